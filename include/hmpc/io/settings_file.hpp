#pragma once
/// \file settings_file.hpp
/// Controller settings files (YAML): `setting: value` for any field of
/// ControllerSettings (include/hmpc/control/settings.hpp).
#include <cstddef>
#include <filesystem>
#include <string>

#include "hmpc/control/settings.hpp"
#include "hmpc/eval/compare.hpp"

namespace hmpc {

/// What a settings file may hold (docs/errors.md).
struct SettingsFileLimits {
  static constexpr std::size_t max_bytes = std::size_t{64} << 10;
};

/// `base` overridden by the keys of a YAML file (same names as the fields;
/// enums by name: `priority_mode: inequality|equality`, `hierarchy_mode:
/// shifted_plan|refined|paper|high_level_only`), then validated. A
/// `preset: default|paper` key replaces `base` by preset_settings() before
/// the other keys apply, wherever it stands in the file; a key that
/// contradicts the paper preset is then refused by validate(). The keys
/// `refine_priority`, `plan_from_previous` and `high_level_only` are
/// refused with their hierarchy_mode replacement named. Unknown keys,
/// wrong types and out-of-range values throw InputError naming file, field
/// and line; so do a file that is not a regular file, is over
/// SettingsFileLimits::max_bytes or holds more than one YAML document.
ControllerSettings load_controller_settings(const std::filesystem::path& yaml_file,
                                            ControllerSettings base = {});

/// The same from YAML text; `source` names it in errors. For tests and
/// fuzzing.
ControllerSettings parse_controller_settings(const std::string& yaml_text,
                                             const std::filesystem::path& source,
                                             ControllerSettings base = {});

/// Where the shipped tuned settings are (settings/tuned/CONTROLLER.yaml,
/// relative to the working directory, else the installed data).
inline constexpr const char* kDefaultTunedDir = "settings/tuned";

/// One runner's settings in a comparison (hmpc/eval/compare.hpp), by the
/// tuned-settings policy: `base`, overridden by the fields of
/// TUNED_DIR/RUNNER.yaml (hmpc tune's output, docs/tuning.md), except
///  - for the oracle, which has no settings to tune (it reads dt and the
///    limits);
///  - for hmpc when `hmpc_as_given` (the caller gave a preset or a settings
///    file: hmpc runs them as they are);
///  - when `tuned_dir` is "none".
/// A baseline under the paper preset runs its tuned fields as the default
/// variant's. Only kDefaultTunedDir may lack a runner's file (an installed
/// copy without it runs untuned); another directory must hold every
/// runner's: InputError(`who`, "--tuned", ...) otherwise.
RunnerSettings tuned_runner_settings(const std::string& runner, const ControllerSettings& base,
                                     const std::filesystem::path& tuned_dir, bool hmpc_as_given,
                                     const std::string& who = "hmpc compare");

}  // namespace hmpc
