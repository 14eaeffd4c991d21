#pragma once
// What plan_oracle checks before it allocates anything (oracle.hpp): for
// check_run, which must refuse bad input before a caller writes a file;
// and plan_oracle's method from any start, for the controllers' planner
// (src/control/planner.hpp).
#include <atomic>
#include <memory>

#include "hmpc/eval/oracle.hpp"

namespace hmpc {

/// Throws std::invalid_argument as plan_oracle(model, reference, limits, dt,
/// steps, settings) would before planning: bad settings, steps < 2, dt,
/// limits (sizes nv, finite, positive ranges), a plan larger than the memory
/// bound, a home outside the position limits.
void check_oracle_plan(const RobotModel& model, const JointLimits& limits, double dt, int steps,
                       const OracleSettings& settings);

/// Where a plan starts: time t0 (s; step k samples the reference at t0 + k
/// dt), state (q0, v0) (nv, rad and rad/s, inside the limits), an optional
/// first guess of the accelerations (nv x steps, rad/s^2; clipped, knot by
/// knot along its rollout, into the viable box of hmpc/control/safety.hpp,
/// so that from a viable start it keeps the limits: a plan that touches a
/// limit, shifted to a start a little off it, would otherwise leave them and
/// give the SCP nothing to accept; dropped if it still leaves them) and the
/// secondary directions' weight
/// relative to the high ones (0: the oracle's cost); and a band (nv, rad)
/// whose outside costs band_weight (1/rad^2) times the squared distance to
/// it, per joint and step (empty or 0: none).
struct PlanStart {
  double t0 = 0.0;
  Vector q0, v0;
  const Matrix* a_guess = nullptr;
  double secondary_weight = 0.0;
  Vector band_lo, band_hi;
  double band_weight = 0.0;
};

/// The scratch of plan_from for plans of `steps` knots (>= 2) of an
/// nv-joint model, sized at construction (which allocates about 8 steps
/// (14 nv^2 + 40 nv) bytes, as check_oracle_plan counts). Keeps a reference
/// to `model`, which must outlive it.
class PlanWorkspace {
 public:
  PlanWorkspace(const RobotModel& model, int steps);
  ~PlanWorkspace();
  PlanWorkspace(const PlanWorkspace&) = delete;
  PlanWorkspace& operator=(const PlanWorkspace&) = delete;

  int nv() const { return nv_; }
  int steps() const { return steps_; }

  struct Impl;  // oracle.cpp

 private:
  friend void plan_from(const RobotModel&, const TaskReference&, const JointLimits&, double,
                        const OracleSettings&, const PlanStart&, PlanWorkspace&, OraclePlan&,
                        const std::atomic<int>*);
  int nv_, steps_;
  std::unique_ptr<Impl> impl_;
};

/// plan_oracle's method from `start` instead of the home at rest, without
/// plan_oracle's checks (the caller's: sizes, limits, memory), over
/// workspace.steps() knots of dt s, into `plan` (q, v, a: nv x steps, rad,
/// rad/s, rad/s^2; resized only if their sizes differ). workspace.nv() must
/// be model.nv(). With `plan` already of those sizes, and a reference whose
/// sample() does not allocate, it allocates nothing.
void plan_from(const RobotModel& model, const TaskReference& reference, const JointLimits& limits,
               double dt, const OracleSettings& settings, const PlanStart& start,
               PlanWorkspace& workspace, OraclePlan& plan, const std::atomic<int>* stop = nullptr);

/// The same with a workspace of its own and a fresh plan: allocates.
OraclePlan plan_from(const RobotModel& model, const TaskReference& reference,
                     const JointLimits& limits, double dt, int steps,
                     const OracleSettings& settings, const PlanStart& start,
                     const std::atomic<int>* stop = nullptr);

}  // namespace hmpc
