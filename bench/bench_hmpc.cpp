// hmpc benchmark suite. Every timed call replays the states of a
// real closed loop (robot, spiral task, default settings: 3001 steps of
// 0.01 s), one state per iteration in order, so hot starts see the same
// sequence of QPs as in the control loop, not one state over and over.
//
//   hmpc_bench --benchmark_min_time=0.2 [--benchmark_filter=REGEX]
//
// Families (robot = shipped robots/<name>.yaml):
//   Kinematics/<robot>            pose + J + Jdot at one state
//   LevelBuild/<role>/<robot>     one level's build along a fixed model (prediction,
//                                 constraints, targets, cost), N = 10
//   LevelSolve/<variant>/<robot>  one high-level QP solve: qpOASES hot start,
//                                 qpOASES re-initialised, ProxSuite warm, dual
//                                 active set warm (same QPs)
//   LevelSolve/low/<variant>/D    one low-level QP solve (priority rows included): the
//                                 low-level QPs of the default hmpc loop, recorded
//                                 in order, solved again by each variant
//   Step/<controller>/<robot>     the whole Controller::step (counters: allocs/step,
//                                 heap allocations per step after the first; and the
//                                 mean time of each stage, from ControlOutput::timings)
//   Step/hmpc_refined/<robot>     hmpc, hierarchy_mode refined (the fixed-model
//                                 high level every step, and the refinement)
//   Step/hmpc_paper/<robot>       hmpc with the paper preset (Algorithm 1)
//   Step/<controller>_reinit/D    the same with qpOASES re-initialised every solve
//   Step/<controller>_proxsuite/D the same with the ProxSuite dense backend
//   Step/<controller>_dual_active_set/D  the same with hmpc's dual active-set backend
//   Horizon/<controller>/N        step of morphology D with N_h = N_l = N
//   Dof/<controller>/dof          step of A (4), B (5), D (6), panda (7)
//   Floor/cholesky/n              one LLT of an n x n SPD matrix (the floor of a dense solve)
//   Floor/dense_GtWG/n            the dense 12N x n product G^T W G (the structured
//                                 builds avoid it)
//   Kernel/<kernel>/<isa>/n       hmpc's dense kernels (hmpc/math/dense_kernels.hpp) in
//                                 each build, baseline and avx2_fma (skipped where the
//                                 CPU lacks it): cholesky, lower_solve and
//                                 lower_transpose_solve of an n x n factor, gram = the
//                                 time-varying level's G'WG, 10 steps of 6 rows on
//                                 (k n / 10) columns, k = 1..10
//   PlantStep/<plant>/D           one control period of the plant alone (mujoco: 10
//                                 servo ticks of RNEA + PD + mj_step), zero command
//   Loop/hmpc_spiral/<plant>/D    the whole closed loop, hmpc on the 30 s spiral
//                                 (run_closed_loop, 5 repetitions of 3 runs, with
//                                 their median; counter realtime_factor =
//                                 simulated / wall time)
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

#include "control/level.hpp"
#include "hmpc/control/controller.hpp"
#include "hmpc/control/safety.hpp"
#include "hmpc/eval/run.hpp"
#include "hmpc/math/dense_kernels.hpp"
#include "hmpc/robot/kinematics.hpp"

// Every heap allocation of this binary is counted (tests/support/counting_new.hpp,
// switched on for the whole run in main(): a relaxed atomic, a few ns), so the
// step benchmarks report allocations per step beside the time.
#include "../tests/support/counting_new.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"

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
  r->model = std::make_unique<RobotModel>(load_robot(source_path("robots/" + robot + ".yaml")));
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

/// The model fixed at kin's along h, and h's prediction from (v0, kin.p).
void fixed_horizon(detail::Horizon& h, const KinematicsData& kin,
                   const Eigen::Ref<const Vector>& v0, double dt) {
  for (int k = 0; k < h.N; ++k) {
    h.J[k] = kin.J;
    h.Jdot[k] = kin.Jdot;
  }
  detail::build_prediction(h, dt, v0, kin.p);
}

QpSolverFactory factory(QpBackend b) {
  return [b] { return make_qp_solver(b); };
}

void LevelBuild(benchmark::State& state, std::string robot, detail::LevelRole role) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  ControllerSettings s;
  const bool priority = role == detail::LevelRole::Low;
  detail::Level level(*r.model, s, s.N_l, role, priority, factory(QpBackend::QpOases));
  detail::Horizon h(level.N(), r.model->nv(), priority);
  LevelInputs in(r);
  const Vector e_star = Vector::Zero(6 * level.N());
  const Vector a_prev = Vector::Zero(r.model->nv());
  int k = 0;
  for (auto _ : state) {
    state.PauseTiming();
    in.at(r, s.dt, k);
    state.ResumeTiming();
    fixed_horizon(h, in.kin, r.v.col(k), s.dt);
    level.build(h, r.t[k], r.q.col(k), r.v.col(k), in.kin.R, *r.reference, in.lb, in.ub, a_prev);
    if (priority) level.set_priority(h, e_star);
    benchmark::ClobberMemory();
    if (++k == r.steps()) k = 0;
  }
  state.counters["n"] = level.N() * r.model->nv();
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

/// Counters of a sequence of solves.
struct SolveCounters {
  long failures = 0, iterations = 0, solves = 0, allocs = 0;
  void report(benchmark::State& state) const {
    state.counters["failures"] = static_cast<double>(failures);
    state.counters["iters/solve"] = static_cast<double>(iterations) / std::max(1L, solves);
    state.counters["allocs/solve"] = static_cast<double>(allocs) / std::max(1L, solves);
  }
};

/// The same sequence of high-level QPs of the hmpc loop, solved by one variant.
void LevelSolve(benchmark::State& state, std::string robot, SolveVariant variant) {
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  ControllerSettings s;
  if (variant == SolveVariant::QpOasesReinit) s.qp.hot_start = false;
  const QpBackend b = backend_of(variant);
  detail::Level level(*r.model, s, s.N_h, detail::LevelRole::High, false, factory(b));
  detail::Horizon h(level.N(), r.model->nv(), false);
  LevelInputs in(r);
  const Vector a_prev = Vector::Zero(r.model->nv());
  int k = 0;
  SolveCounters c;
  for (auto _ : state) {
    state.PauseTiming();
    in.at(r, s.dt, k);
    fixed_horizon(h, in.kin, r.v.col(k), s.dt);
    level.build(h, r.t[k], r.q.col(k), r.v.col(k), in.kin.R, *r.reference, in.lb, in.ub, a_prev);
    state.ResumeTiming();
    const long a0 = g_allocations.load(std::memory_order_relaxed);
    const QpStatus st = level.solve();
    c.allocs += g_allocations.load(std::memory_order_relaxed) - a0;
    c.failures += st != QpStatus::Solved;
    c.iterations += level.iterations();
    ++c.solves;
    if (++k == r.steps()) k = 0;
  }
  c.report(state);
}

/// A solver that hands every QP to `inner` and keeps a copy of the first
/// `cap` problems with priority rows (m > 2 n: hmpc's low level).
class RecordingSolver final : public QpSolver {
 public:
  RecordingSolver(std::vector<QpProblem>& out, std::size_t cap)
      : inner_(make_qp_solver(kDefaultQpBackend)), out_(out), cap_(cap) {}
  void setup(int n, int m, const QpSettings& s) override {
    inner_->setup(n, m, s);
    n_ = n;
    m_ = m;
  }
  QpStatus solve(const QpProblem& p, QpResult& r) noexcept override {
    if (p.m() > 2 * p.n() && out_.size() < cap_) {
      try {
        out_.push_back(p);  // copies the matrices: allocates
      } catch (...) {
        cap_ = out_.size();  // out of memory: record no more
      }
    }
    return inner_->solve(p, r);
  }
  void reset() noexcept override { inner_->reset(); }
  QpBackend backend() const override { return inner_->backend(); }

 private:
  std::unique_ptr<QpSolver> inner_;
  std::vector<QpProblem>& out_;
  std::size_t cap_;
};

/// The low-level QPs of the default hmpc loop on robot, in order (the first
/// `cap` of them).
const std::vector<QpProblem>& low_level_qps(const std::string& robot, std::size_t cap) {
  static std::map<std::string, std::vector<QpProblem>> cache;
  auto it = cache.find(robot);
  if (it != cache.end()) return it->second;
  std::vector<QpProblem>& qps = cache[robot];
  qps.reserve(cap);
  const Replay& r = replay(robot, ControllerKind::Hmpc);
  auto c = make_controller(ControllerKind::Hmpc, *r.model, ControllerSettings{},
                           [&] { return std::make_unique<RecordingSolver>(qps, cap); });
  ControlOutput out;
  out.qddot = Vector::Zero(r.model->nv());
  for (int k = 0; k < r.steps() && qps.size() < cap; ++k)
    c->step(r.t[k], r.q.col(k), r.v.col(k), *r.reference, out);
  return qps;
}

/// The recorded low-level QPs (priority rows included), solved in order by
/// one variant: every variant sees the same QPs.
void LevelSolveLow(benchmark::State& state, std::string robot, SolveVariant variant) {
  const std::vector<QpProblem>& qps = low_level_qps(robot, 600);
  if (qps.empty()) {
    state.SkipWithError("no low-level QP recorded");
    return;
  }
  QpSettings qs;
  qs.max_iterations = ControllerSettings{}.qp.max_iterations;
  qs.hot_start = variant != SolveVariant::QpOasesReinit;
  auto solver = make_qp_solver(backend_of(variant));
  solver->setup(qps[0].n(), qps[0].m(), qs);
  QpResult result = solver->make_result();
  std::size_t k = 0;
  SolveCounters c;
  for (auto _ : state) {
    const long a0 = g_allocations.load(std::memory_order_relaxed);
    const QpStatus st = solver->solve(qps[k], result);
    c.allocs += g_allocations.load(std::memory_order_relaxed) - a0;
    c.failures += st != QpStatus::Solved;
    c.iterations += result.iterations;
    ++c.solves;
    if (++k == qps.size()) {
      state.PauseTiming();
      k = 0;
      solver->reset();
      state.ResumeTiming();
    }
  }
  state.counters["n"] = qps[0].n();
  state.counters["qps"] = static_cast<double>(qps.size());
  c.report(state);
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
  StepTimings stages;  // sums over the timed steps
  const long allocs0 = g_allocations.load();
  for (auto _ : state) {
    c->step(r.t[k], r.q.col(k), r.v.col(k), *r.reference, out);
    fallbacks += out.status != ControlStatus::Ok;
    iterations += out.qp_iterations;
    stages.nominal += out.timings.nominal;
    stages.linearisation += out.timings.linearisation;
    stages.priority += out.timings.priority;
    stages.low_level += out.timings.low_level;
    stages.command += out.timings.command;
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
  const double per = 1.0 / static_cast<double>(std::max(1L, steps));
  state.counters["nominal_us"] = stages.nominal * per;
  state.counters["linearisation_us"] = stages.linearisation * per;
  state.counters["priority_us"] = stages.priority * per;
  state.counters["low_level_us"] = stages.low_level * per;
  state.counters["command_us"] = stages.command * per;
}

void Step(benchmark::State& state, std::string robot, ControllerKind kind) {
  run_steps(state, replay(robot, kind), kind, ControllerSettings{});
}

/// hmpc with other settings: hierarchy_mode refined (the fixed-model high
/// level every step) or the paper preset.
void StepWith(benchmark::State& state, std::string robot, ControllerSettings s) {
  run_steps(state, replay(robot, ControllerKind::Hmpc), ControllerKind::Hmpc, s);
}

/// The same steps with another QP backend or with re-initialised qpOASES.
void StepVariant(benchmark::State& state, std::string robot, ControllerKind kind,
                 SolveVariant variant) {
  ControllerSettings s;
  if (variant == SolveVariant::QpOasesReinit) s.qp.hot_start = false;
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

// Kernel/<kernel>/<isa>/n: one call of a dense kernel in the build named.
enum class KernelCase { Cholesky, LowerSolve, LowerTransposeSolve, Gram };
void DenseKernel(benchmark::State& state, KernelCase which, KernelIsa isa) {
  if (isa == KernelIsa::Avx2Fma && supported_kernel_isa() != KernelIsa::Avx2Fma) {
    state.SkipWithError("this CPU has no AVX2 + FMA");
    return;
  }
  set_kernel_isa(isa);
  const int n = static_cast<int>(state.range(0));
  std::srand(1);
  const Matrix M = Matrix::Random(n, n);
  const Matrix H = M * M.transpose() + n * Matrix::Identity(n, n);
  Matrix L = H;
  Vector inv(n), x = Vector::Ones(n);
  cholesky_lower(L.data(), n, inv.data());
  const RowMatrix G = RowMatrix::Random(6, n);
  Matrix Hg = Matrix::Zero(n, n);
  for (auto _ : state) {
    switch (which) {
      case KernelCase::Cholesky:
        L = H;
        benchmark::DoNotOptimize(cholesky_lower(L.data(), n, inv.data()));
        break;
      case KernelCase::LowerSolve:
        x.setOnes();
        lower_solve(L.data(), n, n, inv.data(), x.data());
        break;
      case KernelCase::LowerTransposeSolve:
        x.setOnes();
        lower_transpose_solve(L.data(), n, n, inv.data(), x.data());
        break;
      case KernelCase::Gram:
        for (int k = 1; k <= 10; ++k) add_gram_lower(Hg.data(), n, G.data(), n, 6, k * n / 10);
        break;
    }
    benchmark::DoNotOptimize(x.data());
    benchmark::DoNotOptimize(Hg.data());
    benchmark::ClobberMemory();
  }
  set_kernel_isa(KernelIsa::Avx2Fma);
}

// --- closed loop on a plant -------------------------------------------------------

/// One plant period (10 servo ticks of 1 ms on the mujoco plant) at rest
/// with a zero command: the plant's own cost per control period.
void PlantStep(benchmark::State& state, std::string robot, PlantKind kind) {
  const RobotModel model = load_robot(source_path("robots/" + robot + ".yaml"));
  auto plant = make_plant(kind, model, ControllerSettings{}.dt);
  const Vector a = Vector::Zero(model.nv());
  for (auto _ : state) benchmark::DoNotOptimize(plant->step(a));
}

/// The whole closed loop: hmpc on the 30 s shipped spiral through
/// run_closed_loop on the plant, one run per iteration, five repetitions
/// (a shared VM's speed drifts between them; read the median). Counter
/// realtime_factor = simulated time / wall time (the target on the mujoco
/// plant: >= 20).
void Loop(benchmark::State& state, std::string robot, PlantKind kind) {
  const RobotModel model = load_robot(source_path("robots/" + robot + ".yaml"));
  const TaskSpec task = load_task(source_path("tasks/spiral.yaml"));
  RunOptions opt;
  opt.plant = kind;
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = run_closed_loop(model, task, opt);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += r.summary.steps * r.summary.dt;
    benchmark::DoNotOptimize(r.summary.position_error[3].median);
  }
  state.counters["realtime_factor"] = simulated / wall;
}

void register_all() {
  for (const auto& [name, kind] :
       {std::pair{"kinematic", PlantKind::Kinematic}, std::pair{"mujoco", PlantKind::Mujoco}}) {
    benchmark::RegisterBenchmark(("PlantStep/" + std::string(name) + "/D").c_str(), PlantStep,
                                 std::string("D"), kind)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Loop/hmpc_spiral/" + std::string(name) + "/D").c_str(), Loop,
                                 std::string("D"), kind)
        ->Unit(benchmark::kMillisecond)
        ->Iterations(3)
        ->Repetitions(5);
  }
  benchmark::RegisterBenchmark("Floor/cholesky", FloorCholesky)
      ->Arg(40)
      ->Arg(60)
      ->Arg(70)
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("Floor/dense_GtWG", FloorDenseGtWG)
      ->Arg(60)
      ->Unit(benchmark::kMicrosecond);
  for (const auto& [kname, kcase] :
       {std::pair{"cholesky", KernelCase::Cholesky},
        std::pair{"lower_solve", KernelCase::LowerSolve},
        std::pair{"lower_transpose_solve", KernelCase::LowerTransposeSolve},
        std::pair{"gram", KernelCase::Gram}})
    for (const auto& [iname, isa] :
         {std::pair{"baseline", KernelIsa::Baseline}, std::pair{"avx2_fma", KernelIsa::Avx2Fma}})
      benchmark::RegisterBenchmark(
          (std::string("Kernel/") + kname + "/" + iname).c_str(),
          [kcase = kcase, isa = isa](benchmark::State& st) { DenseKernel(st, kcase, isa); })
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
  ControllerSettings refined;
  refined.hierarchy.mode = HierarchyMode::Refined;
  for (const auto& rb : kRobots) {
    benchmark::RegisterBenchmark(("Step/hmpc_refined/" + rb).c_str(), StepWith, rb, refined)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("Step/hmpc_paper/" + rb).c_str(), StepWith, rb,
                                 preset_settings(Preset::Paper))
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
