// edgefly-sec-discovery-stress: test tool for secure discovery (test/system/security). Starts N DDS
// Security participants in one process, all at once, each with a writer and a reader on one topic,
// and waits until every reader has matched every writer (N each: the N - 1 remote ones and its own
// participant's). It repeats this for R rounds and prints one line per round and a summary the
// tests parse:
//   stress summary: rounds=R complete=C participants=N worst_match_s=X incomplete_pairs=P churn_incomplete_pairs=Q guard=on|off guard_calls=K deferred=D
// (guard_calls: Fast DDS's calls that went through the guard, locked or not; > 0 shows it is on the path;
// deferred: leaving participants' authentication infos the guard destroyed after
// SecurityManager::remove_participant's lock, > 0 shows the deadlock's path goes through it).
// N participants authenticating with each other at the same moment is what makes Fast DDS 2.9.1
// run the handshakes of several remote participants on several threads at once: the race that
// edgefly's auth guard (components/common/src/fastdds_auth_guard.cpp) serializes. With
// EDGEFLY_FASTDDS_AUTH_GUARD=off the same run shows what the guard prevents.
// --churn K: once a round has matched, every participant creates K more readers, all participants
// at once (one thread each), while the others' protected discovery traffic arrives (the second race the guard
// closes: a registration growing a participant's crypto handle list under a receive thread's
// lookup in it; without the guard that reads freed memory, e.g. a SIGSEGV). The round is complete
// when these readers too have matched every writer, and only then torn down: deleting endpoints
// and participants while the churn's discovery traffic is still in flight runs into two defects of
// Fast DDS 2.9.1 that edgefly does not guard against (docs/security.md, "Tearing down under
// discovery load"); --no-settle does it anyway, to reproduce them.
// A watchdog ends a phase (create, match, churn, churn match, tear down) that has not finished in
// --hang-s: it names the round and the phase, prints every thread's stack and, for each thread
// waiting for a mutex or rwlock, the thread that owns it (with gdb installed; the owners need glibc's
// debug symbols, libc6-dbg), and exits 3. --stall-s tests it.
// Exit 0: every round complete; 1: a round timed out with pairs unmatched; 2: bad arguments; 3: hung.
#include "edgefly/common/app.hpp"
#include "edgefly/common/dds.hpp"
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <edgefly/msg/MpcCommandPubSubTypes.h>

#include <CLI/CLI.hpp>

#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <fstream>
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

// The phase the main thread is in, and since when; the watchdog thread reads them.
// Static storage: the detached watchdog may still run while main returns.
struct Phase {
  std::atomic<int> round{0};
  std::atomic<const char*> name{"start"};
  std::atomic<std::int64_t> since_ns{0};
  std::atomic<bool> done{false};
  void enter(int r, const char* n) {
    since_ns = Clock::now().time_since_epoch().count();
    round = r;
    name = n;
  }
};
Phase g_phase;

// gdb (Python): each thread blocked in pthread_mutex_lock / pthread_rwlock_*lock, the lock and its
// owner (a mutex's __owner is the owning thread's LWP; a rwlock records only its writer).
constexpr const char* kLockOwnersPy = R"(import gdb
for th in gdb.selected_inferior().threads():
    th.switch()
    f = gdb.newest_frame()
    for _ in range(8):
        if f is None:
            break
        name = f.name() or ''
        if 'pthread_mutex_lock' in name or 'pthread_rwlock_wrlock' in name or 'pthread_rwlock_rdlock' in name:
            f.select()
            try:
                if 'mutex' in name:
                    m = gdb.parse_and_eval('mutex')['__data']
                    print('lock: LWP %d waits for mutex %s owned by LWP %s' % (th.ptid[1], gdb.parse_and_eval('mutex'), m['__owner']))
                else:
                    r = gdb.parse_and_eval('rwlock')['__data']
                    print('lock: LWP %d waits for rwlock %s writer LWP %s readers %s' % (th.ptid[1], gdb.parse_and_eval('rwlock'), r['__cur_writer'], r['__readers']))
            except gdb.error as e:
                print('lock: LWP %d in %s: %s' % (th.ptid[1], name, e))
            break
        f = f.older()
)";

[[noreturn]] void report_hang(const Phase& phase, double hang_s) {
  std::cout << "stress: HUNG: round " << phase.round.load() << " did not finish its phase '" << phase.name.load()
            << "' in " << hang_s << " s (the Fast DDS hangs known here: docs/security.md)" << std::endl;
  if (std::system("command -v gdb > /dev/null 2>&1") == 0) {
    prctl(PR_SET_PTRACER, PR_SET_PTRACER_ANY, 0, 0, 0);
    const std::string py = "/tmp/edgefly-stress-locks-" + std::to_string(getpid()) + ".py";
    std::ofstream(py) << kLockOwnersPy;
    const std::string cmd = "gdb -p " + std::to_string(getpid()) + " -batch -ex 'set pagination off' -ex 'thread apply all bt' -x " +
                            py + " > " + py + ".out 2>&1; echo \"stress: gdb exit $?\"; grep -E '^(Thread|#|lock: |warning: |Error)' " + py +
                            ".out; rm -f " + py + " " + py + ".out";
    std::cout << "stress: every thread's stack:" << std::endl;
    std::system(cmd.c_str());
  } else {
    std::cout << "stress: (gdb is not installed: no stacks)" << std::endl;
  }
  std::cout.flush();
  _exit(3);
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
  double hang_s = 90.0;
  bool settle = true;
  cli.add_option("--pki", pki, "PKI folder (scripts/make-pki)")->required()->check(CLI::ExistingDirectory);
  cli.add_option("--participants", participants, "participants per round")->check(CLI::Range(2, 32));
  cli.add_option("--rounds", rounds, "rounds")->check(CLI::Range(1, 1000));
  cli.add_option("--timeout", timeout_s, "seconds a round may take to match every pair")->check(CLI::Range(1.0, 120.0));
  cli.add_option("--domain-id", domain, "DDS domain")->check(CLI::Range(0, 232));
  cli.add_option("--churn", churn, "readers each participant creates at once after a round has matched")
      ->check(CLI::Range(0, 1000));
  cli.add_flag("!--no-settle", settle,
               "tear a round down 0.3 s after its churn instead of once every churned reader has matched "
               "(reproduces Fast DDS 2.9.1's teardown races: docs/security.md)");
  cli.add_option("--hang-s", hang_s, "seconds a phase may take before the watchdog reports a hang (> --timeout)")
      ->check(CLI::Range(1.0, 600.0));
  double stall_s = 0.0;
  cli.add_option("--stall-s", stall_s, "test of the watchdog: stay this long in a phase 'stall' before round 1")
      ->check(CLI::Range(0.0, 600.0));
  cli.add_option("--role", role, "identity of every participant (its grant must cover rt/*/test/*)");
  CLI11_PARSE(cli, argc, argv);
  if (hang_s <= timeout_s) {
    std::cerr << "edgefly-sec-discovery-stress: --hang-s " << hang_s << " is not longer than --timeout " << timeout_s
              << ": a round's match phases take up to --timeout, so the watchdog would call them hung; raise --hang-s\n";
    return 2;
  }
  edgefly::app::install_crash_reporter();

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

  Phase& phase = g_phase;
  phase.enter(0, "start");
  std::thread watchdog([hang_s] {
    while (!g_phase.done) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      const auto since = Clock::time_point(Clock::duration(g_phase.since_ns.load()));
      if (!g_phase.done && std::chrono::duration<double>(Clock::now() - since).count() > hang_s) report_hang(g_phase, hang_s);
    }
  });
  watchdog.detach();

  if (stall_s > 0) {
    phase.enter(0, "stall");
    std::this_thread::sleep_for(std::chrono::duration<double>(stall_s));
  }

  int complete = 0, incomplete_pairs = 0, churn_incomplete_pairs = 0;
  double worst_s = 0.0;
  for (int r = 1; r <= rounds; ++r) {
    phase.enter(r, "create");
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
    phase.enter(r, "match");
    int missing = missing_pairs(members);
    while (missing > 0 && std::chrono::duration<double>(Clock::now() - t0).count() < timeout_s) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      missing = missing_pairs(members);
    }
    const double took_s = std::chrono::duration<double>(Clock::now() - t0).count();
    if (missing > 0) {
      incomplete_pairs += missing;
      std::cout << "round " << r << ": INCOMPLETE after " << took_s << " s, " << missing << " (reader, writer) pairs unmatched; readers' matches:";
      for (const auto& m : members) std::cout << ' ' << m.reader->matched();
      std::cout << std::endl;
    } else {
      std::cout << "round " << r << ": every reader matched " << participants << " writers in " << took_s << " s" << std::endl;
    }
    std::vector<std::vector<std::unique_ptr<CommandReader>>> extra(members.size());
    int churn_missing = 0;
    if (churn > 0) {
      phase.enter(r, "churn");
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
      const double created_s = std::chrono::duration<double>(Clock::now() - c0).count();
      // Settled: every new reader has matched every writer and every writer every reader, so the
      // crypto tokens of both sides have been exchanged.
      phase.enter(r, "churn match");
      const int readers_per_writer = participants * (1 + churn);
      const auto churn_missing_pairs = [&] {
        int n = 0;
        for (const auto& readers : extra)
          for (const auto& reader : readers) n += std::max(0, participants - reader->matched());
        for (const auto& m : members) n += std::max(0, readers_per_writer - m.writer->matched());
        return n;
      };
      // Settling cannot succeed in a round whose own pairs did not all match: not waited for then.
      const bool wait = settle && missing == 0;
      const auto s0 = Clock::now();
      churn_missing = churn_missing_pairs();
      while (wait && churn_missing > 0 && std::chrono::duration<double>(Clock::now() - s0).count() < timeout_s) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        churn_missing = churn_missing_pairs();
      }
      const double settle_s = std::chrono::duration<double>(Clock::now() - s0).count();
      std::cout << "round " << r << ": churn, " << churn * participants << " readers created in " << created_s << " s";
      if (!settle) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));  // their discovery traffic still arriving
        churn_missing = 0;
        std::cout << ", torn down unsettled (--no-settle)" << std::endl;
      } else if (!wait) {
        churn_missing = 0;
        std::cout << ", not waited for (the round's own pairs did not all match)" << std::endl;
      } else if (churn_missing == 0) {
        std::cout << ", settled (each matched " << participants << " writers, each writer " << readers_per_writer
                  << " readers) " << settle_s << " s later" << std::endl;
      } else {
        std::cout << ", INCOMPLETE: " << churn_missing << " (reader, writer) pairs unmatched " << timeout_s
                  << " s later" << std::endl;
      }
      churn_incomplete_pairs += churn_missing;
    }
    if (missing == 0 && churn_missing == 0) {
      ++complete;
      worst_s = std::max(worst_s, took_s);
    }
    // Endpoints before participants (a Participant deletes its contained entities anyway). Each
    // participant deleted is one that leaves the others: their ::remove_participant runs.
    phase.enter(r, "tear down");
    extra.clear();
    for (auto& m : members) { m.reader.reset(); m.writer.reset(); }
    members.clear();
  }
  phase.done = true;
  std::cout << "stress summary: rounds=" << rounds << " complete=" << complete << " participants=" << participants
            << " worst_match_s=" << worst_s << " incomplete_pairs=" << incomplete_pairs
            << " churn_incomplete_pairs=" << churn_incomplete_pairs << " guard=" << (guard ? "on" : "off")
            << " guard_calls=" << edgefly::fastdds_auth_guard::calls()
            << " deferred=" << edgefly::fastdds_auth_guard::deferred_destructions() << std::endl;
  return complete == rounds ? 0 : 1;
}
