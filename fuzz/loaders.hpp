#pragma once
// The fuzzed entry points, shared by the libFuzzer targets (fuzz_*.cpp) and
// the regression test that replays tests/fuzz_regressions/ in every build.
// Contract checked: on any input a loader either returns a valid object or
// throws hmpc::InputError; any other exception, crash, hang or sanitizer
// report is a bug (a broken contract traps). The step target's contract is
// at step_input.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "hmpc/control/controller.hpp"
#include "hmpc/io/case_file.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc::fuzz {

/// Task YAML text -> parse_task, then sample the parsed path (start, middle,
/// end, past the end) so the trajectory code runs on what the parser accepts.
inline void task_input(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const TaskSpec spec = parse_task(text, "fuzz_task.yaml");
    if (!spec.path) return;
    TaskSample s;
    const double T = spec.duration();
    for (double t : {0.0, 0.5 * T, T, T + 1.0}) spec.path->sample(t, s);
  } catch (const InputError&) {
  }
}

/// Case-file YAML text (hmpc tune --cases) -> parse_case_list; what it
/// accepts has at least one training case, every speed in (0, kMaxTaskSpeed] and
/// non-empty paths.
inline void cases_input(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const CaseList l = parse_case_list(text, "fuzz/cases.yaml");
    if (l.training.empty()) std::abort();
    for (const auto* list : {&l.training, &l.heldout})
      for (const CaseEntry& e : *list)
        if (!(e.speed > 0 && e.speed <= kMaxTaskSpeed) || e.robot.empty() || e.task.empty())
          std::abort();
  } catch (const InputError&) {
  }
}

/// Settings YAML text -> parse_controller_settings (the keys, their types
/// and ControllerSettings::validate()); settings it accepts are validated by
/// effect: every controller is built on robot A with them and steps twice
/// from home with a finite command that is never a rejected state (the
/// ranges keep the QPs well scaled). Horizons are capped for speed here (the
/// extremes have their own test, test_extremes).
inline void settings_input(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ControllerSettings s;
  try {
    s = parse_controller_settings(text, "fuzz_settings.yaml");
  } catch (const InputError&) {
    return;
  }
  if (s.N_h > 20 || s.planner.horizon > 2 || s.planner.horizon / s.planner.dt > 50) return;
  static const RobotModel model = load_robot(std::string(HMPC_SOURCE_DIR) + "/robots/A.yaml");
  static const TaskReference reference = [] {
    KinematicsData kin(model);
    compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
    return TaskReference(load_task(std::string(HMPC_SOURCE_DIR) + "/tasks/spiral.yaml"), kin.p,
                         kin.R);
  }();
  for (const ControllerKind kind :
       {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    std::unique_ptr<Controller> c;
    try {
      c = make_controller(kind, model, s);
    } catch (const std::invalid_argument&) {
      continue;  // documented: e.g. a margin that eats the range, mpc's HighLevelOnly
    }
    ControlOutput out;
    out.qddot = Vector::Zero(model.nv());
    Vector q = model.home(), v = Vector::Zero(model.nv());
    for (int k = 0; k < 2; ++k) {
      if (c->step(k * s.dt, q, v, reference, out) == ControlStatus::RejectedState ||
          !out.qddot.allFinite())
        __builtin_trap();
      v += s.dt * out.qddot;
      q += s.dt * v;
    }
  }
}

/// Bytes -> a run of Controller::step calls on robot D with hostile times
/// and states (the entry point the Python bindings' step() calls): each
/// record is a time, q and v (nv doubles each), read from the bytes, with
/// some bytes picking special values (NaN, +-inf, +-1e308, the last time,
/// a jump). Contract: no crash; the command is finite; a rejected state has
/// a zero command; any other step's command lies within the joint
/// acceleration limits.
inline void step_input(const std::uint8_t* data, std::size_t size) {
  static const RobotModel model = load_robot(std::string(HMPC_SOURCE_DIR) + "/robots/D.yaml");
  static const std::vector<TaskReference> references = [] {
    KinematicsData kin(model);
    compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
    std::vector<TaskReference> r;
    for (const char* t : {"spiral", "square", "pick_place_side"})
      r.emplace_back(load_task(std::string(HMPC_SOURCE_DIR) + "/tasks/" + t + ".yaml"), kin.p,
                     kin.R);
    return r;
  }();
  static std::vector<std::unique_ptr<Controller>> controllers = [] {
    std::vector<std::unique_ptr<Controller>> c;
    for (const ControllerKind kind :
         {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp})
      c.push_back(make_controller(kind, model, ControllerSettings{}));
    return c;
  }();
  std::size_t at = 0;
  const auto byte = [&]() -> std::uint8_t { return at < size ? data[at++] : 0; };
  const auto real = [&](double last) -> double {
    switch (byte() % 12) {
      case 0:
        return std::nan("");
      case 1:
        return HUGE_VAL;
      case 2:
        return -HUGE_VAL;
      case 3:
        return 1e308;
      case 4:
        return -1e308;
      case 5:
        return last;
      case 6:
        return last + 0.01;
      case 7:
        return last + 1e10;
      default: {
        double x = 0;
        std::uint8_t b[8];
        for (auto& c : b) c = byte();
        std::memcpy(&x, b, sizeof x);
        return x;
      }
    }
  };
  Controller& c = *controllers[byte() % controllers.size()];
  const TaskReference& reference = references[byte() % references.size()];
  c.reset();
  const int nv = model.nv();
  Vector q = model.home(), v = Vector::Zero(nv);
  ControlOutput out;
  out.qddot = Vector::Zero(nv);
  double t = 0.0;
  for (int k = 0; k < 8 && at < size; ++k) {
    t = real(t);
    for (int i = 0; i < nv; ++i)
      if (byte() & 1) q[i] = real(q[i]);
    for (int i = 0; i < nv; ++i)
      if (byte() & 1) v[i] = real(v[i]);
    const ControlStatus st = c.step(t, q, v, reference, out);
    if (!out.qddot.allFinite()) __builtin_trap();
    if (st == ControlStatus::RejectedState && !out.qddot.isZero()) __builtin_trap();
    if (st != ControlStatus::RejectedState &&
        !((out.qddot.array().abs() <= model.limits().a_max.array() * (1 + 1e-9) + 1e-12).all()))
      __builtin_trap();
  }
}

/// Robot YAML text -> a file in a private temp folder (the loader reads
/// files; a `urdf:` path resolves next to it, where toy.urdf is provided) ->
/// load_robot_description -> RobotModel (URDF parse and Pinocchio model).
/// The folder, removed when the process exits normally (libFuzzer's end of
/// -max_total_time or -runs, a test binary's return); a crash leaves it.
struct FuzzFolder {
  std::filesystem::path path;
  ~FuzzFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

inline void robot_input(const std::uint8_t* data, std::size_t size) {
  static const FuzzFolder folder = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("hmpc_fuzz_robot_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::filesystem::copy_file(std::filesystem::path(HMPC_SOURCE_DIR) /
                                   "tests/data/robot/packages/toy_description/urdf/toy.urdf",
                               d / "toy.urdf", std::filesystem::copy_options::overwrite_existing);
    return FuzzFolder{d};
  }();
  const std::filesystem::path& dir = folder.path;
  const auto file = dir / "robot.yaml";
  {
    std::ofstream f(file, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const RobotDescription d = load_robot_description(file);
    const RobotModel model(d);
    (void)model.reach();
  } catch (const InputError&) {
  }
}

}  // namespace hmpc::fuzz
