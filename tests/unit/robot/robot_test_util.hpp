#pragma once
// Helpers shared by the robot-layer tests.
#include <random>
#include <string>
#include <vector>

#include "hmpc/robot/robot_model.hpp"

namespace hmpc::test {

inline std::string source_path(const std::string& rel) {
  return std::string(HMPC_SOURCE_DIR) + "/" + rel;
}

inline const std::vector<std::string>& shipped_robots() {
  static const std::vector<std::string> names = {"A", "B", "C", "D", "E", "ur5", "panda"};
  return names;
}
inline const std::vector<std::string>& modular_robots() {
  static const std::vector<std::string> names = {"A", "B", "C", "D", "E"};
  return names;
}
inline std::string robot_file(const std::string& name) {
  return source_path("robots/" + name + ".yaml");
}

/// Uniform q inside the joint limits (shrunk by 5 %), seeded by the caller.
inline Vector random_q(const RobotModel& m, std::mt19937& g) {
  Vector q(m.nq());
  for (int i = 0; i < m.nq(); ++i) {
    const double lo = m.limits().q_min(i), hi = m.limits().q_max(i), pad = 0.05 * (hi - lo);
    q(i) = std::uniform_real_distribution<double>(lo + pad, hi - pad)(g);
  }
  return q;
}

}  // namespace hmpc::test
