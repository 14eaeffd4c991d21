#include "hmpc/control/settings.hpp"

#include <algorithm>
#include <cmath>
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
    case ControllerKind::Oracle:
      return "oracle";
  }
  return "?";
}

ControllerKind controller_kind_from_string(const std::string& s) {
  if (s == "hmpc") return ControllerKind::Hmpc;
  if (s == "mpc") return ControllerKind::Mpc;
  if (s == "hqp") return ControllerKind::Hqp;
  if (s == "oracle") return ControllerKind::Oracle;
  throw std::invalid_argument("unknown controller '" + s + "' (expected hmpc, mpc, hqp or oracle)");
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
       [](const ControllerSettings& s) { return s.hierarchy_mode == HierarchyMode::Paper; },
       [](ControllerSettings& s) { s.hierarchy_mode = HierarchyMode::Paper; }},
      {{"priority_mode", "equality",
        "the low level's printed equality B2 u2 = B1 (eq. 10), read as e_H(a) = e_H(a*)"},
       [](const ControllerSettings& s) { return s.priority_mode == PriorityMode::Equality; },
       [](ControllerSettings& s) { s.priority_mode = PriorityMode::Equality; }},
      {{"error_saturation", "0", "the paper's cost (eq. 5-7) has no error saturation"},
       [](const ControllerSettings& s) { return s.error_saturation == 0.0; },
       [](ControllerSettings& s) { s.error_saturation = 0.0; }},
      {{"regularisation_jerk_time", "0", "the paper's R has no acceleration-change term"},
       [](const ControllerSettings& s) { return s.regularisation_jerk_time == 0.0; },
       [](ControllerSettings& s) { s.regularisation_jerk_time = 0.0; }},
      {{"low_level_keeps_high_cost", "false",
        "the low level's cost is Q^(2) (secondary directions) and R only"},
       [](const ControllerSettings& s) { return !s.low_level_keeps_high_cost; },
       [](ControllerSettings& s) { s.low_level_keeps_high_cost = false; }},
      {{"terminal_weight", "1", "the paper's Q_k is the same at every step"},
       [](const ControllerSettings& s) { return s.terminal_weight == 1.0; },
       [](ControllerSettings& s) { s.terminal_weight = 1.0; }},
      {{"regularisation_velocity_feedforward", "false",
        "the paper's R penalises qdot itself, not its distance to a task velocity"},
       [](const ControllerSettings& s) { return !s.regularisation_velocity_feedforward; },
       [](ControllerSettings& s) { s.regularisation_velocity_feedforward = false; }},
      {{"limit_margin_fraction", "0", "the paper's costs have no joint-limit margin term"},
       [](const ControllerSettings& s) { return s.limit_margin_fraction == 0.0; },
       [](ControllerSettings& s) { s.limit_margin_fraction = 0.0; }},
      {{"planner_horizon", "0", "the paper's levels see their own horizons only"},
       [](const ControllerSettings& s) { return s.planner_horizon == 0.0; },
       [](ControllerSettings& s) { s.planner_horizon = 0.0; }},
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

void ControllerSettings::validate() const {
  auto positive = [](double x, const char* name) {
    if (!(std::isfinite(x) && x > 0))
      throw std::invalid_argument(std::string(name) + " must be a finite number > 0");
  };
  auto non_negative = [](double x, const char* name) {
    if (!(std::isfinite(x) && x >= 0))
      throw std::invalid_argument(std::string(name) + " must be a finite number >= 0");
  };
  // A control period outside [0.1 ms, 1 s] is a typo, not a controller
  // (and a tiny one would make a run's step count explode).
  if (!(std::isfinite(dt) && dt >= 1e-4 && dt <= 1.0))
    throw std::invalid_argument("dt must be in [1e-4, 1] s");
  if (N_h < 1 || N_h > 200) throw std::invalid_argument("N_h must be in [1, 200]");
  if (N_l < 1 || N_l > N_h)
    throw std::invalid_argument(
        "N_l must be in [1, N_h]: the low level is linearised along the high level's prediction");
  positive(position_tolerance, "position_tolerance");
  positive(orientation_tolerance, "orientation_tolerance");
  non_negative(velocity_weight, "velocity_weight");
  positive(regularisation_accel_fraction, "regularisation_accel_fraction");
  positive(regularisation_velocity_fraction, "regularisation_velocity_fraction");
  if (!(std::isfinite(regularisation_jerk_time) && regularisation_jerk_time >= 0 &&
        regularisation_jerk_time <= 10.0))
    throw std::invalid_argument("regularisation_jerk_time must be in [0, 10] s");
  if (!(std::isfinite(error_saturation) && error_saturation >= 0 && error_saturation <= 1e6))
    throw std::invalid_argument("error_saturation must be in [0, 1e6] tolerances (0 = off)");
  positive(mpc_secondary_ratio, "mpc_secondary_ratio");
  positive(terminal_weight, "terminal_weight");
  if (!(std::isfinite(limit_margin_fraction) && limit_margin_fraction >= 0 &&
        limit_margin_fraction < 0.5))
    throw std::invalid_argument("limit_margin_fraction must be in [0, 0.5) (0 = off)");
  positive(limit_margin_tolerance, "limit_margin_tolerance");
  non_negative(regularisation_velocity_limit_weight, "regularisation_velocity_limit_weight");
  if (!(std::isfinite(limit_margin_lookahead) && limit_margin_lookahead >= 0 &&
        limit_margin_lookahead <= 10))
    throw std::invalid_argument("limit_margin_lookahead must be in [0, 10] braking times");
  if (!(std::isfinite(planner_horizon) && planner_horizon >= 0 && planner_horizon <= 60))
    throw std::invalid_argument("planner_horizon must be in [0, 60] s (0 = off)");
  if (planner_horizon > 0) {
    if (!(std::isfinite(planner_dt) && planner_dt >= dt && planner_dt <= 1))
      throw std::invalid_argument("planner_dt must be in [dt, 1] s");
    if (planner_horizon < 2 * planner_dt || planner_horizon > 1000 * planner_dt)
      throw std::invalid_argument(
          "planner_horizon must span 2 to 1000 knots of planner_dt (or be 0 = off)");
    if (!(std::isfinite(planner_period) && planner_period >= dt &&
          planner_period <= planner_horizon))
      throw std::invalid_argument("planner_period must be in [dt, planner_horizon] s");
  }
  if (planner_iterations < 1 || planner_iterations > 100)
    throw std::invalid_argument("planner_iterations must be in [1, 100]");
  non_negative(planner_weight, "planner_weight");
  non_negative(planner_margin_weight, "planner_margin_weight");
  positive(planner_acceleration_weight, "planner_acceleration_weight");
  if (!(std::isfinite(planner_secondary_weight) && planner_secondary_weight >= 0 &&
        planner_secondary_weight <= 1))
    throw std::invalid_argument("planner_secondary_weight must be in [0, 1]");
  non_negative(priority_tolerance, "priority_tolerance");
  if (!(std::isfinite(position_noise) && position_noise >= 0 && position_noise <= 1))
    throw std::invalid_argument("position_noise must be in [0, 1] rad");
  if (!(std::isfinite(velocity_noise) && velocity_noise >= 0 && velocity_noise <= 10))
    throw std::invalid_argument("velocity_noise must be in [0, 10] rad/s");
  non_negative(servo_position_error, "servo_position_error");
  non_negative(servo_velocity_error, "servo_velocity_error");
  if (!(std::isfinite(margin_sigmas) && margin_sigmas >= 0 && margin_sigmas <= 10))
    throw std::invalid_argument("margin_sigmas must be in [0, 10]");
  if (qp_max_iterations < 1) throw std::invalid_argument("qp_max_iterations must be >= 1");
  if (preset == Preset::Paper)
    for (const auto& f : forced_fields())
      if (!f.holds(*this))
        throw std::invalid_argument(std::string(f.doc.name) +
                                    " contradicts preset paper, which forces it to " + f.doc.value +
                                    " (" + f.doc.why + "); drop the preset or the override");
}

}  // namespace hmpc
