// Robot YAML files: parsing and checks (yaml-cpp), package:// resolution and
// the URDF text, into a RobotDescription; the model is built by RobotModel.
#include "hmpc/io/robot_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <functional>

#include "hmpc/io/data.hpp"
#include "io/input_file.hpp"
#include "io/yaml_util.hpp"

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

std::string too_long(const YAML::Node& v) {
  return "must be <= " + std::to_string(static_cast<int>(RobotBounds::max_segment_length)) +
         " m (the longest segment hmpc takes), got " + v.Scalar();
}

void set_parameter(const Reader& r, Module& m, const YAML::Node& v, const std::string& field) {
  switch (m.type) {
    case ModuleType::Link:
      m.length = r.positive(v, field);
      if (m.length > RobotBounds::max_segment_length) r.fail(field, too_long(v), v);
      break;
    case ModuleType::EndEffector:
      m.length = r.number(v, field);
      if (m.length < 0) r.fail(field, "must be >= 0", v);
      if (m.length > RobotBounds::max_segment_length) r.fail(field, too_long(v), v);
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
    if (n["twist"]) {
      m.twist_deg = r.number(n["twist"], field + ".twist");
      if (std::abs(m.twist_deg) > 360)
        r.fail(field + ".twist", "must be in [-360, 360] deg, got " + n["twist"].Scalar(),
               n["twist"]);
    }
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

// A robot name is written into URDF text, file names (made safe) and
// terminals: no control characters (a NUL would cut it short anywhere).
std::string robot_name(const Reader& r, const YAML::Node& n) {
  const std::string s = r.non_empty_string(n, "name");
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      char what[8];
      std::snprintf(what, sizeof what, "0x%02x", c);
      r.fail("name",
             std::string("must not contain control characters; byte ") + std::to_string(i) +
                 " is " + what,
             n);
    }
  }
  return s;
}

Vector parse_home(const Reader& r, const YAML::Node& n) {
  const std::vector<double> h =
      r.numbers(n, "home", "expected a list of joint angles (rad), or auto");
  return Eigen::Map<const Vector>(h.data(), static_cast<Eigen::Index>(h.size()));
}

/// The robot file's text, parsed: its one YAML document, a map (InputError
/// naming the file, and the line where YAML gives one).
YAML::Node read_robot_root(const Reader& r, const fs::path& yaml_file) {
  const io::InputFile in = io::read_input_file(yaml_file, RobotFileLimits::max_bytes);
  const std::string cannot = "cannot read robot file";
  switch (in.status) {
    case io::InputFile::Status::Ok:
      break;
    case io::InputFile::Status::Missing:
    case io::InputFile::Status::Directory:
      throw InputError(r.file(), "", cannot);
    case io::InputFile::Status::NotRegular:
      throw InputError(r.file(), "", cannot + ": it is " + in.error + ", not a regular file");
    case io::InputFile::Status::TooLarge:
      throw InputError(r.file(), "",
                       cannot + ": larger than " + io::byte_size(RobotFileLimits::max_bytes) +
                           ", the limit of a robot file");
    case io::InputFile::Status::Unreadable:
      throw InputError(r.file(), "", cannot + ": " + in.error);
  }
  YAML::Node root;
  try {
    root = yaml::load_one_document(in.text, r.file(), "");
  } catch (const YAML::Exception& e) {
    throw InputError(r.file(), "", "malformed YAML: " + e.msg,
                     e.mark.is_null() ? -1 : e.mark.line + 1);
  }
  r.require_map(root, "", "expected a map with name, urdf or modules, home, limits, lock");
  return root;
}

/// `lock: {joint: value}` (rad or m) into d.lock.
void parse_lock(const Reader& r, const YAML::Node& lk, RobotDescription& d) {
  d.lock_line = yaml::line(lk);
  r.require_map(lk, "lock", "expected a map {joint: value (rad or m)}");
  if (lk.size() > static_cast<std::size_t>(RobotBounds::max_urdf_links))
    r.fail("lock", "more entries than the limit of " + std::to_string(RobotBounds::max_urdf_links),
           lk);
  for (const auto& kv : lk) {
    const std::string joint = r.non_empty_string(kv.first, "lock");
    d.lock.emplace_back(joint, r.number(kv.second, "lock." + joint));
  }
}

/// `limits:` (position, velocity, acceleration, effort): one number for
/// every joint, or one entry per joint, into d's limit fields.
void parse_limits(const Reader& r, const YAML::Node& lim, RobotDescription& d) {
  d.limits_line = yaml::line(lim);
  r.require_map(lim, "limits", "expected {position, velocity, acceleration, effort}");
  r.check_keys(lim, "limits", {"position", "velocity", "acceleration", "effort"});
  // Each limit (key k of limit_lines' order): one number for every joint,
  // read into `all`, or a list with one entry per joint, each read by `entry`.
  const std::string max_dof = std::to_string(RobotBounds::max_dof);
  auto read = [&](int k, const char* key, double& all, const std::string& list_msg,
                  const std::function<void(const YAML::Node&, const std::string&)>& entry) {
    const YAML::Node n = lim[key];
    if (!n) return;
    d.limit_lines[static_cast<std::size_t>(k)] = yaml::line(n);
    const std::string field = std::string("limits.") + key;
    if (!n.IsSequence()) {
      all = r.positive(n, field);
      return;
    }
    if (n.size() == 0 || n.size() > static_cast<std::size_t>(RobotBounds::max_dof))
      r.fail(field, list_msg, n);
    for (std::size_t i = 0; i < n.size(); ++i) entry(n[i], field + "[" + std::to_string(i) + "]");
  };
  auto positive_into = [&](std::vector<double>& per_joint) {
    return [&r, &per_joint](const YAML::Node& n, const std::string& field) {
      per_joint.push_back(r.positive(n, field));
    };
  };
  const std::string values = "expected one value per joint (1 to " + max_dof + " values)";
  read(0, "position", d.limit_position,
       "expected one [lower, upper] pair per joint (1 to " + max_dof +
           " pairs), or one number (+-rad)",
       [&](const YAML::Node& n, const std::string& field) {
         const std::vector<double> lh = r.numbers(n, field, "expected [lower, upper] (rad)", 2);
         if (!(lh[0] < lh[1]))
           r.fail(field,
                  "lower " + n[0].Scalar() + " must be below upper " + n[1].Scalar() +
                      " (a joint held at one value is locked in the URDF: lower == upper there)",
                  n);
         d.limit_position_each.push_back({lh[0], lh[1]});
       });
  read(1, "velocity", d.limit_velocity, values, positive_into(d.limit_velocity_each));
  read(2, "acceleration", d.limit_acceleration, values, positive_into(d.limit_acceleration_each));
  read(3, "effort", d.limit_effort, values, positive_into(d.limit_effort_each));
}

/// Form (a): `urdf:` (resolved against the robot file's folder, read within
/// the URDF size limit) and `ee_frame:`.
void parse_urdf_source(const Reader& r, const YAML::Node& root, const fs::path& yaml_file,
                       RobotDescription& d) {
  const YAML::Node u = root["urdf"];
  d.urdf_line = yaml::line(u);
  d.urdf_path = resolve_urdf(r, u, yaml_file);
  const io::InputFile x = io::read_input_file(d.urdf_path, RobotFileLimits::max_urdf_bytes);
  switch (x.status) {
    case io::InputFile::Status::Ok:
      break;
    case io::InputFile::Status::Missing:
    case io::InputFile::Status::Directory:
      r.fail("urdf", "URDF file not found: " + d.urdf_path.string(), u);
    case io::InputFile::Status::NotRegular:
      r.fail("urdf", "URDF " + d.urdf_path.string() + " is " + x.error + ", not a regular file", u);
    case io::InputFile::Status::TooLarge:
      r.fail("urdf",
             "URDF " + d.urdf_path.string() + " is larger than " +
                 io::byte_size(RobotFileLimits::max_urdf_bytes) + ", the limit of a URDF file",
             u);
    case io::InputFile::Status::Unreadable:
      r.fail("urdf", "cannot read URDF " + d.urdf_path.string() + ": " + x.error, u);
  }
  d.urdf_xml = x.text;
  if (d.urdf_xml.empty()) r.fail("urdf", "cannot read URDF " + d.urdf_path.string(), u);
  if (!root["ee_frame"]) r.fail("ee_frame", "missing (a link or frame of the URDF)", root);
  d.ee_frame = r.non_empty_string(root["ee_frame"], "ee_frame");
  d.ee_frame_line = yaml::line(root["ee_frame"]);
}

/// Form (b): `modules:`, each parsed and the chain assembled.
void parse_modules(const Reader& r, const YAML::Node& ms, RobotDescription& d) {
  if (!ms.IsSequence()) r.fail("modules", "expected a list of modules", ms);
  if (ms.size() > static_cast<std::size_t>(RobotFileLimits::max_modules))
    r.fail("modules",
           "has " + std::to_string(ms.size()) + " modules, more than the limit of " +
               std::to_string(RobotFileLimits::max_modules),
           ms);
  for (std::size_t i = 0; i < ms.size(); ++i)
    d.modules.push_back(parse_module(r, ms[i], "modules[" + std::to_string(i) + "]"));
  d.modules_line = yaml::line(ms);
  assemble_modular_description(d);
}

}  // namespace

RobotDescription load_robot_description(const fs::path& yaml_file) {
  const Reader r(yaml_file.string(), robot_key_rules());
  const YAML::Node root = read_robot_root(r, yaml_file);
  RobotDescription d;
  d.source = yaml_file;
  const bool has_urdf = static_cast<bool>(root["urdf"]);
  const bool has_modules = static_cast<bool>(root["modules"]);
  if (has_urdf && has_modules) r.fail("modules", "give either urdf: or modules:, not both", root);
  if (!has_urdf && !has_modules) r.fail("urdf", "missing: give urdf: or modules:", root);
  if (has_urdf)
    r.check_keys(root, "", {"name", "urdf", "ee_frame", "home", "limits", "lock"});
  else
    r.check_keys(root, "", {"name", "modules", "home", "limits"});

  d.name = root["name"] ? robot_name(r, root["name"]) : yaml_file.stem().string();
  if (root["name"]) d.name_line = yaml::line(root["name"]);
  // No home, or `home: auto`: the model chooses one (HomeRule).
  if (const YAML::Node h = root["home"]) {
    d.home_line = yaml::line(h);
    if (h.IsScalar() && h.Scalar() == "auto")
      d.home_auto = true;
    else
      d.home = parse_home(r, h);
  } else {
    d.home_auto = true;
  }

  if (const YAML::Node lk = root["lock"]) parse_lock(r, lk, d);

  if (const YAML::Node lim = root["limits"]) parse_limits(r, lim, d);

  if (has_urdf)
    parse_urdf_source(r, root, yaml_file, d);
  else
    parse_modules(r, root["modules"], d);
  return d;
}

RobotModel load_robot(const fs::path& yaml_file) {
  return RobotModel(load_robot_description(yaml_file));
}

}  // namespace hmpc
