// Run-time lookup of the shipped data and of package:// roots
// (hmpc/io/data.hpp): the environment first, then where the binaries lie
// (here the build tree: <build>/share/hmpc beside libhmpc).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "hmpc/io/data.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace hmpc {
namespace {

/// Runs `f` from `dir`, back in the old working directory after.
template <class F>
void from_directory(const fs::path& dir, F&& f) {
  const fs::path old = fs::current_path();
  fs::current_path(dir);
  f();
  fs::current_path(old);
}

TEST(DataDir, BuildTreeFindsTheSourceFoldersThroughShareHmpc) {
  unsetenv("HMPC_DATA_DIR");
  const fs::path data = data_dir();
  ASSERT_FALSE(data.empty());
  EXPECT_EQ(data.filename(), "hmpc");
  EXPECT_EQ(data.parent_path().filename(), "share");
  for (const char* d : {"robots", "tasks", "python"})
    EXPECT_TRUE(fs::equivalent(data / d, fs::path(HMPC_SOURCE_DIR) / d)) << d;
}

TEST(DataDir, EnvironmentOverridesAndIsTakenAsGiven) {
  ASSERT_EQ(setenv("HMPC_DATA_DIR", "/no/such/dir", 1), 0);
  EXPECT_EQ(data_dir(), fs::path("/no/such/dir"));
  ASSERT_EQ(setenv("HMPC_DATA_DIR", "", 1), 0);  // empty: as if unset
  EXPECT_NE(data_dir(), fs::path());
  unsetenv("HMPC_DATA_DIR");
}

TEST(ShippedPath, WorkingDirectoryFirstThenDataDirElseAsGiven) {
  unsetenv("HMPC_DATA_DIR");
  // The tests run from the source tree: robots/D.yaml is there.
  EXPECT_EQ(shipped_path("robots/D.yaml"), fs::path("robots/D.yaml"));
  const fs::path empty = testing::temp_path("shipped_path_cwd");
  fs::create_directories(empty);
  from_directory(empty, [] {
    EXPECT_EQ(shipped_path("robots/D.yaml"), data_dir() / "robots/D.yaml");
    EXPECT_EQ(shipped_path("robots/nope.yaml"), fs::path("robots/nope.yaml"));
    EXPECT_EQ(shipped_path("/abs/robots/D.yaml"), fs::path("/abs/robots/D.yaml"));
    // A name the filesystem refuses is "missing", not an exception.
    const std::string too_long(5000, 'x');
    EXPECT_EQ(shipped_path(too_long), fs::path(too_long));
    ASSERT_EQ(setenv("HMPC_DATA_DIR", HMPC_SOURCE_DIR "/tests/data", 1), 0);
    EXPECT_EQ(shipped_path("robot/toy.yaml"),
              fs::path(HMPC_SOURCE_DIR "/tests/data/robot/toy.yaml"));
    unsetenv("HMPC_DATA_DIR");
  });
}

TEST(PackageRoots, EnvironmentThenBesideTheLoadedPinocchio) {
  ASSERT_EQ(setenv("HMPC_PACKAGE_PATH", "/a::/b", 1), 0);
  const std::vector<fs::path> roots = package_roots();
  unsetenv("HMPC_PACKAGE_PATH");
  ASSERT_GE(roots.size(), 4u);
  EXPECT_EQ(roots[0], fs::path("/a"));
  EXPECT_EQ(roots[1], fs::path("/b"));
  // The cmeel prefix of the Pinocchio this test loaded: example-robot-data's URDFs.
  EXPECT_TRUE(fs::exists(roots[2] / "ur_description/urdf/ur5_robot.urdf")) << roots[2];
  EXPECT_EQ(roots[2].parent_path().filename(), "example-robot-data");
  EXPECT_EQ(roots[3].filename(), "share");
}

}  // namespace
}  // namespace hmpc
