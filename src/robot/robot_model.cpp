// Robot YAML loader (yaml-cpp) and the Pinocchio model behind RobotModel.
#include "hmpc/robot/robot_model.hpp"

#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <set>
#include <sstream>

#include "robot/robot_impl.hpp"
#include "yaml_util.hpp"

namespace fs = std::filesystem;

namespace hmpc {
namespace {

using Reader = yaml::Reader;

// Robot files list the known words after an unknown one; a key that is not a
// name reads as "" and is refused as unknown (docs/errors.md, R6-R10).
yaml::KeyRules robot_key_rules() {
  yaml::KeyRules k;
  k.list_label = "known";
  k.refuse_non_names = false;
  return k;
}

const std::vector<std::string> kModuleNames = {"yaw", "elbow", "link", "bend", "end_effector"};

ModuleType module_type_of(const Reader& r, const YAML::Node& n, const std::string& field) {
  const std::string s = r.non_empty_string(n, field);
  if (s == "yaw") return ModuleType::Yaw;
  if (s == "elbow") return ModuleType::Elbow;
  if (s == "link") return ModuleType::Link;
  if (s == "bend") return ModuleType::Bend;
  if (s == "end_effector") return ModuleType::EndEffector;
  r.fail(field, "unknown module '" + s + "'" + r.suggest_listed(s, kModuleNames), n);
}

// Defaults of the modules that take a parameter (docs/modules.md).
constexpr double kDefaultEndEffectorLength = 0.189;
constexpr double kDefaultBendDeg = 45.0;

// The type, with the defaults of its parameters set.
Module typed_module(const Reader& r, const YAML::Node& n, const std::string& field) {
  Module m;
  m.type = module_type_of(r, n, field);
  if (m.type == ModuleType::EndEffector) m.length = kDefaultEndEffectorLength;
  if (m.type == ModuleType::Bend) m.angle_deg = kDefaultBendDeg;
  return m;
}

void set_parameter(const Reader& r, Module& m, const YAML::Node& v, const std::string& field) {
  switch (m.type) {
    case ModuleType::Link:
      m.length = r.positive(v, field);
      break;
    case ModuleType::EndEffector:
      m.length = r.number(v, field);
      if (m.length < 0) r.fail(field, "must be >= 0", v);
      break;
    case ModuleType::Bend:
      m.angle_deg = r.number(v, field);
      if (std::abs(m.angle_deg) >= 180) r.fail(field, "bend angle must be in (-180, 180) deg", v);
      break;
    default:
      r.fail(field, std::string(to_string(m.type)) + " takes no parameter", v);
  }
}

Module parse_module(const Reader& r, const YAML::Node& n, const std::string& field) {
  Module m;
  if (n.IsScalar()) {  // short form without parameter: yaw, elbow, bend, end_effector
    m = typed_module(r, n, field);
    if (m.type == ModuleType::Link) r.fail(field, "link needs a length: {link: 0.3}", n);
  } else if (n.IsMap() && n["type"]) {  // long form
    m = typed_module(r, n["type"], field + ".type");
    std::vector<std::string> keys = {"type", "twist"};
    if (m.type == ModuleType::Link || m.type == ModuleType::EndEffector) keys.push_back("length");
    if (m.type == ModuleType::Bend) keys.push_back("angle");
    r.check_keys(n, field, keys);
    if (n["twist"]) m.twist_deg = r.number(n["twist"], field + ".twist");
    if (n["length"]) set_parameter(r, m, n["length"], field + ".length");
    if (n["angle"]) set_parameter(r, m, n["angle"], field + ".angle");
    if (m.type == ModuleType::Link && !n["length"])
      r.fail(field + ".length", "link needs a length", n);
  } else if (n.IsMap() && n.size() == 1) {  // short form with parameter: {link: 0.3}
    const auto kv = *n.begin();
    m = typed_module(r, kv.first, field);
    set_parameter(r, m, kv.second, field + "." + kv.first.Scalar());
  } else {
    r.fail(field,
           "expected a module: yaw, elbow, {link: L}, {bend: DEG}, {end_effector: L} or "
           "{type: ..., twist: DEG, ...}",
           n);
  }
  return m;
}

std::vector<fs::path> package_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("HMPC_PACKAGE_PATH")) {
    std::stringstream ss(env);
    std::string item;
    while (std::getline(ss, item, ':'))
      if (!item.empty()) roots.emplace_back(item);
  }
#ifdef HMPC_CMEEL_PREFIX
  std::stringstream ss(HMPC_CMEEL_PREFIX);  // a CMake list: ';'-separated
  std::string prefix;
  while (std::getline(ss, prefix, ';')) {
    if (prefix.empty()) continue;
    roots.push_back(fs::path(prefix) / "share" / "example-robot-data" / "robots");
    roots.push_back(fs::path(prefix) / "share");
  }
#endif
  return roots;
}

/// fs::is_regular_file without its exception: a name too long or otherwise
/// unusable (found by fuzz_robot) is "no such file", reported as bad input.
bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec) && !ec;
}

fs::path resolve_urdf(const Reader& r, const YAML::Node& n, const fs::path& yaml) {
  const std::string uri = r.non_empty_string(n, "urdf");
  const std::string scheme = "package://";
  if (uri.rfind(scheme, 0) == 0) {
    const std::string rest = uri.substr(scheme.size());
    const auto slash = rest.find('/');
    if (slash == std::string::npos || slash == 0)
      r.fail("urdf", "expected package://PACKAGE/PATH, got '" + uri + "'", n);
    const std::string pkg = rest.substr(0, slash);
    const std::string sub = rest.substr(slash + 1);
    std::string tried;
    for (const auto& root : package_roots()) {
      const fs::path p = root / pkg / sub;
      if (is_file(p)) return p;
      tried += " " + p.string();
    }
    r.fail("urdf", "cannot resolve '" + uri + "'; tried:" + tried + " (set HMPC_PACKAGE_PATH)", n);
  }
  fs::path p(uri);
  if (p.is_relative()) p = yaml.parent_path() / p;
  return p;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

Vector parse_home(const Reader& r, const YAML::Node& n) {
  const std::vector<double> h = r.numbers(n, "home", "expected a list of joint angles (rad)");
  return Eigen::Map<const Vector>(h.data(), static_cast<Eigen::Index>(h.size()));
}

int count_active(const std::vector<Module>& modules) {
  return static_cast<int>(
      std::count_if(modules.begin(), modules.end(), [](const Module& m) { return m.is_active(); }));
}

void check_modules(const std::string& file, const std::vector<Module>& modules, int line) {
  if (modules.empty()) throw InputError(file, "modules", "empty module list", line);
  if (count_active(modules) == 0) throw InputError(file, "modules", "no active module", line);
  for (std::size_t i = 0; i + 1 < modules.size(); ++i)
    if (modules[i].type == ModuleType::EndEffector)
      throw InputError(file, "modules[" + std::to_string(i) + "]",
                       "end_effector must be the last module", line);
}

// One home angle per active module.
void check_home_size(const std::string& file, const Vector& home,
                     const std::vector<Module>& modules, int line) {
  const int n = count_active(modules);
  if (home.size() != n)
    throw InputError(file, "home",
                     "has " + std::to_string(home.size()) + " values, the arm has " +
                         std::to_string(n) + " active modules",
                     line);
}

[[noreturn]] void model_error(const RobotDescription& d, const std::string& field,
                              const std::string& msg, int line) {
  throw InputError(d.source.string(), field, msg, line);
}

std::string joined(const std::vector<std::string>& v) { return yaml::join(v, ", "); }

}  // namespace

RobotDescription load_robot_description(const fs::path& yaml_file) {
  const Reader r(yaml_file.string(), robot_key_rules());
  if (!is_file(yaml_file)) throw InputError(r.file(), "", "cannot read robot file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_file.string());
  } catch (const YAML::BadFile&) {
    throw InputError(r.file(), "", "cannot read robot file");
  } catch (const YAML::Exception& e) {
    throw InputError(r.file(), "", "malformed YAML: " + e.msg,
                     e.mark.is_null() ? -1 : e.mark.line + 1);
  }
  r.require_map(root, "", "expected a map with name, urdf or modules, home, limits");

  RobotDescription d;
  d.source = yaml_file;
  const bool has_urdf = static_cast<bool>(root["urdf"]);
  const bool has_modules = static_cast<bool>(root["modules"]);
  if (has_urdf && has_modules) r.fail("modules", "give either urdf: or modules:, not both", root);
  if (!has_urdf && !has_modules) r.fail("urdf", "missing: give urdf: or modules:", root);
  if (has_urdf)
    r.check_keys(root, "", {"name", "urdf", "ee_frame", "home", "limits"});
  else
    r.check_keys(root, "", {"name", "modules", "home", "limits"});

  d.name = root["name"] ? r.non_empty_string(root["name"], "name") : yaml_file.stem().string();
  if (!root["home"]) r.fail("home", "missing (one angle per joint, rad)", root);
  d.home = parse_home(r, root["home"]);
  d.home_line = yaml::line(root["home"]);

  if (const YAML::Node lim = root["limits"]) {
    d.limits_line = yaml::line(lim);
    r.require_map(lim, "limits", "expected {position, velocity, acceleration}");
    r.check_keys(lim, "limits", {"position", "velocity", "acceleration"});
    if (lim["position"]) d.limit_position = r.positive(lim["position"], "limits.position");
    if (lim["velocity"]) d.limit_velocity = r.positive(lim["velocity"], "limits.velocity");
    if (lim["acceleration"])
      d.limit_acceleration = r.positive(lim["acceleration"], "limits.acceleration");
  }

  if (has_urdf) {
    const YAML::Node u = root["urdf"];
    d.urdf_line = yaml::line(u);
    d.urdf_path = resolve_urdf(r, u, yaml_file);
    if (!is_file(d.urdf_path)) r.fail("urdf", "URDF file not found: " + d.urdf_path.string(), u);
    d.urdf_xml = read_text(d.urdf_path);
    if (d.urdf_xml.empty()) r.fail("urdf", "cannot read URDF " + d.urdf_path.string(), u);
    if (!root["ee_frame"]) r.fail("ee_frame", "missing (a link or frame of the URDF)", root);
    d.ee_frame = r.non_empty_string(root["ee_frame"], "ee_frame");
    d.ee_frame_line = yaml::line(root["ee_frame"]);
  } else {
    const YAML::Node ms = root["modules"];
    if (!ms.IsSequence()) r.fail("modules", "expected a list of modules", ms);
    for (std::size_t i = 0; i < ms.size(); ++i)
      d.modules.push_back(parse_module(r, ms[i], "modules[" + std::to_string(i) + "]"));
    check_modules(r.file(), d.modules, yaml::line(ms));
    check_home_size(r.file(), d.home, d.modules, d.home_line);
    d.ee_frame = "ee_link";
    d.urdf_xml =
        modules_to_urdf(d.name, d.modules,
                        std::isnan(d.limit_position) ? DefaultLimits::position : d.limit_position,
                        std::isnan(d.limit_velocity) ? DefaultLimits::velocity : d.limit_velocity);
  }
  return d;
}

RobotDescription describe_modular_robot(const std::string& name, const std::vector<Module>& modules,
                                        const Vector& home) {
  check_modules("", modules, -1);
  check_home_size("", home, modules, -1);
  RobotDescription d;
  d.name = name;
  d.modules = modules;
  d.home = home;
  d.ee_frame = "ee_link";
  d.urdf_xml = modules_to_urdf(name, modules, DefaultLimits::position, DefaultLimits::velocity);
  return d;
}

RobotModel::RobotModel(const RobotDescription& desc) {
  auto impl = std::make_shared<Impl>();
  impl->description = desc;
  const std::string urdf_name = desc.urdf_path.empty() ? "generated URDF" : desc.urdf_path.string();
  const double pos_limit =
      std::isnan(desc.limit_position) ? DefaultLimits::position : desc.limit_position;

  // urdfdom first: malformed XML is reported here, and continuous joints are
  // turned into limited revolute ones so that nq == nv (Pinocchio would give
  // them a (cos, sin) pair otherwise).
  const std::shared_ptr<urdf::ModelInterface> tree = urdf::parseURDF(desc.urdf_xml);
  if (!tree) model_error(desc, "urdf", "malformed URDF: " + urdf_name, desc.urdf_line);
  for (auto& [jname, joint] : tree->joints_) {
    if (joint->type != urdf::Joint::CONTINUOUS) continue;
    joint->type = urdf::Joint::REVOLUTE;
    if (!joint->limits) joint->limits = std::make_shared<urdf::JointLimits>();
    joint->limits->lower = -pos_limit;
    joint->limits->upper = pos_limit;
  }
  pinocchio::Model full;
  try {
    pinocchio::urdf::buildModel(tree, full);
  } catch (const std::exception& e) {
    model_error(desc, "urdf", "cannot build a model from " + urdf_name + ": " + e.what(),
                desc.urdf_line);
  }
  if (!full.existFrame(desc.ee_frame)) {
    std::vector<std::string> bodies;
    for (const auto& f : full.frames)
      if (f.type == pinocchio::BODY) bodies.push_back(f.name);
    model_error(desc, "ee_frame",
                "no frame '" + desc.ee_frame + "' in " + urdf_name + "; links: " + joined(bodies),
                desc.ee_frame_line);
  }

  // Joints on the base-to-ee chain stay; every other joint is locked.
  const pinocchio::JointIndex ee_parent = full.frames[full.getFrameId(desc.ee_frame)].parentJoint;
  std::set<pinocchio::JointIndex> chain;
  for (pinocchio::JointIndex j = ee_parent; j != 0; j = full.parents[j]) chain.insert(j);
  std::vector<pinocchio::JointIndex> lock;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(full.njoints); ++j) {
    if (chain.count(j) == 0) {
      lock.push_back(j);
      impl->locked_joints.push_back(full.names[j]);
    }
  }
  if (lock.empty()) {
    impl->model = full;
  } else {
    pinocchio::buildReducedModel(full, lock, pinocchio::neutral(full), impl->model);
    std::cerr << "hmpc: " << desc.name << ": locked " << lock.size() << " joint(s) off the base-to-"
              << desc.ee_frame
              << " chain at their neutral position: " << joined(impl->locked_joints) << "\n";
  }
  pinocchio::Model& model = impl->model;
  if (model.nv == 0)
    model_error(desc, "ee_frame", "no joint between the base and '" + desc.ee_frame + "'",
                desc.ee_frame_line);
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    if (model.joints[j].nq() != 1 || model.joints[j].nv() != 1)
      model_error(desc, "urdf",
                  "joint '" + model.names[j] + "' on the chain is not revolute or prismatic",
                  desc.urdf_line);
    impl->joint_names.push_back(model.names[j]);
  }
  impl->ee_frame_id = model.getFrameId(desc.ee_frame);

  // Limits: YAML overrides, else the URDF's, else the defaults (docs/modules.md).
  const int n = model.nv;
  JointLimits& L = impl->limits;
  L.q_min.resize(n), L.q_max.resize(n), L.v_max.resize(n), L.a_max.resize(n);
  for (int i = 0; i < n; ++i) {
    double lo = model.lowerPositionLimit(i), hi = model.upperPositionLimit(i);
    if (!std::isnan(desc.limit_position)) {
      lo = -desc.limit_position, hi = desc.limit_position;
    } else if (std::isfinite(lo) && std::isfinite(hi) && lo > hi) {
      // An inverted range is a broken URDF, not a missing limit: never invent one.
      model_error(desc, "urdf",
                  "joint '" + impl->joint_names[i] + "': lower limit " + std::to_string(lo) +
                      " > upper limit " + std::to_string(hi),
                  desc.urdf_line);
    } else if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      lo = -DefaultLimits::position, hi = DefaultLimits::position;
    }
    double v = model.upperVelocityLimit(i);
    if (!std::isnan(desc.limit_velocity))
      v = desc.limit_velocity;
    else if (!std::isfinite(v) || !(v > 0))
      v = DefaultLimits::velocity;
    L.q_min(i) = lo, L.q_max(i) = hi, L.v_max(i) = v;
    L.a_max(i) =
        std::isnan(desc.limit_acceleration) ? DefaultLimits::acceleration : desc.limit_acceleration;
  }
  model.lowerPositionLimit = L.q_min;
  model.upperPositionLimit = L.q_max;
  model.upperVelocityLimit = L.v_max;
  model.lowerVelocityLimit = -L.v_max;

  if (desc.home.size() != n)
    model_error(desc, "home",
                "has " + std::to_string(desc.home.size()) + " values, the robot has " +
                    std::to_string(n) + " joints (" + joined(impl->joint_names) + ")",
                desc.home_line);
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(desc.home(i)))
      model_error(desc, "home[" + std::to_string(i) + "]", "not finite", desc.home_line);
    if (desc.home(i) < L.q_min(i) - 1e-12 || desc.home(i) > L.q_max(i) + 1e-12)
      model_error(desc, "home[" + std::to_string(i) + "]",
                  std::to_string(desc.home(i)) + " rad is outside the limits [" +
                      std::to_string(L.q_min(i)) + ", " + std::to_string(L.q_max(i)) + "] of " +
                      impl->joint_names[static_cast<std::size_t>(i)],
                  desc.home_line);
  }
  impl->home = desc.home;

  // reach: segment lengths between consecutive joints, then to the ee frame.
  double reach = 0.0;
  for (pinocchio::JointIndex j = 2; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j)
    reach += model.jointPlacements[j].translation().norm();
  impl->reach = reach + model.frames[impl->ee_frame_id].placement.translation().norm();
  impl_ = std::move(impl);
}

RobotModel RobotModel::from_file(const fs::path& yaml_file) {
  return RobotModel(load_robot_description(yaml_file));
}

RobotModel::~RobotModel() = default;
RobotModel::RobotModel(const RobotModel&) = default;
RobotModel& RobotModel::operator=(const RobotModel&) = default;
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;

const std::string& RobotModel::name() const { return impl_->description.name; }
int RobotModel::nq() const { return impl_->model.nq; }
int RobotModel::nv() const { return impl_->model.nv; }
const JointLimits& RobotModel::limits() const { return impl_->limits; }
const Vector& RobotModel::home() const { return impl_->home; }
const std::string& RobotModel::ee_frame() const { return impl_->description.ee_frame; }
const std::vector<std::string>& RobotModel::joint_names() const { return impl_->joint_names; }
const std::vector<std::string>& RobotModel::locked_joints() const { return impl_->locked_joints; }
const RobotDescription& RobotModel::description() const { return impl_->description; }
double RobotModel::reach() const { return impl_->reach; }

}  // namespace hmpc
