#include "hmpc/control/settings.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "hmpc/common.hpp"

namespace hmpc {

const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::Hmpc:
      return "hmpc";
    case ControllerKind::Mpc:
      return "mpc";
    case ControllerKind::Hqp:
      return "hqp";
  }
  return "?";
}

ControllerKind controller_kind_from_string(const std::string& s) {
  if (s == "hmpc") return ControllerKind::Hmpc;
  if (s == "mpc") return ControllerKind::Mpc;
  if (s == "hqp") return ControllerKind::Hqp;
  if (s == "oracle")
    throw std::invalid_argument(
        "'oracle' is the offline bound, not a feedback controller: replay it with "
        "RunOptions::replay_oracle (hmpc/eval/run.hpp; the CLI's --controller oracle)");
  throw std::invalid_argument("unknown controller '" + s + "' (expected hmpc, mpc or hqp)");
}

PriorityMode priority_mode_from_string(const std::string& s) {
  if (s == "inequality") return PriorityMode::Inequality;
  if (s == "equality") return PriorityMode::Equality;
  throw std::invalid_argument("expected 'inequality' or 'equality', got '" + s + "'");
}
const char* to_string(PriorityMode m) {
  return m == PriorityMode::Equality ? "equality" : "inequality";
}

HierarchyMode hierarchy_mode_from_string(const std::string& s) {
  if (s == "shifted_plan") return HierarchyMode::ShiftedPlan;
  if (s == "refined") return HierarchyMode::Refined;
  if (s == "paper") return HierarchyMode::Paper;
  if (s == "high_level_only") return HierarchyMode::HighLevelOnly;
  throw std::invalid_argument(
      "expected 'shifted_plan', 'refined', 'paper' or 'high_level_only', got '" + s + "'");
}
const char* to_string(HierarchyMode m) {
  switch (m) {
    case HierarchyMode::ShiftedPlan:
      return "shifted_plan";
    case HierarchyMode::Refined:
      return "refined";
    case HierarchyMode::Paper:
      return "paper";
    case HierarchyMode::HighLevelOnly:
      return "high_level_only";
  }
  return "?";
}

PlannerMode planner_mode_from_string(const std::string& s) {
  if (s == "in_step") return PlannerMode::InStep;
  if (s == "sliced") return PlannerMode::Sliced;
  throw std::invalid_argument("expected 'in_step' or 'sliced', got '" + s + "'");
}
const char* to_string(PlannerMode m) { return m == PlannerMode::InStep ? "in_step" : "sliced"; }

PlanStartMode plan_start_from_string(const std::string& s) {
  if (s == "state") return PlanStartMode::State;
  if (s == "prediction") return PlanStartMode::Prediction;
  throw std::invalid_argument("expected 'state' or 'prediction', got '" + s + "'");
}
const char* to_string(PlanStartMode m) {
  return m == PlanStartMode::State ? "state" : "prediction";
}

VelocitySource velocity_source_from_string(const std::string& s) {
  if (s == "measured") return VelocitySource::Measured;
  if (s == "command") return VelocitySource::Command;
  throw std::invalid_argument("expected 'measured' or 'command', got '" + s + "'");
}
const char* to_string(VelocitySource v) {
  return v == VelocitySource::Measured ? "measured" : "command";
}

Preset preset_from_string(const std::string& s) {
  if (s == "default") return Preset::Default;
  if (s == "paper") return Preset::Paper;
  throw std::invalid_argument("expected 'default' or 'paper', got '" + s + "'");
}
const char* to_string(Preset p) { return p == Preset::Paper ? "paper" : "default"; }

namespace {

// The paper preset's forced fields: the table (names, values as text, why)
// and, in the same order, the check and the assignment of each.
struct ForcedField {
  PresetField doc;
  bool (*holds)(const ControllerSettings&);
  void (*force)(ControllerSettings&);
};

const std::vector<ForcedField>& forced_fields() {
  static const std::vector<ForcedField> fields = {
      {{"hierarchy_mode", "paper",
        "Algorithm 1: the fixed-model high level every step, e* its answer"},
       [](const ControllerSettings& s) { return s.hierarchy.mode == HierarchyMode::Paper; },
       [](ControllerSettings& s) { s.hierarchy.mode = HierarchyMode::Paper; }},
      {{"priority_mode", "equality",
        "the low level's printed equality B2 u2 = B1 (eq. 10), read as e_H(a) = e_H(a*)"},
       [](const ControllerSettings& s) { return s.hierarchy.priority == PriorityMode::Equality; },
       [](ControllerSettings& s) { s.hierarchy.priority = PriorityMode::Equality; }},
      {{"error_saturation", "0", "the paper's cost (eq. 5-7) has no error saturation"},
       [](const ControllerSettings& s) { return s.task.error_saturation == 0.0; },
       [](ControllerSettings& s) { s.task.error_saturation = 0.0; }},
      {{"regularisation_jerk_time", "0", "the paper's R has no acceleration-change term"},
       [](const ControllerSettings& s) { return s.regularisation.jerk_time == 0.0; },
       [](ControllerSettings& s) { s.regularisation.jerk_time = 0.0; }},
      {{"low_level_keeps_high_cost", "false",
        "the low level's cost is Q^(2) (secondary directions) and R only"},
       [](const ControllerSettings& s) { return !s.hierarchy.low_level_keeps_high_cost; },
       [](ControllerSettings& s) { s.hierarchy.low_level_keeps_high_cost = false; }},
      {{"terminal_weight", "1", "the paper's Q_k is the same at every step"},
       [](const ControllerSettings& s) { return s.task.terminal_weight == 1.0; },
       [](ControllerSettings& s) { s.task.terminal_weight = 1.0; }},
      {{"regularisation_velocity_feedforward", "false",
        "the paper's R penalises qdot itself, not its distance to a task velocity"},
       [](const ControllerSettings& s) { return !s.regularisation.velocity_feedforward; },
       [](ControllerSettings& s) { s.regularisation.velocity_feedforward = false; }},
      {{"limit_margin_fraction", "0", "the paper's costs have no joint-limit margin term"},
       [](const ControllerSettings& s) { return s.limit_margin.fraction == 0.0; },
       [](ControllerSettings& s) { s.limit_margin.fraction = 0.0; }},
      {{"planner_horizon", "0", "the paper's levels see their own horizons only"},
       [](const ControllerSettings& s) { return s.planner.horizon == 0.0; },
       [](ControllerSettings& s) { s.planner.horizon = 0.0; }},
  };
  return fields;
}

}  // namespace

const std::vector<PresetField>& paper_preset_fields() {
  static const std::vector<PresetField> docs = [] {
    std::vector<PresetField> d;
    for (const auto& f : forced_fields()) d.push_back(f.doc);
    return d;
  }();
  return docs;
}

ControllerSettings preset_settings(Preset p) {
  ControllerSettings s;
  s.preset = p;
  if (p == Preset::Paper)
    for (const auto& f : forced_fields()) f.force(s);
  return s;
}

struct SettingFieldTable {
  using F = SettingField;
  using T = SettingField::Type;
  static F real(const char* key, const char* comp, const char* member,
                double& (*ref)(ControllerSettings&), double lo, double hi, const char* unit,
                const char* summary, bool common = false, bool hi_open = false) {
    F f;
    f.key = key, f.component = comp, f.member = member, f.type = T::Real;
    f.min = lo, f.max = hi, f.max_open = hi_open, f.unit = unit, f.summary = summary;
    f.common = common;
    f.real_ref_ = ref;
    return f;
  }
  static F integer(const char* key, const char* comp, const char* member,
                   int& (*ref)(ControllerSettings&), int lo, int hi, const char* summary,
                   bool common = false) {
    F f;
    f.key = key, f.component = comp, f.member = member, f.type = T::Integer;
    f.min = lo, f.max = hi, f.summary = summary, f.common = common;
    f.int_ref_ = ref;
    return f;
  }
  static F boolean(const char* key, const char* comp, const char* member,
                   bool& (*ref)(ControllerSettings&), const char* summary) {
    F f;
    f.key = key, f.component = comp, f.member = member, f.type = T::Boolean;
    f.summary = summary;
    f.bool_ref_ = ref;
    return f;
  }
  static F choice(const char* key, const char* comp, const char* member, const char* choices,
                  std::string (*get)(const ControllerSettings&),
                  void (*set)(ControllerSettings&, const std::string&), const char* summary,
                  bool common = false) {
    F f;
    f.key = key, f.component = comp, f.member = member, f.type = T::Choice;
    f.choices = choices, f.summary = summary, f.common = common;
    f.choice_get_ = get, f.choice_set_ = set;
    return f;
  }

  /// The fields of the period and the horizons.
  static std::vector<F> period_fields() {
    using S = ControllerSettings;
    return {
        real(
            "dt", "", "dt", [](S& s) -> double& { return s.dt; }, 1e-4, 1, "s",
            "control period and prediction step", true),
        integer(
            "N_h", "", "N_h", [](S& s) -> int& { return s.N_h; }, 1, 200,
            "high-level horizon, steps (also mpc's)", true),
        integer(
            "N_l", "", "N_l", [](S& s) -> int& { return s.N_l; }, 1, 200,
            "low-level horizon, steps, at most N_h", true),
    };
  }

  /// The fields of TaskCostSettings.
  static std::vector<F> task_fields() {
    using S = ControllerSettings;
    return {
        real(
            "position_tolerance", "task", "position_tolerance",
            [](S& s) -> double& { return s.task.position_tolerance; }, 1e-6, 1, "m",
            "position error that costs one unit of regularisation", true),
        real(
            "orientation_tolerance", "task", "orientation_tolerance",
            [](S& s) -> double& { return s.task.orientation_tolerance; }, 1e-6, 1, "rad",
            "orientation error that costs one unit of regularisation", true),
        real(
            "velocity_weight", "task", "velocity_weight",
            [](S& s) -> double& { return s.task.velocity_weight; }, 0, 1e6, "",
            "task-space velocity errors, relative to the pose terms"),
        real(
            "terminal_weight", "task", "terminal_weight",
            [](S& s) -> double& { return s.task.terminal_weight; }, 1e-6, 1e6, "",
            "terminal-step factor on the pose rows (1 = none)"),
        real(
            "error_saturation", "task", "error_saturation",
            [](S& s) -> double& { return s.task.error_saturation; }, 0, 1e6, "tolerances",
            "cap of each step's pose error (0 = off)"),
        real(
            "mpc_secondary_ratio", "task", "mpc_secondary_ratio",
            [](S& s) -> double& { return s.task.mpc_secondary_ratio; }, 1e-6, 1e6, "",
            "mpc: weight of the secondary directions, relative"),
    };
  }

  /// The fields of RegularisationSettings.
  static std::vector<F> regularisation_fields() {
    using S = ControllerSettings;
    return {
        real(
            "regularisation_accel_fraction", "regularisation", "accel_fraction",
            [](S& s) -> double& { return s.regularisation.accel_fraction; }, 1e-3, 1e6, "",
            "acceleration scale of the regularisation, times a_max"),
        real(
            "regularisation_velocity_fraction", "regularisation", "velocity_fraction",
            [](S& s) -> double& { return s.regularisation.velocity_fraction; }, 1e-3, 1e6, "",
            "velocity scale of the regularisation, times v_max"),
        boolean(
            "regularisation_velocity_feedforward", "regularisation", "velocity_feedforward",
            [](S& s) -> bool& { return s.regularisation.velocity_feedforward; },
            "damp qdot - qdot_ff (the velocity that follows the high-priority reference)"),
        real(
            "regularisation_velocity_limit_weight", "regularisation", "velocity_limit_weight",
            [](S& s) -> double& { return s.regularisation.velocity_limit_weight; }, 0, 1e6, "",
            "weight of the limit-margin band in qdot_ff's split between joints"),
        real(
            "regularisation_jerk_time", "regularisation", "jerk_time",
            [](S& s) -> double& { return s.regularisation.jerk_time; }, 0, 10, "s",
            "acceleration-change penalty's time (0 = off)"),
    };
  }

  /// The fields of LimitMarginSettings.
  static std::vector<F> limit_margin_fields() {
    using S = ControllerSettings;
    return {
        real(
            "limit_margin_fraction", "limit_margin", "fraction",
            [](S& s) -> double& { return s.limit_margin.fraction; }, 0, 0.5, "",
            "joint-limit margin band, fraction of each range (0 = off)", false, true),
        real(
            "limit_margin_tolerance", "limit_margin", "tolerance",
            [](S& s) -> double& { return s.limit_margin.tolerance; }, 1e-6, 10, "rad",
            "depth into the band that costs one orientation tolerance"),
        real(
            "limit_margin_lookahead", "limit_margin", "lookahead",
            [](S& s) -> double& { return s.limit_margin.lookahead; }, 0, 10, "braking times",
            "the band is tested on q + T v, T = lookahead v_max / a_max"),
    };
  }

  /// The fields of PlannerSettings.
  static std::vector<F> planner_fields() {
    using S = ControllerSettings;
    return {
        real(
            "planner_horizon", "planner", "horizon",
            [](S& s) -> double& { return s.planner.horizon; }, 0, 60, "s",
            "planner look-ahead (0 = off)", true),
        real(
            "planner_dt", "planner", "dt", [](S& s) -> double& { return s.planner.dt; }, 1e-4, 1,
            "s", "planner knot spacing, at least dt"),
        real(
            "planner_period", "planner", "period", [](S& s) -> double& { return s.planner.period; },
            1e-4, 60, "s", "replanning period, in [dt, planner_horizon]"),
        integer(
            "planner_iterations", "planner", "iterations",
            [](S& s) -> int& { return s.planner.iterations; }, 1, 100,
            "subproblems (QP solves) of one replanning"),
        real(
            "planner_weight", "planner", "weight", [](S& s) -> double& { return s.planner.weight; },
            0, 1e6, "", "pull of every level toward the plan, times R_v"),
        real(
            "planner_secondary_weight", "planner", "secondary_weight",
            [](S& s) -> double& { return s.planner.secondary_weight; }, 0, 1, "",
            "secondary directions in the planner's cost, relative"),
        real(
            "planner_margin_weight", "planner", "margin_weight",
            [](S& s) -> double& { return s.planner.margin_weight; }, 0, 1e6, "",
            "the limit-margin band in the planner's cost"),
        real(
            "planner_acceleration_weight", "planner", "acceleration_weight",
            [](S& s) -> double& { return s.planner.acceleration_weight; }, 1e-9, 1e6, "",
            "the accelerations |a / a_max|^2 in the planner's cost"),
    };
  }

  /// The fields of HierarchySettings.
  static std::vector<F> hierarchy_fields() {
    using S = ControllerSettings;
    return {
        choice(
            "planner_mode", "planner", "mode", "in_step|sliced",
            [](const S& s) -> std::string { return to_string(s.planner.mode); },
            [](S& s, const std::string& v) { s.planner.mode = planner_mode_from_string(v); },
            "where the planner works: all inside the step that is due, or in slices over the "
            "periods before its plan takes effect"),
        choice(
            "planner_start", "planner", "start", "state|prediction",
            [](const S& s) -> std::string { return to_string(s.planner.start); },
            [](S& s, const std::string& v) { s.planner.start = plan_start_from_string(v); },
            "sliced planner: a plan starts from the state when it began, or from the state "
            "predicted at its handover"),
        integer(
            "planner_slice_work", "planner", "slice_work",
            [](S& s) -> int& { return s.planner.slice_work; }, 1, 1000,
            "sliced planner: most work per control period, in passes along the plan"),
        choice(
            "hierarchy_mode", "hierarchy", "mode", "shifted_plan|refined|paper|high_level_only",
            [](const S& s) -> std::string { return to_string(s.hierarchy.mode); },
            [](S& s, const std::string& v) { s.hierarchy.mode = hierarchy_mode_from_string(v); },
            "what hmpc's step solves: the model sequence and the priority bounds", true),
        choice(
            "priority_mode", "hierarchy", "priority", "inequality|equality",
            [](const S& s) -> std::string { return to_string(s.hierarchy.priority); },
            [](S& s, const std::string& v) { s.hierarchy.priority = priority_mode_from_string(v); },
            "how the low level keeps the high level's errors"),
        real(
            "priority_tolerance", "hierarchy", "priority_tolerance",
            [](S& s) -> double& { return s.hierarchy.priority_tolerance; }, 0, 1e-3, "m or rad",
            "numerical slack of the priority rows"),
        boolean(
            "low_level_keeps_high_cost", "hierarchy", "low_level_keeps_high_cost",
            [](S& s) -> bool& { return s.hierarchy.low_level_keeps_high_cost; },
            "the low level keeps the high-priority cost terms too"),
    };
  }

  /// The fields of ArmSettings.
  static std::vector<F> arm_fields() {
    using S = ControllerSettings;
    return {
        boolean(
            "command_delay", "arm", "command_delay",
            [](S& s) -> bool& { return s.arm.command_delay; },
            "the arm applies each command one period late: compensate it"),
        choice(
            "velocity_source", "arm", "velocity_source", "measured|command",
            [](const S& s) -> std::string { return to_string(s.arm.velocity_source); },
            [](S& s, const std::string& v) {
              s.arm.velocity_source = velocity_source_from_string(v);
            },
            "the velocity the prediction starts from: the measured one, or the joint layer's "
            "reference (the commands' integral, pulled toward the measurement)"),
        real(
            "position_noise", "arm", "position_noise",
            [](S& s) -> double& { return s.arm.position_noise; }, 0, 1, "rad",
            "stated std of the measured joint positions"),
        real(
            "velocity_noise", "arm", "velocity_noise",
            [](S& s) -> double& { return s.arm.velocity_noise; }, 0, 10, "rad/s",
            "stated std of the measured joint velocities"),
        real(
            "servo_position_error", "arm", "servo_position_error",
            [](S& s) -> double& { return s.arm.servo_position_error; }, 0, 1, "rad",
            "stated servo tracking-error change per period, position"),
        real(
            "servo_velocity_error", "arm", "servo_velocity_error",
            [](S& s) -> double& { return s.arm.servo_velocity_error; }, 0, 10, "rad/s",
            "stated servo tracking-error change per period, velocity"),
        real(
            "margin_sigmas", "arm", "margin_sigmas",
            [](S& s) -> double& { return s.arm.margin_sigmas; }, 0, 10, "",
            "Gaussian quantile of the noise margin on the limits"),
        real(
            "step_budget", "deadline", "budget", [](S& s) -> double& { return s.deadline.budget; },
            0, 1, "periods",
            "time one step may take, fraction of dt (0 = none); longer steps are counted"),
        boolean(
            "step_degrade", "deadline", "degrade", [](S& s) -> bool& { return s.deadline.degrade; },
            "keep step_budget: degrade a step that would exceed it (reads the clock)"),
    };
  }

  /// The fields of QpSettings' share.
  static std::vector<F> qp_fields() {
    using S = ControllerSettings;
    return {
        integer(
            "qp_max_iterations", "qp", "max_iterations",
            [](S& s) -> int& { return s.qp.max_iterations; }, 1, 1000000,
            "iteration cap of every level's QP solver"),
        boolean(
            "qp_hot_start", "qp", "hot_start", [](S& s) -> bool& { return s.qp.hot_start; },
            "warm-start every level's QP from its last working set"),
    };
  }

  // Each field's range keeps the QPs well scaled (weights are 1/scale^2:
  // a tolerance of 1e-300 is a weight of infinity) and its physics in
  // sense (docs/settings.md). In this order in the docs and the YAML writer.
  static std::vector<F> make() {
    std::vector<F> all;
    for (auto part : {period_fields, task_fields, regularisation_fields, limit_margin_fields,
                      planner_fields, hierarchy_fields, arm_fields, qp_fields})
      for (F& f : part()) all.push_back(std::move(f));
    return all;
  }
};

const std::vector<SettingField>& setting_fields() {
  static const std::vector<SettingField> fields = SettingFieldTable::make();
  return fields;
}

const SettingField* find_setting_field(const std::string& key) {
  for (const SettingField& f : setting_fields())
    if (key == f.key) return &f;
  return nullptr;
}

std::string SettingField::text(const ControllerSettings& s) const {
  auto& m = const_cast<ControllerSettings&>(s);  // read only
  char b[40];
  switch (type) {
    case Type::Real:
      std::snprintf(b, sizeof b, "%.17g", real_ref_(m));
      return b;
    case Type::Integer:
      return std::to_string(int_ref_(m));
    case Type::Boolean:
      return bool_ref_(m) ? "true" : "false";
    case Type::Choice:
      return choice_get_(s);
  }
  return "";
}

double SettingField::number(const ControllerSettings& s) const {
  auto& m = const_cast<ControllerSettings&>(s);  // read only
  switch (type) {
    case Type::Real:
      return real_ref_(m);
    case Type::Integer:
      return int_ref_(m);
    case Type::Boolean:
      return bool_ref_(m) ? 1.0 : 0.0;
    case Type::Choice:
      break;
  }
  throw std::invalid_argument(std::string(key) + ": a choice (" + choices + "), not a number");
}

void SettingField::set_number(ControllerSettings& s, double value) const {
  switch (type) {
    case Type::Real:
      real_ref_(s) = value;
      return;
    case Type::Integer:
      if (!(std::isfinite(value) && value == std::floor(value) &&
            value >= std::numeric_limits<int>::min() && value <= std::numeric_limits<int>::max()))
        throw std::invalid_argument(std::string(key) + " must be an integer in " + range_text() +
                                    ", got " + number_text(value));
      int_ref_(s) = static_cast<int>(value);
      return;
    case Type::Boolean:
      if (!(value == 0.0 || value == 1.0))
        throw std::invalid_argument(std::string(key) + " must be true or false");
      bool_ref_(s) = value == 1.0;
      return;
    case Type::Choice:
      break;
  }
  throw std::invalid_argument(std::string(key) + " takes a name (" + choices + "), not a number");
}

void SettingField::set_choice(ControllerSettings& s, const std::string& name) const {
  if (type != Type::Choice)
    throw std::invalid_argument(std::string(key) + " takes a number, not a name");
  try {
    choice_set_(s, name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(key) + ": " + e.what());
  }
}

std::string SettingField::range_text() const {
  if (type == Type::Boolean) return "true | false";
  if (type == Type::Choice) {
    std::string c = choices;
    for (std::size_t i = 0; (i = c.find('|', i)) != std::string::npos; i += 3)
      c.replace(i, 1, " | ");
    return c;
  }
  std::string r = std::string(min_open ? "(" : "[") + number_text(min) + ", " + number_text(max) +
                  (max_open ? ")" : "]");
  if (*unit != '\0') r += std::string(" ") + unit;
  return r;
}

void SettingField::check(const ControllerSettings& s) const {
  if (type != Type::Real && type != Type::Integer) return;
  const double x = number(s);
  if (!((min_open ? x > min : x >= min) && (max_open ? x < max : x <= max)))
    throw std::invalid_argument(std::string(key) + " must be in " + range_text() + ", got " +
                                number_text(x));
}

void ControllerSettings::validate() const {
  for (const SettingField& f : setting_fields()) f.check(*this);
  // The rules between fields (each message starts with the field it names).
  if (N_l > N_h)
    throw std::invalid_argument(
        "N_l must be in [1, N_h]: the low level is linearised along the high level's "
        "prediction; got N_l " +
        std::to_string(N_l) + " > N_h " + std::to_string(N_h));
  if (planner.horizon > 0) {
    if (!(planner.dt >= dt))
      throw std::invalid_argument("planner_dt must be in [dt, 1] s, got " +
                                  number_text(planner.dt) + " < dt " + number_text(dt));
    if (planner.horizon < 2 * planner.dt || planner.horizon > 1000 * planner.dt)
      throw std::invalid_argument(
          "planner_horizon must span 2 to 1000 knots of planner_dt (or be 0 = off), got " +
          number_text(planner.horizon) + " s of " + number_text(planner.dt) + " s knots");
    if (!(planner.period >= dt && planner.period <= planner.horizon))
      throw std::invalid_argument("planner_period must be in [dt, planner_horizon] s, got " +
                                  number_text(planner.period));
  }
  if (preset == Preset::Paper)
    for (const auto& f : forced_fields())
      if (!f.holds(*this))
        throw std::invalid_argument(std::string(f.doc.name) +
                                    " contradicts preset paper, which forces it to " + f.doc.value +
                                    " (" + f.doc.why + "); drop the preset or the override");
}

std::string to_settings_yaml(const ControllerSettings& s, const ControllerSettings& base) {
  std::string out;
  if (s.preset != base.preset) out += std::string("preset: ") + to_string(s.preset) + "\n";
  // Against the preset's own values when it differs: the file's preset
  // line replaces the base before the other keys apply.
  const ControllerSettings ref = s.preset != base.preset ? preset_settings(s.preset) : base;
  for (const SettingField& f : setting_fields()) {
    const std::string v = f.text(s);
    if (v != f.text(ref)) out += std::string(f.key) + ": " + v + "\n";
  }
  return out;
}

std::string settings_markdown(bool common_only) {
  const ControllerSettings d;
  std::string out = "| key | component | default | range | what it does |\n|---|---|---|---|---|\n";
  for (const bool common : {true, false})
    for (const SettingField& f : setting_fields()) {
      if (f.common != common || (common_only && !common)) continue;
      std::string def = f.text(d);
      if (f.type == SettingField::Type::Real) def = number_text(f.number(d));
      const std::string where =
          *f.component == '\0' ? std::string("-") : std::string(f.component) + "." + f.member;
      std::string range = f.range_text();
      for (std::size_t i = 0; (i = range.find('|', i)) != std::string::npos; i += 2)
        range.replace(i, 1, "\\|");  // a choice's bar inside a table cell
      out += std::string("| `") + f.key + "`" + (common ? " (common)" : "") + " | `" + where +
             "` | " + def + " | " + range + " | " + f.summary + " |\n";
    }
  return out;
}

}  // namespace hmpc
