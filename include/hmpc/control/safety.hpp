#pragma once
/// \file safety.hpp
/// Joint-limit safety of a commanded acceleration, in one place.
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
/// |qdot_next| <= v_max. When (q, v) is itself not viable the interval is
/// empty in exact arithmetic; then lb = ub = the braking acceleration
/// (toward rest, at most A). Sizes nv; no allocation.
void viable_acceleration_bounds(const JointLimits& limits, double dt,
                                const Eigen::Ref<const Vector>& q,
                                const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> lb,
                                Eigen::Ref<Vector> ub);

/// True when (q, v) is viable (see file comment) within `tol`.
bool is_viable(const JointLimits& limits, const Eigen::Ref<const Vector>& q,
               const Eigen::Ref<const Vector>& v, double tol = 1e-9);

/// The braking command: per joint, the acceleration that brings v toward 0
/// as fast as the limits allow (clamp(-v/dt, lb, ub) with the viable bounds).
void braking_acceleration(const JointLimits& limits, double dt, const Eigen::Ref<const Vector>& q,
                          const Eigen::Ref<const Vector>& v, Eigen::Ref<Vector> qddot);

}  // namespace hmpc
