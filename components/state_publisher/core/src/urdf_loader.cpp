// Reads a multirotor URDF: urdfdom gives the links, joints and inertials; the <edgefly_multirotor>
// extension element (urdfdom drops elements it does not know) and the joint-graph check read one
// parse by TinyXML 1, the parser urdfdom itself uses, so both see the document urdfdom will see.
// Every problem found is reported at once, each naming the element/attribute, the value and the fix.
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <tinyxml.h>  // TinyXML 1 (libtinyxml 2.6), as inside urdfdom
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace edgefly::vehicle {
namespace {

constexpr const char* kExtension = "edgefly_multirotor";
// A rotor axis within ~0.08 deg of body z counts as vertical; beyond that the thrust-along-z model
// would silently drop a lateral force.
constexpr double kVerticalAxisTol = 1e-6;
// The model puts the body origin at the CoM; a 1 micrometre offset is below any URDF's precision.
constexpr double kComOffsetTol_m = 1e-6;

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(9);
  os << v;
  return os.str();
}

std::string fmt(const Eigen::Vector3d& v) { return "(" + fmt(v.x()) + " " + fmt(v.y()) + " " + fmt(v.z()) + ")"; }

struct Pose {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

Pose to_pose(const urdf::Pose& u) {
  Pose out;
  double x = 0, y = 0, z = 0, w = 1;
  u.rotation.getQuaternion(x, y, z, w);
  out.q = Eigen::Quaterniond(w, x, y, z).normalized();
  out.p = Eigen::Vector3d(u.position.x, u.position.y, u.position.z);
  return out;
}

// a_T_c = a_T_b * b_T_c
Pose compose(const Pose& a_b, const Pose& b_c) {
  Pose out;
  out.q = a_b.q * b_c.q;
  out.p = a_b.p + a_b.q * b_c.p;
  return out;
}

// Parses a whole attribute as one finite number; std::nullopt-like via bool.
bool parse_number(const char* text, double* out) {
  if (text == nullptr) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || errno == ERANGE) return false;
  while (*end == ' ' || *end == '\t') ++end;
  if (*end != '\0' || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool parse_vector3(const char* text, Eigen::Vector3d* out) {
  if (text == nullptr) return false;
  std::istringstream is(text);
  std::string tok;
  std::vector<double> vals;
  while (is >> tok) {
    double v = 0;
    if (!parse_number(tok.c_str(), &v)) return false;
    vals.push_back(v);
  }
  if (vals.size() != 3) return false;
  *out = Eigen::Vector3d(vals[0], vals[1], vals[2]);
  return true;
}

// "rotor_12" with prefix "rotor_" -> 12; -1 when the name is not a rotor link.
int rotor_number(const std::string& link, const std::string& prefix) {
  if (link.size() <= prefix.size() || link.compare(0, prefix.size(), prefix) != 0) return -1;
  const std::string digits = link.substr(prefix.size());
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return -1;
  if (digits.size() > 3) return -1;
  return std::stoi(digits);
}

struct ExtensionAttr {
  const char* name;
  double* field;
  bool required;
  bool strictly_positive;  // else non-negative
  const char* example;
};

// Reads <edgefly_multirotor .../> into p; spin overrides per rotor link go into spin_override.
void read_extension(const TiXmlDocument& doc, VehicleParams& p, std::map<std::string, int>& spin_override,
                    std::vector<std::string>& errors) {
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  const TiXmlElement* ext = robot != nullptr ? robot->FirstChildElement(kExtension) : nullptr;
  if (ext == nullptr) {
    errors.push_back(std::string("<") + kExtension +
                     ">: element missing under <robot> (add e.g. <edgefly_multirotor motor_constant=\"8.54858e-06\" "
                     "moment_constant=\"0.016\" time_constant_up=\"0.0125\" time_constant_down=\"0.025\" "
                     "max_rot_velocity=\"838\"/>; see docs/vehicle.md)");
    return;
  }
  const ExtensionAttr attrs[] = {
      {"motor_constant", &p.motor_constant_n_s2, true, true, "8.54858e-06"},
      {"moment_constant", &p.moment_constant_m, true, true, "0.016"},
      {"time_constant_up", &p.time_constant_up_s, true, true, "0.0125"},
      {"time_constant_down", &p.time_constant_down_s, true, true, "0.025"},
      {"max_rot_velocity", &p.max_rot_velocity_rad_s, true, true, "838"},
      {"rotor_drag_coefficient", &p.rotor_drag_coefficient, false, false, "8.06428e-05"},
  };
  const std::string where = std::string("<") + kExtension + "> attribute ";
  for (const auto& a : attrs) {
    const char* text = ext->Attribute(a.name);
    if (text == nullptr) {
      if (a.required) {
        errors.push_back(where + a.name + ": missing (add " + a.name + "=\"" + a.example + "\")");
      }
      continue;
    }
    double v = 0;
    if (!parse_number(text, &v)) {
      errors.push_back(where + a.name + "=\"" + text + "\": not a finite number (write e.g. " + a.name + "=\"" +
                       a.example + "\")");
      continue;
    }
    if (a.strictly_positive ? !(v > 0.0) : !(v >= 0.0)) {
      errors.push_back(where + a.name + "=\"" + text + "\": must be " + (a.strictly_positive ? "> 0" : ">= 0") +
                       " (e.g. " + a.example + ")");
      continue;
    }
    *a.field = v;
  }
  if (const char* text = ext->Attribute("body_drag")) {
    Eigen::Vector3d c;
    if (!parse_vector3(text, &c)) {
      errors.push_back(where + "body_drag=\"" + text + "\": needs three finite numbers \"cx cy cz\" in N/(m/s)");
    } else if ((c.array() < 0.0).any()) {
      errors.push_back(where + "body_drag=\"" + text + "\": every coefficient must be >= 0 (drag removes energy)");
    } else {
      p.body_drag_n_s_m = c;
    }
  }
  // Unknown attributes are typos until proven otherwise: a misspelt optional key would silently
  // fall back to its default.
  for (const TiXmlAttribute* a = ext->FirstAttribute(); a != nullptr; a = a->Next()) {
    const std::string n = a->Name();
    const bool known = n == "body_drag" || std::any_of(std::begin(attrs), std::end(attrs),
                                                       [&](const ExtensionAttr& k) { return n == k.name; });
    if (!known) {
      errors.push_back(where + n + "=\"" + a->Value() +
                       "\": unknown (allowed: motor_constant moment_constant time_constant_up time_constant_down "
                       "max_rot_velocity rotor_drag_coefficient body_drag)");
    }
  }
  for (const TiXmlElement* r = ext->FirstChildElement("rotor"); r != nullptr;
       r = r->NextSiblingElement("rotor")) {
    const char* link = r->Attribute("link");
    const char* spin = r->Attribute("spin");
    if (link == nullptr) {
      errors.push_back(std::string("<") + kExtension + "><rotor>: attribute link missing (add link=\"rotor_0\")");
      continue;
    }
    const std::string s = spin != nullptr ? spin : "";
    if (s == "ccw") {
      spin_override[link] = 1;
    } else if (s == "cw") {
      spin_override[link] = -1;
    } else {
      errors.push_back(std::string("<") + kExtension + "><rotor link=\"" + link + "\"> attribute spin=\"" + s +
                       "\": must be \"ccw\" or \"cw\"");
    }
  }
}

}  // namespace

double VehicleParams::max_total_thrust_n() const {
  return static_cast<double>(rotors.size()) * motor_constant_n_s2 * max_rot_velocity_rad_s * max_rot_velocity_rad_s;
}

double VehicleParams::hover_rotor_speed_rad_s(double gravity_mps2) const {
  if (rotors.empty() || !(motor_constant_n_s2 > 0.0)) return 0.0;
  return std::sqrt(mass_kg * gravity_mps2 / (static_cast<double>(rotors.size()) * motor_constant_n_s2));
}

namespace {

void check_body(const VehicleParams& p, const std::string& link, std::vector<std::string>& errors) {
  if (!(std::isfinite(p.mass_kg) && p.mass_kg > 0.0)) {
    errors.push_back("<link name=\"" + link + "\"><inertial><mass value=\"" + fmt(p.mass_kg) +
                     "\">: must be > 0 kg (set the vehicle mass)");
  }
  if (!p.inertia_B_kgm2.allFinite()) {
    errors.push_back("<link name=\"" + link + "\"><inertial><inertia>: non-finite entry (write finite ixx..izz in kg m^2)");
    return;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(p.inertia_B_kgm2);
  const double min_ev = es.eigenvalues().minCoeff();
  if (!(min_ev > 0.0)) {
    errors.push_back("<link name=\"" + link + "\"><inertial><inertia>: not positive definite (smallest eigenvalue " +
                     fmt(min_ev) + " kg m^2; ixx iyy izz must be > 0 and dominate the products ixy ixz iyz)");
  }
}

}  // namespace

std::vector<std::string> validate(const VehicleParams& p) {
  std::vector<std::string> errors;
  check_body(p, "base_link", errors);
  if (p.rotors.empty()) {
    errors.push_back("rotors: none found (add continuous joints whose child links are named rotor_0..rotor_N-1)");
  }
  if (p.rotor_count() > kMaxRotors) {
    errors.push_back("rotors: " + std::to_string(p.rotor_count()) + " found, at most " + std::to_string(kMaxRotors) +
                     " supported (remove rotors or raise kMaxRotors)");
  }
  const std::pair<const char*, double> positive[] = {
      {"motor_constant", p.motor_constant_n_s2},   {"moment_constant", p.moment_constant_m},
      {"time_constant_up", p.time_constant_up_s},  {"time_constant_down", p.time_constant_down_s},
      {"max_rot_velocity", p.max_rot_velocity_rad_s}};
  for (const auto& [name, v] : positive) {
    if (!(std::isfinite(v) && v > 0.0)) {
      errors.push_back(std::string("<edgefly_multirotor> attribute ") + name + "=\"" + fmt(v) + "\": must be > 0");
    }
  }
  if (!(std::isfinite(p.rotor_drag_coefficient) && p.rotor_drag_coefficient >= 0.0)) {
    errors.push_back("<edgefly_multirotor> attribute rotor_drag_coefficient=\"" + fmt(p.rotor_drag_coefficient) +
                     "\": must be >= 0");
  }
  if (!(p.body_drag_n_s_m.allFinite() && (p.body_drag_n_s_m.array() >= 0.0).all())) {
    errors.push_back("<edgefly_multirotor> attribute body_drag=\"" + fmt(p.body_drag_n_s_m) + "\": must be finite and >= 0");
  }
  for (const auto& r : p.rotors) {
    if (!r.p_B.allFinite()) errors.push_back("rotor " + r.link_name + ": non-finite position " + fmt(r.p_B));
    if (r.spin != 1 && r.spin != -1) errors.push_back("rotor " + r.link_name + ": spin must be +1 (ccw) or -1 (cw)");
  }
  // The mixer needs independent thrust, roll, pitch and yaw authority (allocation rank 4).
  if (errors.empty()) {
    Eigen::MatrixXd A(4, p.rotor_count());
    for (int i = 0; i < p.rotor_count(); ++i) {
      const auto& r = p.rotors[static_cast<std::size_t>(i)];
      A.col(i) << 1.0, r.p_B.y(), -r.p_B.x(), -r.spin * p.moment_constant_m;
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(A);
    lu.setThreshold(1e-9);
    if (lu.rank() < 4) {
      errors.push_back("rotors: the layout of " + std::to_string(p.rotor_count()) +
                       " rotors cannot produce independent thrust, roll, pitch and yaw (allocation rank " +
                       std::to_string(lu.rank()) + " < 4; check rotor positions and alternate spin directions)");
    }
  }
  return errors;
}

namespace {

// urdfdom parses with TinyXML 2.6, which walks past the end of the buffer on a truncated multi-byte
// UTF-8 sequence (found by test/fuzz). Text that is not strict UTF-8, or holds a NUL, is refused
// here, naming the byte and line, before it reaches that parser. So is '%': urdfdom 3.0 passes error
// messages that quote the file's text to console_bridge as a printf format, and a "%n" in a bad
// value crashed it (found by test/fuzz). A quote gone missing moves comment text into a value, so
// '%' is refused in comments as well.
void check_text(const std::string& xml, const std::string& source) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < xml.size();) {
    const auto c = static_cast<unsigned char>(xml[i]);
    std::size_t len = 0;
    std::uint32_t cp = 0;
    if (c == 0) {
      throw UrdfError(source + ": byte " + std::to_string(i) + " (line " + std::to_string(line) +
                      ") is a NUL character (a URDF is UTF-8 text; check the file is not binary or truncated)");
    }
    if (c == '%') {
      throw UrdfError(source + ": byte " + std::to_string(i) + " (line " + std::to_string(line) +
                      ") is a '%': urdfdom reports bad values with the file's text as a printf format, so edgefly "
                      "refuses '%' anywhere in a URDF (comments included); write 'percent' instead");
    }
    if (c < 0x80) {
      line += c == '\n' ? 1 : 0;
      ++i;
      continue;
    }
    if ((c & 0xE0) == 0xC0) { len = 2; cp = c & 0x1F; }
    else if ((c & 0xF0) == 0xE0) { len = 3; cp = c & 0x0F; }
    else if ((c & 0xF8) == 0xF0) { len = 4; cp = c & 0x07; }
    bool ok = len != 0 && i + len <= xml.size();
    for (std::size_t k = 1; ok && k < len; ++k) {
      const auto cc = static_cast<unsigned char>(xml[i + k]);
      ok = (cc & 0xC0) == 0x80;
      cp = (cp << 6) | (cc & 0x3F);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8 either.
    static constexpr std::uint32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
    ok = ok && cp >= kMin[len] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok) {
      std::ostringstream hex;
      hex << std::hex << std::uppercase << static_cast<unsigned>(c);
      throw UrdfError(source + ": byte " + std::to_string(i) + " (line " + std::to_string(line) + ", 0x" + hex.str() +
                      ") starts no valid UTF-8 character (save the file as UTF-8)");
    }
    i += len;
  }
}

// urdfdom links every joint's parent to its child with a shared_ptr (Link::child_links) before it
// looks for the root. Joints that close a loop (a joint whose child is its own parent, or a chain
// that returns to its start) make a reference cycle: urdfdom then refuses the file, but the cycle's
// links are never freed (found by test/fuzz, LeakSanitizer). The joint graph is checked here first,
// reading each joint the way urdfdom does (its first <parent link=..> and first <child link=..>),
// from urdfdom's own parser: the fuzzer found a malformed file that TinyXML2 and TinyXML 1 read into
// different joint graphs, so a check on a TinyXML2 parse missed the loop urdfdom then leaked.
void check_joint_tree(const TiXmlDocument& doc, const std::string& source) {
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (robot == nullptr) return;  // urdfdom refuses that itself, with nothing allocated
  // child link -> (parent link, joint name), one entry per joint
  std::multimap<std::string, std::pair<std::string, std::string>> parent_of;
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* pe = j->FirstChildElement("parent");
    const TiXmlElement* ce = j->FirstChildElement("child");
    const char* parent = pe != nullptr ? pe->Attribute("link") : nullptr;
    const char* child = ce != nullptr ? ce->Attribute("link") : nullptr;
    if (parent == nullptr || child == nullptr) continue;  // urdfdom refuses these before linking
    const char* name = j->Attribute("name");
    parent_of.emplace(child, std::make_pair(parent, name != nullptr ? name : "?"));
  }
  // A loop exists iff walking up from some link along parent edges reaches a link already on the
  // walk. Depth-first over every parent of every link (a link that is the child of two joints is
  // walked up both), iterative so that a long chain cannot exhaust the stack.
  using Edge = decltype(parent_of)::const_iterator;
  struct Step {
    std::string link;
    Edge next, end;  // the parent edges of `link` not yet walked
  };
  std::map<std::string, int> state;  // absent: unvisited, 1: on the current walk, 2: done
  for (const auto& start : parent_of) {
    if (state.count(start.first) != 0) continue;
    std::vector<Step> walk;
    const auto enter = [&](const std::string& link) {
      state[link] = 1;
      const auto [lo, hi] = parent_of.equal_range(link);
      walk.push_back({link, lo, hi});
    };
    enter(start.first);
    while (!walk.empty()) {
      Step& top = walk.back();
      if (top.next == top.end) {
        state[top.link] = 2;
        walk.pop_back();
        continue;
      }
      const Edge edge = top.next++;
      const std::string& up = edge->second.first;
      const auto seen = state.find(up);
      if (seen == state.end()) {
        enter(up);
      } else if (seen->second == 1) {
        // The loop: from `up`'s place on the walk to the top, then this edge back to `up`.
        std::string joints;
        bool in_loop = false;
        for (const Step& s : walk) {
          in_loop = in_loop || s.link == up;
          if (in_loop) joints += " \"" + std::prev(s.next)->second.second + "\"";
        }
        throw UrdfError(source + ": the joints form a loop: link \"" + up + "\" is its own ancestor through joint(s)" +
                        joints + " (a URDF is a tree: a joint's <child link> must differ from its <parent link> "
                        "and from every link above it)");
      }
    }
  }
}

}  // namespace

VehicleParams load_urdf_string(const std::string& xml, const UrdfOptions& options, const std::string& source) {
  check_text(xml, source);
  // One parse, by urdfdom's parser, serves the joint-graph check and the extension element; XML it
  // cannot parse is refused here, before urdfdom sees it.
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw UrdfError(source + ": XML parse error: " + doc.ErrorDesc() + " at line " + std::to_string(doc.ErrorRow()) +
                    " (fix the XML syntax)");
  }
  check_joint_tree(doc, source);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) {
    throw UrdfError(source + ": urdfdom refused the file (see its log line above; check the XML, the <robot name>, "
                    "and that every joint names existing parent and child links)");
  }
  VehicleParams p;
  p.name = model->getName();
  std::vector<std::string> errors;

  // ---- body: mass and inertia of the base link
  const urdf::LinkConstSharedPtr base = model->getLink(options.base_link);
  if (!base) {
    std::string names;
    for (const auto& [n, l] : model->links_) names += " " + n;
    throw UrdfError(source + ": <link name=\"" + options.base_link + "\">: not found (links:" + names +
                    "; set the base link option to the body link)");
  }
  if (!base->inertial) {
    errors.push_back("<link name=\"" + options.base_link +
                     "\">: <inertial> missing (add <inertial><mass value=\"1.5\"/><inertia ixx=.. iyy=.. izz=.. "
                     "ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial>)");
  } else {
    const urdf::Inertial& in = *base->inertial;
    const Pose com = to_pose(in.origin);
    if (com.p.norm() > kComOffsetTol_m) {
      errors.push_back("<link name=\"" + options.base_link + "\"><inertial><origin xyz=\"" + fmt(com.p) +
                       "\">: the CoM must be at the base link origin (move the base link frame to the CoM)");
    }
    p.mass_kg = in.mass;
    Eigen::Matrix3d I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    const Eigen::Matrix3d R = com.q.toRotationMatrix();  // inertia given in the inertial frame
    p.inertia_B_kgm2 = R * I * R.transpose();
    check_body(p, options.base_link, errors);
  }

  // ---- extension element: motor and aero constants
  std::map<std::string, int> spin_override;
  read_extension(doc, p, spin_override, errors);

  // ---- rotors: links <prefix>N, positioned by the joint chain from the base link
  std::map<int, RotorParams> by_number;
  for (const auto& [link_name, link] : model->links_) {
    const int n = rotor_number(link_name, options.rotor_prefix);
    if (n < 0) continue;
    const urdf::JointConstSharedPtr joint = link->parent_joint;
    if (!joint) {
      errors.push_back("<link name=\"" + link_name + "\">: no parent joint (attach it to " + options.base_link +
                       " with a continuous joint)");
      continue;
    }
    if (joint->type != urdf::Joint::CONTINUOUS) {
      errors.push_back("<joint name=\"" + joint->name + "\">: type must be \"continuous\" for rotor " + link_name);
      continue;
    }
    Pose base_T_rotor;
    urdf::LinkConstSharedPtr cur = link;
    bool reached = false;
    for (int depth = 0; depth < 64 && cur; ++depth) {
      if (cur->name == options.base_link) {
        reached = true;
        break;
      }
      const urdf::JointConstSharedPtr j = cur->parent_joint;
      if (!j) break;
      base_T_rotor = compose(to_pose(j->parent_to_joint_origin_transform), base_T_rotor);
      cur = model->getLink(j->parent_link_name);
    }
    if (!reached) {
      errors.push_back("<link name=\"" + link_name + "\">: not connected to <link name=\"" + options.base_link +
                       "\"> (fix the joint chain)");
      continue;
    }
    const Eigen::Vector3d axis_B =
        base_T_rotor.q * Eigen::Vector3d(joint->axis.x, joint->axis.y, joint->axis.z).normalized();
    if (std::abs(std::abs(axis_B.z()) - 1.0) > kVerticalAxisTol) {
      errors.push_back("<joint name=\"" + joint->name + "\"><axis xyz>: rotor axis in the base frame is " + fmt(axis_B) +
                       ", must be +z (ccw) or -z (cw); urdfdom uses 1 0 0 when <axis> is omitted (add <axis xyz=\"0 0 "
                       "1\"/>)");
      continue;
    }
    RotorParams r;
    r.link_name = link_name;
    r.p_B = base_T_rotor.p;
    r.spin = axis_B.z() > 0.0 ? 1 : -1;
    if (auto it = spin_override.find(link_name); it != spin_override.end()) {
      r.spin = it->second;
      spin_override.erase(it);
    }
    if (by_number.count(n) != 0) {
      errors.push_back("<link name=\"" + link_name + "\">: rotor number " + std::to_string(n) + " used twice");
      continue;
    }
    by_number[n] = r;
  }
  for (const auto& [link, s] : spin_override) {
    (void)s;
    errors.push_back("<edgefly_multirotor><rotor link=\"" + link + "\">: no such rotor link (rotor links are " +
                     options.rotor_prefix + "0.." + options.rotor_prefix + "N-1)");
  }
  int expect = 0;
  for (const auto& [n, r] : by_number) {
    if (n != expect) {
      errors.push_back("rotors: numbers must be 0..N-1 without gaps, found " + r.link_name + " after " +
                       std::to_string(expect) + " rotor(s) (renumber the rotor links)");
      break;
    }
    p.rotors.push_back(r);
    ++expect;
  }
  if (by_number.empty()) {
    errors.push_back("rotors: no link named " + options.rotor_prefix +
                     "N found (add continuous joints rotor_N_joint from " + options.base_link +
                     " to links rotor_0..rotor_N-1 with <axis xyz=\"0 0 1\"/> for ccw or \"0 0 -1\" for cw)");
  }

  if (errors.empty()) {
    errors = validate(p);
  }
  if (!errors.empty()) {
    std::string msg = source + ": not a valid multirotor URDF:";
    for (const auto& e : errors) msg += "\n  " + e;
    throw UrdfError(msg);
  }
  return p;
}

VehicleParams load_urdf_file(const std::string& path, const UrdfOptions& options) {
  std::ifstream in(path);
  if (!in) throw UrdfError(path + ": cannot open the URDF file (check the path)");
  std::stringstream ss;
  ss << in.rdbuf();
  return load_urdf_string(ss.str(), options, path);
}

}  // namespace edgefly::vehicle
