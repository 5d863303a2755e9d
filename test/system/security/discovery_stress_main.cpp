// edgefly-sec-discovery-stress: test tool for secure discovery (test/system/security). Starts N DDS
// Security participants in one process, all at once, each with a writer and a reader on one topic,
// and waits until every reader has matched every writer (N each: the N - 1 remote ones and its own
// participant's). It repeats this for R rounds and prints one line per round and a summary the
// tests parse:
//   stress summary: rounds=R complete=C participants=N worst_match_s=X incomplete_pairs=P guard=on|off guard_calls=K
// (guard_calls: Fast DDS's calls that went through the guard, locked or not; > 0 shows it is on the path).
// N participants authenticating with each other at the same moment is what makes Fast DDS 2.9.1
// run the handshakes of several remote participants on several threads at once: the race that
// edgefly's auth guard (components/common/src/fastdds_auth_guard.cpp) serializes. With
// EDGEFLY_FASTDDS_AUTH_GUARD=off the same run shows what the guard prevents.
// --churn K: once a round has matched, every participant creates K more readers at once, each on
// its own thread, while the others' protected discovery traffic arrives (the second race the guard
// closes: a registration growing a participant's crypto handle list under a receive thread's
// lookup in it; without the guard that reads freed memory, e.g. a SIGSEGV).
// Exit 0: every round complete; 1: a round timed out with pairs unmatched; 2: bad arguments.
#include "edgefly/common/dds.hpp"
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using CommandWriter = edgefly::dds::Writer<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;
using CommandReader = edgefly::dds::Reader<edgefly::msg::MpcCommand, edgefly::msg::MpcCommandPubSubType>;

struct Member {
  std::unique_ptr<edgefly::dds::Participant> participant;
  std::unique_ptr<CommandWriter> writer;
  std::unique_ptr<CommandReader> reader;
};

// The pairs (reader, writer) still missing: sum over readers of N minus the writers each matched.
int missing_pairs(const std::vector<Member>& members) {
  const int n = static_cast<int>(members.size());
  int missing = 0;
  for (const auto& m : members) missing += std::max(0, n - m.reader->matched());
  return missing;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"edgefly-sec-discovery-stress: N secure participants at once, R rounds; every reader must match every writer"};
  std::string pki;
  int participants = 8;
  int rounds = 5;
  double timeout_s = 15.0;
  int domain = 63;
  std::string role = "msg_echo";
  int churn = 0;
  cli.add_option("--pki", pki, "PKI folder (scripts/make-pki)")->required()->check(CLI::ExistingDirectory);
  cli.add_option("--participants", participants, "participants per round")->check(CLI::Range(2, 32));
  cli.add_option("--rounds", rounds, "rounds")->check(CLI::Range(1, 1000));
  cli.add_option("--timeout", timeout_s, "seconds a round may take to match every pair")->check(CLI::Range(1.0, 120.0));
  cli.add_option("--domain-id", domain, "DDS domain")->check(CLI::Range(0, 232));
  cli.add_option("--churn", churn, "readers each participant creates at once after a round has matched")
      ->check(CLI::Range(0, 1000));
  cli.add_option("--role", role, "identity of every participant (its grant must cover rt/*/test/*)");
  CLI11_PARSE(cli, argc, argv);

  edgefly::dds::ParticipantOptions options;
  options.domain_id = domain;
  options.discovery = "simple";
  options.security_dir = pki;
  options.security_role = role;
  const std::string topic = edgefly::dds::topic_name("stress", "test/command");
  const bool guard = edgefly::fastdds_auth_guard::active();
  std::cout << "stress: " << participants << " participants x " << rounds << " rounds on domain " << domain
            << ", auth guard " << (guard ? "on" : "off") << " (" << edgefly::fastdds_auth_guard::describe() << ")"
            << std::endl;

  int complete = 0, incomplete_pairs = 0;
  double worst_s = 0.0;
  for (int r = 1; r <= rounds; ++r) {
    std::vector<Member> members(static_cast<std::size_t>(participants));
    const auto t0 = Clock::now();
    // All participants first (their handshakes start at once), then the endpoints.
    for (int i = 0; i < participants; ++i)
      members[static_cast<std::size_t>(i)].participant =
          std::make_unique<edgefly::dds::Participant>(options, "stress_" + std::to_string(i));
    for (auto& m : members) {
      m.writer = std::make_unique<CommandWriter>(*m.participant, topic, edgefly::dds::Qos::command());
      m.reader = std::make_unique<CommandReader>(*m.participant, topic, edgefly::dds::Qos::command(),
                                                 [](const edgefly::msg::MpcCommand&, const edgefly::dds::SampleMeta&) {});
    }
    int missing = missing_pairs(members);
    while (missing > 0 && std::chrono::duration<double>(Clock::now() - t0).count() < timeout_s) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      missing = missing_pairs(members);
    }
    const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (missing == 0) {
      ++complete;
      worst_s = std::max(worst_s, took_s);
      std::cout << "round " << r << ": complete, every reader matched " << participants << " writers in " << took_s
                << " s" << std::endl;
    } else {
      incomplete_pairs += missing;
      std::cout << "round " << r << ": INCOMPLETE after " << took_s << " s, " << missing << " (reader, writer) pairs unmatched; readers' matches:";
      for (const auto& m : members) std::cout << ' ' << m.reader->matched();
      std::cout << std::endl;
    }
    if (churn > 0) {
      std::vector<std::vector<std::unique_ptr<CommandReader>>> extra(members.size());
      std::vector<std::thread> threads;
      const auto c0 = Clock::now();
      for (std::size_t i = 0; i < members.size(); ++i)
        threads.emplace_back([&, i] {
          for (int k = 0; k < churn; ++k)
            extra[i].push_back(std::make_unique<CommandReader>(
                *members[i].participant, topic, edgefly::dds::Qos::command(),
                [](const edgefly::msg::MpcCommand&, const edgefly::dds::SampleMeta&) {}));
        });
      for (auto& t : threads) t.join();
      std::this_thread::sleep_for(std::chrono::milliseconds(300));  // their discovery traffic still arriving
      std::cout << "round " << r << ": churn, " << churn * participants << " readers created in "
                << std::chrono::duration<double>(Clock::now() - c0).count() << " s" << std::endl;
    }
    // Endpoints before participants (a Participant deletes its contained entities anyway).
    for (auto& m : members) { m.reader.reset(); m.writer.reset(); }
    members.clear();
  }
  std::cout << "stress summary: rounds=" << rounds << " complete=" << complete << " participants=" << participants
            << " worst_match_s=" << worst_s << " incomplete_pairs=" << incomplete_pairs << " guard=" << (guard ? "on" : "off")
            << " guard_calls=" << edgefly::fastdds_auth_guard::calls() << std::endl;
  return complete == rounds ? 0 : 1;
}
