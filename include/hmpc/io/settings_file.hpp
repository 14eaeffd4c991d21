#pragma once
/// \file settings_file.hpp
/// Controller settings files (YAML): `setting: value` for any field of
/// ControllerSettings (include/hmpc/control/settings.hpp).
#include <filesystem>
#include <string>

#include "hmpc/control/settings.hpp"

namespace hmpc {

/// `base` overridden by the keys of a YAML file (same names as the fields;
/// `priority_mode: inequality|equality`), then validated. Unknown keys,
/// wrong types and out-of-range values throw InputError naming file, field
/// and line.
ControllerSettings load_controller_settings(const std::filesystem::path& yaml_file,
                                            ControllerSettings base = {});

}  // namespace hmpc
