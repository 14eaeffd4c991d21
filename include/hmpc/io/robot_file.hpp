#pragma once
/// \file robot_file.hpp
/// Robot YAML files, either form (docs/modules.md): (a) `urdf:` with
/// `ee_frame:`, (b) `modules:`. The io layer reads and checks the file,
/// resolves `package://` URIs and reads the URDF text into a
/// RobotDescription; RobotModel (robot layer) builds the model from it.
#include <filesystem>

#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// Parse a robot YAML (either form). `package://PACKAGE/PATH` URIs in
/// `urdf:` resolve against the folders of $HMPC_PACKAGE_PATH (':'-separated),
/// then the installed share folders (example-robot-data); a relative path
/// against the YAML's folder. Throws InputError naming the file, the field
/// and the line on bad input (docs/errors.md).
RobotDescription load_robot_description(const std::filesystem::path& yaml_file);

}  // namespace hmpc
