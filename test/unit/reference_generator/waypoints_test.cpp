// Waypoint files (YAML, CSV) and the waypoint trajectory through them.
#include "edgefly/reference_generator/trajectory.hpp"
#include "edgefly/reference_generator/waypoints.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace edgefly::reference {
namespace {

std::string write_file(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/edgefly_ref_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(ReferenceGeneratorWaypoints, LoadsTimedYaml) {
  const std::string path = write_file("timed.yaml",
                                      "waypoints:\n"
                                      "  - [0, 0, 0, 1, 0]\n"
                                      "  - [4, 2, 0, 1.5, 0.5]\n"
                                      "  - {t: 8, x: 2, y: 2, z: 2, yaw: 1.0}\n");
  const WaypointList w = load_waypoints(path);
  ASSERT_EQ(w.points.size(), 3u);
  EXPECT_TRUE(w.timed);
  EXPECT_DOUBLE_EQ(w.points[1].t_s, 4.0);
  EXPECT_DOUBLE_EQ(w.points[2].p_W.y(), 2.0);
  EXPECT_DOUBLE_EQ(w.points[2].yaw_rad, 1.0);
}

TEST(ReferenceGeneratorWaypoints, LoadsCsvWithHeaderAndComments) {
  const std::string path = write_file("plain.csv",
                                      "# a square at 2 m\n"
                                      "x,y,z\n"
                                      "0,0,2\n"
                                      "2, 0, 2   # corner\n"
                                      "\n"
                                      "2,2,2\n"
                                      "0,2,2\n");
  const WaypointList w = load_waypoints(path);
  ASSERT_EQ(w.points.size(), 4u);
  EXPECT_FALSE(w.timed);
  EXPECT_DOUBLE_EQ(w.points[3].p_W.y(), 2.0);
  // Times from the speed limit: 2 m at 1 m/s -> 1.875 * 2 / 1 = 3.75 s per segment.
  const auto t = waypoint_times(w, 1.0, 6.0, 0.5);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[1], 3.75, 1e-12);
  EXPECT_NEAR(t[3], 11.25, 1e-12);
}

TEST(ReferenceGeneratorWaypoints, ErrorsNameTheFileAndRow) {
  auto message = [](const std::string& text) {
    try {
      parse_waypoints_csv(text, "bad.csv");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("0,0,1\n1,1\n").find("row 2 has 2 values"), std::string::npos) << message("0,0,1\n1,1\n");
  EXPECT_NE(message("0,0,0,1,0\n0,1,0,1,0\n").find("not after the previous"), std::string::npos);
  EXPECT_NE(message("0,0,1\nnan,1,1\n").find("non-finite"), std::string::npos);
  EXPECT_NE(message("0,0,1\n").find("at least 2"), std::string::npos);
  EXPECT_NE(message("0,0,1\n1,1,x\n").find("line 2"), std::string::npos);
  EXPECT_THROW(load_waypoints("/nonexistent/w.yaml"), std::invalid_argument);
}

TEST(ReferenceGeneratorWaypoints, TrajectoryPassesTimedPointsC2) {
  Params p;
  p.type = "waypoints";
  p.waypoints.file = write_file("path.csv", "t,x,y,z,yaw\n0,0,0,1,0\n3,2,0,1.5,0\n5,2,2,2,0\n9,0,2,1,0\n");
  p.ramp.duration_s = 0.0;
  p.start.p_m = {0, 0, 1};
  const Trajectory tr = Trajectory::from_params(p);
  EXPECT_DOUBLE_EQ(tr.duration_s(), 9.0);
  EXPECT_LT((tr.sample(3.0).p_W - Eigen::Vector3d(2, 0, 1.5)).norm(), 1e-9);
  EXPECT_LT((tr.sample(5.0).p_W - Eigen::Vector3d(2, 2, 2)).norm(), 1e-9);
  EXPECT_LT(tr.sample(9.0).v_W.norm(), 1e-9);
  EXPECT_LT((tr.sample(20.0).p_W - Eigen::Vector3d(0, 2, 1)).norm(), 1e-9);
  const double eps = 1e-7;
  for (double tj : {3.0, 5.0}) {
    const ReferenceSample l = tr.sample(tj - eps), r = tr.sample(tj + eps);
    EXPECT_LT((l.v_W - r.v_W).norm(), 1e-5) << tj;
    EXPECT_LT((l.a_W - r.a_W).norm(), 1e-4) << tj;
    EXPECT_GT(tr.sample(tj).v_W.norm(), 0.1) << "flies through waypoint at t=" << tj;
  }
}

TEST(ReferenceGeneratorWaypoints, YawFromTheFileOrTheChords) {
  Params p;
  p.type = "waypoints";
  p.ramp.duration_s = 0.0;
  p.waypoints.file = write_file("yaw.yaml", "- [0, 0, 0, 1, 0]\n- [4, 2, 0, 1, 3.0]\n- [8, 2, 2, 1, -3.0]\n");
  p.yaw.mode = "waypoints";
  const Trajectory tr = Trajectory::from_params(p);
  EXPECT_NEAR(tr.sample(4.0).yaw_rad, 3.0, 1e-9);
  // 3.0 -> -3.0 unwrapped is a 0.28 rad turn through pi, not 6 rad the long way.
  EXPECT_NEAR(wrap_pi(tr.sample(8.0).yaw_rad - (-3.0)), 0.0, 1e-9);
  EXPECT_LT(std::fabs(tr.sample(6.0).yaw_rate_rad_s), 0.2);
  p.yaw.mode = "tangent";
  const Trajectory tangent = Trajectory::from_params(p);
  EXPECT_NEAR(tangent.sample(0.0).yaw_rad, 0.0, 1e-9);                     // first chord along +x
  EXPECT_NEAR(tangent.sample(4.0).yaw_rad, 3.14159265358979 / 4, 1e-9);   // bisector of +x and +y
  EXPECT_NEAR(tangent.sample(8.0).yaw_rad, 3.14159265358979 / 2, 1e-9);   // last chord along +y
}

}  // namespace
}  // namespace edgefly::reference
