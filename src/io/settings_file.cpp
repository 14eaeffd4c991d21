// Controller settings files (YAML): each key overrides the field of the same
// name, then ControllerSettings::validate() checks the ranges; its refusals
// get the file and the line of the key they name.
#include "hmpc/io/settings_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "hmpc/common.hpp"
#include "hmpc/io/data.hpp"
#include "io/input_file.hpp"
#include "io/yaml_util.hpp"

namespace fs = std::filesystem;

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
  // Every key is a field of setting_fields(), read by its type.
  const auto read = [&f, &s](const SettingField& field, const YAML::Node& n,
                             const std::string& key) {
    switch (field.type) {
      case SettingField::Type::Real:
        field.set_number(s, yaml::as_finite_double(n, f, key));
        return;
      case SettingField::Type::Integer:
        field.set_number(s, yaml::as_int(n, f, key));
        return;
      case SettingField::Type::Boolean:
        field.set_number(s, yaml::as_bool(n, f, key) ? 1.0 : 0.0);
        return;
      case SettingField::Type::Choice: {
        const std::string v = yaml::as_string(n, f, key);
        try {
          field.set_choice(s, v);
        } catch (const std::invalid_argument& e) {
          // set_choice's message leads with the key, which InputError names.
          std::string m = e.what();
          if (m.rfind(key + ": ", 0) == 0) m = m.substr(key.size() + 2);
          throw InputError(f, key, m, yaml::line(n));
        }
        return;
      }
    }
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
  std::vector<std::string> known = {"preset"};
  for (const SettingField& field : setting_fields()) known.push_back(field.key);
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
    if (key == "preset") continue;  // applied above
    const SettingField* field = find_setting_field(key);
    if (field == nullptr)
      throw InputError(f, key, "unknown setting" + yaml::suggestion(key, known),
                       yaml::line(kv.first));
    read(*field, kv.second, key);
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    // validate()'s messages lead with the field's key, which InputError
    // names: "FILE:LINE: KEY: must be in ...".
    const std::string msg = e.what();
    const std::string field = msg.substr(0, msg.find(' '));
    int line = -1;
    if (root[field]) line = yaml::line(root[field]);
    throw InputError(f, field, msg.substr(std::min(msg.size(), field.size() + 1)), line);
  }
  return s;
}

RunnerSettings tuned_runner_settings(const std::string& runner, const ControllerSettings& base,
                                     const fs::path& tuned_dir, bool hmpc_as_given,
                                     const std::string& who) {
  RunnerSettings r{base, ""};
  const bool applies =
      tuned_dir != "none" && runner != "oracle" && !(runner == "hmpc" && hmpc_as_given);
  if (!applies) return r;
  const fs::path f = shipped_path(tuned_dir / (runner + ".yaml"));
  std::error_code ec;
  if (fs::exists(f, ec)) {
    // The tuned fields are the default variant's: a baseline under the
    // paper preset runs them as its own, not as the paper's.
    if (runner != "hmpc") r.settings.preset = Preset::Default;
    r.settings = load_controller_settings(f, r.settings);
    r.tuned_file = f.string();
  } else if (tuned_dir.lexically_normal() != fs::path(kDefaultTunedDir)) {
    throw InputError(
        who, "--tuned",
        "no " + (tuned_dir / (runner + ".yaml")).string() + " for controller " + runner);
  }
  return r;
}

}  // namespace hmpc
