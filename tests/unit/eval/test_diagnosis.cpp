// diagnose_run against hand-made logs: jumps split by the viability box,
// rms jerk, where the path was lost and the joint closest to its limit.
#include <gtest/gtest.h>

#include <cmath>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"

using namespace hmpc;

namespace {
int column(const RunLog& log, const std::string& name) {
  for (size_t c = 0; c < log.columns.size(); ++c)
    if (log.columns[c] == name) return static_cast<int>(c);
  ADD_FAILURE() << "no column " << name;
  return 0;
}
}  // namespace

TEST(Diagnosis, JumpsAreSplitByTheViabilityBoxAndTheWorstStepIsFound) {
  const RobotModel model = load_robot("robots/B.yaml");
  const int nv = model.nv();
  const JointLimits& L = model.limits();
  RunResult r;
  r.summary.dt = 0.01;
  r.summary.dof = nv;
  r.log.columns = log_columns(nv);
  r.log.steps = 6;
  r.log.data = Matrix::Zero(r.log.steps, static_cast<Eigen::Index>(r.log.columns.size()));
  const int ct = column(r.log, "t"), cq = column(r.log, "q_0"), cv = column(r.log, "qd_0"),
            ca = column(r.log, "qdd_0"), ce = column(r.log, "ep_x");
  for (int k = 0; k < r.log.steps; ++k) {
    r.log.data(k, ct) = 0.01 * k;
    for (int j = 0; j < nv; ++j) r.log.data(k, cq + j) = model.home()[j];
  }
  const double A = L.a_max[0];
  // Step 1: joint 0 flips from +A to -A at rest mid-range: the box is
  // [-A, A], the last command inside it: free.
  r.log.data(0, ca + 0) = A;
  r.log.data(1, ca + 0) = -A;
  // Step 3: joint 1 at its upper limit moving toward it at 0.5 rad/s: the
  // box holds the full brake only, the last command (+A, 1 step before) is
  // outside: forced.
  r.log.data(2, ca + 1) = A;
  r.log.data(3, cq + 1) = L.q_max[1] - 0.01;
  r.log.data(3, cv + 1) = 0.5;
  r.log.data(3, ca + 1) = -A;
  // Position errors: above 1 cm from step 4 on, worst at step 4.
  r.log.data(4, ce) = 0.03;
  r.log.data(5, ce + 1) = 0.02;
  const RunDiagnosis d = diagnose_run(model, r, 0.01);
  EXPECT_EQ(d.jumps_free, 1);
  EXPECT_EQ(d.jumps_forced, 1);
  // RMS over the 5 x nv changes: (2A)^2 twice (steps 1 and 3), A^2 once
  // (step 2: joint 1 from 0 to A), A^2 once more (step 1 -> 2: joint 0 back
  // from -A to 0), then joint 1 from -A to 0 at step 4.
  const double sum = (4 * A * A + A * A + A * A + 4 * A * A + A * A) / (0.01 * 0.01);
  EXPECT_NEAR(d.rms_jerk, std::sqrt(sum / (5.0 * nv)), 1e-9);
  EXPECT_EQ(d.lost_step, 4);
  EXPECT_DOUBLE_EQ(d.lost_t, 0.04);
  EXPECT_DOUBLE_EQ(d.worst_error, 0.03);
  EXPECT_DOUBLE_EQ(d.worst_t, 0.04);
  EXPECT_DOUBLE_EQ(d.end_error, 0.02);
  EXPECT_GT(d.sigma_min, 0.0);
  EXPECT_GT(d.lost_sigma_min, 0.0);
  // At the worst step every joint is at home: the closest to a limit is the
  // one whose home is nearest to one of its bounds.
  double best = 1e9;
  int jb = -1;
  for (int j = 0; j < nv; ++j) {
    const double dist = std::min(L.q_max[j] - model.home()[j], model.home()[j] - L.q_min[j]);
    if (dist < best) {
      best = dist;
      jb = j;
    }
  }
  EXPECT_EQ(d.worst_limit_joint, jb);
  EXPECT_DOUBLE_EQ(d.worst_limit_distance, best);
}

TEST(Diagnosis, ALogWithoutTheColumnsIsAClearError) {
  const RobotModel model = load_robot("robots/B.yaml");
  RunResult r;
  r.log.columns = {"t"};
  EXPECT_THROW(diagnose_run(model, r), std::invalid_argument);
}
