// Line splitting across chunk boundaries, CRLF, long lines; tail capacity; aligned prefixes.
#include <gtest/gtest.h>

#include "edgefly/launch/output_lines.hpp"

namespace edgefly::launch {
namespace {

TEST(LaunchOutputLines, LinesSpanChunksAndCrIsStripped) {
  LineSplitter s;
  EXPECT_TRUE(s.feed("hel").empty());
  EXPECT_EQ(s.partial(), "hel");
  EXPECT_EQ(s.feed("lo\r\nwor"), (std::vector<std::string>{"hello"}));
  EXPECT_EQ(s.feed("ld\n\n"), (std::vector<std::string>{"world", ""}));
  EXPECT_EQ(s.feed("tail"), (std::vector<std::string>{}));
  EXPECT_EQ(s.flush(), "tail");
  EXPECT_EQ(s.flush(), "");
}

TEST(LaunchOutputLines, LongLineIsCutIntoBoundedPieces) {
  LineSplitter s;
  const std::string big(LineSplitter::kMaxLineBytes * 2 + 10, 'x');
  const auto lines = s.feed(big);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].size(), LineSplitter::kMaxLineBytes);
  EXPECT_EQ(s.partial().size(), 10u);
}

TEST(LaunchOutputLines, TailKeepsTheLastN) {
  TailBuffer tail(3);
  for (int i = 0; i < 10; ++i) tail.push(std::to_string(i));
  EXPECT_EQ(std::vector<std::string>(tail.lines().begin(), tail.lines().end()),
            (std::vector<std::string>{"7", "8", "9"}));
}

TEST(LaunchOutputLines, PrefixIsPaddedToTheWidestName) {
  EXPECT_EQ(line_prefix("mpc", 9, 0, false), "mpc       | ");
  EXPECT_EQ(line_prefix("discovery", 9, 0, false), "discovery | ");
  const auto coloured = line_prefix("mpc", 9, 1, true);
  EXPECT_EQ(coloured.rfind("\x1b[", 0), 0u);
  EXPECT_NE(coloured.find("mpc       |"), std::string::npos);
  EXPECT_NE(line_prefix("a", 1, 0, true), line_prefix("a", 1, 1, true));  // neighbours differ in colour
}

}  // namespace
}  // namespace edgefly::launch
