// URDF loader: the shipped airframes load with their published numbers, and broken files are
// refused with a message naming the element/attribute at fault.
#include "edgefly/common/types.hpp"
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

namespace edgefly::vehicle {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string read(const std::string& name) {
  std::ifstream in(std::string(EDGEFLY_URDF_DIR) + "/" + name);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The error message of loading `xml`, or "" when it loads.
std::string load_error(const std::string& xml, const UrdfOptions& o = {}) {
  try {
    load_urdf_string(xml, o, "test.urdf");
  } catch (const UrdfError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << "fixture text not found: " << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

TEST(UrdfLoader, FireflyHasThePublishedRotorSFigures) {
  const VehicleParams p = load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/firefly.urdf");
  EXPECT_EQ(p.name, "firefly");
  EXPECT_DOUBLE_EQ(p.mass_kg, 1.5);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(0, 0), 0.0347563);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(1, 1), 0.0458929);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(2, 2), 0.0977);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(0, 1), 0.0);
  EXPECT_DOUBLE_EQ(p.motor_constant_n_s2, 8.54858e-06);
  EXPECT_DOUBLE_EQ(p.moment_constant_m, 0.016);
  EXPECT_DOUBLE_EQ(p.time_constant_up_s, 0.0125);
  EXPECT_DOUBLE_EQ(p.time_constant_down_s, 0.025);
  EXPECT_DOUBLE_EQ(p.max_rot_velocity_rad_s, 838.0);
  EXPECT_DOUBLE_EQ(p.rotor_drag_coefficient, 8.06428e-05);
  ASSERT_EQ(p.rotor_count(), 6);
  for (int i = 0; i < 6; ++i) {
    const RotorParams& r = p.rotors[static_cast<std::size_t>(i)];
    EXPECT_EQ(r.link_name, "rotor_" + std::to_string(i));
    EXPECT_NEAR(std::hypot(r.p_B.x(), r.p_B.y()), 0.215, 1e-8) << r.link_name;
    // 60 deg spacing starting 30 deg left of the nose (RotorS layout)
    const double expected_rad = wrap_pi((30.0 + 60.0 * i) * kPi / 180.0);
    EXPECT_NEAR(wrap_pi(std::atan2(r.p_B.y(), r.p_B.x()) - expected_rad), 0.0, 1e-7) << r.link_name;
    EXPECT_EQ(r.spin, i % 2 == 0 ? 1 : -1) << r.link_name;  // alternating, rotor 0 ccw
  }
  EXPECT_NEAR(p.max_total_thrust_n(), 6 * 8.54858e-06 * 838.0 * 838.0, 1e-9);
  EXPECT_NEAR(p.hover_rotor_speed_rad_s(kGravity_mps2), std::sqrt(1.5 * kGravity_mps2 / (6 * 8.54858e-06)), 1e-9);
}

TEST(UrdfLoader, QuadrotorLoads) {
  const VehicleParams p = load_urdf_file(std::string(EDGEFLY_URDF_DIR) + "/quadrotor.urdf");
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.68);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(0, 0), 0.007);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(1, 1), 0.007);
  EXPECT_DOUBLE_EQ(p.inertia_B_kgm2(2, 2), 0.012);
  EXPECT_DOUBLE_EQ(p.motor_constant_n_s2, 8.54858e-06);
  EXPECT_DOUBLE_EQ(p.moment_constant_m, 0.016);
  EXPECT_DOUBLE_EQ(p.max_rot_velocity_rad_s, 838.0);
  ASSERT_EQ(p.rotor_count(), 4);
  for (int i = 0; i < 4; ++i) {
    const RotorParams& r = p.rotors[static_cast<std::size_t>(i)];
    EXPECT_NEAR(std::hypot(r.p_B.x(), r.p_B.y()), 0.17, 1e-9);
    EXPECT_NEAR(wrap_pi(std::atan2(r.p_B.y(), r.p_B.x()) - wrap_pi(i * kPi / 2.0)), 0.0, 1e-9);
    EXPECT_EQ(r.spin, i % 2 == 0 ? -1 : 1);  // front cw, left ccw, ...
  }
}

TEST(UrdfLoader, MissingInertialIsRefusedNamingTheElement) {
  const std::string xml = std::regex_replace(read("firefly.urdf"), std::regex("<inertial>\\s*<origin[\\s\\S]*?</inertial>"), "");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("<link name=\"base_link\">"), std::string::npos) << e;
  EXPECT_NE(e.find("<inertial> missing"), std::string::npos) << e;
}

TEST(UrdfLoader, MissingRotorsAreRefused) {
  std::string xml = read("firefly.urdf");
  xml = std::regex_replace(xml, std::regex("<joint name=\"rotor_[\\s\\S]*?</joint>"), "");
  xml = std::regex_replace(xml, std::regex("<link name=\"rotor_[\\s\\S]*?</link>"), "");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("rotors: no link named rotor_N"), std::string::npos) << e;
}

TEST(UrdfLoader, NegativeMassIsRefusedWithTheValue) {
  const std::string e = load_error(replace(read("firefly.urdf"), "<mass value=\"1.5\"/>", "<mass value=\"-1.5\"/>"));
  EXPECT_NE(e.find("<mass value=\"-1.5\">: must be > 0 kg"), std::string::npos) << e;
}

TEST(UrdfLoader, NonPositiveDefiniteInertiaIsRefused) {
  const std::string e = load_error(replace(read("firefly.urdf"), "ixx=\"0.0347563\"", "ixx=\"-0.0347563\""));
  EXPECT_NE(e.find("<inertia>: not positive definite"), std::string::npos) << e;
}

TEST(UrdfLoader, BadExtensionAttributesAreRefusedByName) {
  const std::string ff = read("firefly.urdf");
  std::string e = load_error(replace(ff, "motor_constant=\"8.54858e-06\"", "motor_constant=\"abc\""));
  EXPECT_NE(e.find("motor_constant=\"abc\": not a finite number"), std::string::npos) << e;
  e = load_error(replace(ff, "motor_constant=\"8.54858e-06\"", "motor_constant=\"nan\""));
  EXPECT_NE(e.find("motor_constant=\"nan\": not a finite number"), std::string::npos) << e;
  e = load_error(replace(ff, "time_constant_down=\"0.025\"", "time_constant_down=\"0\""));
  EXPECT_NE(e.find("time_constant_down=\"0\": must be > 0"), std::string::npos) << e;
  e = load_error(replace(ff, "max_rot_velocity=\"838\"", ""));
  EXPECT_NE(e.find("max_rot_velocity: missing"), std::string::npos) << e;
  e = load_error(replace(ff, "body_drag=\"0.02 0.02 0.03\"", "body_drag=\"0.02 0.03\""));
  EXPECT_NE(e.find("body_drag=\"0.02 0.03\": needs three finite numbers"), std::string::npos) << e;
  e = load_error(replace(ff, "rotor_drag_coefficient=", "rotor_drag_coeficient="));
  EXPECT_NE(e.find("rotor_drag_coeficient=\"8.06428e-05\": unknown"), std::string::npos) << e;
  e = load_error(std::regex_replace(ff, std::regex("<edgefly_multirotor[^>]*/>"), ""));
  EXPECT_NE(e.find("<edgefly_multirotor>: element missing"), std::string::npos) << e;
}

TEST(UrdfLoader, EveryProblemIsReportedAtOnce) {
  std::string xml = replace(read("firefly.urdf"), "<mass value=\"1.5\"/>", "<mass value=\"0\"/>");
  xml = replace(xml, "moment_constant=\"0.016\"", "moment_constant=\"-0.016\"");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("<mass value=\"0\">"), std::string::npos) << e;
  EXPECT_NE(e.find("moment_constant=\"-0.016\""), std::string::npos) << e;
}

TEST(UrdfLoader, RotorAxisMustBeVertical) {
  const std::string xml = replace(read("firefly.urdf"), "<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1 0 0\"/>");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("<joint name=\"rotor_0_joint\"><axis xyz>"), std::string::npos) << e;
}

TEST(UrdfLoader, ExtensionSpinOverridesTheAxisSign) {
  // RotorS-converted URDFs give every rotor axis +z and the direction elsewhere.
  std::string xml = std::regex_replace(read("quadrotor.urdf"), std::regex("<axis xyz=\"0 0 -1\"/>"), "<axis xyz=\"0 0 1\"/>");
  xml = replace(xml, "body_drag=\"0.01 0.01 0.015\"/>",
                "body_drag=\"0.01 0.01 0.015\"><rotor link=\"rotor_0\" spin=\"cw\"/><rotor link=\"rotor_2\" spin=\"cw\"/>"
                "</edgefly_multirotor>");
  const VehicleParams p = load_urdf_string(xml);
  ASSERT_EQ(p.rotor_count(), 4);
  EXPECT_EQ(p.rotors[0].spin, -1);
  EXPECT_EQ(p.rotors[1].spin, 1);
  EXPECT_EQ(p.rotors[2].spin, -1);
  EXPECT_EQ(p.rotors[3].spin, 1);
  const std::string e = load_error(replace(xml, "<rotor link=\"rotor_0\" spin=\"cw\"/>", "<rotor link=\"rotor_9\" spin=\"up\"/>"));
  EXPECT_NE(e.find("spin=\"up\": must be \"ccw\" or \"cw\""), std::string::npos) << e;
}

TEST(UrdfLoader, AllSameSpinHasNoYawAuthority) {
  const std::string xml = std::regex_replace(read("quadrotor.urdf"), std::regex("<axis xyz=\"0 0 -1\"/>"), "<axis xyz=\"0 0 1\"/>");
  const std::string e = load_error(xml);
  EXPECT_NE(e.find("allocation rank 3 < 4"), std::string::npos) << e;
}

TEST(UrdfLoader, BaseLinkAndCoMChecks) {
  UrdfOptions o;
  o.base_link = "body";
  std::string e = load_error(read("quadrotor.urdf"), o);
  EXPECT_NE(e.find("<link name=\"body\">: not found"), std::string::npos) << e;
  e = load_error(replace(read("quadrotor.urdf"), "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>", "<origin xyz=\"0 0 0.05\" rpy=\"0 0 0\"/>"));
  EXPECT_NE(e.find("the CoM must be at the base link origin"), std::string::npos) << e;
}

TEST(UrdfLoader, InertiaInARotatedInertialFrameIsExpressedInBodyAxes) {
  // ixx/iyy swapped in a frame yawed by 90 deg is the original tensor in body axes.
  std::string xml = replace(read("firefly.urdf"), "<origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>",
                            "<origin xyz=\"0 0 0\" rpy=\"0 0 1.5707963267948966\"/>");
  xml = replace(xml, "ixx=\"0.0347563\" ixy=\"0\" ixz=\"0\" iyy=\"0.0458929\"", "ixx=\"0.0458929\" ixy=\"0\" ixz=\"0\" iyy=\"0.0347563\"");
  const VehicleParams p = load_urdf_string(xml);
  EXPECT_NEAR(p.inertia_B_kgm2(0, 0), 0.0347563, 1e-12);
  EXPECT_NEAR(p.inertia_B_kgm2(1, 1), 0.0458929, 1e-12);
}

TEST(UrdfLoader, UnreadableInputIsRefused) {
  EXPECT_THROW(load_urdf_file("/nonexistent/firefly.urdf"), UrdfError);
  EXPECT_NE(load_error("<robot name=\"x\"><link name=\"base_link\"/><joint").find("XML parse error"), std::string::npos);
  EXPECT_NE(load_error("<robot name=\"x\"><link name=\"base_link\"/><joint name=\"j\" type=\"fixed\">"
                       "<parent link=\"base_link\"/><child link=\"nope\"/></joint></robot>")
                .find("urdfdom refused"),
            std::string::npos);
}

// Joints that close a loop made urdfdom leak the loop's links (a shared_ptr cycle) when it refused the
// file (test/fuzz/regressions/urdf_loader, LeakSanitizer). Loops are refused first, naming the joints.
TEST(UrdfLoader, JointLoopsAreRefusedBeforeParsing) {
  const std::string ok = read("firefly.urdf");
  // A joint whose first <child> is its own parent (urdfdom reads the first of each).
  const std::string self = replace(ok, "<child link=\"rotor_0\"/>", "<child link=\"base_link\"/><child link=\"rotor_0\"/>");
  std::string e = load_error(self);
  EXPECT_NE(e.find("loop"), std::string::npos) << e;
  EXPECT_NE(e.find("link \"base_link\" is its own ancestor through joint(s) \"rotor_0_joint\""), std::string::npos) << e;
  // Two joints back to back: rotor_0 -> base_link closes base_link -> rotor_0.
  const std::string two = replace(ok, "</robot>",
                                  "<joint name=\"back\" type=\"fixed\"><parent link=\"rotor_0\"/>"
                                  "<child link=\"base_link\"/></joint></robot>");
  e = load_error(two);
  EXPECT_NE(e.find("\"rotor_0_joint\""), std::string::npos) << e;
  EXPECT_NE(e.find("\"back\""), std::string::npos) << e;
  EXPECT_EQ(e.find("\"rotor_1_joint\""), std::string::npos) << e;  // not in the loop
}

// A truncated multi-byte UTF-8 sequence made TinyXML 2.6 (inside urdfdom) read past the buffer
// (test/fuzz/regressions/urdf_loader); such text is refused before parsing, naming byte and line.
TEST(UrdfLoader, TextThatIsNotUtf8IsRefusedBeforeParsing) {
  const std::string ok = read("firefly.urdf");
  EXPECT_EQ(load_error(ok + "<!-- caf\xC3\xA9 \xE2\x82\xAC \xF0\x9F\x9A\x81 -->"), "");
  const std::string truncated = ok + "\n<\xE0\xE0";
  const std::string e = load_error(truncated);
  EXPECT_NE(e.find("byte " + std::to_string(ok.size() + 2)), std::string::npos) << e;
  EXPECT_NE(e.find("0xE0"), std::string::npos) << e;
  EXPECT_NE(e.find("UTF-8"), std::string::npos) << e;
  EXPECT_NE(load_error(ok + "\xC0\x80").find("UTF-8"), std::string::npos);        // overlong NUL
  EXPECT_NE(load_error(ok + "\xED\xA0\x80").find("UTF-8"), std::string::npos);    // surrogate
  EXPECT_NE(load_error(std::string("<robot\0>", 8)).find("NUL"), std::string::npos);
}

// urdfdom 3.0 hands error messages that quote the file to console_bridge as a printf format: a "%n"
// in a bad value crashed it (test/fuzz/regressions/urdf_loader). '%' is refused before parsing.
TEST(UrdfLoader, PercentSignIsRefusedBeforeParsing) {
  std::string bad = read("firefly.urdf");
  const auto at = bad.find("<mass value=\"") + 13;
  bad.insert(at, "%n%s");
  const std::string e = load_error(bad);
  EXPECT_NE(e.find("byte " + std::to_string(at)), std::string::npos) << e;
  EXPECT_NE(e.find("'%'"), std::string::npos) << e;
}

}  // namespace
}  // namespace edgefly::vehicle
