#pragma once
// What plan_oracle checks before it allocates anything (oracle.hpp): for
// check_run, which must refuse bad input before a caller writes a file.
#include "hmpc/eval/oracle.hpp"

namespace hmpc {

/// Throws std::invalid_argument as plan_oracle(model, reference, limits, dt,
/// steps, settings) would before planning: bad settings, steps < 2, dt,
/// limits (sizes nv, finite, positive ranges), a plan larger than the memory
/// bound, a home outside the position limits.
void check_oracle_plan(const RobotModel& model, const JointLimits& limits, double dt, int steps,
                       const OracleSettings& settings);

}  // namespace hmpc
