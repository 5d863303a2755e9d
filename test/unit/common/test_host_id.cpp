// Host id: which kernel, hence which clock, a stamp came from (the relay splits T_ttre / T_tter
// exactly when the edge's id equals its own). Same boot id -> same id, different -> different, the
// file's line ending does not matter, and no boot id is no id (0, which never matches).
// One implementation: edgefly/common/host_id.hpp; the relay core's host_id.hpp only re-exports it.
#include "edgefly/common/host_id.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <string>

namespace edgefly {
namespace {

constexpr const char* kBootA = "6c1d8f0e-3b1a-4f6e-9a51-2f3c7d9e4b10";
constexpr const char* kBootB = "6c1d8f0e-3b1a-4f6e-9a51-2f3c7d9e4b11";  // one character apart

TEST(CommonHostId, Fnv1a64KnownVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST(CommonHostId, SameBootIdSameHostDifferentBootIdDifferentHost) {
  const std::uint64_t a = host_id_from_boot_id(kBootA);
  EXPECT_NE(a, 0u);
  EXPECT_EQ(a, fnv1a64(kBootA));
  EXPECT_EQ(host_id_from_boot_id(kBootA), a);
  // As read from /proc: with a line feed (or CR LF, spaces, a tab) it is the same host.
  for (const char* tail : {"\n", "\r\n", "  \n", "\t\n"})
    EXPECT_EQ(host_id_from_boot_id(std::string(kBootA) + tail), a) << "tail " << static_cast<int>(tail[0]);
  EXPECT_NE(host_id_from_boot_id(kBootB), a);
  std::set<std::uint64_t> ids;
  for (int i = 0; i < 1000; ++i) ids.insert(host_id_from_boot_id(std::string(kBootA).substr(0, 30) + std::to_string(i)));
  EXPECT_EQ(ids.size(), 1000u) << "1000 boot ids, 1000 hosts";
}

TEST(CommonHostId, NoBootIdIsNoHost) {
  EXPECT_EQ(host_id_from_boot_id(""), 0u);
  EXPECT_EQ(host_id_from_boot_id("\n"), 0u);
  EXPECT_EQ(host_id_from_boot_id("  \r\n"), 0u);
}

TEST(CommonHostId, ThisHostIsItsBootIdFile) {
  std::ifstream f("/proc/sys/kernel/random/boot_id");
  std::string line;
  ASSERT_TRUE(f && std::getline(f, line)) << "/proc/sys/kernel/random/boot_id unreadable (Linux has it)";
  EXPECT_EQ(host_id(), host_id_from_boot_id(line));
  EXPECT_NE(host_id(), 0u);
  EXPECT_EQ(host_id(), host_id()) << "stable within a boot";
}

}  // namespace
}  // namespace edgefly
