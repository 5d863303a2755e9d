// The Fast DDS 2.9.1 auth race guard (edgefly/common/fastdds_auth_guard.hpp): a test executable
// linked like every component resolves libfastrtps's seven SecurityManager functions to the guard,
// and EDGEFLY_FASTDDS_AUTH_GUARD=off and =no-deferral are seen. That the library really calls it, and what it
// prevents, is shown with secure participants by system.security.discovery_stress.
#include "edgefly/common/fastdds_auth_guard.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <gtest/gtest.h>

#include <cstdlib>

namespace edgefly::fastdds_auth_guard {
namespace {

// The components use libfastrtps; so does this test (the factory is only looked up, nothing starts),
// else the linker drops the library and there is nothing for the guard to stand in front of.
bool fastdds_loaded() { return eprosima::fastdds::dds::DomainParticipantFactory::get_instance() != nullptr; }

TEST(FastddsAuthGuard, ResolvedInAnEdgeflyExecutable) {
  ASSERT_TRUE(fastdds_loaded());
  unsetenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  EXPECT_TRUE(active()) << describe();
  EXPECT_EQ(describe().rfind("on (", 0), 0u) << describe();
}

TEST(FastddsAuthGuard, SwitchedOffByTheEnvironment) {
  ASSERT_TRUE(fastdds_loaded());
  setenv("EDGEFLY_FASTDDS_AUTH_GUARD", "off", 1);
  EXPECT_FALSE(active());
  EXPECT_EQ(describe(), "off (EDGEFLY_FASTDDS_AUTH_GUARD=off)");
  unsetenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  EXPECT_TRUE(active()) << describe();  // the same process, switched back on: the control
}

TEST(FastddsAuthGuard, DeferralSwitchedOffAlone) {
  ASSERT_TRUE(fastdds_loaded());
  setenv("EDGEFLY_FASTDDS_AUTH_GUARD", "no-deferral", 1);
  EXPECT_TRUE(active()) << describe();  // the locks stay
  EXPECT_EQ(describe().rfind("on without the deferral", 0), 0u) << describe();
  unsetenv("EDGEFLY_FASTDDS_AUTH_GUARD");
  EXPECT_EQ(describe().rfind("on (", 0), 0u) << describe();
}

}  // namespace
}  // namespace edgefly::fastdds_auth_guard
