// hmpc tune from the command line (its files reproduce what it evaluated,
// the same seed gives the same file, bad input writes nothing) and compare's
// use of the shipped tuned settings.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hmpc/eval/tune.hpp"
#include "hmpc/io/settings_file.hpp"
#include "support/run_cli.hpp"

namespace fs = std::filesystem;

namespace {
int run(const std::string& args, std::string* output = nullptr) {
  return hmpc::testing::run_cli(args, output, "tune_cli");
}
fs::path fresh_dir(const std::string& name) {
  return hmpc::testing::fresh_temp_dir("tune_cli", name);
}
std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
const std::string kSmall =
    "tune --controller hqp --robots robots/E.yaml --tasks tasks/square.yaml --budget 7 --seed 3 ";
}  // namespace

TEST(TuneCli, WritesSettingsThatReproduceTheBestCandidateExactly) {
  const fs::path out = fresh_dir("small");
  std::string text;
  ASSERT_EQ(run(kSmall + "--out " + out.string(), &text), 0) << text;
  const auto j = nlohmann::json::parse(slurp(out / "tune.json"));
  ASSERT_EQ(j["history"].size(), 8u);
  const hmpc::ControllerSettings s = hmpc::load_controller_settings(out / "settings.yaml");
  for (const auto& p : hmpc::tune_parameters(hmpc::ControllerKind::Hqp))
    EXPECT_EQ(hmpc::get_tuned_field(s, p.name), j["tuned"][p.name].get<double>()) << p.name;
  // The best is the lowest objective of the history, and no worse than the start.
  const int best = j["best"];
  for (const auto& h : j["history"])
    EXPECT_LE(j["history"][best]["objective"].get<double>(), h["objective"].get<double>());
  // Only the searched fields are in the file.
  EXPECT_EQ(slurp(out / "settings.yaml").find("dt:"), std::string::npos);
}

TEST(TuneCli, TheFileAloneGivesTheBestCandidateWhenTheBaseSetsFieldsTheSearchLeavesAlone) {
  const fs::path out = fresh_dir("base_fields");
  fs::create_directories(out);
  const fs::path base = out / "base.yaml";
  std::ofstream(base) << "velocity_source: measured\nN_h: 8\nN_l: 8\nerror_saturation: 0.5\n";
  std::string text;
  ASSERT_EQ(run(kSmall + "--settings " + base.string() + " --out " + (out / "t").string(), &text),
            0)
      << text;
  const std::string file = slurp(out / "t" / "settings.yaml");
  // Loaded over the defaults (not over the base), the file gives the base's
  // unsearched choices and the search's values.
  const hmpc::ControllerSettings s = hmpc::load_controller_settings(out / "t" / "settings.yaml");
  EXPECT_EQ(s.arm.velocity_source, hmpc::VelocitySource::Measured) << file;
  EXPECT_EQ(s.N_h, 8) << file;
  const auto j = nlohmann::json::parse(slurp(out / "t" / "tune.json"));
  for (const auto& p : hmpc::tune_parameters(hmpc::ControllerKind::Hqp))
    EXPECT_EQ(hmpc::get_tuned_field(s, p.name), j["tuned"][p.name].get<double>()) << p.name;
  // A searched field is written once, with the search's value.
  EXPECT_EQ(file.find("error_saturation:"), file.rfind("error_saturation:")) << file;
}

TEST(TuneCli, APaperPresetBaseWritesAFileThatLoadsBackToIt) {
  const fs::path out = fresh_dir("paper_base");
  std::string text;
  ASSERT_EQ(run("tune --controller hmpc --robots robots/E.yaml --tasks tasks/square.yaml "
                "--budget 0 --preset paper --out " +
                    out.string(),
                &text),
            0)
      << text;
  const std::string file = slurp(out / "settings.yaml");
  const hmpc::ControllerSettings s = hmpc::load_controller_settings(out / "settings.yaml");
  EXPECT_EQ(s.preset, hmpc::Preset::Paper) << file;
  const auto j = nlohmann::json::parse(slurp(out / "tune.json"));
  for (const auto& p : hmpc::tune_parameters(hmpc::ControllerKind::Hmpc)) {
    EXPECT_EQ(hmpc::get_tuned_field(s, p.name), j["tuned"][p.name].get<double>()) << p.name;
    EXPECT_EQ(file.find(p.name + ":"), file.rfind(p.name + ":")) << file;
  }
}

TEST(TuneCli, TheSameSeedWritesTheSameFile) {
  const fs::path a = fresh_dir("seed_a"), b = fresh_dir("seed_b");
  ASSERT_EQ(run(kSmall + "--threads 1 --out " + a.string()), 0);
  ASSERT_EQ(run(kSmall + "--threads 2 --out " + b.string()), 0);
  EXPECT_EQ(slurp(a / "settings.yaml"), slurp(b / "settings.yaml"));
  auto ja = nlohmann::json::parse(slurp(a / "tune.json"));
  auto jb = nlohmann::json::parse(slurp(b / "tune.json"));
  EXPECT_EQ(ja["history"], jb["history"]);
}

TEST(TuneCli, HeldOutCasesAreEveryNewPair) {
  const fs::path out = fresh_dir("holdout");
  std::string text;
  ASSERT_EQ(run("tune --controller hqp --robots robots/E.yaml --tasks tasks/square.yaml --budget 0 "
                "--holdout-robots robots/B.yaml --holdout-tasks tasks/zigzag.yaml --out " +
                    out.string(),
                &text),
            0)
      << text;
  const auto j = nlohmann::json::parse(slurp(out / "tune.json"));
  std::vector<std::string> cases;
  for (const auto& c : j["holdout"]["start_cases"]) cases.push_back(c["case"]);
  EXPECT_EQ(cases, (std::vector<std::string>{"morphology_B/square", "morphology_B/zigzag",
                                             "morphology_E/zigzag"}));
}

TEST(TuneCli, ACaseFileRunsEachCaseAtItsSpeedOncePerRunSeed) {
  // A relative task path resolves against the case file's folder.
  const fs::path out = fresh_dir("cases"), dir = fresh_dir("cases_in");
  fs::create_directories(dir);
  fs::copy_file("tasks/square.yaml", dir / "sq.yaml");
  {
    std::ofstream f(dir / "cases.yaml");
    f << "training:\n  - {robot: " << fs::absolute("robots/E.yaml").string()
      << ", task: sq.yaml, speed: 2}\n  - {robot: " << fs::absolute("robots/E.yaml").string()
      << ", task: sq.yaml}\nheldout:\n  - {robot: " << fs::absolute("robots/B.yaml").string()
      << ", task: sq.yaml, speed: 1.5}\n";
  }
  std::string text;
  ASSERT_EQ(run("tune --controller hqp --budget 0 --noise-q 1e-4 --run-seeds 1 2 --cases " +
                    (dir / "cases.yaml").string() + " --out " + out.string(),
                &text),
            0)
      << text;
  const auto j = nlohmann::json::parse(slurp(out / "tune.json"));
  std::vector<std::string> train, hold;
  std::vector<double> medians;
  for (const auto& c : j["training"]["start_cases"]) {
    train.push_back(c["case"]);
    medians.push_back(c["high_median_m"]);
  }
  for (const auto& c : j["holdout"]["start_cases"]) hold.push_back(c["case"]);
  EXPECT_EQ(train,
            (std::vector<std::string>{"morphology_E/square@2#1", "morphology_E/square@2#2",
                                      "morphology_E/square@1#1", "morphology_E/square@1#2"}));
  EXPECT_EQ(hold,
            (std::vector<std::string>{"morphology_B/square@1.5#1", "morphology_B/square@1.5#2"}));
  // The seeds draw different noise, and the speed is applied.
  ASSERT_EQ(medians.size(), 4u);
  EXPECT_NE(medians[0], medians[1]);
  EXPECT_NE(medians[0], medians[2]);
  const std::string command = j["command"];
  EXPECT_NE(command.find("--cases "), std::string::npos) << command;
  EXPECT_NE(command.find("--noise-q 0.0001 --run-seeds 1 2"), std::string::npos) << command;
  EXPECT_EQ(command.find("--robots"), std::string::npos) << command;
  EXPECT_EQ(j["conditions"]["plant"], "kinematic");
  EXPECT_EQ(j["conditions"]["noise_q_rad"], 1e-4);
  EXPECT_EQ(j["start"], j["tuned"]);  // budget 0: the start is the best
}

TEST(TuneCli, ACaseFilesRefusalsNameTheCaseAndItsLine) {
  const fs::path dir = fresh_dir("cases_bad");
  fs::create_directories(dir);
  auto refusal = [&](const std::string& body, const std::string& flags = "") {
    fs::remove_all(dir / "out");
    {
      std::ofstream f(dir / "c.yaml");
      f << body;
    }
    std::string text;
    EXPECT_EQ(run("tune --controller hqp --budget 0 " + flags + "--cases " +
                      (dir / "c.yaml").string() + " --out " + (dir / "out").string(),
                  &text),
              2)
        << text;
    EXPECT_FALSE(fs::exists(dir / "out"));
    return text;
  };
  const std::string e = fs::absolute("robots/E.yaml").string();
  // A task path is the case file's, never the shipped copy of the same name.
  std::string t = refusal("training:\n  - {robot: " + e + ", task: tasks/square.yaml}\n");
  EXPECT_NE(t.find("c.yaml:2: training[0].task:"), std::string::npos) << t;
  // A speed the task's own `speed:` takes past the limit is named by the case's speed.
  {
    std::ofstream f(dir / "fast.yaml");
    f << slurp("tasks/square.yaml") << "speed: 2\n";
  }
  t = refusal("training:\n  - {robot: " + e + ", task: fast.yaml, speed: 60}\n");
  EXPECT_NE(t.find("c.yaml:2: training[0].speed:"), std::string::npos) << t;
  // A seed given twice would count every case twice.
  t = refusal("training:\n  - {robot: " + e +
                  ", task: " + fs::absolute("tasks/square.yaml").string() + "}\n",
              "--run-seeds 3 3 ");
  EXPECT_NE(t.find("hmpc tune: --run-seeds: seed 3 is given twice"), std::string::npos) << t;
}

TEST(TuneCli, BadInputExitsWithTwoAndWritesNothing) {
  const fs::path out = fresh_dir("bad");
  std::string text;
  EXPECT_EQ(run(kSmall + "--budget -1 --out " + out.string(), &text), 2);
  EXPECT_NE(text.find("budget"), std::string::npos) << text;
  EXPECT_EQ(run(kSmall + "--threads 0 --out " + out.string(), &text), 2);
  EXPECT_NE(text.find("threads"), std::string::npos) << text;
  EXPECT_EQ(run("tune --controller pid --out " + out.string(), &text), 2);
  EXPECT_EQ(run("tune --controller hqp --tasks tests/data/task/orientation_high.yaml --out " +
                    out.string(),
                &text),
            2);
  EXPECT_NE(text.find("priorities"), std::string::npos) << text;
  EXPECT_NE(text.find("orientation_high.yaml"), std::string::npos) << text;
  EXPECT_EQ(run(kSmall + "--holdout-robots robots/nope.yaml --out " + out.string(), &text), 2);
  EXPECT_EQ(run(kSmall + "--preset paper --out " + out.string(), &text), 2);
  EXPECT_NE(text.find("hmpc tune: --preset: the paper preset forces"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CompareCli, BaselinesRunTheirShippedTunedSettingsUnlessTold) {
  const std::string base =
      "compare --robots robots/E.yaml --task tasks/square.yaml --controllers hmpc hqp --no-report ";
  auto tuned_of = [](const fs::path& dir) {
    return nlohmann::json::parse(slurp(dir / "summary.json"))["tuned_settings"];
  };
  const fs::path d1 = fresh_dir("cmp_tuned"), d2 = fresh_dir("cmp_none"),
                 d3 = fresh_dir("cmp_paper");
  std::string text;
  ASSERT_EQ(run(base + "--out " + d1.string(), &text), 0) << text;
  auto t = tuned_of(d1);
  ASSERT_TRUE(t["hqp"].is_string()) << t;
  EXPECT_NE(t["hqp"].get<std::string>().find("settings/tuned/hqp.yaml"), std::string::npos);
  ASSERT_TRUE(t["hmpc"].is_string()) << t;
  ASSERT_EQ(run(base + "--tuned none --out " + d2.string(), &text), 0) << text;
  EXPECT_TRUE(tuned_of(d2)["hqp"].is_null());
  // A preset is run as it is; the baselines keep their tuned fields.
  ASSERT_EQ(run(base + "--preset paper --out " + d3.string(), &text), 0) << text;
  EXPECT_TRUE(tuned_of(d3)["hmpc"].is_null());
  EXPECT_TRUE(tuned_of(d3)["hqp"].is_string());
  // The tuned run differs from the untuned one (the file is really applied).
  auto med = [](const fs::path& dir) {
    const auto j = nlohmann::json::parse(slurp(dir / "morphology_E/hqp/summary.json"));
    return j["position_error_m"]["norm"]["median"].get<double>();
  };
  EXPECT_NE(med(d1), med(d2));
  // Under the paper preset a baseline runs its tuned fields labelled default.
  const auto hqp_paper =
      nlohmann::json::parse(slurp(d3 / "morphology_E/hqp/summary.json"))["preset"];
  const auto hmpc_paper =
      nlohmann::json::parse(slurp(d3 / "morphology_E/hmpc/summary.json"))["preset"];
  EXPECT_EQ(hqp_paper, "default");
  EXPECT_EQ(hmpc_paper, "paper");
  // A settings file given: hmpc runs it as it is, the baselines keep theirs.
  const fs::path d5 = fresh_dir("cmp_settings");
  ASSERT_EQ(run(base + "--settings tests/data/settings_paper.yaml --out " + d5.string(), &text), 0)
      << text;
  EXPECT_TRUE(tuned_of(d5)["hmpc"].is_null());
  EXPECT_TRUE(tuned_of(d5)["hqp"].is_string());
  const fs::path d4 = fresh_dir("cmp_missing");
  EXPECT_EQ(run(base + "--tuned /nonexistent/dir --out " + d4.string(), &text), 2);
  EXPECT_NE(text.find("--tuned"), std::string::npos) << text;
}
