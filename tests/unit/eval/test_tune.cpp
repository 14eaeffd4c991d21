// The tuning procedure: CMA-ES against known minima, the objective's
// ordering, and tune() itself reproducible for a seed whatever the threads.
#include <gtest/gtest.h>

#include <cmath>

#include "eval/cma_es.hpp"
#include "hmpc/eval/tune.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

using namespace hmpc;

namespace {

/// Runs CMA-ES for `generations` on f; returns the best point seen.
template <class F>
Eigen::VectorXd minimise(const F& f, const Eigen::VectorXd& x0, int generations, std::uint64_t seed,
                         double* best_f) {
  detail::CmaEs es(x0, 0.3, seed);
  Eigen::VectorXd best = x0;
  *best_f = f(x0);
  for (int g = 0; g < generations; ++g) {
    const auto x = es.ask();
    std::vector<double> v;
    for (const auto& xi : x) {
      v.push_back(f(xi));
      if (v.back() < *best_f) {
        *best_f = v.back();
        best = xi;
      }
    }
    es.tell(x, v);
  }
  return best;
}

}  // namespace

TEST(CmaEs, FindsTheMinimumOfARotatedIllConditionedQuadratic) {
  // f = (x - c)' Q' diag(1, 1e2, 1e4) Q (x - c): condition 1e4, axes rotated.
  const Eigen::Vector3d c(0.3, 0.7, 0.55);
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).matrix();
  const Eigen::Vector3d scale(1, 1e2, 1e4);
  auto f = [&](const Eigen::VectorXd& x) {
    const Eigen::Vector3d y = Q * (Eigen::Vector3d(x) - c);
    return y.dot(scale.cwiseProduct(y));
  };
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    double fb = 0;
    const Eigen::VectorXd x = minimise(f, Eigen::Vector3d(0.5, 0.5, 0.5), 150, seed, &fb);
    EXPECT_LT((x - c).norm(), 1e-4) << "seed " << seed;
    EXPECT_LT(fb, 1e-8) << "seed " << seed;
  }
}

TEST(CmaEs, FindsTheRosenbrockValley) {
  auto f = [](const Eigen::VectorXd& x) {
    double s = 0;
    for (int i = 0; i + 1 < x.size(); ++i)
      s += 100 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1 - x[i], 2);
    return s;
  };
  double fb = 0;
  const Eigen::VectorXd x = minimise(f, Eigen::VectorXd::Zero(4), 400, 7, &fb);
  EXPECT_LT((x - Eigen::VectorXd::Ones(4)).norm(), 1e-3);
}

TEST(CmaEs, TheSameSeedGivesTheSamePoints) {
  detail::CmaEs a(Eigen::VectorXd::Constant(4, 0.5), 0.25, 42),
      b(Eigen::VectorXd::Constant(4, 0.5), 0.25, 42);
  for (int g = 0; g < 5; ++g) {
    const auto xa = a.ask(), xb = b.ask();
    ASSERT_EQ(xa.size(), xb.size());
    std::vector<double> f;
    for (std::size_t i = 0; i < xa.size(); ++i) {
      EXPECT_EQ(xa[i], xb[i]);
      f.push_back(xa[i].squaredNorm());
    }
    a.tell(xa, f);
    b.tell(xb, f);
  }
}

TEST(TuneObjective, AFailedCaseCostsMoreThanAnyFeasibleError) {
  const TuneObjective o;
  CaseScore good{true, 0, 1e-6, 1e-5, 0.05};
  CaseScore far{true, 0, 0.009, 0.0099, 0.05};  // completed, at the completion tolerance
  CaseScore failed{false, 0, 1e-6, 0.5, 0.05};  // tiny median, lost once
  CaseScore violating{true, 3, 1e-6, 1e-5, 0.05};
  const std::vector<double> bounds{0.06, 0.06};
  const double f_far = tune_objective({good, far}, bounds, o);
  EXPECT_LT(f_far, tune_objective({good, failed}, bounds, o));
  EXPECT_LT(f_far, tune_objective({good, violating}, bounds, o));
  // With every case feasible, 10^f is the geometric mean of the medians.
  EXPECT_NEAR(std::pow(10.0, f_far), std::sqrt(1e-6 * 0.009), 1e-12);
}

TEST(TuneObjective, TheSecondaryBoundIsAConstraintGradedPerDecadeOverIt) {
  const TuneObjective o;
  const CaseScore within{true, 0, 1e-6, 1e-6, 0.1};
  CaseScore over = within;
  over.low_median = 1.0;  // one decade over the bound 0.1
  const double f0 = tune_objective({within}, {0.1}, o);
  EXPECT_NEAR(tune_objective({over}, {0.1}, o) - f0, o.bound_penalty + o.secondary_penalty, 1e-12);
  // Over the bound costs more than any feasible error (1 cm against 1 um).
  const CaseScore far{true, 0, 0.01, 0.01, 0.1};
  CaseScore slightly = within;
  slightly.low_median = 0.1001;
  EXPECT_LT(tune_objective({far}, {0.1}, o), tune_objective({slightly}, {0.1}, o));
  EXPECT_EQ(tune_objective({within}, {0.2}, o), f0);  // under the bound: no cost
}

TEST(TuneObjective, TheSecondaryGivesWayBeforeTheHighPriority) {
  // Completing a case with a secondary a decade over its bound ranks before
  // keeping the bound and losing the path, and before a violation.
  const TuneObjective o;
  const CaseScore completed_over{true, 0, 1e-3, 5e-3, 1.0};
  const CaseScore lost_within{false, 0, 1e-3, 0.05, 0.05};
  const CaseScore violating_within{true, 2, 1e-3, 5e-3, 0.05};
  EXPECT_LT(tune_objective({completed_over}, {0.1}, o), tune_objective({lost_within}, {0.1}, o));
  EXPECT_LT(tune_objective({completed_over}, {0.1}, o),
            tune_objective({violating_within}, {0.1}, o));
  // However far over its bound (ten decades), a completed case stays ahead of a lost one.
  CaseScore far_over = completed_over;
  far_over.low_median = 1e9;
  EXPECT_LT(tune_objective({far_over}, {0.1}, o), tune_objective({lost_within}, {0.1}, o));
  TuneObjective bad = o;
  bad.bound_penalty = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad.bound_penalty = bad.failure_penalty;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

TEST(TuneSettings, ValidateNamesTheField) {
  TuneSettings s;
  s.budget = -1;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = {};
  s.threads = 0;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = {};
  s.objective.secondary_slack = -0.1;
  try {
    s.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("secondary_slack"), std::string::npos);
  }
}

TEST(TuneParameters, EveryRangeHoldsTheDefaultAndIsValid) {
  for (ControllerKind k : {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp}) {
    const ControllerSettings d;
    for (const auto& p : tune_parameters(k)) {
      const double v = get_tuned_field(d, p.name);
      EXPECT_GE(v, p.lo) << p.name;
      EXPECT_LE(v, p.hi) << p.name;
      for (double x : {p.lo, p.hi}) {
        ControllerSettings s;
        set_tuned_field(s, p.name, x);
        EXPECT_NO_THROW(s.validate()) << p.name << " = " << x;
      }
    }
  }
  EXPECT_THROW(set_tuned_field(*std::make_unique<ControllerSettings>(), "dt", 0.1),
               std::invalid_argument);
}

TEST(Tune, TheSameSeedGivesTheSameSettingsWhateverTheThreads) {
  const RobotModel e = load_robot(shipped_path("robots/E.yaml"));
  const std::vector<TuneCase> cases{
      {&e, load_task(shipped_path("tasks/square.yaml")), "E/square", {}}};
  RunOptions opt;
  opt.controller = ControllerKind::Hqp;
  TuneSettings ts;
  ts.budget = 14;  // two generations of 7
  ts.seed = 5;
  ts.threads = 1;
  const TuneResult a = tune(cases, opt, ts);
  ts.threads = 3;
  const TuneResult b = tune(cases, opt, ts);
  ASSERT_EQ(a.history.size(), 15u);
  ASSERT_EQ(b.history.size(), 15u);
  for (std::size_t i = 0; i < a.history.size(); ++i) {
    EXPECT_EQ(a.history[i].values, b.history[i].values) << i;
    EXPECT_EQ(a.history[i].objective, b.history[i].objective) << i;
  }
  EXPECT_EQ(a.best, b.best);
  EXPECT_LE(a.history[a.best].objective, a.history[0].objective);
  // Another seed searches elsewhere.
  ts.seed = 6;
  const TuneResult c = tune(cases, opt, ts);
  EXPECT_NE(a.history[1].values, c.history[1].values);
}

TEST(TuneObjective, OneInfeasibleCaseRanksLastWhateverTheNumberOfCases) {
  const TuneObjective o;
  // 40 cases: a feasible candidate at the completion tolerance everywhere
  // against one with 1e-9 m everywhere but a single failed case.
  const CaseScore worst_feasible{true, 0, 0.0099, 0.0099, 0.05};
  const CaseScore best{true, 0, 1e-9, 1e-9, 0.05};
  CaseScore failed = best;
  failed.completed = false;
  std::vector<CaseScore> a(40, worst_feasible), b(40, best);
  b[17] = failed;
  const std::vector<double> bounds(40, 0.06);
  EXPECT_LT(tune_objective(a, bounds, o), tune_objective(b, bounds, o));
  EXPECT_THROW(tune_objective(a, std::vector<double>(39, 0.06), o), std::invalid_argument);
  EXPECT_THROW(tune_objective({}, {}, o), std::invalid_argument);
  // A non-finite secondary error is over any bound; the bound of a zero
  // start error is the floor's, not "no bound".
  CaseScore nan_low = best;
  nan_low.low_median = std::nan("");
  EXPECT_TRUE(over_secondary_bound(nan_low, 1.0));
  CaseScore zero = best;
  zero.low_median = 0.0;
  EXPECT_GT(secondary_bound(zero, o), 0.0);
  EXPECT_TRUE(over_secondary_bound(best, secondary_bound(zero, o)) ==
              (best.low_median > secondary_bound(zero, o)));
}

TEST(Tune, MisuseIsRefusedBeforeAnyRun) {
  const RobotModel e = load_robot(shipped_path("robots/E.yaml"));
  const TaskSpec square = load_task(shipped_path("tasks/square.yaml"));
  RunOptions opt;
  opt.controller = ControllerKind::Hqp;
  TuneSettings ts;
  EXPECT_THROW(tune({}, opt, ts), std::invalid_argument);
  EXPECT_THROW(tune({{nullptr, square, "none", {}}}, opt, ts), std::invalid_argument);
  EXPECT_THROW(score_cases({{nullptr, square, "none", {}}}, {ControllerSettings{}}, opt, 1),
               std::invalid_argument);
  TaskSpec orientation = square;
  orientation.phases[0].priorities.high[5] = true;
  EXPECT_THROW(tune({{&e, orientation, "E/o", {}}}, opt, ts), std::invalid_argument);
  RunOptions paper = opt;
  paper.settings = preset_settings(Preset::Paper);
  try {
    tune({{&e, square, "E/square", {}}}, paper, ts);
    FAIL();
  } catch (const std::invalid_argument& x) {
    EXPECT_EQ(std::string(x.what()).rfind("preset:", 0), 0u) << x.what();
  }
  // Budget 0 scores the preset as it is.
  ts.budget = 0;
  EXPECT_EQ(tune({{&e, square, "E/square", {}}}, paper, ts).history.size(), 1u);
}

TEST(Tune, TheStartPointIsRoundedLikeEveryCandidate) {
  const RobotModel e = load_robot(shipped_path("robots/E.yaml"));
  RunOptions opt;
  opt.controller = ControllerKind::Hqp;
  opt.settings.regularisation.accel_fraction = 10.123456;
  TuneSettings ts;
  ts.budget = 0;
  const TuneResult r =
      tune({{&e, load_task(shipped_path("tasks/square.yaml")), "E/square", {}}}, opt, ts);
  EXPECT_EQ(r.history[0].values[0], 10.12);
  EXPECT_EQ(r.history[0].settings.regularisation.accel_fraction, 10.12);
}

TEST(ScoreCases, ARunThatThrowsIsRethrownAfterEveryWorkerEnded) {
  const RobotModel e = load_robot(shipped_path("robots/E.yaml"));
  const TaskSpec square = load_task(shipped_path("tasks/square.yaml"));
  RunOptions opt;
  opt.controller = ControllerKind::Hqp;
  ControllerSettings bad;
  bad.dt = -1.0;  // refused by the run's validate()
  for (int threads : {1, 2, 4})
    EXPECT_THROW(
        score_cases({{&e, square, "E/square", {}}}, {ControllerSettings{}, bad}, opt, threads),
        std::invalid_argument)
        << threads;
}
