#include "hmpc/eval/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include "hmpc/common.hpp"

namespace hmpc {

namespace {

/// A random arm of the sweep (its name "arm_INDEX").
RandomArm arm_of(const SweepOptions& o, int index) {
  return make_random_arm(o.seed, static_cast<std::uint64_t>(index), o.arms,
                         "arm_" + std::to_string(index));
}

TaskSpec task_of(const SweepOptions& o, const RandomArm& arm) {
  if (o.task) return *o.task;
  const TaskSpec spiral = make_spiral_task_for_reach(arm.model.reach());
  return o.speed == 1.0 ? spiral : time_scaled(spiral, o.speed);
}

RunOptions oracle_options(const SweepOptions& o) {
  RunOptions r = o.run;
  r.replay_oracle = true;
  return r;
}

}  // namespace

void check_sweep(const SweepOptions& o) {
  if (o.indices.empty()) throw InputError(o.who, "--count", "must be between 1 and 100000, got 0");
  for (std::size_t i = 0; i < o.indices.size(); ++i) {
    if (o.indices[i] < 0 || o.indices[i] >= 100000)
      throw InputError(
          o.who, "--arms",
          "every index must be between 0 and 99999, got '" + std::to_string(o.indices[i]) + "'");
    for (std::size_t k = 0; k < i; ++k)
      if (o.indices[k] == o.indices[i])
        throw InputError(o.who, "--arms",
                         "index " + std::to_string(o.indices[i]) + " is given twice");
  }
  const RandomArmOptions& a = o.arms;
  if (a.dof_min < kMinSweepDof || a.dof_min > kMaxSweepDof)
    throw InputError(o.who, "--dof-min",
                     "must be between 3 and 12 (the position task needs 3 joints), got " +
                         std::to_string(a.dof_min));
  if (a.dof_max < a.dof_min || a.dof_max > kMaxSweepDof)
    throw InputError(o.who, "--dof-max",
                     "must be between --dof-min (" + std::to_string(a.dof_min) + ") and 12, got " +
                         std::to_string(a.dof_max));
  if (o.run.replay_oracle)
    throw InputError(o.who, "--controller", "expected hmpc, mpc or hqp (the oracle is --oracle)");
  if (o.task) run_step_count(*o.task, o.run);
  if (!o.task && o.speed != 1.0) {
    try {
      time_scaled(make_spiral_task_for_reach(1.0), o.speed);
    } catch (const InputError& e) {
      throw InputError(o.who, "--speed", e.message());
    }
  }
  // The first arm's setup (settings, margins, plant) is checked before
  // anything runs: the others share its options.
  const RandomArm first = arm_of(o, o.indices[0]);
  const TaskSpec t0 = task_of(o, first);
  check_run(first.model, t0, o.run);
  if (o.oracle) {
    try {
      check_run(first.model, t0, oracle_options(o));
    } catch (const std::invalid_argument& e) {
      throw InputError(o.who, "--oracle", e.what());
    }
  }
}

SweepResult run_sweep(const SweepOptions& o, const std::function<void(const SweepArm&)>& on_arm) {
  check_sweep(o);
  const RunOptions oracle_opt = oracle_options(o);
  SweepResult r;
  std::vector<double> med_err, max_err, p99_us, max_us, p99_ratio, max_ratio;
  for (const int i : o.indices) {
    SweepArm a{i, "arm_" + std::to_string(i), arm_of(o, i), {}, {}, {}, {}};
    const TaskSpec spec = task_of(o, a.arm);
    const RunResult run = run_closed_loop(a.arm.model, spec, o.run);
    if (run.summary.interrupted) {
      r.interrupted = true;
      break;
    }
    a.summary = run.summary;
    a.diagnosis = diagnose_run(a.arm.model, run, o.run.completion_position_tolerance);
    a.cls = a.summary.completed ? "completed" : "not_completed";
    if (o.oracle && !a.summary.completed) {
      const RunResult oracle = run_closed_loop(a.arm.model, spec, oracle_opt);
      if (oracle.summary.interrupted) {
        r.interrupted = true;
        break;
      }
      a.oracle = oracle.summary;
      a.cls = a.oracle->completed ? "lost" : "infeasible";
      (a.oracle->completed ? r.lost : r.infeasible) += 1;
    }
    const RunSummary& s = a.summary;
    r.completed += s.completed;
    r.ran_to_end += s.ran_to_end;
    r.fallbacks += s.fallbacks;
    r.violations += s.violations.total();
    for (std::size_t k = 0; k < r.fallback_reasons.size(); ++k)
      r.fallback_reasons[k] += s.fallback_reasons[k];
    med_err.push_back(s.position_error[3].median);
    max_err.push_back(s.position_error[3].max);
    p99_us.push_back(s.solve_time_us.p99);
    max_us.push_back(s.solve_time_us.max);
    if (s.solve_time_us.median > 0) {
      p99_ratio.push_back(s.solve_time_us.p99 / s.solve_time_us.median);
      max_ratio.push_back(s.solve_time_us.max / s.solve_time_us.median);
    }
    r.deadline_misses += s.deadline_misses;
    if (on_arm) on_arm(a);
    r.arms.push_back(std::move(a));
  }
  r.per_arm_median_error = compute_stats(med_err);
  r.per_arm_max_error = compute_stats(max_err);
  r.per_arm_p99_us = compute_stats(p99_us);
  r.per_arm_max_us = compute_stats(max_us);
  r.per_arm_p99_ratio = compute_stats(p99_ratio);
  r.per_arm_max_ratio = compute_stats(max_ratio);
  std::vector<std::pair<int, double>> slow;
  for (const SweepArm& a : r.arms) slow.emplace_back(a.index, a.summary.solve_time_us.max);
  std::stable_sort(slow.begin(), slow.end(),
                   [](const auto& x, const auto& y) { return x.second > y.second; });
  slow.resize(std::min<std::size_t>(5, slow.size()));
  r.slowest = slow;
  return r;
}

namespace {

/// Resident memory of this process, KiB (-1 when /proc cannot tell).
double rss_kib() {
  std::ifstream f("/proc/self/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6));
  return -1;
}

/// A closed task repeated forever: the spiral, then a straight rest-to-rest
/// segment back to its start, so every lap starts where the last ended.
class RepeatedTask final : public Trajectory {
 public:
  RepeatedTask(std::shared_ptr<const Trajectory> spiral, double total)
      : spiral_(std::move(spiral)), total_(total) {
    TaskSample end;
    spiral_->sample(spiral_->duration(), end);
    Waypoint a, b;
    a.p = end.p;
    back_ = make_waypoint_trajectory({a, b}, 0.05, 0.1);
    period_ = spiral_->duration() + back_->duration();
  }
  double duration() const override { return total_; }
  double period() const { return period_; }
  void sample(double t, TaskSample& out) const override {
    const double tm = std::fmod(std::clamp(t, 0.0, total_), period_);
    if (tm < spiral_->duration())
      spiral_->sample(tm, out);
    else
      back_->sample(tm - spiral_->duration(), out);
    out.phase = 0;
  }

 private:
  std::shared_ptr<const Trajectory> spiral_, back_;
  double total_, period_ = 0;
};

/// The long run's task of `steps` periods of dt.
TaskSpec repeated_spiral(long long steps, double dt, double* period) {
  TaskSpec spec;
  spec.name = "spiral_repeated";
  auto rep = std::make_shared<RepeatedTask>(make_spiral_trajectory(SpiralSpec{}),
                                            static_cast<double>(steps + 1) * dt);
  *period = rep->period();
  spec.path = rep;
  TaskPhase ph;
  ph.t_end = rep->duration();
  ph.t_motion_end = ph.t_end;
  spec.phases = {ph};
  return spec;
}

/// The median of `v` from `from`, `count` entries (the one quantile
/// definition, compute_stats).
double window_median(const std::vector<float>& v, long long from, long long count) {
  return compute_stats(std::vector<double>(v.begin() + from, v.begin() + from + count)).median;
}

}  // namespace

void check_long_run(const RobotModel& robot, const LongRunOptions& o) {
  if (o.steps < 1000 || o.steps > 100000000)
    throw InputError(o.who, "--long",
                     "must be between 1000 and 1e8 steps, got " + std::to_string(o.steps));
  double period = 0;
  const ClosedLoop loop(robot, repeated_spiral(o.steps, o.run.settings.dt, &period), o.run);
}

LongRunResult run_long(const RobotModel& robot, const LongRunOptions& o,
                       const LongRunProgress& progress) {
  check_long_run(robot, o);
  LongRunResult r;
  const long long steps = o.steps;
  r.dt = o.run.settings.dt;
  ClosedLoop loop(robot, repeated_spiral(steps, r.dt, &r.task_period), o.run);
  r.robot = robot.name();
  r.controller = runner_name(o.run);
  r.plant = to_string(o.run.plant);
  r.servo = servo_name(o.run.plant, o.run.servo);
  const LoopStep& st = loop.last();
  const int nv = robot.nv();
  // Per-step records, allocated and touched before the first RSS reading.
  std::vector<float> solve_us(static_cast<std::size_t>(steps), 0.f),
      err(static_cast<std::size_t>(steps), 0.f);
  const long long block = std::max<long long>(steps / 10, 1);
  r.rss_start = rss_kib();
  const JointLimits& L = robot.limits();
  long long k = 0;
  for (; k < steps; ++k) {
    if (o.run.stop && o.run.stop->load() != 0) {
      r.interrupted = true;
      break;
    }
    const bool go_on = loop.step();
    const ControlOutput& out = st.out;
    if (out.status == ControlStatus::RejectedState) {
      ++r.rejected;
      break;
    }
    if (out.status == ControlStatus::Fallback) ++r.fallbacks;
    for (int j = 0; j < nv; ++j) {
      const double q = st.q[j], v = st.v[j], acc = out.qddot[j];
      if (q > L.q_max[j] + 1e-6 || q < L.q_min[j] - 1e-6 || std::abs(v) > L.v_max[j] + 1e-6 ||
          std::abs(acc) > L.a_max[j] + 1e-6)
        ++r.violations;
    }
    const double e = st.ep.norm();
    r.worst_error = std::max(r.worst_error, e);
    solve_us[k] = static_cast<float>(st.solve_us);
    err[k] = static_cast<float>(e);
    if (!go_on) {
      ++k;
      break;
    }
    if ((k + 1) % block == 0) {
      r.rss_blocks.push_back(rss_kib());
      if (progress)
        progress(k + 1, r.rss_blocks.back(), window_median(solve_us, k + 1 - block, block),
                 r.violations, r.fallbacks);
    }
  }
  r.steps = k;
  r.rss_end = rss_kib();
  r.window = std::min<long long>(100000, std::max<long long>(k / 10, 1));
  if (k >= r.window) {
    r.first_solve_median = window_median(solve_us, 0, r.window);
    r.last_solve_median = window_median(solve_us, k - r.window, r.window);
    r.first_error_median = window_median(err, 0, r.window);
    r.last_error_median = window_median(err, k - r.window, r.window);
  }
  return r;
}

}  // namespace hmpc
