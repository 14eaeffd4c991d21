#pragma once
/// \file robot_file.hpp
/// Robot YAML files, either form (docs/modules.md): (a) `urdf:` with
/// `ee_frame:`, (b) `modules:`. The io layer reads and checks the file,
/// resolves `package://` URIs and reads the URDF text into a
/// RobotDescription; RobotModel (robot layer) builds the model from it.
#include <cstddef>
#include <filesystem>

#include "hmpc/robot/robot_model.hpp"

namespace hmpc {

/// What a robot file may hold, checked before anything large is parsed or
/// allocated (docs/errors.md). RobotBounds (robot_model.hpp) has the bounds
/// of the model itself (DoF, URDF tree depth, segment lengths).
struct RobotFileLimits {
  static constexpr std::size_t max_bytes = std::size_t{1} << 20;        ///< the robot YAML
  static constexpr std::size_t max_urdf_bytes = std::size_t{16} << 20;  ///< the URDF of form (a)
  static constexpr int max_modules = 256;                               ///< entries of `modules:`
};

/// Parse a robot YAML (either form). `package://PACKAGE/PATH` URIs in
/// `urdf:` resolve against the folders of $HMPC_PACKAGE_PATH (':'-separated),
/// then the installed share folders (example-robot-data); a relative path
/// against the YAML's folder. Throws InputError naming the file, the field
/// and the line on bad input (docs/errors.md): a file that is not a regular
/// file or is over RobotFileLimits, more than one YAML document, a name
/// with control characters, a module length over
/// RobotBounds::max_segment_length, a twist outside [-360, 360] deg.
RobotDescription load_robot_description(const std::filesystem::path& yaml_file);

/// The robot of a robot YAML: RobotModel(load_robot_description(yaml_file)).
RobotModel load_robot(const std::filesystem::path& yaml_file);

}  // namespace hmpc
