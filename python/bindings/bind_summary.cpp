/// \file bind_summary.cpp
/// hmpc._hmpc: a run's summary as typed, read-only records. Each record
/// mirrors one object of summary.json (src/io/run_files.cpp writes it): its
/// attributes are that object's keys, its values that object's values, and
/// as_dict() is the object as json.loads reads it from the file. The records
/// are made from the C++ RunSummary, not from its JSON text.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "bindings.hpp"
#include "hmpc/eval/run.hpp"
#include "summary_records.hpp"

namespace hmpc::python {
namespace {

using namespace record;

template <class T>
struct is_optional : std::false_type {};
template <class T>
struct is_optional<std::optional<T>> : std::true_type {};
template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

/// When as_dict() leaves a key out, as summary.json does.
enum class Omit {
  Never,
  IfNone,  ///< the value is None (an optional record)
  IfZero   ///< the value is 0 (a count the file lists only when nonzero)
};

template <class T>
class Record;

/// `v` as summary.json holds it: a number, bool or str; None for a
/// non-finite double or an empty optional (nlohmann::json writes null); a
/// list; a record as its dict.
template <class M>
nb::object plain(const M& v) {
  if constexpr (std::is_same_v<M, double>) {
    return std::isfinite(v) ? nb::cast(v) : nb::none();
  } else if constexpr (std::is_arithmetic_v<M> || std::is_same_v<M, std::string>) {
    return nb::cast(v);
  } else if constexpr (is_optional<M>::value) {
    return v ? plain(*v) : nb::none();
  } else if constexpr (is_vector<M>::value) {
    nb::list out;
    for (const auto& x : v) out.append(plain(x));
    return out;
  } else {
    return Record<M>::as_dict(v);
  }
}

/// A plain aggregate bound as a read-only record: attributes in the order
/// declared, as_dict() (keys sorted, as the file has them), copy, deepcopy,
/// pickle (through the attributes' values) and repr. No constructor.
template <class T>
class Record {
 public:
  Record(nb::module_& m, const char* name, const char* doc) : cls_(m, name, doc), name_(name) {}

  /// The member `key` (a bound record, or a value nanobind converts).
  template <class M>
  Record& field(const char* key, M T::*member, const char* doc, Omit omit = Omit::Never) {
    cls_.def_ro(key, member, doc);
    table().push_back({key, omit, [member](const T& o) { return plain(o.*member); },
                       [member](const T& o) { return nb::cast(o.*member, nb::rv_policy::copy); },
                       [member](T& o, nb::handle h) { o.*member = nb::cast<M>(h); }});
    return *this;
  }

  /// An element of an array member, named at run time (a stage, a reason).
  template <class E, std::size_t N>
  Record& element(const std::string& key, std::array<E, N> T::*member, std::size_t i,
                  const std::string& doc, Omit omit = Omit::Never) {
    cls_.def_prop_ro(
        key.c_str(), [member, i](const T& o) -> const E& { return (o.*member)[i]; }, doc.c_str());
    table().push_back(
        {key, omit, [member, i](const T& o) { return plain((o.*member)[i]); },
         [member, i](const T& o) { return nb::cast((o.*member)[i], nb::rv_policy::copy); },
         [member, i](T& o, nb::handle h) { (o.*member)[i] = nb::cast<E>(h); }});
    return *this;
  }

  /// The record as summary.json's object: {key: value}, keys sorted.
  static nb::dict as_dict(const T& o) {
    std::vector<const Field*> fields;
    for (const Field& f : table()) fields.push_back(&f);
    std::sort(fields.begin(), fields.end(),
              [](const Field* a, const Field* b) { return a->key < b->key; });
    nb::dict d;
    for (const Field* f : fields) {
      nb::object v = f->plain(o);
      if (f->omit == Omit::IfNone && v.is_none()) continue;
      if (f->omit == Omit::IfZero && nb::cast<long long>(v) == 0) continue;
      d[f->key.c_str()] = v;
    }
    return d;
  }

  /// The value of summary.json's `key` (as_dict()[key]); KeyError if the
  /// file would not have it.
  static nb::object item(const T& o, const std::string& key) {
    nb::dict d = as_dict(o);
    if (!d.contains(key.c_str())) throw nb::key_error(key.c_str());
    return d[key.c_str()];
  }

  nb::class_<T>& cls() { return cls_; }

  void finish() {
    cls_.def(
        "as_dict", [](const T& o) { return as_dict(o); },
        "This object as summary.json has it (json.loads of the file's text): a dict of its "
        "keys, records as dicts, non-finite numbers as None.");
    cls_.def("__copy__", [](const T& o) { return T(o); });
    cls_.def(
        "__deepcopy__", [](const T& o, nb::handle) { return T(o); }, nb::arg("memo"));
    cls_.def("__getstate__", [](const T& o) {
      nb::dict d;
      for (const Field& f : table()) d[f.key.c_str()] = f.value(o);
      return d;
    });
    cls_.def("__setstate__", [](T& o, const nb::dict& d) {
      new (&o) T();
      for (const Field& f : table())
        if (d.contains(f.key.c_str())) f.set(o, d[f.key.c_str()]);
    });
    const std::string name = name_;
    cls_.def("__repr__", [name](const T& o) {
      std::string s = name + "(";
      bool first = true;
      for (const Field& f : table()) {
        s += (first ? "" : ", ") + f.key + "=" + nb::cast<std::string>(nb::repr(f.value(o)));
        first = false;
      }
      return s + ")";
    });
  }

 private:
  struct Field {
    std::string key;
    Omit omit;
    std::function<nb::object(const T&)> plain;  ///< as summary.json holds it
    std::function<nb::object(const T&)> value;  ///< the attribute's value (a copy)
    std::function<void(T&, nb::handle)> set;
  };
  static std::vector<Field>& table() {
    static std::vector<Field> t;
    return t;
  }
  nb::class_<T> cls_;
  std::string name_;
};

AxisStats axes_of(const std::array<Stats, 4>& a) { return {a[0], a[1], a[2], a[3]}; }

std::vector<double> list_of(const Vector& v) { return {v.data(), v.data() + v.size()}; }

std::optional<double> finite_or_none(double x) {
  return std::isfinite(x) ? std::optional<double>(x) : std::nullopt;
}

}  // namespace

record::Summary record::summary_of(const RunSummary& s) {
  Summary r;
  r.robot = s.robot;
  r.dof = s.dof;
  r.controller = s.controller;
  r.preset = s.preset;
  r.hierarchy_mode = s.hierarchy_mode;
  r.priority_mode = s.priority_mode;
  r.task = s.task;
  r.task_speed = s.task_speed;
  r.completed = s.completed;
  r.ran_to_end = s.ran_to_end;
  r.steps = s.steps;
  r.dt = s.dt;
  r.position_error_m = axes_of(s.position_error);
  r.orientation_error_rad = axes_of(s.orientation_error);
  const LimitViolations& v = s.violations;
  r.joint_limit_violations = {
      v.position,
      v.velocity,
      v.acceleration,
      {v.worst_position, v.worst_velocity, v.worst_acceleration},
  };
  r.peak = {s.peak_qdot, s.peak_qddot, s.peak_jerk};
  r.solve_time_us = {s.solve_time_us.median, s.solve_time_us.p99, s.solve_time_us.p999,
                     s.solve_time_us.max};
  r.fallbacks = s.fallbacks;
  r.deadline_misses = s.deadline_misses;
  r.deadline = {s.deadline_budget,
                s.deadline_misses,
                {s.degraded_skipped_low_level, s.degraded_last_plan},
                s.planner_deferred};
  for (std::size_t i = 0; i < kStageNames.size(); ++i) {
    const Stats& st = s.stage_time_us[i];
    r.stage_time_us.stages[i] = {st.median, st.p99, st.p999, st.max};
  }
  for (std::size_t i = 0; i < s.fallback_reasons.size(); ++i)
    r.fallback_reasons.counts[i] = s.fallback_reasons[i];
  r.qp_iterations_max = s.qp_iterations_max;
  r.limits = {list_of(s.limits.q_min), list_of(s.limits.q_max), list_of(s.limits.v_max),
              list_of(s.limits.a_max)};
  r.controller_limits = {list_of(s.controller_limits.q_min), list_of(s.controller_limits.q_max),
                         list_of(s.controller_limits.v_max)};
  if (s.oracle) {
    const PlanInfo& o = *s.oracle;
    r.oracle = OraclePlanInfo{to_string(o.status), o.iterations,   o.accepted, o.qp_failures,
                              o.qp_inexact,        o.initial_cost, o.cost,     o.plan_seconds};
  }
  r.plant = s.plant;
  r.servo = s.servo;
  const PlantOptions& d = s.disturbances;
  r.disturbances = {d.command_delay, d.position_noise, d.velocity_noise,     d.model_error,
                    d.payload,       d.seed,           s.controller_informed};
  r.plant_diverged = s.plant_diverged;
  r.torque = {s.torque_max_ratio,
              s.torque_max_demanded_ratio,
              s.torque_saturated_steps,
              s.torque_clamps,
              {}};
  for (Eigen::Index i = 0; i < s.effort_limit.size(); ++i)
    r.torque.effort_limit_Nm.push_back(finite_or_none(s.effort_limit[i]));
  for (const PhaseSummary& p : s.phases)
    r.phases.push_back(
        {p.name, p.t_begin, p.t_end, p.gripper_event, p.steps, p.completed,
         p.max_high_position_error, p.max_high_orientation_error,
         p.first_violation_t < 0 ? std::nullopt : finite_or_none(p.first_violation_t),
         axes_of(p.position_error), axes_of(p.orientation_error)});
  r.all_phases_completed = s.all_phases_completed;
  if (!s.failed_phase.empty()) r.failed_phase = s.failed_phase;
  for (const GripperEventRecord& e : s.gripper_events)
    r.gripper_events.push_back({e.phase, e.event, e.t, e.position_error, e.orientation_error});
  r.grasp_position_error_m = finite_or_none(s.grasp_position_error);
  r.place_position_error_m = finite_or_none(s.place_position_error);
  r.object = {s.max_tilt, s.held_steps};
  return r;
}

namespace {

/// The per-step statistics, limit violations, peaks and times.
void bind_step_records(nb::module_& m) {
  Record<Stats> st(m, "Stats",
                   "Box-plot statistics of a per-step sample (summary.json's error blocks): "
                   "quantiles by linear interpolation between order statistics (numpy's "
                   "default); whiskers: the most extreme samples within 1.5 IQR of the "
                   "quartiles; outliers: the samples beyond them. Unit: the block's (m, rad).");
  st.field("median", &Stats::median, "50th percentile")
      .field("p25", &Stats::p25, "25th percentile (lower quartile)")
      .field("p75", &Stats::p75, "75th percentile (upper quartile)")
      .field("p95", &Stats::p95, "95th percentile")
      .field("max", &Stats::max, "largest sample")
      .field("rms", &Stats::rms, "root mean square")
      .field("whisker_low", &Stats::whisker_low, "smallest sample within 1.5 IQR of p25")
      .field("whisker_high", &Stats::whisker_high, "largest sample within 1.5 IQR of p75")
      .field("outliers", &Stats::outliers, "samples beyond the whiskers")
      .finish();

  Record<AxisStats>(m, "AxisStats",
                    "Per-step |error| per world axis and its norm, as Stats (m or rad).")
      .field("x", &AxisStats::x, "world x")
      .field("y", &AxisStats::y, "world y")
      .field("z", &AxisStats::z, "world z")
      .field("norm", &AxisStats::norm, "Euclidean norm of the three per step")
      .finish();

  Record<LimitExcess>(m, "LimitExcess",
                      "The largest excess over a joint limit (rad, rad/s, rad/s^2).")
      .field("position", &LimitExcess::position, "rad")
      .field("velocity", &LimitExcess::velocity, "rad/s")
      .field("acceleration", &LimitExcess::acceleration, "rad/s^2")
      .finish();

  Record<Violations>(m, "LimitViolations",
                     "Steps x joints beyond the robot's limits (by more than the run's "
                     "violation tolerance), and the worst excess.")
      .field("position", &Violations::position, "steps x joints beyond q_min / q_max")
      .field("velocity", &Violations::velocity, "steps x joints beyond v_max")
      .field("acceleration", &Violations::acceleration, "steps x joints beyond a_max")
      .field("worst_excess", &Violations::worst_excess, "LimitExcess")
      .finish();

  Record<Peaks>(m, "Peaks", "The largest |qdot|, |qddot|, |jerk| over joints and steps.")
      .field("qdot", &Peaks::qdot, "rad/s")
      .field("qddot", &Peaks::qddot, "rad/s^2")
      .field("jerk", &Peaks::jerk, "rad/s^3")
      .finish();

  Record<SolveTimeStats>(m, "SolveTimeStats", "Wall time of Controller::step per step, us.")
      .field("median", &SolveTimeStats::median, "us")
      .field("p99", &SolveTimeStats::p99, "us")
      .field("p999", &SolveTimeStats::p999, "us")
      .field("max", &SolveTimeStats::max, "us")
      .finish();

  Record<StageTimeStats>(m, "StageTimeStats", "Wall time of one stage of a step, us.")
      .field("median", &StageTimeStats::median, "us")
      .field("p99", &StageTimeStats::p99, "us")
      .field("p999", &StageTimeStats::p999, "us")
      .field("max", &StageTimeStats::max, "us")
      .finish();

  Record<DegradedCounts>(m, "DegradedCounts", "Steps degraded to keep the budget, by action.")
      .field("skipped_low_level", &DegradedCounts::skipped_low_level, "steps")
      .field("last_plan", &DegradedCounts::last_plan, "steps")
      .finish();

  Record<DeadlineSummary>(m, "DeadlineSummary", "The step's time budget and what kept it.")
      .field("budget_s", &DeadlineSummary::budget_s, "step_budget x dt, s; 0: none")
      .field("misses", &DeadlineSummary::misses, "steps longer than the budget")
      .field("degraded", &DeadlineSummary::degraded, "DegradedCounts")
      .field("planner_deferred", &DeadlineSummary::planner_deferred,
             "planner slices left for a later period")
      .finish();

  Record<StageTimes> stages(m, "StageTimes",
                            "Per-step wall time by stage of Controller::step (StepTimings).");
  for (std::size_t i = 0; i < kStageNames.size(); ++i)
    stages.element(kStageNames[i], &StageTimes::stages, i, "StageTimeStats");
  stages.finish();

  Record<FallbackReasonCounts> reasons(
      m, "FallbackReasonCounts",
      "Steps whose command was the braking fallback, by FallbackReason (0: none; "
      "summary.json lists the nonzero ones).");
  for (int r = 1; r < static_cast<int>(FallbackReason::Count); ++r)
    reasons.element(to_string(static_cast<FallbackReason>(r)), &FallbackReasonCounts::counts,
                    static_cast<std::size_t>(r), "steps", Omit::IfZero);
  reasons.finish();
}

/// The run's limits, oracle plan, disturbances and torques.
void bind_run_records(nb::module_& m) {
  Record<RunLimits>(m, "RunLimits",
                    "The robot's joint limits (size nv each; non-finite: unbounded, None in "
                    "as_dict()).")
      .field("q_min", &RunLimits::q_min, "rad")
      .field("q_max", &RunLimits::q_max, "rad")
      .field("v_max", &RunLimits::v_max, "rad/s")
      .field("a_max", &RunLimits::a_max, "rad/s^2")
      .finish();

  Record<ControllerLimits>(m, "ControllerLimits",
                           "The limits the controller kept the measured state in: the robot's "
                           "minus the safety margins (size nv each).")
      .field("q_min", &ControllerLimits::q_min, "rad")
      .field("q_max", &ControllerLimits::q_max, "rad")
      .field("v_max", &ControllerLimits::v_max, "rad/s")
      .finish();

  Record<OraclePlanInfo>(m, "PlanInfo", "How the oracle's plan was found (docs/oracle.md).")
      .field("status", &OraclePlanInfo::status, "PlanStatus, by name")
      .field("iterations", &OraclePlanInfo::iterations, "QPs solved")
      .field("accepted", &OraclePlanInfo::accepted, "steps kept")
      .field("qp_failures", &OraclePlanInfo::qp_failures, "subproblems without a finite answer")
      .field("qp_inexact", &OraclePlanInfo::qp_inexact,
             "subproblems stopped short of their tolerance")
      .field("initial_cost", &OraclePlanInfo::initial_cost, "cost of the start (home held)")
      .field("cost", &OraclePlanInfo::cost, "cost of the plan")
      .field("plan_seconds", &OraclePlanInfo::plan_seconds, "wall time of the planning, s")
      .finish();

  Record<Disturbances>(m, "Disturbances",
                       "The plant's disturbances as the run had them (PlantOptions).")
      .field("delay", &Disturbances::delay, "each command applied one period late")
      .field("noise_q_rad", &Disturbances::noise_q_rad, "std of measured q noise, rad")
      .field("noise_v_rad_s", &Disturbances::noise_v_rad_s, "std of measured qdot noise, rad/s")
      .field("model_error", &Disturbances::model_error, "mass/inertia factors in [1-F, 1+F]")
      .field("payload_kg", &Disturbances::payload_kg, "kg at the ee")
      .field("seed", &Disturbances::seed, "noise and model-error seed")
      .field("controller_informed", &Disturbances::controller_informed,
             "the controller was told the delay, noise and servo error")
      .finish();

  Record<TorqueSummary>(m, "TorqueSummary",
                        "Joint torques over every servo tick (zeros on the kinematic plant).")
      .field("max_ratio", &TorqueSummary::max_ratio, "largest applied |tau| / limit (<= 1)")
      .field("max_demanded_ratio", &TorqueSummary::max_demanded_ratio, "the same before the clamp")
      .field("saturated_steps", &TorqueSummary::saturated_steps, "periods with a clamped torque")
      .field("clamps", &TorqueSummary::clamps, "clamped (joint, tick) pairs")
      .field("effort_limit_Nm", &TorqueSummary::effort_limit_Nm, "N m, size nv; None: unbounded")
      .finish();
}

/// A task's phases, gripper events and carried object.
void bind_task_records(nb::module_& m) {
  Record<Phase>(m, "PhaseSummary",
                "One task phase of a run: the steps whose reference lies in its window.")
      .field("name", &Phase::name, "the task file's phase name")
      .field("t_begin", &Phase::t_begin, "s")
      .field("t_end", &Phase::t_end, "s")
      .field("gripper", &Phase::gripper, "'' | 'open' | 'close'")
      .field("steps", &Phase::steps, "steps executed in the window")
      .field("completed", &Phase::completed,
             "every step ran and the high-priority errors stayed within the tolerances")
      .field("max_high_position_error_m", &Phase::max_high_position_error_m,
             "m, over the high directions")
      .field("max_high_orientation_error_rad", &Phase::max_high_orientation_error_rad,
             "rad, over the high directions")
      .field("first_out_of_tolerance_t", &Phase::first_out_of_tolerance_t,
             "s, first step out of tolerance; None if none")
      .field("position_error_m", &Phase::position_error_m, "AxisStats, m")
      .field("orientation_error_rad", &Phase::orientation_error_rad, "AxisStats, rad")
      .finish();

  Record<GripperEvent>(m, "GripperEventRecord",
                       "A gripper event as it happened, with the pose error of the step it "
                       "fired.")
      .field("phase", &GripperEvent::phase, "the phase whose end fired it")
      .field("event", &GripperEvent::event, "'open' | 'close'")
      .field("t", &GripperEvent::t, "s")
      .field("position_error_m", &GripperEvent::position_error_m, "|p - p_ref|, m")
      .field("orientation_error_rad", &GripperEvent::orientation_error_rad,
             "norm over the phase's high orientation directions, rad")
      .finish();

  Record<CarriedObject>(m, "CarriedObject",
                        "The carried object (from a 'close' until the next 'open').")
      .field("max_tilt_rad", &CarriedObject::max_tilt_rad,
             "largest angle of its up axis from world z while held, rad")
      .field("held_steps", &CarriedObject::held_steps, "steps it was held")
      .finish();
}

}  // namespace

/// RunSummary, over the records above.
void bind_summary(nb::module_& m) {
  bind_step_records(m);
  bind_run_records(m);
  bind_task_records(m);

  Record<Summary> run(m, "RunSummary",
                      "A run's summary: summary.json's figures as attributes named as its keys "
                      "(docs/reporting.md), read-only. as_dict() is the file's dict.");
  run.field("robot", &Summary::robot, "the robot's name")
      .field("dof", &Summary::dof, "joints (nv)")
      .field("controller", &Summary::controller, "'hmpc' | 'mpc' | 'hqp' | 'oracle'")
      .field("preset", &Summary::preset, "the settings' preset: 'default' | 'paper'")
      .field("hierarchy_mode", &Summary::hierarchy_mode, "the settings' hierarchy_mode")
      .field("priority_mode", &Summary::priority_mode, "the settings' priority_mode")
      .field("task", &Summary::task, "the task's name")
      .field("task_speed", &Summary::task_speed, "how much faster than its file the task ran")
      .field("completed", &Summary::completed,
             "ran to the end within the tolerances, not all fallbacks, and moved")
      .field("ran_to_end", &Summary::ran_to_end, "every step executed")
      .field("steps", &Summary::steps, "steps executed")
      .field("dt", &Summary::dt, "control period, s")
      .field("position_error_m", &Summary::position_error_m, "AxisStats of |p - p_ref|, m")
      .field("orientation_error_rad", &Summary::orientation_error_rad,
             "AxisStats of |log(R R_ref^T)|, rad, world axes")
      .field("joint_limit_violations", &Summary::joint_limit_violations, "LimitViolations")
      .field("peak", &Summary::peak, "Peaks")
      .field("solve_time_us", &Summary::solve_time_us, "SolveTimeStats, us")
      .field("fallbacks", &Summary::fallbacks, "steps whose command was the braking fallback")
      .field("deadline_misses", &Summary::deadline_misses, "steps longer than step_budget")
      .field("deadline", &Summary::deadline, "DeadlineSummary")
      .field("stage_time_us", &Summary::stage_time_us, "StageTimes, us")
      .field("fallback_reasons", &Summary::fallback_reasons, "FallbackReasonCounts")
      .field("qp_iterations_max", &Summary::qp_iterations_max,
             "most QP iterations of a step (summed over its levels)")
      .field("limits", &Summary::limits, "RunLimits: the robot's")
      .field("controller_limits", &Summary::controller_limits, "ControllerLimits")
      .field("oracle", &Summary::oracle, "PlanInfo of an oracle run; None otherwise", Omit::IfNone)
      .field("plant", &Summary::plant, "'kinematic' | 'mujoco'")
      .field("servo", &Summary::servo, "'none' (kinematic) | 'ideal' | 'module'")
      .field("disturbances", &Summary::disturbances, "Disturbances")
      .field("plant_diverged", &Summary::plant_diverged,
             "the physics went non-finite: the run ended there")
      .field("torque", &Summary::torque, "TorqueSummary")
      .field("phases", &Summary::phases, "list of PhaseSummary, one per task phase")
      .field("all_phases_completed", &Summary::all_phases_completed, "every phase completed")
      .field("failed_phase", &Summary::failed_phase, "first phase not completed; None if none")
      .field("gripper_events", &Summary::gripper_events, "list of GripperEventRecord")
      .field("grasp_position_error_m", &Summary::grasp_position_error_m,
             "m, at the first 'close'; None if the task has none")
      .field("place_position_error_m", &Summary::place_position_error_m,
             "m, at the last 'open'; None if the task has none")
      .field("object", &Summary::object, "CarriedObject");
  run.finish();
  // Until the next release: summary["key"] as when the summary was a dict.
  run.cls().def(
      "__getitem__",
      [](const Summary& s, const std::string& key) {
        if (PyErr_WarnEx(PyExc_DeprecationWarning,
                         "RunSummary[key] is deprecated: use the attribute "
                         "(summary.position_error_m.norm.median) or summary.as_dict()[key]",
                         1) != 0)
          throw nb::python_error();
        return Record<Summary>::item(s, key);
      },
      nb::arg("key"), "Deprecated: summary.as_dict()[key], with a DeprecationWarning.");
}

}  // namespace hmpc::python
