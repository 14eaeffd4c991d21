// RobotModel: the Pinocchio model of a RobotDescription (URDF text -> urdfdom
// tree -> Pinocchio model reduced to the base-to-ee chain, limits, home).
// Files are read by the io layer (src/io/robot_file.cpp).
#include "hmpc/robot/robot_model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <random>
#include <set>
#include <tuple>

#include "hmpc/log.hpp"
#include "robot/robot_impl.hpp"

namespace hmpc {
namespace {

/// urdfdom reports through console_bridge, which prints on stderr: its
/// messages are collected instead (joined by "; " into `messages`) while
/// the XML is parsed, and the previous console_bridge handler restored.
class CollectUrdfdomMessages final : public console_bridge::OutputHandler {
 public:
  explicit CollectUrdfdomMessages(std::string& out)
      : out_(out), previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~CollectUrdfdomMessages() override { console_bridge::useOutputHandler(previous_); }
  CollectUrdfdomMessages(const CollectUrdfdomMessages&) = delete;
  CollectUrdfdomMessages& operator=(const CollectUrdfdomMessages&) = delete;
  void log(const std::string& text, console_bridge::LogLevel, const char*, int) override {
    std::string line = text;
    while (!line.empty() && (line.back() == '\n' || line.back() == ' ')) line.pop_back();
    if (line.empty()) return;
    if (!out_.empty()) out_ += "; ";
    out_ += line;
  }

 private:
  std::string& out_;
  console_bridge::OutputHandler* previous_;
};

std::shared_ptr<urdf::ModelInterface> parse_urdf_quietly(const std::string& xml,
                                                         std::string& messages) {
  CollectUrdfdomMessages collect(messages);
  return urdf::parseURDF(xml);
}

int count_active(const std::vector<Module>& modules) {
  return static_cast<int>(
      std::count_if(modules.begin(), modules.end(), [](const Module& m) { return m.is_active(); }));
}

// A robot file's override of one limit for joint k: its per-joint list's
// entry, else its value for every joint (NaN when neither is given).
double given(const std::vector<double>& each, double all, std::size_t k) {
  return each.empty() ? all : each[k];
}

/// The limits by effect (RobotBounds): each joint's final range, rates and
/// effort. A refusal names the robot file's field when the value came from
/// it (limits.KEY, or limits.KEY[i] for a per-joint list), else the URDF's
/// joint.
void check_limit_ranges(const RobotDescription& d, const std::vector<std::string>& names,
                        const JointLimits& L, const Vector& effort) {
  const bool from_urdf = d.modules.empty();
  for (int j = 0; j < static_cast<int>(names.size()); ++j) {
    // k: the limit's index in limit_lines' order; each / all: the robot file
    // gave it per joint / for every joint (else the URDF's or the default).
    const auto fail = [&](int k, const char* key, bool each, bool all, const std::string& what) {
      std::string field = std::string("limits.") + key;
      if (each) field += "[" + std::to_string(j) + "]";
      int line = d.limit_lines[static_cast<std::size_t>(k)];
      if (!each && !all && from_urdf) field = "urdf", line = d.urdf_line;
      throw InputError(d.source.string(), field,
                       "joint '" + names[static_cast<std::size_t>(j)] + "': " + what, line);
    };
    const bool pe = !d.limit_position_each.empty(), pa = !std::isnan(d.limit_position);
    const double lo = L.q_min(j), hi = L.q_max(j);
    if (!(std::abs(lo) <= RobotBounds::max_position && std::abs(hi) <= RobotBounds::max_position))
      fail(0, "position", pe, pa,
           "position limits [" + number_text(lo) + ", " + number_text(hi) + "] must lie within +-" +
               number_text(RobotBounds::max_position) + " (rad, or m)");
    if (!(hi - lo >= RobotBounds::min_range))
      fail(0, "position", pe, pa,
           "position range [" + number_text(lo) + ", " + number_text(hi) + "] must span at least " +
               number_text(RobotBounds::min_range) +
               " (a joint held at one value is locked: lower == upper in the URDF)");
    const double v = L.v_max(j), a = L.a_max(j), e = effort(j);
    if (!(v >= RobotBounds::min_rate && v <= RobotBounds::max_velocity))
      fail(1, "velocity", !d.limit_velocity_each.empty(), !std::isnan(d.limit_velocity),
           "velocity limit " + number_text(v) + " must be in [" +
               number_text(RobotBounds::min_rate) + ", " + number_text(RobotBounds::max_velocity) +
               "] rad/s");
    if (!(a >= RobotBounds::min_rate && a <= RobotBounds::max_acceleration))
      fail(2, "acceleration", !d.limit_acceleration_each.empty(), !std::isnan(d.limit_acceleration),
           "acceleration limit " + number_text(a) + " must be in [" +
               number_text(RobotBounds::min_rate) + ", " +
               number_text(RobotBounds::max_acceleration) + "] rad/s^2");
    if (!(e >= 0 && e <= RobotBounds::max_effort))
      fail(3, "effort", !d.limit_effort_each.empty(), !std::isnan(d.limit_effort),
           "effort limit " + number_text(e) + " must be in [0, " +
               number_text(RobotBounds::max_effort) + "] N m");
  }
}

void check_modules(const std::string& file, const std::vector<Module>& modules, int line) {
  if (modules.empty()) throw InputError(file, "modules", "empty module list", line);
  if (count_active(modules) == 0) throw InputError(file, "modules", "no active module", line);
  if (count_active(modules) > RobotBounds::max_dof)
    throw InputError(file, "modules",
                     "has " + std::to_string(count_active(modules)) +
                         " active modules, more than the limit of " +
                         std::to_string(RobotBounds::max_dof) + " joints",
                     line);
  for (std::size_t i = 0; i + 1 < modules.size(); ++i)
    if (modules[i].type == ModuleType::EndEffector)
      throw InputError(file, "modules[" + std::to_string(i) + "]",
                       "end_effector must be the last module", line);
  // The bounds the robot-file loader checks with their lines, again for
  // modules built in code (describe_modular_robot).
  for (std::size_t i = 0; i < modules.size(); ++i) {
    const Module& m = modules[i];
    const std::string field = "modules[" + std::to_string(i) + "]";
    const auto bad = [&](const std::string& what, const std::string& why, double x) {
      throw InputError(file, field + "." + what, why + ", got " + std::to_string(x), line);
    };
    if (!(std::isfinite(m.twist_deg) && std::abs(m.twist_deg) <= 360))
      bad("twist", "must be finite and in [-360, 360] deg", m.twist_deg);
    const double max_len = RobotBounds::max_segment_length;
    const std::string max = std::to_string(static_cast<int>(max_len));
    if (m.type == ModuleType::Link && !(m.length > 0 && m.length <= max_len))
      bad("length", "a link's length must be in (0, " + max + "] m", m.length);
    if (m.type == ModuleType::EndEffector && !(m.length >= 0 && m.length <= max_len))
      bad("length", "an end_effector's length must be in [0, " + max + "] m", m.length);
    if (m.type == ModuleType::Bend && !(std::abs(m.angle_deg) < 180))
      bad("angle", "a bend angle must be in (-180, 180) deg", m.angle_deg);
  }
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

// 1-based line of the first <TAG ... name="NAME" ...> element of `xml`, -1
// when there is none: URDF errors name the line of the element they are about.
int xml_line(const std::string& xml, const std::string& tag, const std::string& name) {
  const std::string open = "<" + tag;
  for (std::size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const std::size_t end = xml.find('>', at);
    if (end == std::string::npos) break;
    const std::string element = xml.substr(at, end - at);
    for (const char q : {'"', '\''})
      if (element.find(std::string("name=") + q + name + q) != std::string::npos)
        return 1 +
               static_cast<int>(std::count(xml.begin(), xml.begin() + static_cast<long>(at), '\n'));
  }
  return -1;
}

// The kinematic tree of a parsed URDF, checked before Pinocchio walks it
// (its parser recurses once per joint: a chain thousands of joints deep
// overflows the stack): the link count, one parent joint per link (a
// closed loop is not a serial arm), the depth. A joint may share its name
// with a link (legal URDF): frame lookups resolve such a name to the link.
void check_urdf_tree(const urdf::ModelInterface& tree, const RobotDescription& d,
                     const std::string& urdf_name) {
  const auto fail = [&](const std::string& what, const std::string& tag, const std::string& name) {
    const int l = xml_line(d.urdf_xml, tag, name);
    model_error(d, "urdf", urdf_name + (l > 0 ? ":" + std::to_string(l) : "") + ": " + what,
                d.urdf_line);
  };
  if (tree.links_.size() > static_cast<std::size_t>(RobotBounds::max_urdf_links))
    model_error(d, "urdf",
                urdf_name + ": has " + std::to_string(tree.links_.size()) +
                    " links, more than the limit of " + std::to_string(RobotBounds::max_urdf_links),
                d.urdf_line);
  std::map<std::string, std::string> parent_joint, parent_link;  // of each child link
  for (const auto& [jname, joint] : tree.joints_) {
    const auto [it, fresh] = parent_joint.emplace(joint->child_link_name, jname);
    if (!fresh)
      fail("joint '" + jname + "': link '" + joint->child_link_name +
               "' is already the child of joint '" + it->second +
               "'; a closed loop is not a serial arm",
           "joint", jname);
    parent_link[joint->child_link_name] = joint->parent_link_name;
  }
  for (const auto& [link, parent] : parent_link) {
    int depth = 1;
    for (auto up = parent_link.find(parent); up != parent_link.end();
         up = parent_link.find(up->second)) {
      if (++depth > RobotBounds::max_urdf_depth)
        fail("link '" + link + "' is more than " + std::to_string(RobotBounds::max_urdf_depth) +
                 " joints from the root, the limit of a URDF tree",
             "link", link);
    }
  }
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& w : v) s += (s.empty() ? "" : ", ") + w;
  return s;
}

// The frame called `name`: the link's when a joint has the same name
// (Pinocchio makes a frame of each), else the only one.
pinocchio::FrameIndex frame_named(const pinocchio::Model& model, const std::string& name) {
  if (model.existFrame(name, pinocchio::BODY)) return model.getFrameId(name, pinocchio::BODY);
  return model.getFrameId(name);
}

// The Pinocchio model of the URDF tree, reduced to the base-to-ee chain,
// with the chain's joint names and the ee frame (into impl). Locked: every
// joint off the chain (at its neutral position) and every chain joint whose
// URDF range is a single value (lower == upper, at that value). A mimic
// joint on the chain is refused: hmpc controls independent joints.
void build_reduced_model(const RobotDescription& desc,
                         const std::shared_ptr<urdf::ModelInterface>& tree,
                         const std::string& urdf_name, RobotModel::Impl& impl) {
  pinocchio::Model full;
  pinocchio::urdf::buildModel(tree, full);
  if (!full.existFrame(desc.ee_frame)) {
    std::vector<std::string> bodies;
    for (const auto& f : full.frames)
      if (f.type == pinocchio::BODY) bodies.push_back(f.name);
    model_error(desc, "ee_frame",
                "no frame '" + desc.ee_frame + "' in " + urdf_name + "; links: " + joined(bodies),
                desc.ee_frame_line);
  }

  // Joints on the base-to-ee chain stay; every other joint is locked.
  const pinocchio::JointIndex ee_parent = full.frames[frame_named(full, desc.ee_frame)].parentJoint;
  std::set<pinocchio::JointIndex> chain;
  for (pinocchio::JointIndex j = ee_parent; j != 0; j = full.parents[j]) chain.insert(j);
  // The file's `lock:` entries: joints of the URDF with one DoF, each value
  // inside the joint's URDF range.
  std::map<std::string, double> by_file;
  for (const auto& [name, value] : desc.lock) {
    const std::string field = "lock." + name;
    if (!full.existJointName(name)) {
      std::vector<std::string> names(full.names.begin() + 1, full.names.end());
      model_error(desc, field,
                  "no joint '" + name + "' in " + urdf_name + "; joints: " + joined(names),
                  desc.lock_line);
    }
    const pinocchio::JointIndex j = full.getJointId(name);
    if (full.joints[j].nq() != 1 || full.joints[j].nv() != 1)
      model_error(desc, field, "joint '" + name + "' is not revolute or prismatic", desc.lock_line);
    const double lo = full.lowerPositionLimit(full.joints[j].idx_q());
    const double hi = full.upperPositionLimit(full.joints[j].idx_q());
    if (!std::isfinite(value) || (std::isfinite(lo) && std::isfinite(hi) && lo <= hi &&
                                  (value < lo - 1e-12 || value > hi + 1e-12)))
      model_error(desc, field,
                  number_text(value) + " is outside the URDF's range [" + number_text(lo) + ", " +
                      number_text(hi) + "] of '" + name + "'",
                  desc.lock_line);
    by_file[name] = value;
  }
  std::vector<pinocchio::JointIndex> lock;
  Eigen::VectorXd q_lock = pinocchio::neutral(full);
  std::vector<std::string> fixed_on_chain, fixed_by_file;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(full.njoints); ++j) {
    const std::string& name = full.names[j];
    const auto joint = tree->getJoint(name);
    double at = 0.0;
    bool locked = chain.count(j) == 0;
    if (const auto f = by_file.find(name); f != by_file.end()) {
      locked = true;
      at = f->second;
      fixed_by_file.push_back(name + " at " + number_text(at));
    }
    if (!locked && joint && joint->mimic)
      model_error(desc, "urdf",
                  urdf_name + ":" + std::to_string(xml_line(desc.urdf_xml, "joint", name)) +
                      ": joint '" + name + "' on the chain mimics '" + joint->mimic->joint_name +
                      "'; hmpc controls independent joints (fix it with lower == upper, or "
                      "remove the mimic)",
                  desc.urdf_line);
    if (!locked && joint && joint->limits &&
        (joint->type == urdf::Joint::REVOLUTE || joint->type == urdf::Joint::PRISMATIC) &&
        std::isfinite(joint->limits->lower) && joint->limits->lower == joint->limits->upper) {
      locked = true;
      at = joint->limits->lower;
      fixed_on_chain.push_back(name + " at " + number_text(at));
    }
    if (chain.count(j) != 0) impl.chain_slots.push_back({name, locked, at});
    if (!locked) continue;
    lock.push_back(j);
    if (full.joints[j].nq() == 1) q_lock[full.joints[j].idx_q()] = at;
    impl.locked_joints.push_back(name);
    impl.locked_positions.push_back(at);
  }
  if (lock.empty()) {
    impl.model = full;
  } else {
    // buildReducedModel looks frames up by name alone and refuses a name
    // that a link and a joint share: such link frames carry a '\x01' (which
    // no XML name holds) through the reduction.
    std::map<std::string, int> uses;
    for (const auto& f : full.frames) ++uses[f.name];
    for (auto& f : full.frames)
      if (f.type == pinocchio::BODY && uses[f.name] > 1) f.name += '\x01';
    pinocchio::buildReducedModel(full, lock, q_lock, impl.model);
    for (auto& f : impl.model.frames)
      if (!f.name.empty() && f.name.back() == '\x01') f.name.pop_back();
    std::vector<std::string> off_chain;
    for (const pinocchio::JointIndex j : lock)
      if (chain.count(j) == 0 && by_file.count(full.names[j]) == 0)
        off_chain.push_back(full.names[j]);
    std::string msg = desc.name + ":";
    if (!off_chain.empty())
      msg += " locked " + std::to_string(off_chain.size()) + " joint(s) off the base-to-" +
             desc.ee_frame + " chain at their neutral position: " + joined(off_chain);
    if (!fixed_on_chain.empty())
      msg += std::string(off_chain.empty() ? "" : ";") + " locked " +
             std::to_string(fixed_on_chain.size()) +
             " joint(s) on the chain whose URDF range is one value: " + joined(fixed_on_chain);
    if (!fixed_by_file.empty())
      msg += std::string(off_chain.empty() && fixed_on_chain.empty() ? "" : ";") + " locked " +
             std::to_string(fixed_by_file.size()) +
             " joint(s) by the file's lock: " + joined(fixed_by_file);
    log_message(LogLevel::Info, msg);
  }
  pinocchio::Model& model = impl.model;
  if (model.nv == 0)
    model_error(desc, "ee_frame", "no joint between the base and '" + desc.ee_frame + "'",
                desc.ee_frame_line);
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j) {
    if (model.joints[j].nq() != 1 || model.joints[j].nv() != 1)
      model_error(desc, "urdf",
                  "joint '" + model.names[j] + "' on the chain is not revolute or prismatic",
                  desc.urdf_line);
    impl.joint_names.push_back(model.names[j]);
  }
  impl.ee_frame_id = frame_named(model, desc.ee_frame);
}

// HomeRule (robot_model.hpp). Uniform draws from the raw 64-bit output of
// std::mt19937_64 (specified by the standard), not from a distribution
// (implementation-defined), so the choice is the same on every platform.
Vector choose_home(const pinocchio::Model& model, pinocchio::FrameIndex ee, const JointLimits& L,
                   const HomeRule& rule) {
  const int n = model.nv;
  std::mt19937_64 rng(rule.seed);
  const auto uniform = [&rng] { return static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  pinocchio::Data data(model);
  Matrix6x J = Matrix6x::Zero(6, n);
  const Vector mid = 0.5 * (L.q_min + L.q_max);
  const Vector span = rule.central_fraction * (L.q_max - L.q_min);
  const auto samples = static_cast<std::size_t>(rule.samples);
  std::vector<Vector> q(samples, Vector(n));
  std::vector<double> sigma(samples);
  std::vector<Vector3> pos(samples);
  std::vector<Eigen::MatrixXd> Js(samples);
  std::vector<bool> above(samples);
  double farthest = 0;
  for (std::size_t s = 0; s < samples; ++s) {
    for (int j = 0; j < n; ++j) q[s](j) = mid(j) + (uniform() - 0.5) * span(j);
    pinocchio::computeFrameJacobian(model, data, q[s], ee, pinocchio::LOCAL_WORLD_ALIGNED, J);
    const Vector3 p = pinocchio::updateFramePlacement(model, data, ee).translation();
    above[s] = p.z() >= 0;
    pos[s] = p;
    farthest = std::max(farthest, (p - data.oMi[1].translation()).norm());
    Js[s] = J;
  }
  // Dexterity: the smallest singular value of J with its position rows per
  // `farthest` metres (unit-free), over min(6, nv) directions.
  for (std::size_t s = 0; s < samples; ++s) {
    Js[s].topRows(3) /= std::max(farthest, 1e-9);
    sigma[s] =
        n >= 6 ? Eigen::JacobiSVD<Eigen::MatrixXd>(Js[s]).singularValues().minCoeff()
               : Eigen::JacobiSVD<Eigen::MatrixXd>(Js[s].topRows(3)).singularValues().minCoeff();
  }
  // Room around the ee: of the 26 points at room_fraction * farthest from
  // it along the axes, the face and the body diagonals, how many lie within
  // 0.05 * farthest of an ee position of some sample (the sampled
  // workspace), for the `finalists` candidates of largest sigma.
  std::vector<std::size_t> order(samples);
  for (std::size_t s = 0; s < samples; ++s) order[s] = s;
  // Ties keep the sample order (a total order: the same choice everywhere;
  // std::sort, as std::stable_sort's temporary buffer trips ASan's
  // new/free pairing when MuJoCo is linked in).
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::make_tuple(above[a], sigma[a], b) > std::make_tuple(above[b], sigma[b], a);
  });
  const std::size_t finalists = std::min<std::size_t>(samples, 64);
  const double r = rule.room_fraction * farthest, tol2 = std::pow(0.05 * farthest, 2);
  const double dexterous = 0.25 * sigma[order[0]];
  std::size_t best = order[0];
  int best_room = -1;
  for (std::size_t f = 0; f < finalists; ++f) {
    const std::size_t c = order[f];
    if (above[c] != above[order[0]]) break;
    int room = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          if (dx == 0 && dy == 0 && dz == 0) continue;
          const Vector3 probe = pos[c] + r * Vector3(dx, dy, dz).normalized();
          for (std::size_t s = 0; s < samples; ++s)
            if (sigma[s] >= dexterous && (pos[s] - probe).squaredNorm() <= tol2) {
              ++room;
              break;
            }
        }
    if (room > best_room) best = c, best_room = room;
  }
  return q[best];
}

}  // namespace

void assemble_modular_description(RobotDescription& d) {
  const std::string file = d.source.string();
  check_modules(file, d.modules, d.modules_line);
  if (!d.home_auto) check_home_size(file, d.home, d.modules, d.home_line);
  d.ee_frame = "ee_link";
  d.urdf_xml = modules_to_urdf(
      d.name, d.modules, std::isnan(d.limit_position) ? DefaultLimits::position : d.limit_position,
      std::isnan(d.limit_velocity) ? DefaultLimits::velocity : d.limit_velocity);
}

RobotDescription describe_modular_robot(const std::string& name, const std::vector<Module>& modules,
                                        const Vector& home) {
  RobotDescription d;
  d.name = name;
  d.modules = modules;
  d.home = home;
  assemble_modular_description(d);
  return d;
}

namespace {

/// The model's size and segment lengths within RobotBounds (InputError
/// naming the robot file's urdf or ee_frame field).
void check_model_bounds(const RobotDescription& desc, const std::string& urdf_name,
                        const RobotModel::Impl& impl) {
  const pinocchio::Model& model = impl.model;
  if (model.nv > RobotBounds::max_dof)
    model_error(desc, "urdf",
                urdf_name + ": " + std::to_string(model.nv) +
                    " joints between the base and the ee frame, more than the limit of " +
                    std::to_string(RobotBounds::max_dof),
                desc.urdf_line);
  // Absurd geometry (1e300 m) leaves every error lost in rounding; a URDF
  // segment is bounded like a module's length (the loader checks those).
  if (desc.modules.empty()) {
    for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j)
      if (!(model.jointPlacements[j].translation().norm() <= RobotBounds::max_segment_length))
        model_error(desc, "urdf",
                    urdf_name + ": joint '" + model.names[j] + "' is more than " +
                        std::to_string(static_cast<int>(RobotBounds::max_segment_length)) +
                        " m from the joint before it (the longest segment hmpc takes)",
                    desc.urdf_line);
    if (!(model.frames[impl.ee_frame_id].placement.translation().norm() <=
          RobotBounds::max_segment_length))
      model_error(desc, "ee_frame",
                  "'" + desc.ee_frame + "' is more than " +
                      std::to_string(static_cast<int>(RobotBounds::max_segment_length)) +
                      " m from the last joint (the longest segment hmpc takes)",
                  desc.ee_frame_line);
  }
}

/// Limits: the YAML's per-joint lists, else its single values, else the
/// URDF's, else the defaults (docs/modules.md); written into impl.limits and
/// into the Pinocchio model's limit vectors.
void set_limits(const RobotDescription& desc, RobotModel::Impl& impl) {
  pinocchio::Model& model = impl.model;
  const int n = model.nv;
  auto check_count = [&](std::size_t given, const char* key, int k) {
    if (given != 0 && given != static_cast<std::size_t>(n))
      model_error(desc, std::string("limits.") + key,
                  "has " + std::to_string(given) + " entries, the robot has " + std::to_string(n) +
                      " joints (" + joined(impl.joint_names) + ")",
                  desc.limit_lines[static_cast<std::size_t>(k)]);
  };
  check_count(desc.limit_position_each.size(), "position", 0);
  check_count(desc.limit_velocity_each.size(), "velocity", 1);
  check_count(desc.limit_acceleration_each.size(), "acceleration", 2);
  check_count(desc.limit_effort_each.size(), "effort", 3);
  JointLimits& L = impl.limits;
  L.q_min.resize(n), L.q_max.resize(n), L.v_max.resize(n), L.a_max.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    double lo = model.lowerPositionLimit(i), hi = model.upperPositionLimit(i);
    if (!desc.limit_position_each.empty()) {
      lo = desc.limit_position_each[k][0], hi = desc.limit_position_each[k][1];
    } else if (!std::isnan(desc.limit_position)) {
      lo = -desc.limit_position, hi = desc.limit_position;
    } else if (std::isfinite(lo) && std::isfinite(hi) && lo > hi) {
      // An inverted range is a broken URDF, not a missing limit: never invent one.
      model_error(desc, "urdf",
                  "joint '" + impl.joint_names[i] + "': lower limit " + number_text(lo) +
                      " > upper limit " + number_text(hi),
                  desc.urdf_line);
    } else if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      lo = -DefaultLimits::position, hi = DefaultLimits::position;
    }
    double v = given(desc.limit_velocity_each, desc.limit_velocity, k);
    if (std::isnan(v)) {
      v = model.upperVelocityLimit(i);
      if (!std::isfinite(v) || !(v > 0)) v = DefaultLimits::velocity;
    }
    const double a = given(desc.limit_acceleration_each, desc.limit_acceleration, k);
    L.q_min(i) = lo, L.q_max(i) = hi, L.v_max(i) = v;
    L.a_max(i) = std::isnan(a) ? DefaultLimits::acceleration : a;
    // Effort (N m): only the physics plant reads it; the URDF's unless overridden.
    if (const double e = given(desc.limit_effort_each, desc.limit_effort, k); !std::isnan(e))
      model.upperEffortLimit(i) = e;
    model.lowerEffortLimit(i) = -model.upperEffortLimit(i);
  }
  check_limit_ranges(desc, impl.joint_names, L, model.upperEffortLimit);
  model.lowerPositionLimit = L.q_min;
  model.upperPositionLimit = L.q_max;
  model.upperVelocityLimit = L.v_max;
  model.lowerVelocityLimit = -L.v_max;
}

/// A home given over every joint of the URDF chain, the locked ones
/// included: their entries must equal the locked values; returns the
/// controlled joints' entries (InputError naming home[i] otherwise).
Vector home_without_locked(const RobotDescription& desc, const RobotModel::Impl& impl) {
  const auto& slots = impl.chain_slots;
  Vector home(impl.model.nv);
  std::vector<std::string> dropped;
  int k = 0;
  for (std::size_t i = 0; i < slots.size(); ++i) {
    const double h = desc.home(static_cast<Eigen::Index>(i));
    const std::string field = "home[" + std::to_string(i) + "]";
    if (!slots[i].locked) {
      home(k++) = h;
      continue;
    }
    if (!(std::abs(h - slots[i].at) <= 1e-12))
      model_error(desc, field,
                  number_text(h) + " for '" + slots[i].joint + "', which is locked at " +
                      number_text(slots[i].at) + "; give its locked value, or leave it out",
                  desc.home_line);
    dropped.push_back(slots[i].joint);
  }
  log_message(LogLevel::Info, desc.name + ": home over the chain's " +
                                  std::to_string(slots.size()) +
                                  " joints; the locked joints' "
                                  "entries (" +
                                  joined(dropped) +
                                  ") equal their locked values "
                                  "and are left out");
  return home;
}

/// impl.home: chosen by HomeRule (`home: auto`), or the file's, checked
/// against the limits.
void set_home(const RobotDescription& desc, RobotModel::Impl& impl) {
  const JointLimits& L = impl.limits;
  const int n = impl.model.nv;
  if (desc.home_auto) {
    impl.home = choose_home(impl.model, impl.ee_frame_id, L, HomeRule{});
    impl.home_chosen = true;
    // The limits are bounded (RobotBounds): only a broken URDF's kinematics gets here.
    if (!impl.home.allFinite())
      model_error(desc, "home", "the home chosen from the limits is not finite", desc.home_line);
    return;
  }
  const auto count = static_cast<std::size_t>(desc.home.size());
  const bool over_chain = count != static_cast<std::size_t>(n) && count == impl.chain_slots.size();
  if (count != static_cast<std::size_t>(n) && !over_chain)
    model_error(desc, "home",
                "has " + std::to_string(count) + " values, the robot has " + std::to_string(n) +
                    " joints (" + joined(impl.joint_names) + ")" +
                    (impl.chain_slots.size() != static_cast<std::size_t>(n)
                         ? " (or " + std::to_string(impl.chain_slots.size()) +
                               " over every joint of the URDF chain, the locked ones included)"
                         : ""),
                desc.home_line);
  for (Eigen::Index i = 0; i < desc.home.size(); ++i)
    if (!std::isfinite(desc.home(i)))
      model_error(desc, "home[" + std::to_string(i) + "]", "not finite", desc.home_line);
  impl.home = over_chain ? home_without_locked(desc, impl) : desc.home;
  for (int i = 0, k = 0; i < n; ++i, ++k) {
    // The file's index of controlled joint i (past the locked entries).
    while (over_chain && impl.chain_slots[static_cast<std::size_t>(k)].locked) ++k;
    if (impl.home(i) < L.q_min(i) - 1e-12 || impl.home(i) > L.q_max(i) + 1e-12)
      model_error(desc, "home[" + std::to_string(k) + "]",
                  number_text(impl.home(i)) + " rad is outside the limits [" +
                      number_text(L.q_min(i)) + ", " + number_text(L.q_max(i)) + "] of " +
                      impl.joint_names[static_cast<std::size_t>(i)],
                  desc.home_line);
  }
}

}  // namespace

RobotModel::RobotModel(const RobotDescription& desc) {
  auto impl = std::make_shared<Impl>();
  impl->description = desc;
  const std::string urdf_name = desc.urdf_path.empty() ? "generated URDF" : desc.urdf_path.string();
  const double pos_limit =
      std::isnan(desc.limit_position) ? DefaultLimits::position : desc.limit_position;

  // urdfdom first: malformed XML is reported here, and continuous joints are
  // turned into limited revolute ones so that nq == nv (Pinocchio would give
  // them a (cos, sin) pair otherwise).
  std::string parser_says;
  const std::shared_ptr<urdf::ModelInterface> tree = parse_urdf_quietly(desc.urdf_xml, parser_says);
  if (!tree)
    model_error(
        desc, "urdf",
        "malformed URDF: " + urdf_name + (parser_says.empty() ? "" : " (" + parser_says + ")"),
        desc.urdf_line);
  if (!parser_says.empty()) log_message(LogLevel::Warning, urdf_name + ": " + parser_says);
  check_urdf_tree(*tree, desc, urdf_name);
  for (auto& [jname, joint] : tree->joints_) {
    if (joint->type != urdf::Joint::CONTINUOUS) continue;
    joint->type = urdf::Joint::REVOLUTE;
    if (!joint->limits) joint->limits = std::make_shared<urdf::JointLimits>();
    joint->limits->lower = -pos_limit;
    joint->limits->upper = pos_limit;
  }
  // Pinocchio's own refusals (here and in the frame lookups and the
  // reduction below) become errors naming the file, the field and the line.
  try {
    build_reduced_model(desc, tree, urdf_name, *impl);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    model_error(desc, "urdf", "cannot build a model from " + urdf_name + ": " + e.what(),
                desc.urdf_line);
  }
  check_model_bounds(desc, urdf_name, *impl);

  set_limits(desc, *impl);

  set_home(desc, *impl);

  const pinocchio::Model& model = impl->model;
  // reach: segment lengths between consecutive joints, then to the ee frame.
  double reach = 0.0;
  for (pinocchio::JointIndex j = 2; j < static_cast<pinocchio::JointIndex>(model.njoints); ++j)
    reach += model.jointPlacements[j].translation().norm();
  impl->reach = reach + model.frames[impl->ee_frame_id].placement.translation().norm();
  impl_ = std::move(impl);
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
bool RobotModel::home_chosen() const { return impl_->home_chosen; }
const std::string& RobotModel::ee_frame() const { return impl_->description.ee_frame; }
const std::vector<std::string>& RobotModel::joint_names() const { return impl_->joint_names; }
const std::vector<std::string>& RobotModel::locked_joints() const { return impl_->locked_joints; }
const std::vector<double>& RobotModel::locked_positions() const { return impl_->locked_positions; }
const RobotDescription& RobotModel::description() const { return impl_->description; }
double RobotModel::reach() const { return impl_->reach; }

std::vector<BodyInertia> RobotModel::moving_bodies() const {
  const pinocchio::Model& m = impl_->model;
  std::vector<BodyInertia> v;
  for (pinocchio::JointIndex j = 1; j < static_cast<pinocchio::JointIndex>(m.njoints); ++j) {
    BodyInertia b;
    // The joint's child link: the first body frame it carries.
    for (const auto& f : m.frames)
      if (f.parentJoint == j && f.type == pinocchio::BODY) {
        b.link = f.name;
        break;
      }
    const pinocchio::Inertia& I = m.inertias[j];
    b.mass = I.mass();
    b.com = I.lever();
    b.inertia = I.inertia().matrix();
    v.push_back(std::move(b));
  }
  return v;
}

}  // namespace hmpc
