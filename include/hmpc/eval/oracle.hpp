#pragma once
/// \file oracle.hpp
/// The oracle: the best tracking of a task's high-priority directions that
/// any controller could achieve on the kinematic plant, computed offline
/// with the whole reference known (docs/oracle.md): the trajectory
/// optimiser (hmpc/planning/trajectory_optimizer.hpp) over the whole run
/// from the robot's home at rest, with the oracle's settings (PlanSettings'
/// defaults), replayed open loop.
///
/// It optimises F of trajectory_optimizer.hpp over K = steps - 1 periods
/// from the home at rest (t0 = 0), under the same limits and dt as the
/// controllers; the optimum is local: the start is the robot held at home.
#include <atomic>
#include <memory>

#include "hmpc/common.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/planning/trajectory_optimizer.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

/// Plan `steps` periods of `dt` s of `reference` (anchored at the home pose)
/// on `model` within `limits` (sizes nv; the home must lie inside). Throws
/// std::invalid_argument on bad settings, steps < 2, a wrong-sized limit or
/// a plan whose storage (about 8 steps (11 nv^2 + 109 nv + 64) bytes) would exceed
/// 4 GiB; numerical outcomes are in TrajectoryPlan::info. Allocates (offline).
/// `stop` (may be null) is polled once per iteration: nonzero ends the
/// planning with PlanStatus::Interrupted.
TrajectoryPlan plan_oracle(const RobotModel& model, const TaskReference& reference,
                           const JointLimits& limits, double dt, int steps,
                           const PlanSettings& settings = {},
                           const std::atomic<int>* stop = nullptr);

/// A Controller that replays `plan`: step(t, ...) returns plan.a's column
/// round(t / dt) (the last column after the plan's end), whatever the
/// measured state, with status Ok; a non-finite or wrong-sized state is
/// RejectedState, as for the controllers. Its predictions are the plan's
/// next N_h (high) and N_l (applied) steps. `settings` gives dt, N_h, N_l
/// (validated). No allocation in step().
std::unique_ptr<Controller> make_oracle_controller(TrajectoryPlan plan,
                                                   const ControllerSettings& settings);

}  // namespace hmpc
