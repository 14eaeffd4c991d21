// The low level's time-varying model against the fixed linearisation
// (paper section III-B: the re-linearisation captures second-order terms).
#include <gtest/gtest.h>

#include <random>

#include "control/level.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/robot/kinematics.hpp"

using namespace hmpc;

namespace {
TaskSpec still_task() {
  TaskSpec t;
  t.name = "still";
  SpiralSpec sp;
  sp.radius = 1e-6;
  sp.pitch = 0;
  sp.turns = 1;
  sp.duration = 1.0;
  t.path = make_spiral_trajectory(sp);
  TaskPhase ph;
  ph.t_end = 1.0;
  t.phases = {ph};
  return t;
}
}  // namespace

class PredictionTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PredictionTest, TimeVaryingModelPredictsTheRolloutBetterThanTheFixedOne) {
  const RobotModel model = load_robot(GetParam());
  const int nv = model.nv();
  ControllerSettings s;
  // pose_errors measure against the level's targets; with the error
  // saturation those are moved toward the free response when the random
  // motion runs far from the still reference, which is no prediction error.
  s.task.error_saturation = 0.0;
  const int N = s.N_l;
  const QpSolverFactory qp = [] { return make_qp_solver(QpBackend::QpOases); };
  detail::Level level(model, s, N, detail::LevelRole::High, false, qp);
  detail::Horizon fixed(N, nv, true), varying(N, nv, true);
  KinematicsData kin(model), kk(model);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  double err_fixed = 0, err_varying = 0;
  for (int trial = 0; trial < 20; ++trial) {
    Vector q0 = model.home(), v0(nv), a(N * nv);
    for (int j = 0; j < nv; ++j) {
      q0[j] += 0.3 * u(rng);
      v0[j] = 1.0 * u(rng);  // fast motion, where curvature matters
    }
    for (int i = 0; i < a.size(); ++i) a[i] = 0.5 * u(rng);
    compute_kinematics(model, kin, q0, v0);
    const TaskReference ref(still_task(), kin.p, kin.R);
    // True rollout of the joint double integrator.
    Matrix Q = Matrix::Zero(nv, N + 1), V = Matrix::Zero(nv, N + 1), Acc(nv, N);
    Q.col(0) = q0;
    V.col(0) = v0;
    detail::rollout(s.dt, a, Q, V, Acc);
    for (int k = 0; k < N; ++k) {
      fixed.J[k] = kin.J;
      fixed.Jdot[k] = kin.Jdot;
      compute_kinematics(model, kk, Q.col(k), V.col(k));
      varying.J[k] = kk.J;
      varying.Jdot[k] = kk.Jdot;
    }
    const Vector lb = -model.limits().a_max, ub = model.limits().a_max;
    Vector ef(6 * N), ev(6 * N);
    for (auto [h, e] : {std::pair{&fixed, &ef}, std::pair{&varying, &ev}}) {
      detail::build_prediction(*h, s.dt, v0, kin.p);
      level.build(*h, 0.0, q0, v0, kin.R, ref, lb, ub, Vector::Zero(nv));
      level.pose_errors(*h, a, *e);
    }
    // Both errors are against the same reference, so e_model - e_true is the
    // model's prediction error of the position.
    TaskSample rs;
    for (int k = 1; k <= N; ++k) {
      compute_pose(model, kk, Q.col(k));
      ref.sample(k * s.dt, rs);
      const Vector3 e_true = kk.p - rs.p;
      err_fixed += (ef.segment<3>(6 * (k - 1)) - e_true).norm();
      err_varying += (ev.segment<3>(6 * (k - 1)) - e_true).norm();
    }
  }
  EXPECT_LT(err_varying, 0.5 * err_fixed)
      << "fixed " << err_fixed << " m, time-varying " << err_varying << " m (summed)";
}

INSTANTIATE_TEST_SUITE_P(Robots, PredictionTest,
                         ::testing::Values("robots/A.yaml", "robots/B.yaml", "robots/C.yaml",
                                           "robots/D.yaml", "robots/E.yaml", "robots/ur5.yaml",
                                           "robots/panda.yaml"));
