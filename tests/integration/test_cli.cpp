// The CLI contract: exit codes, files written, no partial output on bad input.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hmpc/io/settings_file.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args, std::string* output = nullptr) {
  return hmpc::testing::run_cli(args, output, "cli");
}

fs::path fresh_dir(const std::string& name) { return hmpc::testing::fresh_temp_dir("cli", name); }
}  // namespace

TEST(Cli, RunWritesSummaryAndLog) {
  const fs::path out = fresh_dir("run");
  std::string text;
  ASSERT_EQ(run("run --robot robots/B.yaml --task tasks/spiral.yaml --controller hmpc --out " +
                    out.string(),
                &text),
            0)
      << text;
  std::ifstream f(out / "summary.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* key : {"robot", "dof", "controller", "completed", "steps", "position_error_m",
                          "orientation_error_rad", "joint_limit_violations", "solve_time_us"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* ax : {"x", "y", "z", "norm"})
    for (const char* st : {"median", "p25", "p75", "p95", "max", "rms"})
      EXPECT_TRUE(j["position_error_m"][ax].contains(st)) << ax << "." << st;
  EXPECT_EQ(j["dof"], 5);
  EXPECT_EQ(j["controller"], "hmpc");
  EXPECT_TRUE(j["completed"].get<bool>());
  std::ifstream log(out / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("t,phase,q_0", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(log, line);) ++rows;
  EXPECT_EQ(rows, j["steps"].get<int>());
}

TEST(Cli, BadInputExitsWithTwoNamesTheFileAndWritesNothing) {
  struct Case {
    std::string args, must_mention;
  };
  const std::vector<Case> cases = {
      {"run --robot robots/does_not_exist.yaml", "does_not_exist.yaml"},
      {"run --robot robots/B.yaml --task tasks/nope.yaml", "nope.yaml"},
      {"run --robot robots/B.yaml --controller pid", "pid"},
      {"run --robot robots/B.yaml --settings tasks/spiral.yaml", "spiral.yaml"},
      {"run --robot", "--help"},
      {"frobnicate", "subcommand"},
  };
  for (const auto& c : cases) {
    const fs::path out = fresh_dir("bad");
    std::string text;
    EXPECT_EQ(run(c.args + " --out " + out.string(), &text), 2) << c.args << "\n" << text;
    EXPECT_NE(text.find(c.must_mention), std::string::npos) << c.args << "\n" << text;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << c.args;
  }
}

TEST(Cli, UnwritableOutputDirectoryIsBadInput) {
  std::string text;
  EXPECT_EQ(run("run --robot robots/B.yaml --out /proc/hmpc_cannot_write_here", &text), 2) << text;
  EXPECT_NE(text.find("--out"), std::string::npos) << text;
}

TEST(Cli, UrdfPrintsTheGeneratedUrdf) {
  std::string text;
  ASSERT_EQ(run("urdf robots/A.yaml", &text), 0) << text;
  EXPECT_NE(text.find("<robot"), std::string::npos);
  EXPECT_NE(text.find("joint_1"), std::string::npos);
}

// docs/settings.md's table is what `hmpc settings --markdown` prints: the
// docs are made from the one description of the settings, never typed.
namespace {
// The table between `<!-- table: COMMAND -->` and `<!-- end of table -->` in `doc`.
std::string table_in(const std::string& path, const std::string& command) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string doc = ss.str();
  const std::string begin = "<!-- table: " + command + " -->\n", end = "<!-- end of table -->";
  const auto b = doc.find(begin);
  if (b == std::string::npos) return "no table of `" + command + "` in " + path;
  const auto e = doc.find(end, b);
  if (e == std::string::npos) return "no end of the table in " + path;
  return doc.substr(b + begin.size(), e - b - begin.size());
}
}  // namespace

TEST(Cli, SettingsDocIsTheGeneratedTable) {
  std::string table, err;
  ASSERT_EQ(hmpc::testing::run_cli_argv({"settings", "--markdown"}, &table, &err, "cli"), 0) << err;
  EXPECT_EQ(table_in("docs/settings.md", "hmpc settings --markdown"), table)
      << "regenerate the table of docs/settings.md with `hmpc settings --markdown`";
  std::string common;
  ASSERT_EQ(
      hmpc::testing::run_cli_argv({"settings", "--markdown", "--common"}, &common, &err, "cli"), 0)
      << err;
  EXPECT_EQ(table_in("docs/formulation.md", "hmpc settings --markdown --common"), common)
      << "regenerate the table of docs/formulation.md with `hmpc settings --markdown --common`";
  // The common table is the full one's first rows, and shorter.
  EXPECT_EQ(table.rfind(common.substr(0, common.size() - 1), 0), 0u);
  EXPECT_LT(common.size(), table.size());
  EXPECT_EQ(hmpc::testing::run_cli_argv({"settings", "--common"}, &common, &err, "cli"), 2);
}

// `hmpc settings` prints a settings file that loads back to the defaults
// (and the paper preset's, with --preset paper).
TEST(Cli, SettingsTemplateLoadsBackToTheDefaults) {
  for (const std::string preset : {"default", "paper"}) {
    std::string text, err;
    ASSERT_EQ(hmpc::testing::run_cli_argv({"settings", "--preset", preset}, &text, &err, "cli"), 0);
    const hmpc::ControllerSettings s = hmpc::parse_controller_settings(text, "template.yaml");
    const hmpc::ControllerSettings want = hmpc::preset_settings(hmpc::preset_from_string(preset));
    EXPECT_EQ(hmpc::to_settings_yaml(s, want), "") << preset;
  }
}
