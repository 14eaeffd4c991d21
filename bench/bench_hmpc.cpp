// hmpc benchmark suite (issue 5). Every timed call replays the states of a
// real closed loop (robot, spiral task, default settings: 3001 steps of
// 0.01 s), one state per iteration in order, so hot starts see the same
// sequence of QPs as in the control loop, not one state over and over.
//
//   hmpc_bench --benchmark_min_time=0.2 [--benchmark_filter=REGEX]
//
// Families (robot = shipped robots/<name>.yaml):
//   Kinematics/<robot>            pose + J + Jdot at one state
//   LevelBuild/<role>/<robot>     LevelQp::build (condensing, cost, constraints), N = 10
//   LevelSolve/<variant>/<robot>  one high-level QP solve: qpOASES hot start,
//                                 qpOASES re-initialised, ProxSuite warm, dual
//                                 active set warm (same QPs)
//   LevelSolve/low/<variant>/D    one low-level QP solve (priority rows included;
//                                 the levels before it by the dual active set)
//   Step/<controller>/<robot>     the whole Controller::step (counter allocs/step:
//                                 heap allocations per step after the first)
//   Step/<controller>_reinit/D    the same with qpOASES re-initialised every solve
//   Step/<controller>_proxsuite/D the same with the ProxSuite dense backend
//   Step/<controller>_dual_active_set/D  the same with hmpc's dual active-set backend
//   Horizon/<controller>/N        step of morphology D with N_h = N_l = N
//   Dof/<controller>/dof          step of A (4), B (5), D (6), panda (7)
//   HmpcBreakdown/<robot>         one hmpc step split into its phases (counters, us),
//                                 all levels on the dual active set
//   HmpcBreakdown/paper/<robot>   the same with plan_from_previous off (Algorithm 1:
//                                 the fixed-model high level every step)
//   HmpcBreakdown/qpoases/<robot> the same on qpOASES hot-started
//   Floor/cholesky/n              one LLT of an n x n SPD matrix (the floor of a dense solve)
//   Floor/dense_GtWG/n            the dense 12N x n product G^T W G the build used to do
#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <map>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "control/level_qp.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/robot/kinematics.hpp"

// Every heap allocation of this binary is counted (tests/support/counting_new.hpp,
// switched on for the whole run in main(): a relaxed atomic, a few ns), so the
// step benchmarks report allocations per step beside the time.
#include "../tests/support/counting_new.hpp"

using hmpc::testing::g_allocations;

namespace hmpc::bench {
namespace {

const std::vector<std::string> kRobots = {"A", "B", "C", "D", "E", "ur5", "panda"};

std::string source_path(const std::string& rel) { return std::string(HMPC_SOURCE_DIR) + "/" + rel; }

/// The recorded closed loop of one (robot, controller): the states the
/// controller saw, in order, and the task anchored as in the run.
struct Replay {
  std::unique_ptr<RobotModel> model;
  std::unique_ptr<TaskReference> reference;
  std::vector<double> t;
  Matrix q, v;  // nv x steps
  int steps() const { return static_cast<int>(t.size()); }
};

const Replay& replay(const std::string& robot, ControllerKind kind) {
  static std::map<std::string, std::unique_ptr<Replay>> cache;
  const std::string key = robot + "/" + to_string(kind);
  auto it = cache.find(key);
  if (it != cache.end()) return *it->second;
  auto r = std::make_unique<Replay>();
  r->model =
      std::make_unique<RobotModel>(RobotModel::from_file(source_path("robots/" + robot + ".yaml")));
  const TaskSpec task = load_task(source_path("tasks/spiral.yaml"));
  RunOptions opt;
  opt.controller = kind;
  const RunResult run = run_closed_loop(*r->model, task, opt);
  const int nv = r->model->nv(), n = run.log.steps;
  r->t.resize(n);
  r->q.resize(nv, n);
  r->v.resize(nv, n);
  // Log columns: t, phase, q_0..q_{nv-1}, qd_0..qd_{nv-1}, ...
  for (int k = 0; k < n; ++k) {
    r->t[k] = run.log.data(k, 0);
    r->q.col(k) = run.log.data.row(k).segment(2, nv).transpose();
    r->v.col(k) = run.log.data.row(k).segment(2 + nv, nv).transpose();
  }
  KinematicsData kin(*r->model);
  compute_kinematics(*r->model, kin, r->model->home(), Vector::Zero(nv));
  r->reference = std::make_unique<TaskReference>(task, kin.p, kin.R);
  return *cache.emplace(key, std::move(r)).first->second;
}

// --- kinematics ---------------------------------------------------------------

void Kinematics(benchmark::State& state, std::string robot) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  KinematicsData kin(*r.model);
  int k = 0;
  for (auto _ : state) {
    compute_kinematics(*r.model, kin, r.q.col(k), r.v.col(k));
    benchmark::DoNotOptimize(kin.Jdot.data());
    if (++k == r.steps()) k = 0;
  }
  state.counters["dof"] = r.model->nv();
}

// --- one level: build and solve ------------------------------------------------

/// Per-state inputs of a fixed-model level, precomputed so the timed region
/// holds only the level's own work.
struct LevelInputs {
  explicit LevelInputs(const Replay& r) : kin(*r.model) {
    const int nv = r.model->nv();
    lb = Vector::Zero(nv);
    ub = Vector::Zero(nv);
  }
  void at(const Replay& r, double dt, int k) {
    compute_kinematics(*r.model, kin, r.q.col(k), r.v.col(k));
    viable_acceleration_bounds(r.model->limits(), dt, r.q.col(k), r.v.col(k), lb, ub);
  }
  KinematicsData kin;
  Vector lb, ub;
};

void fill_fixed(detail::LevelQp& level, const KinematicsData& kin) {
  for (int k = 0; k < level.N(); ++k) {
    level.J(k) = kin.J;
    level.Jdot(k) = kin.Jdot;
  }
}

/// hmpc's low-level model: J, Jdot at the state (step 0) and along the
/// predicted (pq, pv) (steps 1..N-1), as HierarchicalController::step.
void model_along(const RobotModel& model, const KinematicsData& kin, KinematicsData& nominal,
                 const Matrix& pq, const Matrix& pv, detail::LevelQp& low) {
  low.J(0) = kin.J;
  low.Jdot(0) = kin.Jdot;
  for (int j = 1; j < low.N(); ++j) {
    compute_kinematics(model, nominal, pq.col(j), pv.col(j));
    low.J(j) = nominal.J;
    low.Jdot(j) = nominal.Jdot;
  }
}

/// The same model sequence into another level of the same horizon.
void copy_model(const detail::LevelQp& from, detail::LevelQp& to) {
  for (int j = 0; j < to.N(); ++j) {
    to.J(j) = from.J(j);
    to.Jdot(j) = from.Jdot(j);
  }
}

QpSolverFactory factory(QpBackend b) {
  return [b] { return make_qp_solver(b); };
}

void LevelBuild(benchmark::State& state, std::string robot, detail::LevelRole role) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  ControllerSettings s;
  const bool priority = role == detail::LevelRole::Low;
  detail::LevelQp level(*r.model, s, s.N_l, role, priority, factory(QpBackend::QpOases));
  LevelInputs in(r);
  Vector e_star = Vector::Zero(6 * level.N());
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    in.at(r, s.dt, k);
    state.ResumeTiming();
    fill_fixed(level, in.kin);
    level.build(r.t[k], r.q.col(k), r.v.col(k), in.kin.p, in.kin.R, *r.reference, in.lb, in.ub);
    if (priority) level.set_priority(e_star, s.priority_mode, s.priority_tolerance);
    benchmark::ClobberMemory();
    if (++k == r.steps()) k = 0;
  }
  state.counters["n"] = level.N() * level.nv();
}

enum class SolveVariant { QpOasesHot, QpOasesReinit, ProxSuiteWarm, DualActiveSetWarm };

QpBackend backend_of(SolveVariant v) {
  switch (v) {
    case SolveVariant::ProxSuiteWarm:
      return QpBackend::ProxSuite;
    case SolveVariant::DualActiveSetWarm:
      return QpBackend::DualActiveSet;
    default:
      return QpBackend::QpOases;
  }
}

/// The same sequence of high-level QPs of the hmpc loop, solved by one variant.
void LevelSolve(benchmark::State& state, std::string robot, SolveVariant variant) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  ControllerSettings s;
  if (variant == SolveVariant::QpOasesReinit) s.qp_hot_start = false;
  const QpBackend b = backend_of(variant);
  detail::LevelQp level(*r.model, s, s.N_h, detail::LevelRole::High, false, factory(b));
  LevelInputs in(r);
  int k = 0;
  long failures = 0, iterations = 0, solves = 0, allocs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    in.at(r, s.dt, k);
    fill_fixed(level, in.kin);
    level.build(r.t[k], r.q.col(k), r.v.col(k), in.kin.p, in.kin.R, *r.reference, in.lb, in.ub);
    state.ResumeTiming();
    const long a0 = g_allocations.load(std::memory_order_relaxed);
    const QpStatus st = level.solve();
    allocs += g_allocations.load(std::memory_order_relaxed) - a0;
    failures += st != QpStatus::Solved;
    iterations += level.iterations();
    ++solves;
    if (++k == r.steps()) k = 0;
  }
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["iters/solve"] = static_cast<double>(iterations) / std::max(1L, solves);
  state.counters["allocs/solve"] = static_cast<double>(allocs) / std::max(1L, solves);
}

/// The hmpc step's levels up to the low-level QP (mirrors
/// HierarchicalController::step with refine_priority on and
/// plan_from_previous off, Algorithm 1's order): high level, rollout, J/Jdot
/// along the prediction, refined high-priority answer, low build and
/// priority rows (the low-level QPs differ from the default's by the
/// linearisation trajectory only). `prep` solves the high and refine
/// levels, `low_backend` the low level.
struct HmpcLevels {
  HmpcLevels(const Replay& r, QpBackend prep, QpBackend low_backend, bool low_hot)
      : model(*r.model),
        low_settings(settings_with_hot(low_hot)),
        high(model, s, s.N_h, detail::LevelRole::High, false, factory(prep)),
        low(model, low_settings, s.N_l, detail::LevelRole::Low, true, factory(low_backend)),
        refine(model, s, s.N_l, detail::LevelRole::High, false, factory(prep)),
        kin(model),
        nominal(model) {
    const int nv = model.nv();
    lb = ub = Vector::Zero(nv);
    a_high = Vector::Zero(low.N() * nv);
    e_star = Vector::Zero(6 * low.N());
    pq = pv = Matrix::Zero(nv, high.N() + 1);
    pa = Matrix::Zero(nv, high.N());
  }
  static ControllerSettings settings_with_hot(bool hot) {
    ControllerSettings c;
    c.qp_hot_start = hot;
    return c;
  }
  /// Everything before low.solve() for replayed state k.
  void prepare_low(const Replay& r, int k) {
    const auto q = r.q.col(k), v = r.v.col(k);
    const double t = r.t[k];
    viable_acceleration_bounds(model.limits(), s.dt, q, v, lb, ub);
    compute_kinematics(model, kin, q, v);
    fill_fixed(high, kin);
    high.build(t, q, v, kin.p, kin.R, *r.reference, lb, ub);
    a_high.setZero();
    if (high.solve() == QpStatus::Solved) a_high = high.solution().head(low.N() * model.nv());
    pq.col(0) = q;
    pv.col(0) = v;
    high.rollout(high.solution(), pq, pv, pa);
    model_along(model, kin, nominal, pq, pv, low);
    copy_model(low, refine);
    refine.build(t, q, v, kin.p, kin.R, *r.reference, lb, ub);
    low.build_on(refine, t, q, v, kin.R, *r.reference, lb, ub);
    if (refine.solve() == QpStatus::Solved) a_high = refine.solution();
    low.pose_errors(a_high, e_star);
    low.set_priority(e_star, s.priority_mode, s.priority_tolerance);
  }
  void reset() {
    high.reset();
    low.reset();
    refine.reset();
  }
  const RobotModel& model;
  const ControllerSettings s{};
  const ControllerSettings low_settings;
  detail::LevelQp high, low, refine;
  KinematicsData kin, nominal;
  Vector lb, ub, a_high, e_star;
  Matrix pq, pv, pa;
};

/// The same sequence of low-level QPs of the hmpc loop (priority rows
/// included), solved by one variant. The levels before it are solved by the
/// dual active set for every variant, so all variants see the same QPs.
void LevelSolveLow(benchmark::State& state, std::string robot, SolveVariant variant) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  HmpcLevels lv(r, QpBackend::DualActiveSet, backend_of(variant),
                variant != SolveVariant::QpOasesReinit);
  int k = 0;
  long failures = 0, iterations = 0, solves = 0, allocs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    lv.prepare_low(r, k);
    state.ResumeTiming();
    const long a0 = g_allocations.load(std::memory_order_relaxed);
    const QpStatus st = lv.low.solve();
    allocs += g_allocations.load(std::memory_order_relaxed) - a0;
    failures += st != QpStatus::Solved;
    iterations += lv.low.iterations();
    ++solves;
    if (++k == r.steps()) {
      state.PauseTiming();
      k = 0;
      lv.reset();
      state.ResumeTiming();
    }
  }
  state.counters["n"] = lv.low.N() * lv.low.nv();
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["iters/solve"] = static_cast<double>(iterations) / std::max(1L, solves);
  state.counters["allocs/solve"] = static_cast<double>(allocs) / std::max(1L, solves);
}

// --- whole steps ------------------------------------------------------------------

void run_steps(benchmark::State& state, const Replay& r, ControllerKind kind,
               const ControllerSettings& s, QpBackend backend = kDefaultQpBackend) {
  auto c = make_controller(kind, *r.model, s, backend);
  ControlOutput out;
  out.qddot = Vector::Zero(r.model->nv());
  c->step(r.t[0], r.q.col(0), r.v.col(0), *r.reference, out);  // first step: may allocate
  int k = 1;
  long fallbacks = 0, iterations = 0, steps = 0;
  const long allocs0 = g_allocations.load();
  for (auto _ : state) {
    c->step(r.t[k], r.q.col(k), r.v.col(k), *r.reference, out);
    fallbacks += out.status != ControlStatus::Ok;
    iterations += out.qp_iterations;
    ++steps;
    if (++k == r.steps()) {
      // Back to the start of the spiral: a jump in the state, as after a reset.
      state.PauseTiming();
      k = 0;
      c->reset();
      state.ResumeTiming();
    }
  }
  state.counters["allocs/step"] =
      static_cast<double>(g_allocations.load() - allocs0) / std::max(1L, steps);
  state.counters["dof"] = r.model->nv();
  state.counters["fallbacks"] = static_cast<double>(fallbacks);
  state.counters["iters/step"] = static_cast<double>(iterations) / std::max(1L, steps);
}

void Step(benchmark::State& state, std::string robot, ControllerKind kind) {
  run_steps(state, replay(robot, kind), kind, ControllerSettings{});
}

/// The same steps with another QP backend or with re-initialised qpOASES.
void StepVariant(benchmark::State& state, std::string robot, ControllerKind kind,
                 SolveVariant variant) {
  ControllerSettings s;
  if (variant == SolveVariant::QpOasesReinit) s.qp_hot_start = false;
  run_steps(state, replay(robot, kind), kind, s, backend_of(variant));
}

void Horizon(benchmark::State& state, ControllerKind kind) {
  ControllerSettings s;
  s.N_h = s.N_l = static_cast<int>(state.range(0));
  // States of the default (N = 10) loop of the same controller.
  run_steps(state, replay("D", kind), kind, s);
}

void Dof(benchmark::State& state, ControllerKind kind) {
  static const std::map<int, std::string> robot_of = {{4, "A"}, {5, "B"}, {6, "D"}, {7, "panda"}};
  run_steps(state, replay(robot_of.at(static_cast<int>(state.range(0))), kind), kind,
            ControllerSettings{});
}

// --- one hmpc step, phase by phase -----------------------------------------------

/// Runs one phase of HmpcBreakdown as its own non-inlined function, so that
/// callgrind's inclusive counts give the instructions per phase
/// (`phase<N, ...>`, N = the phase's index in HmpcBreakdown's enum).
template <int Phase, class F>
[[gnu::noinline]] void phase(F&& f) {
  f();
}

/// Mirrors HierarchicalController::step (src/control/controllers.cpp, in its
/// order, refine_priority on) with a clock between the phases; all three
/// levels on `backend`. `paper`: plan_from_previous off (Algorithm 1: the
/// fixed-model high level every step), else the default (the model along
/// the refinement's shifted plan of the last period; the high level only
/// when that plan is missing or the refinement fails).
void HmpcBreakdown(benchmark::State& state, std::string robot, QpBackend backend, bool paper) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  const RobotModel& model = *r.model;
  ControllerSettings s;
  s.plan_from_previous = !paper;
  const auto f = factory(backend);
  detail::LevelQp high(model, s, s.N_h, detail::LevelRole::High, false, f);
  detail::LevelQp low(model, s, s.N_l, detail::LevelRole::Low, true, f);
  detail::LevelQp refine(model, s, s.N_l, detail::LevelRole::High, false, f);
  KinematicsData kin(model), nominal(model);
  const int nv = model.nv();
  Vector lb = Vector::Zero(nv), ub = Vector::Zero(nv);
  Vector a_high = Vector::Zero(low.N() * nv), e_star = Vector::Zero(6 * low.N());
  Matrix pq = Matrix::Zero(nv, high.N() + 1), pv = pq, pa = Matrix::Zero(nv, high.N());
  Matrix lq = Matrix::Zero(nv, low.N() + 1), lvel = lq, la = Matrix::Zero(nv, low.N());
  Vector plan = Vector::Zero(low.N() * nv);
  bool have_plan = false;
  enum {
    kKin,
    kHighBuild,
    kHighSolve,
    kNominalKin,
    kLowBuild,
    kRefineBuild,
    kRefineSolve,
    kPriority,
    kLowSolve,
    kLowRollout,
    kPhases
  };
  static const char* names[kPhases] = {
      "kin_us",          "high_build_us",   "high_solve_us", "lowmodel_us",  "low_build_us",
      "refine_build_us", "refine_solve_us", "priority_us",   "low_solve_us", "low_rollout_us"};
  double acc[kPhases] = {};
  using clock = std::chrono::steady_clock;
  int k = 0;
  long steps = 0, failures = 0, iterations = 0;
  for (auto _ : state) {
    auto t0 = clock::now();
    auto lap = [&](int phase) {
      const auto t1 = clock::now();
      acc[phase] += std::chrono::duration<double, std::micro>(t1 - t0).count();
      t0 = t1;
    };
    const auto q = r.q.col(k), v = r.v.col(k);
    const double t = r.t[k];
    phase<kKin>([&] {
      viable_acceleration_bounds(model.limits(), s.dt, q, v, lb, ub);
      compute_kinematics(model, kin, q, v);
    });
    lap(kKin);
    const bool from_plan = s.plan_from_previous && have_plan;
    auto solve_high = [&] {
      phase<kHighBuild>([&] {
        fill_fixed(high, kin);
        high.build(t, q, v, kin.p, kin.R, *r.reference, lb, ub);
      });
      lap(kHighBuild);
      phase<kHighSolve>([&] {
        failures += high.solve() != QpStatus::Solved;
        iterations += high.iterations();
      });
      lap(kHighSolve);
    };
    if (!from_plan) solve_high();
    phase<kNominalKin>([&] {
      pq.col(0) = q;
      pv.col(0) = v;
      if (from_plan) {
        const int nl = refine.N();
        plan.head((nl - 1) * nv) = refine.solution().segment(nv, (nl - 1) * nv);
        plan.tail(nv) = refine.solution().tail(nv);
        refine.rollout(plan, pq, pv, pa);
      } else {
        high.rollout(high.solution(), pq, pv, pa);
      }
      model_along(model, kin, nominal, pq, pv, low);
    });
    lap(kNominalKin);
    phase<kRefineBuild>([&] {
      copy_model(low, refine);
      refine.build(t, q, v, kin.p, kin.R, *r.reference, lb, ub);
    });
    lap(kRefineBuild);
    phase<kLowBuild>([&] { low.build_on(refine, t, q, v, kin.R, *r.reference, lb, ub); });
    lap(kLowBuild);
    bool refined = false;
    phase<kRefineSolve>([&] {
      if (!from_plan) a_high = high.solution().head(low.N() * nv);
      refined = refine.solve() == QpStatus::Solved;
      if (refined) a_high = refine.solution();
      iterations += refine.iterations();
    });
    lap(kRefineSolve);
    have_plan = refined;
    if (from_plan && !refined) {
      solve_high();
      a_high = high.solution().head(low.N() * nv);
    }
    phase<kPriority>([&] {
      low.pose_errors(a_high, e_star);
      low.set_priority(e_star, s.priority_mode, s.priority_tolerance);
    });
    lap(kPriority);
    phase<kLowSolve>([&] {
      failures += low.solve() != QpStatus::Solved;
      iterations += low.iterations();
    });
    lap(kLowSolve);
    phase<kLowRollout>([&] {
      lq.col(0) = q;
      lvel.col(0) = v;
      low.rollout(low.solution(), lq, lvel, la);
      benchmark::DoNotOptimize(la.data());
    });
    lap(kLowRollout);
    ++steps;
    if (++k == r.steps()) {
      state.PauseTiming();
      k = 0;
      high.reset();
      low.reset();
      refine.reset();
      have_plan = false;
      state.ResumeTiming();
    }
  }
  for (int i = 0; i < kPhases; ++i) state.counters[names[i]] = acc[i] / std::max(1L, steps);
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["iters/step"] = static_cast<double>(iterations) / std::max(1L, steps);
}

/// The floor of any dense method on these QPs: one Cholesky factorisation of
/// an n x n SPD Hessian (the hmpc levels' n = N nv = 60 for 6 DoF, N = 10),
/// and one H = G^T W G product of the 12N x n prediction matrix, dense.
void FloorCholesky(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::srand(1);
  const Matrix M = Matrix::Random(n, n);
  const Matrix H = M * M.transpose() + n * Matrix::Identity(n, n);
  Eigen::LLT<Matrix> llt(n);
  for (auto _ : state) {
    llt.compute(H);
    benchmark::DoNotOptimize(llt.matrixLLT().data());
  }
}

void FloorDenseGtWG(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::srand(1);
  const Matrix G = Matrix::Random(2 * n, n);
  const Vector w = Vector::Random(2 * n).cwiseAbs();
  Matrix WG(2 * n, n), H(n, n);
  for (auto _ : state) {
    WG.noalias() = w.asDiagonal() * G;
    H.noalias() = G.transpose() * WG;
    benchmark::DoNotOptimize(H.data());
  }
}

void register_all() {
  benchmark::RegisterBenchmark("Floor/cholesky", FloorCholesky)
      ->Arg(40)
      ->Arg(60)
      ->Arg(70)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Floor/dense_GtWG", FloorDenseGtWG)
      ->Arg(60)
      ->Unit(benchmark::kMicrosecond);
  using detail::LevelRole;
  for (const auto& rb : kRobots)
    benchmark::RegisterBenchmark(("Kinematics/" + rb).c_str(), Kinematics, rb)
        ->Unit(benchmark::kMicrosecond);
  for (const auto& rb : kRobots) {
    benchmark::RegisterBenchmark(("LevelBuild/high/" + rb).c_str(), LevelBuild, rb, LevelRole::High)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("LevelBuild/low/" + rb).c_str(), LevelBuild, rb, LevelRole::Low)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& rb : kRobots) {
    benchmark::RegisterBenchmark(("LevelSolve/qpoases_hot/" + rb).c_str(), LevelSolve, rb,
                                 SolveVariant::QpOasesHot)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("LevelSolve/dual_active_set/" + rb).c_str(), LevelSolve, rb,
                                 SolveVariant::DualActiveSetWarm)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& [name, variant] :
       {std::pair{"qpoases_hot", SolveVariant::QpOasesHot},
        std::pair{"dual_active_set", SolveVariant::DualActiveSetWarm}})
    benchmark::RegisterBenchmark(("LevelSolve/low/" + std::string(name) + "/D").c_str(),
                                 LevelSolveLow, std::string("D"), variant)
        ->Unit(benchmark::kMicrosecond);
  for (const std::string rb : {"D"}) {
    benchmark::RegisterBenchmark(("LevelSolve/qpoases_reinit/" + rb).c_str(), LevelSolve, rb,
                                 SolveVariant::QpOasesReinit)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("LevelSolve/proxsuite_warm/" + rb).c_str(), LevelSolve, rb,
                                 SolveVariant::ProxSuiteWarm)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& [name, kind] :
       {std::pair{"hmpc", ControllerKind::Hmpc}, std::pair{"mpc", ControllerKind::Mpc},
        std::pair{"hqp", ControllerKind::Hqp}})
    for (const auto& rb : kRobots)
      benchmark::RegisterBenchmark(("Step/" + std::string(name) + "/" + rb).c_str(), Step, rb, kind)
          ->Unit(benchmark::kMicrosecond);
  for (const auto& [name, kind] :
       {std::pair{"hmpc", ControllerKind::Hmpc}, std::pair{"mpc", ControllerKind::Mpc},
        std::pair{"hqp", ControllerKind::Hqp}}) {
    benchmark::RegisterBenchmark(("Step/" + std::string(name) + "_reinit/D").c_str(), StepVariant,
                                 std::string("D"), kind, SolveVariant::QpOasesReinit)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Step/" + std::string(name) + "_proxsuite/D").c_str(),
                                 StepVariant, std::string("D"), kind, SolveVariant::ProxSuiteWarm)
        ->Unit(benchmark::kMicrosecond);
    // Step/<ctrl>/<robot> runs the default backend (dual active set).
    benchmark::RegisterBenchmark(("Step/" + std::string(name) + "_qpoases/D").c_str(), StepVariant,
                                 std::string("D"), kind, SolveVariant::QpOasesHot)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& [name, kind] :
       {std::pair{"hmpc", ControllerKind::Hmpc}, std::pair{"mpc", ControllerKind::Mpc}}) {
    benchmark::RegisterBenchmark(("Horizon/" + std::string(name)).c_str(), Horizon, kind)
        ->Arg(5)
        ->Arg(10)
        ->Arg(20)
        ->Arg(40)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Dof/" + std::string(name)).c_str(), Dof, kind)
        ->DenseRange(4, 7)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const auto& rb : kRobots) {
    benchmark::RegisterBenchmark(("HmpcBreakdown/" + rb).c_str(), HmpcBreakdown, rb,
                                 QpBackend::DualActiveSet, false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("HmpcBreakdown/paper/" + rb).c_str(), HmpcBreakdown, rb,
                                 QpBackend::DualActiveSet, true)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("HmpcBreakdown/qpoases/" + rb).c_str(), HmpcBreakdown, rb,
                                 QpBackend::QpOases, false)
        ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace hmpc::bench

int main(int argc, char** argv) {
  hmpc::testing::g_counting = true;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  hmpc::bench::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
