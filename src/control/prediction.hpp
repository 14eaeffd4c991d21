#pragma once
// The condensed task-space prediction of one horizon (private header).
//
// Decision of every level: a = [a_0; ...; a_{N-1}] (N nv, rad/s^2). The
// joint double integrator q_{k+1} = q_k + v_k dt + a_k dt^2/2,
// v_{k+1} = v_k + a_k dt ties qdot and qddot together (docs/formulation.md, note 2). The
// task-space prediction is the paper's recursion x_{k+1} = x_k + B_e
// B_kin(q_k, v_k) u_k (eq. 4) in the tangent space (docs/formulation.md, notes 1, 7):
//   pose_{k+1} = pose_k + J_k dq_k,            dq_k = v_k dt + a_k dt^2/2
//   vel_{k+1}  = vel_k + dt (Jdot_k v_k + J_k a_k)
// pose = [p; phi] (m, rad), phi the rotation vector of R R_0^T in world
// axes, vel = [v; omega] (m/s, rad/s), (J_k, Jdot_k) the model at step k:
// all equal to the measured state's for a fixed linearisation (high level,
// mpc, hqp), or along a nominal joint trajectory (hmpc's refinement and low
// level, which share one Horizon). Condensed over a:
//   y = y0 + G a,   y = [pose_1; vel_1; ...; pose_N; vel_N]   (12 N)
// docs/formulation.md, section 2, has the blocks of G.
#include <vector>

#include "hmpc/common.hpp"

namespace hmpc::detail {

/// A model sequence and the condensed prediction built from it.
/// Sizes are fixed at construction; build_prediction() allocates nothing.
struct Horizon {
  /// N >= 1 steps, nv joints. keep_G: G is also written for a fixed model,
  /// whose cost is built from J, Jdot directly (a level with priority rows,
  /// or a caller of pose_errors(), reads G; the high level and mpc do not).
  Horizon(int N, int nv, bool keep_G);

  int N, nv, n;  ///< steps, joints, N nv
  bool keep_G;

  /// The model, k = 0..N-1: 6 x nv, LOCAL_WORLD_ALIGNED, rows [linear;
  /// angular] (hmpc/robot/kinematics.hpp). Written by the caller.
  std::vector<Matrix6x> J, Jdot;

  // Derived by build_prediction():
  std::vector<Matrix6x> JC, JdC;  ///< cumulative sums sum_{i<k} J_i, k = 0..N
  RowMatrix G;                    ///< 12 N x n, block lower triangular
  Vector y0;                      ///< 12 N: the free response (a = 0)
  /// The last build saw N > 1 and every J_k, Jdot_k equal: G is then
  /// Toeplitz in k - j, and G is written only when keep_G.
  bool fixed = false;
};

/// Condensed prediction from the measured joint velocity v0 (nv, rad/s) and
/// end-effector position p0 (world, m). dt: the step, s.
void build_prediction(Horizon& h, double dt, const Eigen::Ref<const Vector>& v0, const Vector3& p0);

/// Joint rollout of an input sequence a (N nv): q, v (nv x (N + 1)) hold the
/// initial state in column 0 on entry; columns 1..N, and acc (nv x N), are
/// written. dt: the step, s.
void rollout(double dt, const Eigen::Ref<const Vector>& a, Matrix& q, Matrix& v, Matrix& acc);

}  // namespace hmpc::detail
