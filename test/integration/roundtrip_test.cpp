// Two processes over real DDS: every message type goes to edgefly-msg-echo and back, field by field
// equal; registered type names are ROS 2's; once with simple discovery, once through a real
// `fastdds discovery` server process.
#include "message_types.hpp"
#include "process.hpp"

#include "edgefly/common/dds.hpp"

#include <gtest/gtest.h>

#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <optional>

using namespace std::chrono_literals;
using edgefly::test::Process;

namespace {

std::string echo_bin() { return EDGEFLY_MSG_ECHO_BIN; }

template <class Msg, class PubSub>
void round_trip(edgefly::dds::Participant& participant, const std::string& ns, const std::string& slug) {
  std::mutex m;
  std::condition_variable cv;
  std::optional<Msg> got;
  edgefly::dds::Reader<Msg, PubSub> reader(participant, edgefly::dds::topic_name(ns, "test/" + slug + "/pong"),
                                           edgefly::dds::Qos::stream(10), [&](const Msg& msg, const auto&) {
                                             std::lock_guard<std::mutex> lock(m);
                                             got = msg;
                                             cv.notify_all();
                                           });
  edgefly::dds::Writer<Msg, PubSub> writer(participant, edgefly::dds::topic_name(ns, "test/" + slug + "/ping"),
                                           edgefly::dds::Qos::stream(10));
  ASSERT_TRUE(writer.wait_for_matched(1, 15s)) << slug << ": echo never matched the ping writer";
  ASSERT_TRUE(reader.wait_for_matched(1, 15s)) << slug << ": echo never matched the pong reader";
  Msg sent;
  edgefly::test::Filler{}.fill(sent);
  // Matching is seen by each side at its own time: resend until the echo's reply arrives (bounded).
  std::unique_lock<std::mutex> lock(m);
  bool replied = false;
  for (int attempt = 0; attempt < 25 && !replied; ++attempt) {
    ASSERT_TRUE(writer.write(sent));
    replied = cv.wait_for(lock, 200ms, [&] { return got.has_value(); });
  }
  ASSERT_TRUE(replied) << slug << ": no reply within 5 s";
  EXPECT_TRUE(*got == sent) << slug << ": reply differs from what was sent";
  Msg blank;
  EXPECT_FALSE(blank == sent) << slug << ": the filler left the sample at its defaults";
}

void run_all(const edgefly::dds::ParticipantOptions& opts, const std::string& ns) {
  edgefly::dds::Participant participant(opts, "roundtrip_test");
#define EDGEFLY_RT(Msg, PubSub, Name)                                       \
  {                                                                         \
    SCOPED_TRACE(#Msg);                                                     \
    round_trip<Msg, PubSub>(participant, ns, edgefly::test::type_slug(#Msg)); \
  }
  EDGEFLY_MESSAGE_TYPES(EDGEFLY_RT)
#undef EDGEFLY_RT
}

std::string unique_ns(const char* what) { return std::string("rt_") + what + "_" + std::to_string(getpid()); }

}  // namespace

TEST(MessagesRos2, RegisteredTypeNamesAreRos2Convention) {
#define EDGEFLY_NAME(Msg, PubSub, Name) \
  {                                     \
    PubSub t;                           \
    EXPECT_STREQ(t.getName(), Name);    \
  }
  EDGEFLY_MESSAGE_TYPES(EDGEFLY_NAME)
#undef EDGEFLY_NAME
  EXPECT_EQ(edgefly::dds::topic_name("uav1", "odometry"), "rt/uav1/odometry");
}

TEST(MessagesRoundTrip, EveryTypeSimpleDiscovery) {
  const std::string ns = unique_ns("simple");
  Process echo({echo_bin(), "--namespace", ns, "--set", "dds.discovery=simple"});
  ASSERT_TRUE(echo.wait_for_output("echoing", 10s)) << echo.output();
  edgefly::dds::ParticipantOptions opts;
  opts.discovery = "simple";
  run_all(opts, ns);
}

// Fast DDS 2.9 makes a simple participant a client of ROS_DISCOVERY_SERVER when it is set; an explicit
// dds.discovery=simple must still be simple (DDS Security needs it). The server named here does not
// exist, so both sides would wait for it forever without the override.
TEST(MessagesRoundTrip, ExplicitSimpleDiscoveryIgnoresRosDiscoveryServer) {
  const std::string dead_server = "127.0.0.1:" + std::to_string(edgefly::test::free_port());
  ::setenv("ROS_DISCOVERY_SERVER", dead_server.c_str(), 1);
  const std::string ns = unique_ns("simple_env");
  Process echo({echo_bin(), "--namespace", ns, "--domain-id", "8", "--set", "dds.discovery=simple",
                "--set", "dds.interfaces=127.0.0.1"});
  ASSERT_TRUE(echo.wait_for_output("echoing", 10s)) << echo.output();
  EXPECT_NE(echo.output().find("discovery simple, transport default: SHM+UDPv4 (UDP on 127.0.0.1)"), std::string::npos)
      << echo.output();
  edgefly::dds::ParticipantOptions opts;
  opts.domain_id = 8;
  opts.discovery = "simple";
  opts.interfaces = "127.0.0.1";
  run_all(opts, ns);
  EXPECT_EQ(std::getenv("ROS_DISCOVERY_SERVER"), nullptr);
}

TEST(MessagesRoundTrip, EveryTypeThroughDiscoveryServer) {
  const int port = edgefly::test::free_port();
  const std::string server = "127.0.0.1:" + std::to_string(port);
  Process discovery({"fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)});
  ASSERT_TRUE(discovery.wait_for_output("Server is running", 10s)) << discovery.output();
  const std::string ns = unique_ns("server");
  // A different domain than the simple-discovery test, and no multicast peers: only the server links them.
  Process echo({echo_bin(), "--namespace", ns, "--domain-id", "7", "--set", "dds.discovery=client",
                "--discovery-server", server});
  ASSERT_TRUE(echo.wait_for_output("echoing", 10s)) << echo.output();
  edgefly::dds::ParticipantOptions opts;
  opts.domain_id = 7;
  opts.discovery = "client";
  opts.discovery_servers = server;
  run_all(opts, ns);
}

TEST(Config, BadKeyExitsTwoNamingTheKey) {
  Process bad({echo_bin(), "--set", "dds.domain_idd=3"});
  EXPECT_EQ(bad.wait(10s), 2);
  EXPECT_NE(bad.output().find("dds.domain_idd"), std::string::npos) << bad.output();
}

TEST(Config, BadInterfaceExitsTwoNamingKeyAndValue) {
  Process bad({echo_bin(), "--set", "dds.interfaces=127.0.0.1,wlan0"});
  EXPECT_EQ(bad.wait(10s), 2);
  EXPECT_NE(bad.output().find("dds.interfaces: 'wlan0' is not an IPv4 address"), std::string::npos) << bad.output();
}

TEST(Config, OutOfRangeValueNamesKeyValueAndRange) {
  Process bad({echo_bin(), "--domain-id", "500"});
  EXPECT_EQ(bad.wait(10s), 2);
  const std::string out = bad.output();
  EXPECT_NE(out.find("dds.domain_id: 500 is outside the allowed range [0, 232]"), std::string::npos) << out;
}

TEST(Config, HelpListsOptions) {
  Process help({echo_bin(), "--help"});
  EXPECT_EQ(help.wait(10s), 0);
  EXPECT_NE(help.output().find("--discovery-server"), std::string::npos) << help.output();
}
