// ${VAR} expansion: precedence (--var > environment > defaults), fallbacks, escapes, errors.
#include <gtest/gtest.h>

#include "edgefly/launch/expand.hpp"

namespace edgefly::launch {
namespace {

using Env = std::map<std::string, std::string>;

TEST(LaunchExpand, PrecedenceIsVarThenEnvironmentThenDefault) {
  Variables vars(Env{{"A", "env-a"}, {"B", "env-b"}});
  vars.set_default("A", "default-a");
  vars.set_default("C", "default-c");
  vars.set("B", "cli-b");
  EXPECT_EQ(expand("${A}/${B}/${C}", vars), "env-a/cli-b/default-c");
}

TEST(LaunchExpand, FallbackUsedOnlyWhenUndefinedAndIsExpandedItself) {
  Variables vars(Env{{"HOME", "/home/u"}});
  EXPECT_EQ(expand("${MISSING:-${HOME}/runs}", vars), "/home/u/runs");
  EXPECT_EQ(expand("${HOME:-unused}", vars), "/home/u");
  EXPECT_EQ(expand("${MISSING:-}", vars), "");
}

TEST(LaunchExpand, ShellDollarTextPassesThroughAndEscapeGivesLiteral) {
  Variables vars(Env{{"X", "1"}});
  EXPECT_EQ(expand("echo $$ $1 $X ${X}", vars), "echo $$ $1 $X 1");
  EXPECT_EQ(expand("$${X}", vars), "${X}");
  EXPECT_EQ(expand("cost$", vars), "cost$");
}

TEST(LaunchExpand, UndefinedVariableNamesItAndTheFix) {
  Variables vars;
  try {
    expand("runs/${RUN_NAME}", vars);
    FAIL() << "expected ExpandError";
  } catch (const ExpandError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("${RUN_NAME}"), std::string::npos) << what;
    EXPECT_NE(what.find("--var RUN_NAME="), std::string::npos) << what;
  }
}

TEST(LaunchExpand, MalformedReferencesAreErrors) {
  Variables vars(Env{{"X", "1"}});
  EXPECT_THROW(expand("${X", vars), ExpandError);
  EXPECT_THROW(expand("${1X}", vars), ExpandError);
  EXPECT_THROW(expand("${}", vars), ExpandError);
}

TEST(LaunchExpand, ParseAssignmentSplitsAtFirstEquals) {
  EXPECT_EQ(parse_assignment("K=a=b"), (std::pair<std::string, std::string>{"K", "a=b"}));
  EXPECT_EQ(parse_assignment("K="), (std::pair<std::string, std::string>{"K", ""}));
  EXPECT_THROW(parse_assignment("novalue"), std::invalid_argument);
  EXPECT_THROW(parse_assignment("=v"), std::invalid_argument);
  EXPECT_THROW(parse_assignment("BAD-KEY=v"), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::launch
