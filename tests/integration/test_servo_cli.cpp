// --servo on the commands that run a loop (docs/plant.md): `ideal` is the
// default path byte for byte (the log without its wall-time column, the
// summary without its wall times), `module` is recorded in every summary
// and refused without the mujoco plant; hmpc with the module servo tracks
// D's spiral within its torque limits.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hmpc/eval/run.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/task_file.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {

int run(const std::string& args, std::string* output = nullptr) {
  return hmpc::testing::run_cli(args, output, "servo_cli");
}
fs::path fresh_dir(const std::string& name) {
  return hmpc::testing::fresh_temp_dir("servo_cli", name);
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// log.csv without the column `solve_us` (a wall time), line by line.
std::vector<std::string> log_without_wall_time(const fs::path& file) {
  std::ifstream f(file);
  std::vector<std::string> rows;
  int drop = -1;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (drop < 0) {
      for (std::size_t i = 0; i < cells.size(); ++i)
        if (cells[i] == "solve_us") drop = static_cast<int>(i);
      EXPECT_GE(drop, 0) << "no solve_us column: " << line;
    }
    std::string out;
    for (std::size_t i = 0; i < cells.size(); ++i)
      if (static_cast<int>(i) != drop) out += cells[i] + ",";
    rows.push_back(out);
  }
  return rows;
}

/// summary.json as written, less its wall times (the steps over the
/// budget among them).
std::string summary_without_wall_time(const fs::path& file) {
  nlohmann::json j = nlohmann::json::parse(read(file));
  j.erase("solve_time_us");
  j.erase("stage_time_us");
  j.erase("deadline_misses");
  if (j.contains("deadline")) j["deadline"].erase("misses");
  return j.dump(2);
}

}  // namespace

TEST(ServoCli, IdealIsTheDefaultByteForByte) {
  const fs::path a = fresh_dir("default"), b = fresh_dir("ideal");
  std::string text;
  ASSERT_EQ(run("run --robot robots/D.yaml --plant mujoco --delay --noise-q 1e-4 --noise-v 1e-3 "
                "--model-error 0.1 --seed 3 --out " +
                    a.string(),
                &text),
            0)
      << text;
  ASSERT_EQ(run("run --robot robots/D.yaml --plant mujoco --servo ideal --delay --noise-q 1e-4 "
                "--noise-v 1e-3 --model-error 0.1 --seed 3 --out " +
                    b.string(),
                &text),
            0)
      << text;
  const auto la = log_without_wall_time(a / "log.csv"), lb = log_without_wall_time(b / "log.csv");
  ASSERT_EQ(la.size(), 3002u);
  EXPECT_TRUE(la == lb) << "log.csv differs";
  EXPECT_EQ(summary_without_wall_time(a / "summary.json"),
            summary_without_wall_time(b / "summary.json"));
  EXPECT_EQ(nlohmann::json::parse(read(a / "summary.json"))["servo"], "ideal");
  // The module servo is another run: the comparison can tell them apart.
  const fs::path c = fresh_dir("module");
  ASSERT_EQ(run("run --robot robots/D.yaml --plant mujoco --servo module --delay --noise-q 1e-4 "
                "--noise-v 1e-3 --model-error 0.1 --seed 3 --out " +
                    c.string(),
                &text),
            0)
      << text;
  EXPECT_FALSE(la == log_without_wall_time(c / "log.csv"));
  const auto j = nlohmann::json::parse(read(c / "summary.json"));
  EXPECT_EQ(j["servo"], "module");
  EXPECT_EQ(j["plant"], "mujoco");
}

TEST(ServoCli, ModuleNeedsTheMujocoPlantAndUnknownProfilesAreRefused) {
  for (const std::string cmd : {"run --robot robots/A.yaml", "compare --robots robots/A.yaml",
                                "sweep --count 1", "bench --robot robots/A.yaml"}) {
    SCOPED_TRACE(cmd);
    const fs::path out = fresh_dir("refused");
    const std::string target = cmd.rfind("bench", 0) == 0 ? " --json " + (out / "b.json").string()
                                                          : " --out " + out.string();
    std::string text;
    EXPECT_EQ(run(cmd + " --servo module" + target, &text), 2) << text;
    EXPECT_NE(text.find("--servo: the kinematic plant has no joint servo; add --plant mujoco"),
              std::string::npos)
        << text;
    EXPECT_EQ(run(cmd + " --plant mujoco --servo perfect" + target, &text), 2) << text;
    EXPECT_NE(text.find("--servo: expected ideal or module, got 'perfect'"), std::string::npos)
        << text;
    EXPECT_FALSE(fs::exists(out)) << "nothing written";
  }
}

TEST(ServoCli, EveryCommandRecordsTheServo) {
  std::string text;
  const fs::path c = fresh_dir("compare");
  ASSERT_EQ(run("compare --robots robots/A.yaml --controllers hqp --plant mujoco --servo module "
                "--no-report --out " +
                    c.string(),
                &text),
            0)
      << text;
  EXPECT_EQ(nlohmann::json::parse(read(c / "summary.json"))["servo"], "module");
  const fs::path s = fresh_dir("sweep");
  ASSERT_EQ(
      run("sweep --count 1 --controller hqp --plant mujoco --servo module --out " + s.string(),
          &text),
      0)
      << text;
  EXPECT_EQ(nlohmann::json::parse(read(s / "summary.json"))["servo"], "module");
  const fs::path b = fresh_dir("bench");
  fs::create_directories(b);
  ASSERT_EQ(run("bench --robot robots/A.yaml --speed 3 --plant mujoco --servo module --json " +
                    (b / "bench.json").string(),
                &text),
            0)
      << text;
  EXPECT_NE(text.find("mujoco plant (servo module)"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(read(b / "bench.json"));
  EXPECT_EQ(j["plant"], "mujoco");
  EXPECT_EQ(j["servo"], "module");
}

// The library path: the module servo through run_closed_loop, and the
// refusal of a module servo on the kinematic plant (RunOptions::validate).
TEST(ServoLoop, HmpcWithTheModuleServoTracksDsSpiralInsideItsLimits) {
  using namespace hmpc;
  const RobotModel model = load_robot("robots/D.yaml");
  const TaskSpec task = load_task("tasks/spiral.yaml");
  RunOptions opt;
  opt.plant = PlantKind::Mujoco;
  opt.servo.profile = ServoProfile::Module;
  const RunResult r = run_closed_loop(model, task, opt);
  const RunSummary& s = r.summary;
  std::printf("[ module   ] D spiral, hmpc: median %.1f um, max %.1f um, max |tau|/limit %.3f\n",
              1e6 * s.position_error[3].median, 1e6 * s.position_error[3].max, s.torque_max_ratio);
  EXPECT_EQ(s.servo, "module");
  EXPECT_TRUE(s.ran_to_end);
  EXPECT_FALSE(s.plant_diverged);
  EXPECT_EQ(s.violations.total(), 0);
  EXPECT_EQ(s.torque_clamps, 0);
  EXPECT_LT(s.position_error[3].max, 5e-3);  // the closed loop holds: not a figure of merit
  RunOptions kin;
  kin.servo.profile = ServoProfile::Module;
  try {
    kin.validate();
    ADD_FAILURE() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("servo.profile"), std::string::npos) << e.what();
  }
}
