#include "ntrfc/config/urdf_arm.hpp"

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace ntrfc::config {

namespace {

// urdfdom reports through console_bridge: its last error becomes our line instead of stderr.
struct CaptureLog : console_bridge::OutputHandler {
  std::string last_error;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) last_error = text;
  }
};

struct ScopedCapture {
  CaptureLog capture;
  ScopedCapture() { console_bridge::useOutputHandler(&capture); }
  ~ScopedCapture() { console_bridge::restorePreviousOutputHandler(); }
};

const TiXmlElement* joint_element(const TiXmlDocument& doc, const std::string& name) {
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  for (const TiXmlElement* j = robot ? robot->FirstChildElement("joint") : nullptr; j; j = j->NextSiblingElement("joint")) {
    const char* n = j->Attribute("name");
    if (n && name == n) return j;
  }
  return nullptr;
}

bool three_numbers(const char* text, double out[3]) {
  if (!text) return true;  // absent: zeros (the caller set them)
  std::istringstream in(text);
  in.imbue(std::locale::classic());
  for (int i = 0; i < 3; ++i)
    if (!(in >> out[i])) return false;
  return true;
}

/// The joint's <origin> as written (xyz, rpy), through the firmware's rpy().
bool origin_of(const TiXmlElement* joint, Transform<double>& T) {
  double xyz[3] = {0, 0, 0}, rpy_rad[3] = {0, 0, 0};
  if (const TiXmlElement* o = joint ? joint->FirstChildElement("origin") : nullptr) {
    if (!three_numbers(o->Attribute("xyz"), xyz) || !three_numbers(o->Attribute("rpy"), rpy_rad)) return false;
  }
  T = from_xyz_rpy<double>(Vec3<double>(xyz[0], xyz[1], xyz[2]), Vec3<double>(rpy_rad[0], rpy_rad[1], rpy_rad[2]));
  return true;
}

bool moves(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
}

const char* type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

/// The joints from `from` down to `to` (parent to child), or false when `to` is not below `from`.
bool path_between(const urdf::ModelInterface& m, const std::string& from, const std::string& to,
                  std::vector<urdf::JointConstSharedPtr>& out) {
  out.clear();
  urdf::LinkConstSharedPtr link = m.getLink(to);
  for (std::size_t guard = 0; link && link->name != from && guard <= m.links_.size(); ++guard) {
    if (!link->parent_joint) return false;
    out.insert(out.begin(), link->parent_joint);
    link = m.getLink(link->parent_joint->parent_link_name);
  }
  return link && link->name == from;
}

class Loader {
 public:
  explicit Loader(const UrdfChainSpec& spec) : spec_(spec) {}

  UrdfArmLoad run() {
    UrdfArmLoad r;
    r.error = load(r.value);
    r.ok = r.error.empty();
    if (!r.ok) r.error = spec_.path + ": " + r.error;
    return r;
  }

 private:
  std::string load(UrdfArm& out) {
    std::ifstream in(spec_.path, std::ios::binary);
    if (!in) return "cannot read the file";
    std::stringstream buf;
    buf << in.rdbuf();
    const std::string xml = buf.str();

    doc_.Parse(xml.c_str());
    if (doc_.Error())
      return "line " + std::to_string(doc_.ErrorRow()) + ": malformed XML: " + doc_.ErrorDesc();
    if (!doc_.FirstChildElement("robot")) return "no <robot> element";

    ScopedCapture log;
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
    if (!model) return refusal_without_model(log.capture.last_error);

    for (const auto& [role, name] : {std::pair<const char*, const std::string*>{"base_link", &spec_.base_link},
                                     {"tip_link", &spec_.tip_link}, {"sensor_link", &spec_.sensor_link},
                                     {"control_link", &spec_.control_link}}) {
      if (name->empty() && (std::string(role) == "base_link" || std::string(role) == "tip_link"))
        return std::string(role) + ": not given";
      if (!name->empty() && !model->getLink(*name)) return std::string(role) + " '" + *name + "': no such link";
    }

    std::vector<urdf::JointConstSharedPtr> path;
    if (!path_between(*model, spec_.base_link, spec_.tip_link, path))
      return "no chain from base_link '" + spec_.base_link + "' to tip_link '" + spec_.tip_link + "' ('" + spec_.tip_link +
             "' is not below '" + spec_.base_link + "')";

    int n = 0;
    for (const urdf::JointConstSharedPtr& j : path) {
      const std::string at = "joint '" + j->name + "'";
      if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR || j->type == urdf::Joint::UNKNOWN)
        return at + ": a " + std::string(type_name(j->type)) + " joint cannot be in the chain (revolute, continuous, prismatic or fixed)";
      if (j->mimic) return at + ": a mimic joint cannot be in the chain (each joint has its own drive)";
      if (!moves(*j)) continue;
      const double norm = std::sqrt(j->axis.x * j->axis.x + j->axis.y * j->axis.y + j->axis.z * j->axis.z);
      if (!(norm > 1e-9)) return at + ": <axis xyz>: the axis is zero";
      if (j->type != urdf::Joint::CONTINUOUS) {
        const TiXmlElement* limit = joint_element(doc_, j->name)->FirstChildElement("limit");
        if (!limit || !limit->Attribute("lower") || !limit->Attribute("upper"))
          return at + ": <limit>: a " + std::string(type_name(j->type)) +
                 " joint needs lower and upper (a joint without stops is type=\"continuous\")";
        if (!(j->limits->lower < j->limits->upper)) return at + ": <limit>: lower must be below upper";
      }
      ++n;
    }
    if (n < 6 || n > kMaxArmJoints)
      return "the chain '" + spec_.base_link + "' -> '" + spec_.tip_link + "' has " + std::to_string(n) +
             " moving joints; ntrfc drives 6 or 7";

    ArmDescription& a = out.arm;
    a.name = "urdf";
    a.summary = "an arm from its URDF";
    a.dof = n;
    // What URDF does not describe (the drives' scaling, a start pose, the rotors, the gains) is
    // left unknown: the board config and the scenario give it, or refuse to run without it.
    constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
    for (ArmArray* v : {&a.encoder_counts_per_rev, &a.gear_ratio, &a.screw_lead_m, &a.start_q, &a.armature_kgm2, &a.torque_limit_Nm,
                        &a.link_radius_m, &a.kP_Nm_per_rad, &a.kD_Nms_per_rad})
      v->fill(kUnknown);
    a.direction.fill(1);
    Transform<double> pending;  // fixed joints since the last moving one
    int i = -1;
    for (const urdf::JointConstSharedPtr& j : path) {
      Transform<double> origin;
      if (!origin_of(joint_element(doc_, j->name), origin)) return "joint '" + j->name + "': <origin>: xyz and rpy need three numbers";
      pending = pending * origin;
      const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
      if (moves(*j)) {
        ++i;
        JointModel<double>& jm = a.chain.joints[static_cast<std::size_t>(i)];
        jm.origin = pending;
        pending = Transform<double>();
        const double norm = std::sqrt(j->axis.x * j->axis.x + j->axis.y * j->axis.y + j->axis.z * j->axis.z);
        jm.axis = Vec3<double>(j->axis.x, j->axis.y, j->axis.z) / norm;
        jm.type = j->type == urdf::Joint::PRISMATIC ? JointType::kPrismatic : JointType::kRevolute;
        if (j->type != urdf::Joint::CONTINUOUS) {
          jm.lower = j->limits->lower;
          jm.upper = j->limits->upper;
        }
        if (j->limits && j->limits->velocity > 0) jm.max_rate = j->limits->velocity;
        const std::size_t k = static_cast<std::size_t>(i);
        if (j->limits && j->limits->effort > 0) a.torque_limit_Nm[k] = j->limits->effort;
        if (j->dynamics) {
          a.damping_Nms[k] = j->dynamics->damping;
          a.friction_Nm[k] = j->dynamics->friction;
        }
        out.joint_names.push_back(j->name);
      }
      if (i >= 0 && child && child->inertial) a.link_mass_kg[static_cast<std::size_t>(i)] += child->inertial->mass;
    }
    a.chain.T_last_F = pending;

    Transform<double> T_F_S;
    if (std::string why = fixed_to_tip(*model, spec_.sensor_link, "sensor_link", T_F_S); !why.empty()) return why;
    a.T_F_S = T_F_S;
    if (!spec_.control_link.empty()) {
      Transform<double> T_F_M;
      std::vector<urdf::JointConstSharedPtr> tool_path;
      if (std::string why = fixed_to_tip(*model, spec_.control_link, "control_link", T_F_M, &tool_path); !why.empty())
        return why;
      const TiXmlElement* only = tool_path.size() == 1 ? joint_element(doc_, tool_path[0]->name)->FirstChildElement("origin") : nullptr;
      double xyz[3] = {T_F_M.p(0), T_F_M.p(1), T_F_M.p(2)}, rpy_rad[3] = {0, 0, 0};
      if (only) {
        // One joint from the flange: its rpy as written (the tool's frame then equals the file's).
        three_numbers(only->Attribute("xyz"), xyz);
        three_numbers(only->Attribute("rpy"), rpy_rad);
      } else {
        rpy_of(T_F_M.R, rpy_rad);
      }
      a.tool_xyz = {xyz[0], xyz[1], xyz[2]};
      a.tool_rpy = {rpy_rad[0], rpy_rad[1], rpy_rad[2]};
      out.has_control_frame = true;
    }
    out.robot_name = model->getName();
    return "";
  }

  /// `link` (or the tip when empty) fixed to the tip: its pose in {F}.
  std::string fixed_to_tip(const urdf::ModelInterface& m, const std::string& link, const char* role, Transform<double>& T,
                           std::vector<urdf::JointConstSharedPtr>* joints = nullptr) const {
    T = Transform<double>();
    if (link.empty() || link == spec_.tip_link) return "";
    std::vector<urdf::JointConstSharedPtr> path;
    if (!path_between(m, spec_.tip_link, link, path))
      return std::string(role) + " '" + link + "': not below tip_link '" + spec_.tip_link + "'";
    for (const urdf::JointConstSharedPtr& j : path) {
      if (j->type != urdf::Joint::FIXED)
        return std::string(role) + " '" + link + "': joint '" + j->name + "' between it and tip_link '" + spec_.tip_link +
               "' moves (it must be fixed to the flange)";
      Transform<double> origin;
      if (!origin_of(joint_element(doc_, j->name), origin)) return "joint '" + j->name + "': <origin>: xyz and rpy need three numbers";
      T = T * origin;
    }
    if (joints) *joints = path;
    return "";
  }

  /// R = Rz(yaw) Ry(pitch) Rx(roll).
  static void rpy_of(const Mat3<double>& R, double out[3]) {
    out[1] = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
    out[0] = std::atan2(R(2, 1), R(2, 2));
    out[2] = std::atan2(R(1, 0), R(0, 0));
  }

  /// urdfdom refused the file: name the element where we can.
  std::string refusal_without_model(const std::string& urdfdom_says) const {
    const TiXmlElement* robot = doc_.FirstChildElement("robot");
    for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
      const char* name = j->Attribute("name");
      const char* type = j->Attribute("type");
      const std::string at = "joint '" + std::string(name ? name : "?") + "'";
      if (type && (std::string(type) == "revolute" || std::string(type) == "prismatic") && !j->FirstChildElement("limit"))
        return at + ": <limit>: a " + std::string(type) + " joint needs lower and upper (a joint without stops is type=\"continuous\")";
    }
    return "not a valid URDF (urdfdom: " + (urdfdom_says.empty() ? std::string("no reason given") : urdfdom_says) + ")";
  }

  const UrdfChainSpec& spec_;
  TiXmlDocument doc_;
};

/// A literal of the stored type T that is the double exactly (hexadecimal), or T's own extremes
/// for an unbounded limit.
std::string literal(double v) {
  if (v >= DBL_MAX) return "std::numeric_limits<T>::max()";
  if (v <= -DBL_MAX) return "std::numeric_limits<T>::lowest()";
  char b[48];
  std::snprintf(b, sizeof b, "T(%a)", v);
  return b;
}

std::string transform_literal(const Transform<double>& T) {
  std::string s = "{";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) s += literal(T.R(r, c)) + ", ";
  for (int k = 0; k < 3; ++k) s += literal(T.p(k)) + (k < 2 ? ", " : "}");
  return s;
}

}  // namespace

UrdfArmLoad load_urdf_arm(const UrdfChainSpec& spec) { return Loader(spec).run(); }

std::string urdf_chain_header(const UrdfArm& u, const std::string& name, const std::string& source, const UrdfChainSpec& spec) {
  const ArmDescription& a = u.arm;
  const std::string N = std::to_string(a.dof), data = name + "_data<" + name + "_stored<S>>";
  std::ostringstream h;
  h << "// Generated by `tools/ntrfc urdf2hpp " << source << " --base " << spec.base_link << " --tip " << spec.tip_link;
  if (!spec.sensor_link.empty()) h << " --sensor " << spec.sensor_link;
  if (!spec.control_link.empty()) h << " --control " << spec.control_link;
  h << " --name " << name << "`\n"
    << "// from the robot \"" << u.robot_name << "\": do not edit, regenerate. The chain of that URDF as the firmware's\n"
    << "// ChainModel (serial_chain.hpp) for builds without an XML parser (bare metal): every number is\n"
    << "// the loaded chain's double written exactly (hexadecimal), stored in the build's own floating\n"
    << "// scalar (a double build holds the loaded chain bit for bit; float, what chain_as<float> gives;\n"
    << "// a fixed-point scalar converts from double at start-up).\n"
    << "#pragma once\n\n#include <limits>\n#include <type_traits>\n\n#include \"ntrfc/rigid.hpp\"\n#include \"ntrfc/serial_chain.hpp\"\n\n"
    << "namespace ntrfc::urdf {\n\n"
    << "template <class S>\nusing " << name << "_stored = std::conditional_t<std::is_floating_point<S>::value, S, double>;\n\n"
    << "template <class T>\nstruct " << name << "_data {\n"
    << "  static constexpr int kDof = " << N << ";\n"
    << "  // Per joint: its origin (R row-major, then p in m), axis, 1 if prismatic, lower, upper, rate limit.\n"
    << "  static constexpr T origin[kDof][12] = {\n";
  for (int i = 0; i < a.dof; ++i)
    h << "      " << transform_literal(a.chain.joints[static_cast<std::size_t>(i)].origin) << ",  // "
      << u.joint_names[static_cast<std::size_t>(i)] << "\n";
  h << "  };\n  static constexpr T axis[kDof][3] = {\n";
  for (int i = 0; i < a.dof; ++i) {
    const JointModel<double>& j = a.chain.joints[static_cast<std::size_t>(i)];
    h << "      {" << literal(j.axis(0)) << ", " << literal(j.axis(1)) << ", " << literal(j.axis(2)) << "},\n";
  }
  h << "  };\n  static constexpr int prismatic[kDof] = {";
  for (int i = 0; i < a.dof; ++i)
    h << (a.chain.joints[static_cast<std::size_t>(i)].type == JointType::kPrismatic ? 1 : 0) << (i + 1 < a.dof ? ", " : "");
  h << "};\n  static constexpr T limits[kDof][3] = {\n";
  for (int i = 0; i < a.dof; ++i) {
    const JointModel<double>& j = a.chain.joints[static_cast<std::size_t>(i)];
    h << "      {" << literal(j.lower) << ", " << literal(j.upper) << ", " << literal(j.max_rate) << "},\n";
  }
  h << "  };\n"
    << "  static constexpr T last_F[12] = " << transform_literal(a.chain.T_last_F) << ";\n"
    << "  static constexpr T flange_sensor[12] = " << transform_literal(a.T_F_S) << ";  // T_F_S\n"
    << "  static constexpr T flange_control[12] = " << transform_literal(a.T_F_T()) << ";  // T_F_M"
    << (u.has_control_frame ? "" : " (no control_link: identity)") << "\n"
    << "};\n\n"
    << "/// A stored value in S: the stored type's extremes (an unbounded limit) become S's own.\n"
    << "template <class S, class T>\nS " << name << "_value(T v) {\n"
    << "  if (v >= std::numeric_limits<T>::max()) return std::numeric_limits<S>::max();\n"
    << "  if (v <= std::numeric_limits<T>::lowest()) return std::numeric_limits<S>::lowest();\n"
    << "  return static_cast<S>(v);\n}\n\n"
    << "template <class S, class T>\nTransform<S> " << name << "_transform(const T (&t)[12]) {\n"
    << "  Transform<S> X;\n  for (int r = 0; r < 3; ++r) {\n"
    << "    for (int c = 0; c < 3; ++c) X.R(r, c) = static_cast<S>(t[3 * r + c]);\n"
    << "    X.p(r) = static_cast<S>(t[9 + r]);\n  }\n  return X;\n}\n\n"
    << "template <class S>\nChainModel<S, " << N << "> " << name << "_chain() {\n"
    << "  using D = " << data << ";\n"
    << "  ChainModel<S, " << N << "> m;\n"
    << "  for (int i = 0; i < D::kDof; ++i) {\n"
    << "    JointModel<S>& j = m.joints[static_cast<std::size_t>(i)];\n"
    << "    j.origin = " << name << "_transform<S>(D::origin[i]);\n"
    << "    j.axis = Vec3<S>(static_cast<S>(D::axis[i][0]), static_cast<S>(D::axis[i][1]), static_cast<S>(D::axis[i][2]));\n"
    << "    j.type = D::prismatic[i] ? JointType::kPrismatic : JointType::kRevolute;\n"
    << "    j.lower = " << name << "_value<S>(D::limits[i][0]);\n    j.upper = " << name << "_value<S>(D::limits[i][1]);\n"
    << "    j.max_rate = " << name << "_value<S>(D::limits[i][2]);\n  }\n"
    << "  m.T_last_F = " << name << "_transform<S>(D::last_F);\n  return m;\n}\n\n"
    << "template <class S>\nTransform<S> " << name << "_T_F_S() {\n  return " << name << "_transform<S>(" << data
    << "::flange_sensor);\n}\n\n"
    << "template <class S>\nTransform<S> " << name << "_T_F_M() {\n  return " << name << "_transform<S>(" << data
    << "::flange_control);\n}\n\n"
    << "}  // namespace ntrfc::urdf\n";
  return h.str();
}

}  // namespace ntrfc::config
