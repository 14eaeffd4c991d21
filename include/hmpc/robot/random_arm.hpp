#pragma once
/// \file random_arm.hpp
/// Random valid modular arms (for sweeps over morphologies): random module
/// orders, twists and link lengths drawn from the module library
/// (modules.hpp, docs/modules.md), each with a reachable, non-singular home.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

struct RandomArmOptions {
  int dof_min = 4, dof_max = 7;  ///< number of active modules, inclusive range, 1 <= min <= max
  /// Probability of a passive module (a link, or a 45-degree bend) after each
  /// active one but the last.
  double passive_probability = 0.35;
  double link_min = 0.1, link_max = 0.3;  ///< straight link lengths, m (multiples of 0.05)
  double end_effector_length = 0.189;     ///< m, the lab's end-effector module
  /// Homes are sampled uniformly in [-home_range, home_range] per joint (rad,
  /// inside the default +-2.75 so the task has room to move).
  double home_range = 1.5;
  int home_samples = 64;  ///< homes tried per arm; the one with the best sigma is kept
  /// An arm is rejected (and another drawn) when its best home's smallest
  /// singular value of the position rows, divided by reach / 1.3 m, is below
  /// this (m/rad). The shipped arms score 0.2-0.5.
  double min_sigma = 0.15;
  int max_attempts = 100;  ///< arms drawn before giving up (std::runtime_error)
  /// Random asymmetric position limits (hmpc sweep's default): each joint's
  /// range has a width uniform in [limit_width_min, 2 x 2.75] rad and lies
  /// uniformly inside +-2.75 rad; homes are then sampled in the middle half
  /// of each joint's range instead of +-home_range. false: every joint
  /// +-2.75 rad.
  bool random_limits = false;
  double limit_width_min = 1.5;  ///< rad, in (0, 5.5]
};

struct RandomArm {
  std::vector<Module> modules;
  Vector home;           ///< rad, one per active module
  double sigma_min = 0;  ///< smallest singular value of the position rows at home, m/rad
  int attempts = 0;      ///< arms drawn until this one was accepted
  /// [lower, upper] per active module, rad, when RandomArmOptions::random_limits; else empty.
  std::vector<std::array<double, 2>> position_limits;
  RobotModel model;
};

/// Draw one arm from a generator seeded with (seed, index): the same pair
/// always gives the same arm (on the same standard library), independently
/// of the other indices. `name` becomes the model's name.
RandomArm make_random_arm(std::uint64_t seed, std::uint64_t index, const RandomArmOptions& options,
                          const std::string& name);

/// Compact description of a module chain: "Y E L0.25 E@90 B45@-90 EE0.189"
/// (Y yaw, E elbow, L link, B bend, EE end effector; @ twist in degrees).
std::string describe_modules(const std::vector<Module>& modules);

/// The chain as the `modules:` value of a robot YAML (flow sequence, long form
/// where a twist is set), so a swept arm can be re-run with `hmpc run`.
std::string modules_to_yaml(const std::vector<Module>& modules);

}  // namespace hmpc
