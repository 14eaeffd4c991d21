#pragma once
// The shipped robot files for tests, each loaded once per test process.
#include <map>
#include <string>

#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/robot_model.hpp"

namespace hmpc::testing {

/// robots/NAME.yaml (relative to the working directory, the source tree
/// under CTest), loaded on first use and kept for the process: loading a
/// URDF robot costs more than many of the closed loops that use it. Not
/// thread-safe.
inline const RobotModel& shipped_robot(const std::string& name) {
  static std::map<std::string, RobotModel> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, load_robot("robots/" + name + ".yaml")).first;
  return it->second;
}

}  // namespace hmpc::testing
