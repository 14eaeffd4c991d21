// Controller settings files (YAML): each key overrides the field of the same
// name, then ControllerSettings::validate() checks the ranges; its refusals
// get the file and the line of the key they name.
#include "hmpc/io/settings_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <functional>
#include <map>
#include <stdexcept>
#include <vector>

#include "hmpc/common.hpp"
#include "io/input_file.hpp"
#include "io/yaml_util.hpp"

namespace hmpc {

ControllerSettings load_controller_settings(const std::filesystem::path& file,
                                            ControllerSettings base) {
  const std::string f = file.string();
  const io::InputFile in = io::read_input_file(file, SettingsFileLimits::max_bytes);
  switch (in.status) {
    case io::InputFile::Status::Ok:
      return parse_controller_settings(in.text, file, base);
    case io::InputFile::Status::Missing:
      throw InputError(f, "", "cannot open file for reading");
    case io::InputFile::Status::Directory:
      throw InputError(f, "", "is a directory, not a settings file");
    case io::InputFile::Status::NotRegular:
      throw InputError(f, "", "is " + in.error + ", not a regular file");
    case io::InputFile::Status::TooLarge:
      throw InputError(f, "",
                       "is larger than " + io::byte_size(SettingsFileLimits::max_bytes) +
                           ", the limit of a settings file");
    case io::InputFile::Status::Unreadable:
      break;
  }
  throw InputError(f, "", "cannot open file for reading: " + in.error);
}

ControllerSettings parse_controller_settings(const std::string& text,
                                             const std::filesystem::path& source,
                                             ControllerSettings s) {
  const std::string f = source.string();
  const YAML::Node root = yaml::load_text(text, f);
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
  // An enum field read from its name by from_string (which throws
  // std::invalid_argument with the expected names).
  auto named = [&](auto& dst, auto from_string) -> Setter {
    return [&dst, from_string, &f](const YAML::Node& n, const std::string& key) {
      const std::string v = yaml::as_string(n, f, key);
      try {
        dst = from_string(v);
      } catch (const std::invalid_argument& e) {
        throw InputError(f, key, e.what(), yaml::line(n));
      }
    };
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
      {"regularisation_velocity_feedforward", boolean(s.regularisation_velocity_feedforward)},
      {"regularisation_velocity_limit_weight", real(s.regularisation_velocity_limit_weight)},
      {"regularisation_jerk_time", real(s.regularisation_jerk_time)},
      {"error_saturation", real(s.error_saturation)},
      {"mpc_secondary_ratio", real(s.mpc_secondary_ratio)},
      {"terminal_weight", real(s.terminal_weight)},
      {"limit_margin_fraction", real(s.limit_margin_fraction)},
      {"limit_margin_tolerance", real(s.limit_margin_tolerance)},
      {"limit_margin_lookahead", real(s.limit_margin_lookahead)},
      {"planner_horizon", real(s.planner_horizon)},
      {"planner_dt", real(s.planner_dt)},
      {"planner_period", real(s.planner_period)},
      {"planner_iterations", integer(s.planner_iterations)},
      {"planner_weight", real(s.planner_weight)},
      {"planner_secondary_weight", real(s.planner_secondary_weight)},
      {"planner_margin_weight", real(s.planner_margin_weight)},
      {"planner_acceleration_weight", real(s.planner_acceleration_weight)},
      {"priority_tolerance", real(s.priority_tolerance)},
      {"low_level_keeps_high_cost", boolean(s.low_level_keeps_high_cost)},
      {"command_delay", boolean(s.command_delay)},
      {"position_noise", real(s.position_noise)},
      {"velocity_noise", real(s.velocity_noise)},
      {"servo_position_error", real(s.servo_position_error)},
      {"servo_velocity_error", real(s.servo_velocity_error)},
      {"margin_sigmas", real(s.margin_sigmas)},
      {"qp_max_iterations", integer(s.qp_max_iterations)},
      {"qp_hot_start", boolean(s.qp_hot_start)},
      {"priority_mode", named(s.priority_mode, priority_mode_from_string)},
      {"hierarchy_mode", named(s.hierarchy_mode, hierarchy_mode_from_string)},
      // Applied before every other key (below); listed for the key check.
      {"preset", [](const YAML::Node&, const std::string&) {}},
  };
  // The keys replaced by hierarchy_mode: refused with the replacement named,
  // not silently read as something else.
  static const std::map<std::string, std::string> replaced = {
      {"refine_priority",
       "replaced by hierarchy_mode: 'refined' or 'shifted_plan' (true), 'paper' (false)"},
      {"plan_from_previous",
       "replaced by hierarchy_mode: 'shifted_plan' (true), 'refined' or 'paper' (false)"},
      {"high_level_only", "replaced by hierarchy_mode: 'high_level_only'"},
  };
  // A preset is the base the other keys override, whatever the key order.
  if (const YAML::Node p = root["preset"]) {
    const std::string v = yaml::as_string(p, f, "preset");
    try {
      s = preset_settings(preset_from_string(v));
    } catch (const std::invalid_argument& e) {
      throw InputError(f, "preset", e.what(), yaml::line(p));
    }
  }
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
    if (auto r = replaced.find(key); r != replaced.end())
      throw InputError(f, key, r->second, yaml::line(kv.first));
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
