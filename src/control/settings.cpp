#include "hmpc/control/settings.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <stdexcept>

#include "hmpc/common.hpp"
#include "yaml_util.hpp"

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
  throw std::invalid_argument("unknown controller '" + s + "' (expected hmpc, mpc or hqp)");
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
  non_negative(priority_tolerance, "priority_tolerance");
  if (qp_max_iterations < 1) throw std::invalid_argument("qp_max_iterations must be >= 1");
}

ControllerSettings load_controller_settings(const std::filesystem::path& file,
                                            ControllerSettings s) {
  const YAML::Node root = yaml::load_file(file);
  const std::string f = file.string();
  if (!root.IsMap())
    throw InputError(f, "", "expected a mapping of setting: value", yaml::line(root));
  using Setter = std::function<void(const YAML::Node&, const std::string&)>;
  auto real = [&](double& dst) -> Setter {
    return [&dst, &f](const YAML::Node& n, const std::string& key) {
      dst = yaml::as_finite_double(n, f, key);
    };
  };
  auto integer = [&](int& dst) -> Setter {
    return
        [&dst, &f](const YAML::Node& n, const std::string& key) { dst = yaml::as_int(n, f, key); };
  };
  auto boolean = [&](bool& dst) -> Setter {
    return
        [&dst, &f](const YAML::Node& n, const std::string& key) { dst = yaml::as_bool(n, f, key); };
  };
  const std::map<std::string, Setter> setters = {
      {"dt", real(s.dt)},
      {"N_h", integer(s.N_h)},
      {"N_l", integer(s.N_l)},
      {"position_tolerance", real(s.position_tolerance)},
      {"orientation_tolerance", real(s.orientation_tolerance)},
      {"velocity_weight", real(s.velocity_weight)},
      {"regularisation_accel_fraction", real(s.regularisation_accel_fraction)},
      {"regularisation_velocity_fraction", real(s.regularisation_velocity_fraction)},
      {"regularisation_jerk_time", real(s.regularisation_jerk_time)},
      {"error_saturation", real(s.error_saturation)},
      {"mpc_secondary_ratio", real(s.mpc_secondary_ratio)},
      {"terminal_weight", real(s.terminal_weight)},
      {"priority_tolerance", real(s.priority_tolerance)},
      {"low_level_keeps_high_cost", boolean(s.low_level_keeps_high_cost)},
      {"refine_priority", boolean(s.refine_priority)},
      {"plan_from_previous", boolean(s.plan_from_previous)},
      {"high_level_only", boolean(s.high_level_only)},
      {"qp_max_iterations", integer(s.qp_max_iterations)},
      {"qp_hot_start", boolean(s.qp_hot_start)},
      {"priority_mode",
       [&s, &f](const YAML::Node& n, const std::string& key) {
         const std::string v = yaml::as_string(n, f, key);
         if (v == "inequality")
           s.priority_mode = PriorityMode::Inequality;
         else if (v == "equality")
           s.priority_mode = PriorityMode::Equality;
         else
           throw InputError(f, key, "expected 'inequality' or 'equality', got '" + v + "'",
                            yaml::line(n));
       }},
  };
  std::vector<std::string> known;
  for (const auto& [k, _] : setters) known.push_back(k);
  std::vector<std::string> seen;
  for (const auto& kv : root) {
    if (!kv.first.IsScalar())
      throw InputError(f, "", "expected a setting name", yaml::line(kv.first));
    const std::string key = kv.first.Scalar();
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw InputError(f, key, "duplicate key", yaml::line(kv.first));
    seen.push_back(key);
    auto it = setters.find(key);
    if (it == setters.end())
      throw InputError(f, key, "unknown setting" + yaml::suggestion(key, known),
                       yaml::line(kv.first));
    it->second(kv.second, key);
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    const std::string field = msg.substr(0, msg.find(' '));
    int line = -1;
    if (root[field]) line = yaml::line(root[field]);
    throw InputError(f, field, msg, line);
  }
  return s;
}

}  // namespace hmpc
