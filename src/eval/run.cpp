#include "hmpc/eval/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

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

RunResult run_closed_loop(const RobotModel& model, const TaskSpec& task, const RunOptions& opt) {
  const int steps = run_step_count(task, opt);
  const int nv = model.nv();
  const double dt = opt.settings.dt;
  ClosedLoop loop(model, task, opt);
  const Plant& plant = loop.plant();
  const TaskReference& reference = loop.reference();
  const LoopStep& st = loop.last();

  RunResult result;
  RunSummary& s = result.summary;
  s.robot = model.name();
  s.task = task.name;
  s.task_speed = task.speed;
  s.controller = runner_name(opt);
  s.preset = to_string(opt.settings.preset);
  s.hierarchy_mode = to_string(opt.settings.hierarchy.mode);
  s.priority_mode = to_string(opt.settings.hierarchy.priority);
  s.dof = nv;
  s.dt = dt;
  s.limits = model.limits();
  s.controller_limits = loop.controller_limits();
  s.plant = to_string(plant.kind());
  s.servo = servo_name(plant.kind(), opt.servo);
  s.disturbances = opt.disturbances;
  s.controller_informed = opt.inform_controller;
  s.effort_limit = plant.effort_limit();
  if (loop.oracle_info()) s.oracle = *loop.oracle_info();
  const bool torques = plant.has_dynamics();
  RunLog& log = result.log;
  log.columns = log_columns(nv, torques);
  log.data = Matrix::Zero(steps, static_cast<Eigen::Index>(log.columns.size()));

  Vector prev_qddot = Vector::Zero(nv);
  std::vector<double> e_pos[4], e_rot[4], solve_us;
  std::array<std::vector<double>, 6> stage_us;  // in the order of kStageNames
  for (auto& v : stage_us) v.reserve(steps);
  for (auto& v : e_pos) v.reserve(steps);
  for (auto& v : e_rot) v.reserve(steps);
  solve_us.reserve(steps);
  bool within_tolerance = true;
  const auto& L = model.limits();
  const double tol = opt.violation_tolerance;

  // Per-phase errors and the carried object.
  const std::size_t nph = task.phases.size();
  std::vector<std::array<std::vector<double>, 4>> ph_pos(nph), ph_rot(nph);
  for (std::size_t i = 0; i < nph; ++i) {
    const double window =
        task.phases[i].t_end - task.phases[i].t_begin + (i + 1 == nph ? opt.settle_time : 0.0);
    const auto n = static_cast<std::size_t>(std::max(0.0, window / dt)) + 2;
    for (auto& v : ph_pos[i]) v.reserve(n);
    for (auto& v : ph_rot[i]) v.reserve(n);
  }
  s.phases.resize(nph);
  for (std::size_t i = 0; i < nph; ++i) {
    s.phases[i].name = task.phases[i].name;
    s.phases[i].t_begin = task.phases[i].t_begin;
    s.phases[i].t_end = task.phases[i].t_end;
    s.phases[i].gripper_event = task.phases[i].gripper_event;
  }
  std::vector<char> phase_ok(nph, 1);
  std::size_t next_event = 0;  // first phase whose end has not been reached
  bool held = false;
  Matrix3 R_grasp_T = Matrix3::Identity();  // R_ee^T at the grasp: object = ee * this
  int last_phase = 0;

  // The reference's start, to tell a task that moves from one that holds.
  TaskSample ref0;
  reference.sample(0.0, ref0);
  bool reference_moves = false;

  int k = 0;
  for (; k < steps; ++k) {
    if (opt.stop != nullptr && opt.stop->load(std::memory_order_relaxed) != 0) {
      s.interrupted = true;
      break;
    }
    const bool go_on = loop.step();
    const double t = st.t;
    const ControlOutput& out = st.out;
    const TaskSample& ref = st.ref;
    const Vector3& ep = st.ep;
    const Vector3& eo = st.eo;
    if (!reference_moves)
      reference_moves =
          (ref.p - ref0.p).norm() > opt.completion_position_tolerance ||
          log3(ref.R * ref0.R.transpose()).norm() > opt.completion_orientation_tolerance;
    const double us = st.solve_us;
    if (out.status == ControlStatus::RejectedState) break;
    if (out.status == ControlStatus::Fallback) {
      ++s.fallbacks;
      ++s.fallback_reasons[static_cast<int>(out.reason)];
    }
    s.qp_iterations_max = std::max(s.qp_iterations_max, out.qp_iterations);

    // Limits of the state at t and of the command applied over [t, t + dt].
    for (int j = 0; j < nv; ++j) {
      const double q = st.q[j], v = st.v[j], a = out.qddot[j];
      record_violation(std::max(q - L.q_max[j], L.q_min[j] - q), s.violations.position,
                       s.violations.worst_position, tol);
      record_violation(std::abs(v) - L.v_max[j], s.violations.velocity, s.violations.worst_velocity,
                       tol);
      record_violation(std::abs(a) - L.a_max[j], s.violations.acceleration,
                       s.violations.worst_acceleration, tol);
      s.peak_qdot = std::max(s.peak_qdot, std::abs(v));
      s.peak_qddot = std::max(s.peak_qddot, std::abs(a));
      if (k > 0) s.peak_jerk = std::max(s.peak_jerk, std::abs(a - prev_qddot[j]) / dt);
    }
    prev_qddot = out.qddot;

    // High-priority errors of the active phase decide completion.
    const auto& pr = task.phases[ref.phase].priorities;
    double hp2 = 0, ho2 = 0;
    for (int i = 0; i < 3; ++i) {
      if (pr.high[i]) hp2 += ep[i] * ep[i];
      if (pr.high[3 + i]) ho2 += eo[i] * eo[i];
    }
    const bool phase_in_tol = std::sqrt(hp2) <= opt.completion_position_tolerance &&
                              std::sqrt(ho2) <= opt.completion_orientation_tolerance;
    if (!phase_in_tol) within_tolerance = false;

    const auto pi = static_cast<std::size_t>(ref.phase);
    last_phase = ref.phase;
    PhaseSummary& ps = s.phases[pi];
    ++ps.steps;
    ps.max_high_position_error = std::max(ps.max_high_position_error, std::sqrt(hp2));
    ps.max_high_orientation_error = std::max(ps.max_high_orientation_error, std::sqrt(ho2));
    if (!phase_in_tol && phase_ok[pi]) {
      phase_ok[pi] = 0;
      ps.first_violation_t = t;
    }
    for (int i = 0; i < 3; ++i) {
      ph_pos[pi][i].push_back(ep[i]);
      ph_rot[pi][i].push_back(eo[i]);
    }
    ph_pos[pi][3].push_back(ep.norm());
    ph_rot[pi][3].push_back(eo.norm());

    // Carried object: tilt of the state at t while held, then the events
    // of every phase that has ended by t (a release at t still counts t).
    double tilt = 0.0;
    const bool held_now = held;
    if (held) {
      const Vector3 up = (st.R * R_grasp_T).col(2);
      tilt = std::atan2(up.cross(Vector3::UnitZ()).norm(), up.z());
      s.max_tilt = std::max(s.max_tilt, tilt);
      ++s.held_steps;
    }
    while (next_event < nph && t >= task.phases[next_event].t_end - 1e-9) {
      const TaskPhase& ph = task.phases[next_event];
      if (!ph.gripper_event.empty()) {
        double eo2 = 0;
        for (int i = 0; i < 3; ++i)
          if (ph.priorities.high[3 + i]) eo2 += eo[i] * eo[i];
        s.gripper_events.push_back({ph.name, ph.gripper_event, t, ep.norm(), std::sqrt(eo2)});
        if (ph.gripper_event == "close") {
          if (std::isnan(s.grasp_position_error)) s.grasp_position_error = ep.norm();
          held = true;
          R_grasp_T = st.R.transpose();
        } else {
          s.place_position_error = ep.norm();
          held = false;
        }
      }
      ++next_event;
    }

    for (int i = 0; i < 3; ++i) {
      e_pos[i].push_back(ep[i]);
      e_rot[i].push_back(eo[i]);
    }
    e_pos[3].push_back(ep.norm());
    e_rot[3].push_back(eo.norm());
    solve_us.push_back(us);
    const StepTimings& tm = out.timings;
    for (const auto& [i, x] :
         {std::pair{0, tm.nominal}, std::pair{1, tm.linearisation}, std::pair{2, tm.priority},
          std::pair{3, tm.low_level}, std::pair{4, tm.command}, std::pair{5, tm.planning}})
      stage_us[i].push_back(x);

    auto row = log.data.row(k);
    int c = 0;
    row[c++] = t;
    row[c++] = ref.phase;
    for (int j = 0; j < nv; ++j) row[c++] = st.q[j];
    for (int j = 0; j < nv; ++j) row[c++] = st.v[j];
    for (int j = 0; j < nv; ++j) row[c++] = out.qddot[j];
    const Vector3 rv = log3(st.R), rvref = log3(ref.R);
    const std::array<const Vector3*, 6> blocks = {&st.p, &ref.p, &rv, &rvref, &ep, &eo};
    for (const Vector3* x : blocks)
      for (int i = 0; i < 3; ++i) row[c++] = (*x)[i];
    row[c++] = us;
    row[c++] =
        static_cast<double>(static_cast<int>(out.status) * 100 + static_cast<int>(out.reason));
    row[c++] = held_now ? 1.0 : 0.0;
    row[c++] = tilt;
    if (torques)
      for (int j = 0; j < nv; ++j) row[c++] = st.tau[j];
    s.torque_max_ratio = std::max(s.torque_max_ratio, st.torque_ratio);
    s.torque_max_demanded_ratio = std::max(s.torque_max_demanded_ratio, st.demanded_torque_ratio);
    if (opt.observer) opt.observer(st);
    if (!go_on) {
      s.plant_diverged = st.plant_status == PlantStatus::Diverged;
      ++k;
      break;
    }
  }
  s.torque_saturated_steps = plant.saturated_steps();
  s.torque_clamps = plant.clamp_count();
  log.steps = k;
  s.steps = k;
  s.ran_to_end = (k == steps);
  // Errors read small when nothing happened (a command always the braking
  // fallback, an arm so large that the reference is lost in its rounding):
  // such a run did not complete.
  const bool all_fallbacks = k > 0 && s.fallbacks == k;
  const bool stood_still = reference_moves && !(s.peak_qdot > 0);
  s.completed = s.ran_to_end && within_tolerance && !all_fallbacks && !stood_still;
  for (int i = 0; i < 4; ++i) {
    s.position_error[i] = compute_stats(e_pos[i]);
    s.orientation_error[i] = compute_stats(e_rot[i]);
  }
  s.solve_time_us = compute_stats(solve_us);
  for (std::size_t i = 0; i < stage_us.size(); ++i) s.stage_time_us[i] = compute_stats(stage_us[i]);
  // A phase completed when all of its steps ran (the loop went past it) and
  // stayed in tolerance.
  s.all_phases_completed = nph > 0;
  for (std::size_t i = 0; i < nph; ++i) {
    PhaseSummary& ps = s.phases[i];
    const bool ran_through = s.ran_to_end || static_cast<std::size_t>(last_phase) > i;
    ps.completed = ran_through && phase_ok[i];
    for (int a = 0; a < 4; ++a) {
      ps.position_error[a] = compute_stats(ph_pos[i][a]);
      ps.orientation_error[a] = compute_stats(ph_rot[i][a]);
    }
    if (!ps.completed && s.all_phases_completed) {
      s.all_phases_completed = false;
      s.failed_phase = ps.name;
    }
  }
  return result;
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
