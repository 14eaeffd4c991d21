#pragma once
/// \file safety.hpp
/// The limits a controller keeps: the robot's, tightened by the margins its
/// settings state (noise, servo error), inside which the viability maths of
/// hmpc/planning/viability.hpp boxes every command.
#include "hmpc/common.hpp"
#include "hmpc/control/settings.hpp"
#include "hmpc/planning/viability.hpp"
#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// The safety margins of ControllerSettings (margin_sigmas): position, rad;
/// velocity, rad/s.
struct Margins {
  double position = 0.0;
  double velocity = 0.0;
};
Margins limit_margins(const ControllerSettings& settings);

/// The limits a controller keeps the measured state in: `robot`'s position
/// limits moved inward by margin_q and velocity limits lowered by margin_v
/// (ArmInterfaceSettings::margin_sigmas has both); acceleration limits
/// unchanged; unbounded joints stay unbounded. Equal to `robot` bit for bit
/// with zero margins. Throws std::invalid_argument naming the settings field
/// and the joint when a margin leaves a joint less than a tenth of its
/// position range or velocity limit.
JointLimits controller_limits(const JointLimits& robot, const ControllerSettings& settings);

}  // namespace hmpc
