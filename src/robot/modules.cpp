// Module geometry (the tables of docs/modules.md) and URDF assembly.
#include "hmpc/robot/modules.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace hmpc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// yaw ("straight joint"): input -> joint frame, joint frame -> output.
constexpr double kYawJointZ = 0.22316;
constexpr double kYawOutputZ = 0.02184;

// bend: elbow_45 = Tz(a) Ry(-45 deg) Tz(b) exactly (a = 0.1745 - 0.0535,
// b = 0.0535 / sin 45 deg); other angles keep a and b (docs/modules.md).
constexpr double kBendA = 0.1745 - 0.0535;
const double kBendB = 0.0535 / std::sin(45.0 * kDeg);

// Masses (kg) of the generated URDF's bodies: the "Dynamics" table of
// modules.md (CONCERT modules) where given; straight links and the end
// effector are assumptions (docs/modules.md, "Dynamics").
constexpr double kYawProximalMass = 3.587, kYawDistalMass = 0.567;
constexpr double kElbowProximalMass = 3.614, kElbowDistalMass = 1.148;
constexpr double kBendMass = 4.86;
constexpr double kLinkMassPerMetre = 4.0;
constexpr double kEndEffectorMass = 0.5;
// Radius of the solid cylinder each body's inertia is approximated by, m.
constexpr double kBodyRadius = 0.06;

Eigen::Isometry3d tz(double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = z;
  return T;
}
Eigen::Isometry3d rz(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Vector3::UnitZ()).toRotationMatrix();
  return T;
}
Eigen::Isometry3d ry(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, Vector3::UnitY()).toRotationMatrix();
  return T;
}
Eigen::Isometry3d from_table(const double (&m)[3][4]) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = m[r][c];
    T.translation()(r) = m[r][3];
  }
  return T;
}

// The elbow tables of docs/modules.md (the rotations are exact: entries 0/+-1).
const Eigen::Isometry3d& elbow_joint() {
  static const double m[3][4] = {{1, 0, 0, 0}, {0, 0, 1, 0.13666}, {0, -1, 0, 0.0875}};
  static const Eigen::Isometry3d T = from_table(m);
  return T;
}
const Eigen::Isometry3d& elbow_output() {
  static const double m[3][4] = {{-1, 0, 0, 0}, {0, 0, -1, -0.0875}, {0, -1, 0, 0.0195}};
  static const Eigen::Isometry3d T = from_table(m);
  return T;
}

// Joint frame -> output connector of an active module (no twist).
Eigen::Isometry3d joint_to_output(const Module& m) {
  return m.type == ModuleType::Yaw ? tz(kYawOutputZ) : elbow_output();
}

// Input -> output of a passive module, twist excluded.
Eigen::Isometry3d passive_body(const Module& m) {
  switch (m.type) {
    case ModuleType::Link:
    case ModuleType::EndEffector:
      return tz(m.length);
    case ModuleType::Bend:
      return tz(kBendA) * ry(-m.angle_deg * kDeg) * tz(kBendB);
    default:
      break;
  }
  return Eigen::Isometry3d::Identity();
}

// URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)), robust at pitch = +-90 deg.
Vector3 rpy_of(const Matrix3& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  double roll, yaw;
  if (std::hypot(R(0, 0), R(1, 0)) < 1e-12) {
    // Gimbal lock: only roll +- yaw is defined; put it all in roll.
    yaw = 0.0;
    roll = std::atan2(-R(1, 2), R(1, 1));
  } else {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  }
  return {roll, pitch, yaw};
}

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", std::abs(x) < 1e-300 ? 0.0 : x);
  return buf;
}

std::string origin(const Eigen::Isometry3d& T) {
  const Vector3 p = T.translation();
  const Vector3 r = rpy_of(T.linear());
  return "<origin xyz=\"" + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\" rpy=\"" +
         num(r.x()) + " " + num(r.y()) + " " + num(r.z()) + "\"/>";
}

// A body without inertia (a frame).
std::string link_xml(const std::string& name) {
  return "  <link name=\"" + name + "\">\n  </link>\n";
}

// A body of `mass` kg approximated by a solid cylinder of radius kBodyRadius
// whose axis runs from the body frame's origin to `end` (body frame, m): the
// centre of mass at end / 2, Izz' = m r^2 / 2 about the axis and
// m (3 r^2 + L^2) / 12 across it, L = |end|, written as the full tensor in
// the body frame. A zero-length body is a disc about the body's z axis.
std::string link_xml(const std::string& name, double mass, const Vector3& end) {
  const double L = end.norm();
  const Vector3 u = L > 1e-12 ? Vector3(end / L) : Vector3(Vector3::UnitZ());
  const double r2 = kBodyRadius * kBodyRadius;
  const double axial = 0.5 * mass * r2, transverse = mass * (3.0 * r2 + L * L) / 12.0;
  const Matrix3 I =
      transverse * (Matrix3::Identity() - u * u.transpose()) + axial * u * u.transpose();
  const Vector3 c = 0.5 * end;
  std::ostringstream s;
  s << "  <link name=\"" << name << "\">\n"
    << "    <inertial><origin xyz=\"" << num(c.x()) << " " << num(c.y()) << " " << num(c.z())
    << "\" rpy=\"0 0 0\"/><mass value=\"" << num(mass) << "\"/><inertia ixx=\"" << num(I(0, 0))
    << "\" ixy=\"" << num(I(0, 1)) << "\" ixz=\"" << num(I(0, 2)) << "\" iyy=\"" << num(I(1, 1))
    << "\" iyz=\"" << num(I(1, 2)) << "\" izz=\"" << num(I(2, 2)) << "\"/></inertial>\n"
    << "  </link>\n";
  return s.str();
}

std::string fixed_xml(const std::string& name, const std::string& parent, const std::string& child,
                      const Eigen::Isometry3d& T) {
  return "  <joint name=\"" + name + "\" type=\"fixed\">\n    <parent link=\"" + parent +
         "\"/>\n    <child link=\"" + child + "\"/>\n    " + origin(T) + "\n  </joint>\n";
}

std::string xml_escaped(const std::string& in) {
  std::string out;
  for (char c : in) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace

const char* to_string(ModuleType t) {
  switch (t) {
    case ModuleType::Yaw:
      return "yaw";
    case ModuleType::Elbow:
      return "elbow";
    case ModuleType::Link:
      return "link";
    case ModuleType::Bend:
      return "bend";
    case ModuleType::EndEffector:
      return "end_effector";
  }
  return "?";
}

Eigen::Isometry3d module_joint_frame(const Module& m) {
  const Eigen::Isometry3d twist = rz(m.twist_deg * kDeg);
  switch (m.type) {
    case ModuleType::Yaw:
      return twist * tz(kYawJointZ);
    case ModuleType::Elbow:
      return twist * elbow_joint();
    default:
      break;
  }
  return twist;  // passive: no joint; the twisted input frame
}

Eigen::Isometry3d module_transform(const Module& m, double q) {
  if (m.is_active()) return module_joint_frame(m) * rz(q) * joint_to_output(m);
  return rz(m.twist_deg * kDeg) * passive_body(m);
}

Eigen::Isometry3d chain_forward_kinematics(const std::vector<Module>& modules, const Vector& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  Eigen::Index j = 0;
  for (const Module& m : modules) {
    if (m.is_active()) {
      if (j >= q.size()) throw InputError("", "q", "fewer angles than active modules");
      T = T * module_transform(m, q(j++));
    } else {
      T = T * module_transform(m, 0.0);
    }
  }
  if (j != q.size()) throw InputError("", "q", "more angles than active modules");
  return T;
}

std::string modules_to_urdf(const std::string& name, const std::vector<Module>& modules,
                            double q_max, double v_max, double effort) {
  for (std::size_t i = 0; i + 1 < modules.size(); ++i) {
    if (modules[i].type == ModuleType::EndEffector)
      throw InputError("", "modules[" + std::to_string(i) + "]",
                       "end_effector must be the last module");
  }
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n<!-- generated by hmpc from a module list -->\n"
    << "<robot name=\"" << xml_escaped(name) << "\">\n"
    << link_xml("base_link");
  std::string parent = "base_link";
  int joint = 0;
  bool has_ee = false;
  for (std::size_t i = 0; i < modules.size(); ++i) {
    const Module& m = modules[i];
    // Built piecewise: GCC 12 warns (-Wrestrict, a false positive) on "m" + ...
    std::string tag = "m";
    tag.append(std::to_string(i + 1)).append("_").append(to_string(m.type));
    const std::string out = (m.type == ModuleType::EndEffector) ? "ee_link" : tag + "_out";
    if (m.is_active()) {
      ++joint;
      const bool yaw = m.type == ModuleType::Yaw;
      // proximal body at the (twisted) input, distal body at the joint frame.
      // proximal: input connector -> joint frame; distal: joint frame -> output.
      const Eigen::Isometry3d J = yaw ? tz(kYawJointZ) : elbow_joint();
      s << link_xml(tag + "_proximal", yaw ? kYawProximalMass : kElbowProximalMass, J.translation())
        << fixed_xml(tag + "_input", parent, tag + "_proximal", rz(m.twist_deg * kDeg))
        << link_xml(tag + "_distal", yaw ? kYawDistalMass : kElbowDistalMass,
                    joint_to_output(m).translation());
      s << "  <joint name=\"joint_" << joint << "\" type=\"revolute\">\n"
        << "    <parent link=\"" << tag << "_proximal\"/>\n    <child link=\"" << tag
        << "_distal\"/>\n    " << origin(J) << "\n    <axis xyz=\"0 0 1\"/>\n"
        << "    <limit lower=\"" << num(-q_max) << "\" upper=\"" << num(q_max) << "\" velocity=\""
        << num(v_max) << "\" effort=\"" << num(effort) << "\"/>\n  </joint>\n";
      s << link_xml(out) << fixed_xml(tag + "_output", tag + "_distal", out, joint_to_output(m));
    } else {
      double mass = 0.0;
      if (m.type == ModuleType::Bend) mass = kBendMass;
      if (m.type == ModuleType::Link) mass = kLinkMassPerMetre * m.length;
      if (m.type == ModuleType::EndEffector) mass = kEndEffectorMass;
      // One cylinder along the chord from the input to the output connector.
      const Eigen::Isometry3d body = passive_body(m);
      s << link_xml(tag, mass, body.translation())
        << fixed_xml(tag + "_input", parent, tag, rz(m.twist_deg * kDeg)) << link_xml(out)
        << fixed_xml(tag + "_output", tag, out, body);
    }
    has_ee = has_ee || m.type == ModuleType::EndEffector;
    parent = out;
  }
  if (!has_ee) s << link_xml("ee_link") << fixed_xml("ee_fixed", parent, "ee_link", tz(0.0));
  s << "</robot>\n";
  return s.str();
}

}  // namespace hmpc
