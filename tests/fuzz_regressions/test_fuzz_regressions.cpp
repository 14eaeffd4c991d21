// Replays every input kept under tests/fuzz_regressions/{task,robot,settings,step,cases}/ (crashes
// and slow inputs found by `make fuzz`, and hand-written hostile inputs)
// through the same entry points as the fuzz targets: each must either load or
// be refused with an InputError. In the sanitizer build this also replays
// them under ASan/UBSan.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../../fuzz/loaders.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> inputs(const std::string& kind) {
  std::vector<fs::path> v;
  for (const auto& e : fs::directory_iterator(fs::path("tests/fuzz_regressions") / kind))
    if (e.is_regular_file()) v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}
std::string read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
/// Every kept input of `kind` (at least 3) through `entry`, the fuzz
/// target's own entry point, which must not throw.
void replay(const std::string& kind, void (*entry)(const std::uint8_t*, std::size_t)) {
  const auto files = inputs(kind);
  EXPECT_GE(files.size(), 3u) << kind;
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(entry(reinterpret_cast<const std::uint8_t*>(s.data()), s.size())) << f;
  }
}
}  // namespace

TEST(FuzzRegressions, TaskInputsLoadOrFailWithAnInputError) {
  replay("task", hmpc::fuzz::task_input);
}

TEST(FuzzRegressions, RobotInputsLoadOrFailWithAnInputError) {
  replay("robot", hmpc::fuzz::robot_input);
}

TEST(FuzzRegressions, SettingsInputsLoadOrFailWithAnInputError) {
  replay("settings", hmpc::fuzz::settings_input);
}

TEST(FuzzRegressions, CaseFileInputsLoadOrFailWithAnInputError) {
  replay("cases", hmpc::fuzz::cases_input);
}

TEST(FuzzRegressions, StepInputsKeepTheStepsContract) { replay("step", hmpc::fuzz::step_input); }
