// The recorder's /proc readers: CPU times and resident memory of a process, and the rate of one.
#include "edgefly/recorder/cpu.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <vector>

namespace edgefly::recorder {
namespace {

TEST(ProcessRss, GrowsWithTouchedMemoryAndIsGoneForNoProcess) {
  const auto before = read_process_rss_mib(getpid());
  ASSERT_TRUE(before.has_value());
  EXPECT_GT(*before, 0.5);
  std::vector<char> block(64u << 20, 1);  // 64 MiB, every page touched
  const auto after = read_process_rss_mib(getpid());
  ASSERT_TRUE(after.has_value());
  EXPECT_GT(*after - *before, 60.0) << "before " << *before << " MiB, after " << *after << " MiB";
  EXPECT_EQ(block[block.size() - 1], 1);
  EXPECT_FALSE(read_process_rss_mib(-1).has_value());
}

TEST(ProcessCpu, CountsThisProcessesWork) {
  const auto t0 = read_process_cpu(getpid());
  ASSERT_TRUE(t0.has_value());
  volatile double x = 0.0;
  for (int i = 0; i < 200'000'000; ++i) x = x + 1e-9 * i;
  const auto t1 = read_process_cpu(getpid());
  ASSERT_TRUE(t1.has_value());
  EXPECT_GT(t1->user_s - t0->user_s, 0.02);
  EXPECT_FALSE(read_process_cpu(-1).has_value());
}

TEST(CpuRate, PercentOfOneCoreOverTheInterval) {
  CpuRate rate;
  EXPECT_FALSE(rate.update({1.0, 0.5}, 10.0).has_value());
  const auto r = rate.update({1.5, 0.6}, 12.0);  // 0.5 s user and 0.1 s system in 2 s
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->first, 25.0, 1e-9);
  EXPECT_NEAR(r->second, 5.0, 1e-9);
}

}  // namespace
}  // namespace edgefly::recorder
