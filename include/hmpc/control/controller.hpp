#pragma once
/// \file controller.hpp
/// The three controllers behind one interface: `hmpc` (paper Algorithm 1),
/// `mpc` (weighted single-level MPC) and `hqp` (hierarchical QP, horizon 1).
///
/// setup (constructor: every matrix and QP sized) -> step() per control
/// period, which allocates nothing and never throws.
#include <memory>

#include "hmpc/common.hpp"
#include "hmpc/control/settings.hpp"
#include "hmpc/qp/qp.hpp"
#include "hmpc/robot/robot_model.hpp"
#include "hmpc/task/trajectory.hpp"

namespace hmpc {

enum class ControlStatus {
  Ok,             ///< the controller's QP answer was applied
  Fallback,       ///< a fallback command was applied (see FallbackReason)
  RejectedState,  ///< the measured state was non-finite or wrong-sized: zero command
};
const char* to_string(ControlStatus s);

enum class FallbackReason {
  None,
  QpMaxIterations,   ///< a level hit its iteration cap
  QpInfeasible,      ///< a level reported infeasibility
  QpNumericalError,  ///< a level failed numerically
  NonFiniteCommand,  ///< the QP answer had NaN/inf
  StateOutOfLimits,  ///< the measured state is not viable: braking
  Count
};
const char* to_string(FallbackReason r);

/// Result of one control step. `qddot` (size nv, rad/s^2) is the joint
/// acceleration to apply over the next period; it always lies inside
/// viable_acceleration_bounds() of the measured state.
struct ControlOutput {
  Vector qddot;
  ControlStatus status = ControlStatus::Ok;
  FallbackReason reason = FallbackReason::None;
  int qp_iterations = 0;  ///< summed over the levels
  QpStatus high_status = QpStatus::NotSetup;
  QpStatus low_status = QpStatus::NotSetup;  ///< NotSetup for `mpc` (single level)
};

/// Predicted joint trajectories of the last step (for tests and plots):
/// q, qdot at steps 0..N (column k), qddot at steps 0..N-1.
struct Prediction {
  Matrix q, qdot, qddot;
};

class Controller {
 public:
  Controller() = default;
  // Polymorphic and holding pointers into itself: not copyable.
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;
  virtual ~Controller() = default;
  virtual ControllerKind kind() const = 0;
  /// One control period at time t (s), measured joint state (q, v).
  /// The reference is sampled at t + k dt for k = 1..N. No allocation, no throw.
  virtual ControlStatus step(double t, const Eigen::Ref<const Vector>& q,
                             const Eigen::Ref<const Vector>& v, const TaskReference& reference,
                             ControlOutput& out) noexcept = 0;
  /// Forget warm starts (e.g. after a jump in the state).
  virtual void reset() noexcept = 0;
  /// The trajectory the last step's model was linearised along: hmpc's high
  /// level's prediction (N_h + 1 columns) or, with plan_from_previous, the
  /// refinement's shifted plan (N_l + 1 columns); mpc's and hqp's own.
  virtual const Prediction& high_prediction() const = 0;
  /// The applied level's last predicted trajectory (the low level for hmpc/hqp).
  virtual const Prediction& prediction() const = 0;
  const ControllerSettings& settings() const { return settings_; }

 protected:
  ControllerSettings settings_;
};

/// The controllers' QP solver unless told otherwise: hmpc's own dual
/// active-set solver (src/qp/dual_active_set.cpp). Chosen by measurement over
/// qpOASES, the paper's solver (figures in docs/performance.md, docs/qp.md):
/// the same optima to rounding, no heap allocation per solve (qpOASES 3.2's
/// hotstart allocates ~50 times), several times faster, and far fewer
/// numerical failures on random arms. qpOASES and ProxSuite stay selectable.
inline constexpr QpBackend kDefaultQpBackend = QpBackend::DualActiveSet;

/// Build a controller for `model`; settings are validated (std::invalid_argument).
/// `backend` selects the QP solver (kDefaultQpBackend unless given).
std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings,
                                            QpBackend backend = kDefaultQpBackend);
/// Same, with every QP solver made by `factory` (fault injection, own backends).
std::unique_ptr<Controller> make_controller(ControllerKind kind, const RobotModel& model,
                                            const ControllerSettings& settings,
                                            const QpSolverFactory& factory);

}  // namespace hmpc
