#pragma once
// The fuzzed entry points, shared by the libFuzzer targets (fuzz_*.cpp) and
// the regression test that replays tests/fuzz_regressions/ in every build.
// Contract checked: on any input a loader either returns a valid object or
// throws hmpc::InputError; any other exception, crash, hang or sanitizer
// report is a bug.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"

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

/// Settings YAML text -> parse_controller_settings (the keys, their types
/// and ControllerSettings::validate()).
inline void settings_input(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)parse_controller_settings(text, "fuzz_settings.yaml");
  } catch (const InputError&) {
  }
}

/// Robot YAML text -> a file in a private temp folder (the loader reads
/// files; a `urdf:` path resolves next to it, where toy.urdf is provided) ->
/// load_robot_description -> RobotModel (URDF parse and Pinocchio model).
inline void robot_input(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("hmpc_fuzz_robot_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::filesystem::copy_file(std::filesystem::path(HMPC_SOURCE_DIR) /
                                   "tests/data/robot/packages/toy_description/urdf/toy.urdf",
                               d / "toy.urdf", std::filesystem::copy_options::overwrite_existing);
    return d;
  }();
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
