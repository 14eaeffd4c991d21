#pragma once
/// \file viability.hpp
/// Joint-limit viability of a commanded acceleration, in one place: what the
/// controllers (hmpc/control/safety.hpp) and the trajectory optimiser
/// (hmpc/planning/trajectory_optimizer.hpp) both keep.
///
/// A joint state (q, v) is *viable* when braking at the acceleration limit
/// A stops it inside the position limits:
///     q + max(v,0)^2 / (2A) <= q_max   and   q - min(v,0)^2 / (2A) >= q_min,
/// with |v| <= v_max. With the command held constant over a control period
/// (the simulator's and the arm's zero-order hold), braking at -A follows
/// the same parabola, so from a viable state a viable successor always
/// exists. viable_acceleration_bounds() gives, per joint, the interval of
/// accelerations whose successor after one period dt is viable: the MPC's
/// first input is boxed by it, and every fallback lands inside it.
/// (docs/formulation.md, note 6: horizon constraints alone cannot do this at
/// 0.5 rad/s^2, where stopping takes 4 s.)
#include "hmpc/common.hpp"
#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// Per-joint bounds [lb, ub] (rad/s^2) on the acceleration applied for one
/// period dt from (q, v) such that the next state is viable and |qddot| <= A,
/// |qdot_next| <= v_max. When (q, v) is itself not viable the interval may
/// be empty; then lb = ub = the recovery acceleration: the middle of the
/// conflicting bounds clamped to [-A, A], which brakes an outward motion at
/// A and pushes a joint at rest beyond a limit back inward at up to A (a
/// measured state beyond a tightened limit, by noise, is brought back, not
/// left to drift). dv (rad/s, >= 0): how far the true velocity may be from
/// v; the braking distance is then taken at |v| + dv, so that a state viable
/// by its measurement is viable in truth (the velocity limit itself is
/// lowered by the caller, controller_limits()). Sizes nv; no allocation.
void viable_acceleration_bounds(const JointLimits& limits, double dt,
                                const Eigen::Ref<const Vector>& q,
                                const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> lb,
                                Eigen::Ref<Vector> ub, double dv = 0.0);

/// True when (q, v) is viable (see file comment) within `tol`.
bool is_viable(const JointLimits& limits, const Eigen::Ref<const Vector>& q,
               const Eigen::Ref<const Vector>& v, double tol = 1e-9);

/// The braking command: per joint, the acceleration that brings v toward 0
/// as fast as the limits allow (clamp(-v/dt, lb, ub) with the viable bounds
/// for the velocity uncertainty dv).
void braking_acceleration(const JointLimits& limits, double dt, const Eigen::Ref<const Vector>& q,
                          const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> qddot,
                          double dv = 0.0);

/// The band of the outer `fraction` of each joint's position range
/// (LimitMarginSettings::fraction): joint i is in it below lo_i or above
/// hi_i (nv, rad). Resizes lo and hi to nv.
void limit_margin_band(const JointLimits& limits, double fraction, Vector& lo, Vector& hi);

}  // namespace hmpc
