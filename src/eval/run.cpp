#include "hmpc/eval/run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "hmpc/control/safety.hpp"
#include "hmpc/planning/trajectory_optimizer.hpp"
#include "hmpc/robot/kinematics.hpp"

namespace hmpc {

std::vector<std::string> log_columns(int nv, bool torques) {
  std::vector<std::string> c = {"t", "phase"};
  for (const char* base : {"q_", "qd_", "qdd_"})
    for (int j = 0; j < nv; ++j) c.push_back(base + std::to_string(j));
  for (const char* base : {"p_", "pref_", "rv_", "rvref_", "ep_", "eo_"})
    for (const char* ax : {"x", "y", "z"}) c.push_back(std::string(base) + ax);
  c.push_back("solve_us");
  c.push_back("status");
  c.push_back("held");  // appended after the original columns: readers index by name
  c.push_back("tilt");
  if (torques)
    for (int j = 0; j < nv; ++j) c.push_back("tau_" + std::to_string(j));
  return c;
}

namespace {

/// What the controller is told (RunOptions::inform_controller): the plant's
/// delay, noise and stated servo error, each the larger of the settings'
/// and the plant's.
ControllerSettings informed(const ControllerSettings& s, const RunOptions& opt,
                            const Plant& plant) {
  ControllerSettings r = s;
  if (!opt.inform_controller) return r;
  const PlantOptions& d = opt.disturbances;
  r.arm.command_delay = r.arm.command_delay || d.command_delay;
  r.arm.position_noise = std::max(r.arm.position_noise, d.position_noise);
  r.arm.velocity_noise = std::max(r.arm.velocity_noise, d.velocity_noise);
  r.arm.servo_position_error = std::max(r.arm.servo_position_error, plant.stated_position_error());
  r.arm.servo_velocity_error = std::max(r.arm.servo_velocity_error, plant.stated_velocity_error());
  return r;
}

}  // namespace

TaskReference home_anchored_reference(const RobotModel& model, const TaskSpec& task) {
  KinematicsData kin(model);
  compute_kinematics(model, kin, model.home(), Vector::Zero(model.nv()));
  return TaskReference(task, kin.p, kin.R);
}

ClosedLoop::ClosedLoop(const RobotModel& model, const TaskSpec& task, const RunOptions& opt)
    : model_(model),
      settings_(opt.settings),
      kin_(model),
      reference_(home_anchored_reference(model, task)) {
  opt.validate();
  plant_ = make_plant(opt.plant, model, settings_.dt, opt.disturbances, opt.servo);
  settings_ = informed(opt.settings, opt, *plant_);
  settings_.validate();
  controller_limits_ = hmpc::controller_limits(model.limits(), settings_);
  if (opt.replay_oracle) {
    PlanSettings os = opt.oracle;
    os.position_scale = opt.completion_position_tolerance;
    os.orientation_scale = opt.completion_orientation_tolerance;
    TrajectoryPlan plan = plan_oracle(model, reference_, controller_limits_, settings_.dt,
                                      run_step_count(task, opt), os, opt.stop);
    oracle_ = plan.info;
    controller_ = make_oracle_controller(std::move(plan), settings_);
  } else {
    controller_ = opt.solver_factory
                      ? make_controller(opt.controller, model, settings_, opt.solver_factory)
                      : make_controller(opt.controller, model, settings_, opt.backend);
  }
  const int nv = model.nv();
  for (Vector* x : {&step_.q, &step_.v, &step_.measured_q, &step_.measured_v, &step_.tau})
    *x = Vector::Zero(nv);
  step_.out.qddot = Vector::Zero(nv);
}

bool ClosedLoop::step() noexcept {
  LoopStep& r = step_;
  Plant& plant = *plant_;
  r.k = k_;
  r.t = k_ * settings_.dt;
  r.q = plant.q();
  r.v = plant.v();
  r.measured_q = plant.measured_q();
  r.measured_v = plant.measured_v();
  compute_pose(model_, kin_, r.q);
  r.p = kin_.p;
  r.R = kin_.R;
  reference_.sample(r.t, r.ref);
  r.ep = (r.p - r.ref.p).cwiseAbs();
  r.eo = log3(r.R * r.ref.R.transpose()).cwiseAbs();
  const auto t0 = std::chrono::steady_clock::now();
  controller_->step(r.t, r.measured_q, r.measured_v, reference_, r.out);
  const auto t1 = std::chrono::steady_clock::now();
  r.solve_us = std::chrono::duration<double, std::micro>(t1 - t0).count();
  ++k_;
  if (r.out.status == ControlStatus::RejectedState) {
    r.plant_status = PlantStatus::Ok;
    r.tau.setZero();
    r.torque_ratio = r.demanded_torque_ratio = 0;
    return false;
  }
  r.plant_status = plant.step(r.out.qddot);
  r.tau = plant.torque();
  r.torque_ratio = plant.torque_ratio();
  r.demanded_torque_ratio = plant.demanded_torque_ratio();
  return r.plant_status != PlantStatus::Diverged;
}

namespace {

void record_violation(double excess, int& count, double& worst, double tol) {
  if (excess > tol) {
    ++count;
    worst = std::max(worst, excess);
  }
}

}  // namespace

void RunOptions::validate() const {
  settings.validate();
  disturbances.validate();
  servo.validate();
  if (plant == PlantKind::Kinematic && servo.profile != ServoProfile::Ideal)
    throw std::invalid_argument(
        "servo.profile: the kinematic plant has no joint servo; the module servo needs the mujoco "
        "plant");
  const auto need = [](bool ok, const std::string& field, const std::string& what, double x) {
    if (!ok) throw std::invalid_argument(field + ": must be " + what + ", got " + number_text(x));
  };
  need(std::isfinite(settle_time) && settle_time >= 0, "settle_time", "finite and >= 0 s",
       settle_time);
  need(std::isfinite(completion_position_tolerance) && completion_position_tolerance > 0,
       "completion_position_tolerance", "finite and > 0 m", completion_position_tolerance);
  need(std::isfinite(completion_orientation_tolerance) && completion_orientation_tolerance > 0,
       "completion_orientation_tolerance", "finite and > 0 rad", completion_orientation_tolerance);
  need(std::isfinite(violation_tolerance) && violation_tolerance >= 0, "violation_tolerance",
       "finite and >= 0", violation_tolerance);
  oracle.validate();
  if (replay_oracle) {
    const PlantOptions& d = disturbances;
    if (plant != PlantKind::Kinematic || d.command_delay || d.position_noise > 0 ||
        d.velocity_noise > 0 || d.model_error > 0 || d.payload > 0)
      throw std::invalid_argument(
          "controller: the oracle plans on the kinematic plant without delay, noise, model "
          "error or payload (it replays its plan open loop)");
  }
}

void set_runner(RunOptions& options, const std::string& name) {
  if (name == "oracle") {
    options.replay_oracle = true;
    return;
  }
  try {
    options.controller = controller_kind_from_string(name);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("unknown controller '" + name +
                                "' (expected hmpc, mpc, hqp or oracle)");
  }
  options.replay_oracle = false;
}

std::string runner_name(const RunOptions& options) {
  return options.replay_oracle ? "oracle" : to_string(options.controller);
}

int run_step_count(const TaskSpec& task, const RunOptions& opt) {
  opt.validate();
  const double dt = opt.settings.dt;
  const double total = task.duration() + opt.settle_time;
  const double steps = std::ceil(total / dt - 1e-9) + 1;
  if (!(steps <= static_cast<double>(kMaxRunSteps))) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "the task lasts %g s%s: %.15g control steps of %g s, more than the limit of %lld "
                  "per run",
                  task.duration(), opt.settle_time > 0 ? " with the settle time" : "", steps, dt,
                  kMaxRunSteps);
    throw InputError(task.source.string(), "duration", msg);
  }
  return static_cast<int>(steps);
}

void check_run(const RobotModel& model, const TaskSpec& task, const RunOptions& opt) {
  run_step_count(task, opt);
  if (opt.replay_oracle) {
    // Planning is the run's work, not a check: the loop is built around a
    // controller instead, which checks the settings, plant and limits.
    RunOptions o = opt;
    o.replay_oracle = false;
    const ClosedLoop loop(model, task, o);
    PlanSettings os = opt.oracle;  // as ClosedLoop plans it
    os.position_scale = opt.completion_position_tolerance;
    os.orientation_scale = opt.completion_orientation_tolerance;
    try {
      check_plan(model, loop.controller_limits(), loop.dt(), run_step_count(task, opt), os);
    } catch (const std::invalid_argument& e) {
      // The optimiser's "plan: ..." is the oracle's plan here.
      const std::string m = e.what();
      throw std::invalid_argument("oracle: " + (m.rfind("plan: ", 0) == 0 ? m.substr(6) : m));
    }
    return;
  }
  const ClosedLoop loop(model, task, opt);
}

namespace {

/// What a run records, step by step, into its RunResult: the summary's
/// header (robot, task, controller, plant, limits), per step the limits'
/// violations and peaks, the errors overall and per phase, the carried
/// object and the gripper events, the stage times and the log row; at the
/// end the statistics and the completion. Buffers are sized for `steps`.
class RunRecorder {
 public:
  RunRecorder(const RobotModel& model, const TaskSpec& task, const RunOptions& opt,
              const ClosedLoop& loop, int steps)
      : task_(task),
        opt_(opt),
        L_(model.limits()),
        nv_(model.nv()),
        dt_(opt.settings.dt),
        torques_(loop.plant().has_dynamics()),
        nph_(task.phases.size()) {
    write_header(model, loop);
    RunLog& log = result_.log;
    log.columns = log_columns(nv_, torques_);
    log.data = Matrix::Zero(steps, static_cast<Eigen::Index>(log.columns.size()));
    prev_qddot_ = Vector::Zero(nv_);
    for (auto& v : stage_us_) v.reserve(steps);
    for (auto& v : e_pos_) v.reserve(steps);
    for (auto& v : e_rot_) v.reserve(steps);
    solve_us_.reserve(steps);
    init_phases();
    loop.reference().sample(0.0, ref0_);
  }

  /// Step k's state, command and errors (`st`, after ClosedLoop::step).
  /// Returns false when the controller rejected the state (nothing recorded).
  bool record(int k, const LoopStep& st) {
    const ControlOutput& out = st.out;
    const TaskSample& ref = st.ref;
    RunSummary& s = result_.summary;
    if (!reference_moves_)
      reference_moves_ =
          (ref.p - ref0_.p).norm() > opt_.completion_position_tolerance ||
          log3(ref.R * ref0_.R.transpose()).norm() > opt_.completion_orientation_tolerance;
    if (out.status == ControlStatus::RejectedState) return false;
    if (out.status == ControlStatus::Fallback) {
      ++s.fallbacks;
      ++s.fallback_reasons[static_cast<int>(out.reason)];
    }
    s.deadline_misses += out.deadline_miss;
    s.degraded_skipped_low_level += out.deadline == DeadlineAction::SkippedLowLevel;
    s.degraded_last_plan += out.deadline == DeadlineAction::LastPlan;
    s.planner_deferred += out.planner_deferred;
    s.qp_iterations_max = std::max(s.qp_iterations_max, out.qp_iterations);
    record_limits(k, st);
    record_phase(st);
    double tilt = 0.0;
    const bool held_now = record_object(st, tilt);
    for (int i = 0; i < 3; ++i) {
      e_pos_[i].push_back(st.ep[i]);
      e_rot_[i].push_back(st.eo[i]);
    }
    e_pos_[3].push_back(st.ep.norm());
    e_rot_[3].push_back(st.eo.norm());
    solve_us_.push_back(st.solve_us);
    const StepTimings& tm = out.timings;
    for (const auto& [i, x] :
         {std::pair{0, tm.nominal}, std::pair{1, tm.linearisation}, std::pair{2, tm.priority},
          std::pair{3, tm.low_level}, std::pair{4, tm.command}, std::pair{5, tm.planning}})
      stage_us_[i].push_back(x);
    write_row(k, st, held_now, tilt);
    s.torque_max_ratio = std::max(s.torque_max_ratio, st.torque_ratio);
    s.torque_max_demanded_ratio = std::max(s.torque_max_demanded_ratio, st.demanded_torque_ratio);
    return true;
  }

  /// The run ended after `k` recorded steps of `steps`.
  RunResult finish(int k, int steps, const Plant& plant) {
    RunSummary& s = result_.summary;
    s.torque_saturated_steps = plant.saturated_steps();
    s.torque_clamps = plant.clamp_count();
    result_.log.steps = k;
    s.steps = k;
    s.ran_to_end = (k == steps);
    // Errors read small when nothing happened (a command always the braking
    // fallback, an arm so large that the reference is lost in its rounding):
    // such a run did not complete.
    const bool all_fallbacks = k > 0 && s.fallbacks == k;
    const bool stood_still = reference_moves_ && !(s.peak_qdot > 0);
    s.completed = s.ran_to_end && within_tolerance_ && !all_fallbacks && !stood_still;
    for (int i = 0; i < 4; ++i) {
      s.position_error[i] = compute_stats(e_pos_[i]);
      s.orientation_error[i] = compute_stats(e_rot_[i]);
    }
    s.solve_time_us = compute_stats(solve_us_);
    for (std::size_t i = 0; i < stage_us_.size(); ++i)
      s.stage_time_us[i] = compute_stats(stage_us_[i]);
    // A phase completed when all of its steps ran (the loop went past it) and
    // stayed in tolerance.
    s.all_phases_completed = nph_ > 0;
    for (std::size_t i = 0; i < nph_; ++i) {
      PhaseSummary& ps = s.phases[i];
      const bool ran_through = s.ran_to_end || static_cast<std::size_t>(last_phase_) > i;
      ps.completed = ran_through && phase_ok_[i];
      for (int a = 0; a < 4; ++a) {
        ps.position_error[a] = compute_stats(ph_pos_[i][a]);
        ps.orientation_error[a] = compute_stats(ph_rot_[i][a]);
      }
      if (!ps.completed && s.all_phases_completed) {
        s.all_phases_completed = false;
        s.failed_phase = ps.name;
      }
    }
    return std::move(result_);
  }

  RunSummary& summary() { return result_.summary; }

 private:
  void write_header(const RobotModel& model, const ClosedLoop& loop) {
    RunSummary& s = result_.summary;
    s.robot = model.name();
    s.task = task_.name;
    s.task_speed = task_.speed;
    s.controller = runner_name(opt_);
    s.preset = to_string(opt_.settings.preset);
    s.hierarchy_mode = to_string(opt_.settings.hierarchy.mode);
    s.priority_mode = to_string(opt_.settings.hierarchy.priority);
    s.dof = nv_;
    s.dt = dt_;
    s.limits = model.limits();
    s.controller_limits = loop.controller_limits();
    s.deadline_budget = loop.settings().deadline.budget * dt_;
    s.plant = to_string(loop.plant().kind());
    s.servo = servo_name(loop.plant().kind(), opt_.servo);
    s.disturbances = opt_.disturbances;
    s.controller_informed = opt_.inform_controller;
    s.effort_limit = loop.plant().effort_limit();
    if (loop.oracle_info()) s.oracle = *loop.oracle_info();
  }

  void init_phases() {
    RunSummary& s = result_.summary;
    ph_pos_.resize(nph_);
    ph_rot_.resize(nph_);
    for (std::size_t i = 0; i < nph_; ++i) {
      const double window = task_.phases[i].t_end - task_.phases[i].t_begin +
                            (i + 1 == nph_ ? opt_.settle_time : 0.0);
      const auto n = static_cast<std::size_t>(std::max(0.0, window / dt_)) + 2;
      for (auto& v : ph_pos_[i]) v.reserve(n);
      for (auto& v : ph_rot_[i]) v.reserve(n);
    }
    s.phases.resize(nph_);
    for (std::size_t i = 0; i < nph_; ++i) {
      s.phases[i].name = task_.phases[i].name;
      s.phases[i].t_begin = task_.phases[i].t_begin;
      s.phases[i].t_end = task_.phases[i].t_end;
      s.phases[i].gripper_event = task_.phases[i].gripper_event;
    }
    phase_ok_.assign(nph_, 1);
  }

  // Limits of the state at t and of the command applied over [t, t + dt].
  void record_limits(int k, const LoopStep& st) {
    RunSummary& s = result_.summary;
    const double tol = opt_.violation_tolerance;
    for (int j = 0; j < nv_; ++j) {
      const double q = st.q[j], v = st.v[j], a = st.out.qddot[j];
      record_violation(std::max(q - L_.q_max[j], L_.q_min[j] - q), s.violations.position,
                       s.violations.worst_position, tol);
      record_violation(std::abs(v) - L_.v_max[j], s.violations.velocity,
                       s.violations.worst_velocity, tol);
      record_violation(std::abs(a) - L_.a_max[j], s.violations.acceleration,
                       s.violations.worst_acceleration, tol);
      s.peak_qdot = std::max(s.peak_qdot, std::abs(v));
      s.peak_qddot = std::max(s.peak_qddot, std::abs(a));
      if (k > 0) s.peak_jerk = std::max(s.peak_jerk, std::abs(a - prev_qddot_[j]) / dt_);
    }
    prev_qddot_ = st.out.qddot;
  }

  // High-priority errors of the active phase decide completion.
  void record_phase(const LoopStep& st) {
    const Vector3& ep = st.ep;
    const Vector3& eo = st.eo;
    const auto& pr = task_.phases[st.ref.phase].priorities;
    double hp2 = 0, ho2 = 0;
    for (int i = 0; i < 3; ++i) {
      if (pr.high[i]) hp2 += ep[i] * ep[i];
      if (pr.high[3 + i]) ho2 += eo[i] * eo[i];
    }
    const bool phase_in_tol = std::sqrt(hp2) <= opt_.completion_position_tolerance &&
                              std::sqrt(ho2) <= opt_.completion_orientation_tolerance;
    if (!phase_in_tol) within_tolerance_ = false;
    const auto pi = static_cast<std::size_t>(st.ref.phase);
    last_phase_ = st.ref.phase;
    PhaseSummary& ps = result_.summary.phases[pi];
    ++ps.steps;
    ps.max_high_position_error = std::max(ps.max_high_position_error, std::sqrt(hp2));
    ps.max_high_orientation_error = std::max(ps.max_high_orientation_error, std::sqrt(ho2));
    if (!phase_in_tol && phase_ok_[pi]) {
      phase_ok_[pi] = 0;
      ps.first_violation_t = st.t;
    }
    for (int i = 0; i < 3; ++i) {
      ph_pos_[pi][i].push_back(ep[i]);
      ph_rot_[pi][i].push_back(eo[i]);
    }
    ph_pos_[pi][3].push_back(ep.norm());
    ph_rot_[pi][3].push_back(eo.norm());
  }

  // Carried object: tilt of the state at t while held (into `tilt`), then
  // the events of every phase that has ended by t (a release at t still
  // counts t). Returns whether the object was held at t.
  bool record_object(const LoopStep& st, double& tilt) {
    RunSummary& s = result_.summary;
    const Vector3& ep = st.ep;
    const Vector3& eo = st.eo;
    const bool held_now = held_;
    if (held_) {
      const Vector3 up = (st.R * R_grasp_T_).col(2);
      tilt = std::atan2(up.cross(Vector3::UnitZ()).norm(), up.z());
      s.max_tilt = std::max(s.max_tilt, tilt);
      ++s.held_steps;
    }
    while (next_event_ < nph_ && st.t >= task_.phases[next_event_].t_end - 1e-9) {
      const TaskPhase& ph = task_.phases[next_event_];
      if (!ph.gripper_event.empty()) {
        double eo2 = 0;
        for (int i = 0; i < 3; ++i)
          if (ph.priorities.high[3 + i]) eo2 += eo[i] * eo[i];
        s.gripper_events.push_back({ph.name, ph.gripper_event, st.t, ep.norm(), std::sqrt(eo2)});
        if (ph.gripper_event == "close") {
          if (std::isnan(s.grasp_position_error)) s.grasp_position_error = ep.norm();
          held_ = true;
          R_grasp_T_ = st.R.transpose();
        } else {
          s.place_position_error = ep.norm();
          held_ = false;
        }
      }
      ++next_event_;
    }
    return held_now;
  }

  void write_row(int k, const LoopStep& st, bool held_now, double tilt) {
    const ControlOutput& out = st.out;
    auto row = result_.log.data.row(k);
    int c = 0;
    row[c++] = st.t;
    row[c++] = st.ref.phase;
    for (int j = 0; j < nv_; ++j) row[c++] = st.q[j];
    for (int j = 0; j < nv_; ++j) row[c++] = st.v[j];
    for (int j = 0; j < nv_; ++j) row[c++] = out.qddot[j];
    const Vector3 rv = log3(st.R), rvref = log3(st.ref.R);
    const std::array<const Vector3*, 6> blocks = {&st.p, &st.ref.p, &rv, &rvref, &st.ep, &st.eo};
    for (const Vector3* x : blocks)
      for (int i = 0; i < 3; ++i) row[c++] = (*x)[i];
    row[c++] = st.solve_us;
    // 100 x status + the fallback's reason (a degraded step's DeadlineAction).
    const int sub = out.status == ControlStatus::Degraded ? static_cast<int>(out.deadline)
                                                          : static_cast<int>(out.reason);
    row[c++] = static_cast<double>(static_cast<int>(out.status) * 100 + sub);
    row[c++] = held_now ? 1.0 : 0.0;
    row[c++] = tilt;
    if (torques_)
      for (int j = 0; j < nv_; ++j) row[c++] = st.tau[j];
  }

  const TaskSpec& task_;
  const RunOptions& opt_;
  const JointLimits& L_;
  const int nv_;
  const double dt_;
  const bool torques_;
  const std::size_t nph_;
  RunResult result_;
  Vector prev_qddot_;
  std::vector<double> e_pos_[4], e_rot_[4], solve_us_;
  std::array<std::vector<double>, 6> stage_us_;  // in the order of kStageNames
  bool within_tolerance_ = true;
  std::vector<std::array<std::vector<double>, 4>> ph_pos_, ph_rot_;
  std::vector<char> phase_ok_;
  std::size_t next_event_ = 0;  // first phase whose end has not been reached
  bool held_ = false;
  Matrix3 R_grasp_T_ = Matrix3::Identity();  // R_ee^T at the grasp: object = ee * this
  int last_phase_ = 0;
  TaskSample ref0_;  // the reference's start, to tell a task that moves from one that holds
  bool reference_moves_ = false;
};

}  // namespace

RunResult run_closed_loop(const RobotModel& model, const TaskSpec& task, const RunOptions& opt) {
  const int steps = run_step_count(task, opt);
  ClosedLoop loop(model, task, opt);
  const LoopStep& st = loop.last();
  RunRecorder rec(model, task, opt, loop, steps);
  int k = 0;
  for (; k < steps; ++k) {
    if (opt.stop != nullptr && opt.stop->load(std::memory_order_relaxed) != 0) {
      rec.summary().interrupted = true;
      break;
    }
    const bool go_on = loop.step();
    if (!rec.record(k, st)) break;
    if (opt.observer) opt.observer(st);
    if (!go_on) {
      rec.summary().plant_diverged = st.plant_status == PlantStatus::Diverged;
      ++k;
      break;
    }
  }
  return rec.finish(k, steps, loop.plant());
}

RunDiagnosis diagnose_run(const RobotModel& model, const RunResult& run, double lost_threshold) {
  const RunLog& log = run.log;
  const int nv = model.nv();
  auto column = [&log](const char* name) {
    for (size_t c = 0; c < log.columns.size(); ++c)
      if (log.columns[c] == name) return static_cast<int>(c);
    throw std::invalid_argument(std::string("diagnose_run: the log has no column ") + name);
  };
  const int ct = column("t"), cq = column("q_0"), cv = column("qd_0"), ca = column("qdd_0"),
            ce = column("ep_x");
  const JointLimits& L = model.limits();
  const double dt = run.summary.dt, a_jump = L.a_max.maxCoeff();
  KinematicsData kin(model);
  Vector q(nv), v(nv), lb(nv), ub(nv);
  RunDiagnosis d;
  d.sigma_min = std::numeric_limits<double>::infinity();
  double sum = 0;
  long n = 0;
  int worst_k = 0;
  for (int k = 0; k < log.steps; ++k) {
    for (int j = 0; j < nv; ++j) {
      q[j] = log.data(k, cq + j);
      v[j] = log.data(k, cv + j);
    }
    const double e = log.data.row(k).segment(ce, 3).norm();
    compute_pose_jacobian(model, kin, q);
    const double s = smallest_singular_value(kin.J, 0, 3);
    if (s < d.sigma_min) {
      d.sigma_min = s;
      d.sigma_min_t = log.data(k, ct);
    }
    if (d.lost_step < 0 && e > lost_threshold) {
      d.lost_step = k;
      d.lost_t = log.data(k, ct);
      d.lost_sigma_min = s;
    }
    if (e > d.worst_error) {
      d.worst_error = e;
      worst_k = k;
    }
    if (k == 0) continue;
    viable_acceleration_bounds(L, dt, q, v, lb, ub);
    for (int j = 0; j < nv; ++j) {
      const double prev = log.data(k - 1, ca + j), change = log.data(k, ca + j) - prev;
      sum += change * change / (dt * dt);
      ++n;
      if (!(std::abs(change) > a_jump)) continue;
      const bool forced = prev < lb[j] - 1e-9 || prev > ub[j] + 1e-9;
      (forced ? d.jumps_forced : d.jumps_free) += 1;
    }
  }
  d.rms_jerk = n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
  if (log.steps > 0) {
    d.worst_t = log.data(worst_k, ct);
    d.worst_limit_distance = std::numeric_limits<double>::infinity();
    for (int j = 0; j < nv; ++j) {
      const double qj = log.data(worst_k, cq + j);
      const double dist = std::min(L.q_max[j] - qj, qj - L.q_min[j]);
      if (dist < d.worst_limit_distance) {
        d.worst_limit_distance = dist;
        d.worst_limit_joint = j;
      }
    }
    d.end_error = log.data.row(log.steps - 1).segment(ce, 3).norm();
  } else {
    d.sigma_min = 0;
  }
  return d;
}

}  // namespace hmpc
