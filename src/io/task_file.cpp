// Task files (YAML): parsing and validation. Every rejection is an
// InputError naming the file, the field (dotted path, e.g.
// "waypoints[2].rpy") and the YAML line, so a user can fix the file without
// reading this code. Validation happens here, with lines, before the
// trajectory constructors (which repeat the checks without lines).
#include "hmpc/io/task_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string_view>

#include "io/input_file.hpp"
#include "io/yaml_util.hpp"

namespace hmpc {
namespace {

constexpr const char* kDirectionNames[6] = {"x", "y", "z", "rx", "ry", "rz"};

using Parser = yaml::Reader;

// Task files list the allowed words after an unknown one, suggest only close
// typos (a third of the word) and name a non-name key "keys must be names"
// (docs/errors.md, T6-T9).
yaml::KeyRules task_key_rules() {
  yaml::KeyRules k;
  k.max_relative = 1.0 / 3.0;
  k.list_label = "allowed";
  k.list_separator = ", ";
  k.non_name = "keys must be names";
  k.top_field = "yaml";
  return k;
}

Vector3 vec3(const Parser& P, const YAML::Node& n, const std::string& field) {
  const std::vector<double> v = P.numbers(n, field, "expected a list of 3 numbers ([a, b, c])", 3);
  return Vector3(v[0], v[1], v[2]);
}

// A 3-vector whose entries lie within +-bound (`unit` for the message).
Vector3 bounded_vec3(const Parser& P, const YAML::Node& n, const std::string& field, double bound,
                     const std::string& unit) {
  const Vector3 v = vec3(P, n, field);
  for (int i = 0; i < 3; ++i)
    if (!(std::abs(v[i]) <= bound))
      P.in_range(n[i], field + "[" + std::to_string(i) + "]", -bound, bound, unit);
  return v;
}

// A speed or acceleration limit: in [TaskBounds::min_rate, max].
double rate(const Parser& P, const YAML::Node& n, const std::string& field, double max,
            const char* unit) {
  return P.in_range(n, field, TaskBounds::min_rate, max, unit);
}

DirectionMask directions(const Parser& P, const YAML::Node& n, const std::string& field) {
  if (!n.IsSequence()) P.fail(field, "expected a list of directions (x, y, z, rx, ry, rz)", n);
  const std::vector<std::string> names(std::begin(kDirectionNames), std::end(kDirectionNames));
  DirectionMask m{};
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string name = P.string(n[i], field);
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      P.fail(field, "unknown direction '" + name + "'" + P.suggest_listed(name, names), n[i]);
    const auto k = static_cast<std::size_t>(it - names.begin());
    if (m[k]) P.fail(field, "direction '" + name + "' listed twice", n[i]);
    m[k] = true;
  }
  return m;
}

// `prefix` is "" at the top level, "phases[i]." inside a phase.
Priorities parse_priorities(const Parser& P, const YAML::Node& n, const std::string& prefix = "") {
  Priorities pr;
  const std::string f = prefix + "priorities";
  P.require_map(n, f);
  P.check_keys(n, f, {"high", "low"});
  pr.high = directions(P, P.require(n, "high", f + ".high"), f + ".high");
  if (std::none_of(pr.high.begin(), pr.high.end(), [](bool b) { return b; }))
    P.fail(f + ".high", "must list at least one direction", n["high"]);
  if (const YAML::Node low = n["low"]) {
    pr.low = directions(P, low, f + ".low");
    for (std::size_t k = 0; k < 6; ++k)
      if (pr.high[k] && pr.low[k])
        P.fail(f + ".low",
               std::string("direction '") + kDirectionNames[k] + "' is in both high and low", low);
  } else {
    for (std::size_t k = 0; k < 6; ++k) pr.low[k] = !pr.high[k];  // the rest
  }
  return pr;
}

std::shared_ptr<const Trajectory> parse_spiral(const Parser& P, const YAML::Node& n) {
  P.require_map(n, "spiral");
  P.check_keys(n, "spiral", {"radius", "pitch", "turns", "axis", "duration"});
  SpiralSpec s;
  using B = TaskBounds;
  s.radius = P.in_range(P.require(n, "radius", "spiral.radius"), "spiral.radius", 0, B::max_length,
                        "m", true);
  s.pitch = P.in_range(P.require(n, "pitch", "spiral.pitch"), "spiral.pitch", -B::max_length,
                       B::max_length, "m");
  s.turns =
      P.in_range(P.require(n, "turns", "spiral.turns"), "spiral.turns", 0, B::max_turns, "", true);
  s.duration = P.in_range(P.require(n, "duration", "spiral.duration"), "spiral.duration",
                          B::min_duration, B::max_duration, "s");
  if (const YAML::Node ax = n["axis"]) {
    s.axis = vec3(P, ax, "spiral.axis");
    if (s.axis.norm() < 1e-9) P.fail("spiral.axis", "must not be the zero vector", ax);
  }
  try {
    return make_spiral_trajectory(s);
  } catch (const InputError& e) {  // overflowing combinations of finite values
    P.fail(e.field(), e.message(), n);
  }
}

// One {position, rpy} entry; without rpy the orientation `held` is kept.
Waypoint parse_pose(const Parser& P, const YAML::Node& w, const std::string& f,
                    const Matrix3& held) {
  P.require_map(w, f);
  P.check_keys(w, f, {"position", "rpy"});
  Waypoint wp;
  wp.p = bounded_vec3(P, P.require(w, "position", f + ".position"), f + ".position",
                      TaskBounds::max_coordinate, "m");
  wp.R = held;
  if (const YAML::Node rpy = w["rpy"])
    wp.R = rpy_to_matrix(bounded_vec3(P, rpy, f + ".rpy", TaskBounds::max_angle, "rad"));
  return wp;
}

std::shared_ptr<const Trajectory> parse_waypoints(const Parser& P, const YAML::Node& root) {
  const YAML::Node list = root["waypoints"];
  WaypointLimits lim;
  using B = TaskBounds;
  lim.max_velocity = rate(P, P.require(root, "max_velocity", "max_velocity"), "max_velocity",
                          B::max_velocity, "m/s");
  lim.max_acceleration = rate(P, P.require(root, "max_acceleration", "max_acceleration"),
                              "max_acceleration", B::max_acceleration, "m/s^2");
  const WaypointLimits def = WaypointLimits::from_linear(lim.max_velocity, lim.max_acceleration);
  const YAML::Node av = root["max_angular_velocity"], aa = root["max_angular_acceleration"];
  lim.max_angular_velocity =
      av ? rate(P, av, "max_angular_velocity", B::max_angular_velocity, "rad/s")
         : def.max_angular_velocity;
  lim.max_angular_acceleration =
      aa ? rate(P, aa, "max_angular_acceleration", B::max_angular_acceleration, "rad/s^2")
         : def.max_angular_acceleration;

  if (!list.IsSequence()) P.fail("waypoints", "expected a list of {position: [...]} entries", list);
  if (list.size() == 0) P.fail("waypoints", "is empty; needs at least 2 waypoints", list);
  if (list.size() < 2)
    P.fail("waypoints", "needs at least 2 waypoints, got " + std::to_string(list.size()), list);
  if (list.size() > TaskFileLimits::max_waypoints)
    P.fail("waypoints",
           "has " + std::to_string(list.size()) + " waypoints, more than the limit of " +
               std::to_string(TaskFileLimits::max_waypoints),
           list);

  std::vector<Waypoint> wps;
  wps.reserve(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node w = list[i];
    const std::string f = "waypoints[" + std::to_string(i) + "]";
    // The orientation is held from the previous waypoint when rpy is omitted.
    const Waypoint wp = parse_pose(P, w, f, wps.empty() ? Waypoint{}.R : wps.back().R);
    if (i > 0 && (wp.p - wps.back().p).norm() < 1e-9 && (wp.R - wps.back().R).norm() < 1e-9)
      P.fail(f, "same position and orientation as waypoints[" + std::to_string(i - 1) + "]", w);
    wps.push_back(wp);
  }
  try {
    return make_waypoint_trajectory(wps, lim);
  } catch (const InputError& e) {  // the constructor's own checks; should not trigger
    P.fail(e.field(), e.message(), list);
  }
}

// Timing limits of a phase: its own keys, else the top-level ones.
WaypointLimits phase_limits(const Parser& P, const YAML::Node& root, const YAML::Node& ph,
                            const std::string& f) {
  using B = TaskBounds;
  auto value = [&](const char* key, bool required, double fallback) {
    const std::string k = key;
    const bool angular = k.find("angular") != std::string::npos;
    const bool accel = k.find("acceleration") != std::string::npos;
    const double max = angular ? (accel ? B::max_angular_acceleration : B::max_angular_velocity)
                               : (accel ? B::max_acceleration : B::max_velocity);
    const char* unit = angular ? (accel ? "rad/s^2" : "rad/s") : (accel ? "m/s^2" : "m/s");
    if (const YAML::Node n = ph[key]) return rate(P, n, f + "." + key, max, unit);
    if (const YAML::Node n = root[key]) return rate(P, n, key, max, unit);
    if (required)
      P.fail(f + "." + key,
             std::string("missing: give '") + key + "' in the phase or at the top level", ph);
    return fallback;
  };
  WaypointLimits lim;
  lim.max_velocity = value("max_velocity", true, 0.0);
  lim.max_acceleration = value("max_acceleration", true, 0.0);
  const WaypointLimits def = WaypointLimits::from_linear(lim.max_velocity, lim.max_acceleration);
  lim.max_angular_velocity = value("max_angular_velocity", false, def.max_angular_velocity);
  lim.max_angular_acceleration =
      value("max_angular_acceleration", false, def.max_angular_acceleration);
  return lim;
}

// The `phases:` form: each phase moves from where the previous one ended.
TaskSpec parse_phases(const Parser& P, const YAML::Node& root, const Priorities& default_pr,
                      const std::string& name, TaskFrame frame) {
  const YAML::Node list = root["phases"];
  if (!list.IsSequence()) P.fail("phases", "expected a list of {name: ..., ...} entries", list);
  if (list.size() == 0) P.fail("phases", "is empty; needs at least one phase", list);
  if (list.size() > TaskFileLimits::max_phases)
    P.fail("phases",
           "has " + std::to_string(list.size()) + " phases, more than the limit of " +
               std::to_string(TaskFileLimits::max_phases),
           list);
  std::size_t waypoint_count = 0;  // over every phase, against max_waypoints
  if (frame != TaskFrame::Start)
    P.fail("frame", "a 'phases' task must use 'frame: start' (it starts at the robot's start pose)",
           root["frame"]);
  std::vector<PhaseMotion> phases;
  std::vector<int> lines;
  Matrix3 R = Matrix3::Identity();  // orientation held from the last pose given
  Vector3 p = Vector3::Zero();
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node ph = list[i];
    const std::string f = "phases[" + std::to_string(i) + "]";
    P.require_map(ph, f);
    P.check_keys(
        ph, f,
        {"name", "waypoints", "target", "max_velocity", "max_acceleration", "max_angular_velocity",
         "max_angular_acceleration", "priorities", "gripper", "hold"});
    PhaseMotion m;
    m.name = P.string(P.require(ph, "name", f + ".name"), f + ".name");
    if (m.name.empty()) P.fail(f + ".name", "must not be empty", ph["name"]);
    for (std::size_t j = 0; j < phases.size(); ++j)
      if (phases[j].name == m.name)
        P.fail(f + ".name",
               "'" + m.name + "' is already the name of phases[" + std::to_string(j) + "]",
               ph["name"]);
    const YAML::Node wl = ph["waypoints"], tg = ph["target"];
    if (wl && tg) P.fail(f + ".target", "give either 'waypoints' or 'target', not both", tg);
    if (tg) {
      m.waypoints.push_back(parse_pose(P, tg, f + ".target", R));
    } else if (wl) {
      if (!wl.IsSequence())
        P.fail(f + ".waypoints", "expected a list of {position: [...]} entries", wl);
      waypoint_count += wl.size();
      if (waypoint_count > TaskFileLimits::max_waypoints)
        P.fail(f + ".waypoints",
               "the phases have more than " + std::to_string(TaskFileLimits::max_waypoints) +
                   " waypoints in all, the limit of a task",
               wl);
      if (wl.size() == 0)
        P.fail(f + ".waypoints", "is empty; give at least one waypoint or use 'hold'", wl);
      for (std::size_t k = 0; k < wl.size(); ++k)
        m.waypoints.push_back(parse_pose(P, wl[k], f + ".waypoints[" + std::to_string(k) + "]",
                                         m.waypoints.empty() ? R : m.waypoints.back().R));
    }
    // Consecutive equal poses (the first against the phase's start).
    for (std::size_t k = 0; k < m.waypoints.size(); ++k) {
      const Vector3& p_prev = k == 0 ? p : m.waypoints[k - 1].p;
      const Matrix3& R_prev = k == 0 ? R : m.waypoints[k - 1].R;
      if ((m.waypoints[k].p - p_prev).norm() < 1e-9 && (m.waypoints[k].R - R_prev).norm() < 1e-9) {
        const std::string wf = tg ? f + ".target" : f + ".waypoints[" + std::to_string(k) + "]";
        P.fail(wf,
               k == 0 ? "same position and orientation as the phase's start (where the "
                        "previous phase ended); use 'hold' to wait"
                      : "same position and orientation as the previous waypoint",
               tg ? tg : wl[k]);
      }
    }
    if (!m.waypoints.empty()) {
      m.limits = phase_limits(P, root, ph, f);
      p = m.waypoints.back().p;
      R = m.waypoints.back().R;
    }
    m.priorities = default_pr;
    if (const YAML::Node n = ph["priorities"]) m.priorities = parse_priorities(P, n, f + ".");
    if (const YAML::Node n = ph["gripper"]) {
      m.gripper_event = P.string(n, f + ".gripper");
      if (m.gripper_event != "open" && m.gripper_event != "close")
        P.fail(f + ".gripper",
               "expected 'open' or 'close', got '" + m.gripper_event + "'" +
                   P.suggest(m.gripper_event, {"open", "close"}),
               n);
    }
    if (const YAML::Node n = ph["hold"]) {
      m.hold = P.in_range(n, f + ".hold", 0, TaskBounds::max_duration, "s");
    }
    if (m.waypoints.empty() && !(m.hold > 0))
      P.fail(f, "has no motion and no hold: give 'waypoints', 'target' or 'hold' > 0", ph);
    phases.push_back(std::move(m));
    lines.push_back(yaml::line(ph));
  }
  try {
    return make_phased_task(name, phases, Waypoint{}, frame);
  } catch (const InputError& e) {  // overflowing durations; the checks above cover the rest
    int line = -1;
    if (e.field().rfind("phases[", 0) == 0) {
      const std::size_t k = std::stoul(e.field().substr(7));
      if (k < lines.size()) line = lines[k];
    }
    P.fail(e.field(), e.message(), line);
  }
}

}  // namespace

TaskSpec parse_task(const std::string& text, const std::filesystem::path& source) {
  const Parser P(source.string(), task_key_rules());
  const YAML::Node root = P.document(text, "yaml");
  if (!root || root.IsNull()) P.fail("yaml", "empty file; expected a task mapping", 1);
  P.require_map(root, "yaml", "expected a task mapping (name:, waypoints: or spiral:)");
  P.check_keys(
      root, "",
      {"name", "frame", "priorities", "speed", "spiral", "max_velocity", "max_acceleration",
       "max_angular_velocity", "max_angular_acceleration", "waypoints", "phases"});

  TaskSpec spec;
  spec.source = source;
  spec.name = source.stem().string();
  if (const YAML::Node n = root["name"]) {
    spec.name = P.string(n, "name");
    if (spec.name.empty()) P.fail("name", "must not be empty", n);
  }
  if (const YAML::Node n = root["frame"]) {
    const std::string f = P.string(n, "frame");
    if (f == "start")
      spec.frame = TaskFrame::Start;
    else if (f == "world")
      spec.frame = TaskFrame::World;
    else
      P.fail("frame",
             "expected 'start' or 'world', got '" + f + "'" + P.suggest(f, {"start", "world"}), n);
  }
  Priorities pr;
  if (const YAML::Node n = root["priorities"]) pr = parse_priorities(P, n);

  const YAML::Node spiral = root["spiral"], waypoints = root["waypoints"], phases = root["phases"];
  if (spiral && waypoints)
    P.fail("spiral", "give either 'spiral' or 'waypoints', not both", spiral);
  if (phases && (spiral || waypoints))
    P.fail("phases",
           std::string("give either 'phases' or '") + (spiral ? "spiral" : "waypoints") +
               "', not both (a phase has its own waypoints)",
           phases);
  // `speed: S` runs the path S times faster (time_scaled), as --speed does.
  const YAML::Node speed_node = root["speed"];
  const double speed =
      speed_node ? P.in_range(speed_node, "speed", 0, kMaxTaskSpeed, "", true) : 1.0;
  const auto scaled = [&](const TaskSpec& t) {
    try {
      return time_scaled(t, speed);
    } catch (const InputError& e) {
      P.fail("speed", e.message(), speed_node);
    }
  };
  if (phases) {
    TaskSpec ph = parse_phases(P, root, pr, spec.name, spec.frame);
    ph.source = spec.source;
    return scaled(ph);
  }
  if (spiral) {
    for (const char* k :
         {"max_velocity", "max_acceleration", "max_angular_velocity", "max_angular_acceleration"})
      if (const YAML::Node n = root[k])
        P.fail(k, "only for 'waypoints' tasks; a spiral is timed by spiral.duration", n);
    spec.path = parse_spiral(P, spiral);
  } else if (waypoints) {
    spec.path = parse_waypoints(P, root);
  } else {
    P.fail("waypoints",
           "missing: a task needs 'waypoints' (with max_velocity, max_acceleration), "
           "'spiral' or 'phases'",
           root);
  }

  TaskPhase ph;
  ph.name = "main";
  ph.t_begin = 0.0;
  ph.t_end = spec.path->duration();
  ph.t_motion_end = ph.t_end;
  ph.priorities = pr;
  spec.phases.push_back(ph);
  return scaled(spec);
}

TaskSpec load_task(const std::filesystem::path& yaml_file) {
  return parse_task(io::read_input_text(yaml_file, TaskFileLimits::max_bytes, "task"), yaml_file);
}

}  // namespace hmpc
