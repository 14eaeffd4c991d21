#pragma once
/// \file data.hpp
/// Where hmpc finds files at run time: its shipped data (robots/, tasks/,
/// python/) and the roots of `package://` URIs. No path is compiled in:
/// everything is found from the environment or from where the binaries lie
/// (docs/install.md).
#include <filesystem>
#include <vector>

namespace hmpc {

/// The folder holding the shipped robots/, tasks/ and python/, the first of:
///  1. `$HMPC_DATA_DIR` when set and non-empty, as given (not checked);
///  2. relative to the folder DIR of the binary that holds hmpc's code
///     (libhmpc.so, or the executable a static hmpc is linked into), the
///     first that is a directory: DIR/<libdir to datadir>/hmpc of the
///     install layout (`../share/hmpc` for lib/), DIR/../share/hmpc,
///     DIR/share/hmpc (the build tree: <build>/share/hmpc);
///  3. otherwise an empty path.
/// Looked up at each call (the environment may change); never throws.
std::filesystem::path data_dir();

/// A shipped file or folder `rel` (e.g. "robots/D.yaml"): `rel` itself when
/// it is absolute or exists (relative to the working directory), else
/// data_dir() / rel when that exists, else `rel` unchanged (so a loader's
/// error names the path as given). Never throws: a path the filesystem
/// rejects counts as missing.
std::filesystem::path shipped_path(const std::filesystem::path& rel);

/// The folders a `package://PKG/PATH` URI is looked up in, as ROOT/PKG/PATH,
/// in order:
///  1. every non-empty entry of the colon-separated `$HMPC_PACKAGE_PATH`;
///  2. beside the Pinocchio library this process has loaded (PREFIX/lib/
///     libpinocchio_*.so, e.g. the venv's cmeel.prefix):
///     PREFIX/share/example-robot-data/robots, then PREFIX/share.
/// Roots are listed whether they exist or not. Never throws.
std::vector<std::filesystem::path> package_roots();

}  // namespace hmpc
