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
}  // namespace

TEST(FuzzRegressions, TaskInputsLoadOrFailWithAnInputError) {
  const auto files = inputs("task");
  EXPECT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(
        hmpc::fuzz::task_input(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()))
        << f;
  }
}

TEST(FuzzRegressions, RobotInputsLoadOrFailWithAnInputError) {
  const auto files = inputs("robot");
  EXPECT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(
        hmpc::fuzz::robot_input(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()))
        << f;
  }
}

TEST(FuzzRegressions, SettingsInputsLoadOrFailWithAnInputError) {
  const auto files = inputs("settings");
  EXPECT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(
        hmpc::fuzz::settings_input(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()))
        << f;
  }
}

TEST(FuzzRegressions, CaseFileInputsLoadOrFailWithAnInputError) {
  const auto files = inputs("cases");
  EXPECT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(
        hmpc::fuzz::cases_input(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()))
        << f;
  }
}

TEST(FuzzRegressions, StepInputsKeepTheStepsContract) {
  const auto files = inputs("step");
  EXPECT_GE(files.size(), 3u);
  for (const auto& f : files) {
    const std::string s = read(f);
    EXPECT_NO_THROW(
        hmpc::fuzz::step_input(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()))
        << f;
  }
}
