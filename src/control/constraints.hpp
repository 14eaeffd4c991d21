#pragma once
// A level's constraints (private header): the box of the inputs, the joint
// rows and hmpc's priority rows (level.hpp for the QP's form).
#include "level.hpp"

namespace hmpc::detail {

/// Box |a_k| <= a_max with a_0 in [a0_lb, a0_ub] (the viable bounds of the
/// measured state, nv each, rad/s^2); joint rows q_k, v_k (k = 1..N) within
/// the limits, widened where needed to contain the braking rollout from
/// (q0, v0), so that the QP is feasible from every state. Also fills
/// data.q_free, data.v_free and, with priority rows, their A from h.G.
void build_joint_constraints(const LevelModel& model, LevelData& data, const Horizon& h,
                             const Eigen::Ref<const Vector>& q0, const Eigen::Ref<const Vector>& v0,
                             const Eigen::Ref<const Vector>& a0_lb,
                             const Eigen::Ref<const Vector>& a0_ub);

/// Predicted pose errors e (6 per step, k = 1..N; m, rad) of an input
/// sequence a (N nv) against the level's targets: G_pose a + y0 - yref.
/// Needs h.G (a varying model, or h.keep_G).
void pose_errors(const LevelData& data, const Horizon& h, const Eigen::Ref<const Vector>& a,
                 Eigen::Ref<Vector> e);

/// Priority rows: keep the high directions' pose errors of every step within
/// those of e_star (6 N; PriorityMode::Inequality) or equal to them
/// (Equality), with the slack settings.hierarchy.priority_tolerance. After
/// build_joint_constraints and the targets.
///
/// The inequality's room is not granted where e* is within the measurement
/// noise the controller is told of (ArmInterfaceSettings::position_noise,
/// velocity_noise): e*_k,i predicted from a measured state that is off by
/// (dq, dv) is off by about J_i (dq + (k + 1) dt dv), so for a band n_k,i =
/// margin_sigmas |J0_i| (position_noise + (k + 1) dt velocity_noise) (J0:
/// the model at the measured state, h.J[0]) the row's room beyond e* is
/// 2 max(|e*| - n, 0), on the side of zero: e in [e* - room, e*] for e* >=
/// 0, [e*, e* + room] below. With no stated noise that is the inequality
/// |e| <= |e*|; within the band, the equality.
void set_priority(const LevelModel& model, const Horizon& h, LevelData& data,
                  const Eigen::Ref<const Vector>& e_star);

}  // namespace hmpc::detail
