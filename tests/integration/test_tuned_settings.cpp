// The shipped tuned settings (settings/tuned/): each is the best candidate
// of its tuning (results/tune/CONTROLLER/, make tune on the benchmark's
// training split), that tuning ranked it no worse than its start point (the
// file it replaced), and tuned for the edge of each arm's speed it still
// completes every shipped arm's task as written (A-E x spiral, square;
// kinematic plant) without a limit violation.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <nlohmann/json.hpp>

#include "hmpc/eval/tune.hpp"
#include "hmpc/io/data.hpp"
#include "hmpc/io/robot_file.hpp"
#include "hmpc/io/settings_file.hpp"
#include "hmpc/io/task_file.hpp"

using namespace hmpc;

namespace {

struct Training {
  std::vector<RobotModel> robots;
  std::vector<TuneCase> cases;
  Training() {
    for (const char* r : {"A", "B", "C", "D", "E"})
      robots.push_back(load_robot(shipped_path(std::string("robots/") + r + ".yaml")));
    for (const auto& m : robots)
      for (const char* t : {"spiral", "square"})
        cases.push_back({&m,
                         load_task(shipped_path(std::string("tasks/") + t + ".yaml")),
                         m.name() + "/" + t,
                         {}});
  }
};

const Training& training() {
  static const Training t;
  return t;
}

ControllerSettings shipped(ControllerKind kind) {
  return load_controller_settings(
      shipped_path(std::string("settings/tuned/") + to_string(kind) + ".yaml"));
}

nlohmann::json tuning(ControllerKind kind) {
  std::ifstream f(shipped_path(std::string("results/tune/") + to_string(kind) + "/tune.json"));
  return nlohmann::json::parse(f);
}

/// `v` as tune evaluates it: 4 significant digits (TuneSettings::significant_digits).
std::string format_significant(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

const ControllerKind kKinds[] = {ControllerKind::Hmpc, ControllerKind::Mpc, ControllerKind::Hqp};

}  // namespace

TEST(TunedSettings, EachShippedFileIsItsTuningsBestAndNoWorseThanItsStart) {
  for (ControllerKind k : kKinds) {
    const nlohmann::json j = tuning(k);
    const ControllerSettings s = shipped(k);
    ASSERT_EQ(j["controller"], to_string(k));
    for (const TuneParameter& p : tune_parameters(k))
      EXPECT_EQ(get_tuned_field(s, p.name), j["tuned"][p.name].get<double>())
          << to_string(k) << " " << p.name;
    // The start point is the committed start file, so the ranking of the
    // tuned file against it can be re-run (make tune).
    const ControllerSettings start = load_controller_settings(
        shipped_path(std::string("results/tune/") + to_string(k) + "/start.yaml"));
    for (const TuneParameter& p : tune_parameters(k))
      EXPECT_EQ(std::stod(format_significant(get_tuned_field(start, p.name))),
                j["start"][p.name].get<double>())
          << to_string(k) << " " << p.name;
    const auto& h = j["history"];
    EXPECT_LE(h[j["best"].get<int>()]["objective"].get<double>(), h[0]["objective"].get<double>());
    // Tuned on the benchmark's cases and conditions (docs/tuning.md).
    const std::string command = j["command"];
    EXPECT_NE(command.find("--cases results/tune/cases.yaml --plant mujoco --servo module"),
              std::string::npos)
        << command;
    EXPECT_NE(command.find("--settings results/tune/" + std::string(to_string(k)) + "/start.yaml"),
              std::string::npos)
        << command;
  }
}

TEST(TunedSettings, EveryShippedArmsTaskAsWrittenCompletesWithoutAViolation) {
  for (ControllerKind k : kKinds) {
    RunOptions opt;
    opt.controller = k;
    const auto s = score_cases(training().cases, {shipped(k)}, opt, 2)[0];
    for (std::size_t c = 0; c < s.size(); ++c) {
      EXPECT_TRUE(s[c].completed) << to_string(k) << " " << training().cases[c].label;
      EXPECT_EQ(s[c].violations, 0) << to_string(k) << " " << training().cases[c].label;
    }
  }
}
