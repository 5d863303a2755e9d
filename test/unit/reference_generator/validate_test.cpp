// Limit checks: default trajectories pass; too-fast ones are refused with the limit and fix named.
#include "edgefly/common/params.hpp"
#include "edgefly/reference_generator/reference_params.hpp"
#include "edgefly/reference_generator/trajectory.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <limits>

namespace edgefly::reference {
namespace {

std::string all(const std::vector<std::string>& e) {
  std::string s;
  for (const auto& m : e) s += m + "\n";
  return s;
}

bool contains(const std::vector<std::string>& e, const std::string& needle) {
  return all(e).find(needle) != std::string::npos;
}

TEST(ReferenceGeneratorValidate, PaperTrajectoriesAreFlyable) {
  for (const char* type : {"hover", "step", "circle", "helix", "figure8"}) {
    Params p;
    p.type = type;
    EXPECT_TRUE(validate(p).empty()) << type << ":\n" << all(validate(p));
  }
}

TEST(ReferenceGeneratorValidate, TooFastCircleIsRefusedWithTheLimitNamed) {
  Params p;
  p.circle.period_s = 2.0;
  p.limits.max_speed_mps = 10.0;  // isolate the acceleration limit
  const auto e = validate(p);
  // R w^2 = 2 (2 pi / 2)^2 = 19.7 m/s^2; the fix is T >= 2 pi sqrt(R / a_max) = 3.628 s.
  EXPECT_TRUE(contains(e, "circle.period_s=2: peak acceleration 19.7 m/s^2 exceeds limits.max_accel_mps2=6 "
                          "(increase circle.period_s to >= 3.63)"))
      << all(e);
  Params fixed = p;
  fixed.circle.period_s = 3.63;
  fixed.ramp.duration_s = 8.0;
  EXPECT_TRUE(validate(fixed).empty()) << all(validate(fixed));
  fixed.circle.period_s = 3.6;
  EXPECT_TRUE(contains(validate(fixed), "peak acceleration")) << "3.6 s is still too fast";
}

TEST(ReferenceGeneratorValidate, SpeedLimitNamedToo) {
  Params p;
  p.type = "figure8";
  p.figure8.period_s = 3.0;
  p.limits.max_accel_mps2 = 100.0;
  const auto e = validate(p);
  EXPECT_TRUE(contains(e, "figure8.period_s=3: peak speed")) << all(e);
  EXPECT_TRUE(contains(e, "exceeds limits.max_speed_mps=5 (increase figure8.period_s to >= ")) << all(e);
}

TEST(ReferenceGeneratorValidate, ShortRampFromFarAwayIsRefused) {
  Params p;
  p.start.p_m = {-5, -5, 0.5};
  p.ramp.duration_s = 1.0;
  const auto e = validate(p);
  EXPECT_TRUE(contains(e, "ramp.duration_s=1: peak")) << all(e);
  EXPECT_TRUE(contains(e, "increase ramp.duration_s to >= ")) << all(e);
}

TEST(ReferenceGeneratorValidate, NonFiniteAndNonPositiveSizesAreRefused) {
  Params p;
  p.circle.radius_m = -1.0;
  p.helix.period_s = std::numeric_limits<double>::quiet_NaN();
  p.start.p_m = {0, 0};
  const auto e = validate(p);
  EXPECT_TRUE(contains(e, "circle.radius_m=-1: must be finite and > 0")) << all(e);
  EXPECT_TRUE(contains(e, "helix.period_s=nan: must be finite and > 0")) << all(e);
  EXPECT_TRUE(contains(e, "start.p_m: has 2 values, expected 3")) << all(e);
}

TEST(ReferenceGeneratorValidate, FastTimedWaypointsNameTheFile) {
  const std::string path = ::testing::TempDir() + "/edgefly_ref_fast.csv";
  std::ofstream(path) << "0,0,0,2,0\n1,10,0,2,0\n";
  Params p;
  p.type = "waypoints";
  p.waypoints.file = path;
  p.start.p_m = {0, 0, 2};
  p.ramp.duration_s = 0.0;
  const auto e = validate(p);
  EXPECT_TRUE(contains(e, "waypoints.file=" + path + ": peak speed 18.8 m/s")) << all(e);
  EXPECT_TRUE(contains(e, "stretch the times in the file by a factor >= ")) << all(e);
}

TEST(ReferenceGeneratorValidate, UntimedWaypointsRespectTheSpeed) {
  const std::string path = ::testing::TempDir() + "/edgefly_ref_square.yaml";
  std::ofstream(path) << "- [0, 0, 2]\n- [3, 0, 2]\n- [3, 3, 2]\n- [0, 3, 2]\n- [0, 0, 2]\n";
  Params p;
  p.type = "waypoints";
  p.waypoints.file = path;
  p.waypoints.max_speed_mps = 1.5;
  p.start.p_m = {0, 0, 2};
  p.limits.max_speed_mps = 1.5;
  EXPECT_TRUE(validate(p).empty()) << all(validate(p));
}

TEST(ReferenceGeneratorValidate, BoundTableRefusesWithEveryError) {
  Params p;
  params::Table table;
  bind(table, p);
  EXPECT_TRUE(table.validate().empty()) << params::join(table.validate());
  EXPECT_TRUE(table.load_yaml_string("type: circle\ncircle: {period_s: 2}\n").empty());
  EXPECT_DOUBLE_EQ(p.circle.period_s, 2.0);
  const auto errors = params::join(table.validate());
  EXPECT_NE(errors.find("exceeds limits.max_accel_mps2=6"), std::string::npos) << errors;
  EXPECT_FALSE(table.set("type=spiral").empty() && table.validate().empty());
}

}  // namespace
}  // namespace edgefly::reference
