// The many-run commands' files (results.hpp), with nlohmann::json (keys in
// its sorted order, two-space indent, a final newline).
#include "hmpc/io/results.hpp"

#include <cassert>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "hmpc/io/output.hpp"
#include "hmpc/io/run_files.hpp"
#include "hmpc/robot/kinematics.hpp"
#include "json_objects.hpp"

namespace hmpc {

std::vector<std::string> robot_dirs(const std::vector<RobotModel>& robots) {
  std::vector<std::string> dirs;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string d = safe_file_name(robots[i].name());
    for (std::size_t k = 0; k < i; ++k)
      if (dirs[k] == d)
        throw InputError(robots[i].description().source.string(), "name",
                         "'" + robots[i].name() + "' gives the run directory '" + d + "', as '" +
                             robots[k].name() + "' of " + robots[k].description().source.string() +
                             " does; give each robot its own name",
                         robots[i].description().name_line);
    dirs.push_back(d);
  }
  return dirs;
}

std::string compare_summary_json(const CompareOptions& o, const CompareResult& result,
                                 const std::vector<std::string>& dirs) {
  nlohmann::json all = {{"task", o.task.name},
                        {"plant", to_string(o.run.plant)},
                        {"servo", servo_name(o.run.plant, o.run.servo)},
                        {"robots", nlohmann::json::array()},
                        {"controllers", o.runners},
                        {"tuned_settings", nlohmann::json::object()},
                        {"runs", nlohmann::json::array()}};
  for (const RobotModel& m : o.robots) all["robots"].push_back(m.name());
  for (std::size_t c = 0; c < o.runners.size(); ++c)
    all["tuned_settings"][o.runners[c]] = o.settings[c].tuned_file.empty()
                                              ? nlohmann::json(nullptr)
                                              : nlohmann::json(o.settings[c].tuned_file);
  for (const CompareResult::Entry& e : result.runs)
    all["runs"].push_back({{"robot", o.robots[e.robot].name()},
                           {"controller", e.runner},
                           {"dir", dirs[e.robot] + "/" + e.runner},
                           {"summary", detail::summary_object(e.summary)}});
  return all.dump(2) + "\n";
}

namespace {

nlohmann::json stats3(const Stats& s) {
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::json reasons_json(const std::array<int, static_cast<int>(FallbackReason::Count)>& n) {
  nlohmann::json fr = nlohmann::json::object();
  for (int k = 1; k < static_cast<int>(FallbackReason::Count); ++k)
    if (n[k] > 0) fr[to_string(static_cast<FallbackReason>(k))] = n[k];
  return fr;
}

nlohmann::json arm_json(const SweepArm& a) {
  const RunSummary& s = a.summary;
  const RunDiagnosis& dg = a.diagnosis;
  nlohmann::json diag = {{"rms_jerk", dg.rms_jerk},
                         {"jumps_free", dg.jumps_free},
                         {"jumps_forced", dg.jumps_forced},
                         {"sigma_min", dg.sigma_min},
                         {"sigma_min_t", dg.sigma_min_t},
                         {"worst_error_m", dg.worst_error},
                         {"worst_t", dg.worst_t},
                         {"worst_limit_joint", dg.worst_limit_joint},
                         {"worst_limit_distance", dg.worst_limit_distance},
                         {"end_error_m", dg.end_error}};
  if (dg.lost_step >= 0) {
    diag["lost_t"] = dg.lost_t;
    diag["lost_sigma_min"] = dg.lost_sigma_min;
  }
  nlohmann::json oracle = nullptr;
  if (a.oracle) {
    const RunSummary& os = *a.oracle;
    oracle = {{"completed", os.completed},
              {"position_m", stats3(os.position_error[3])},
              {"status", to_string(os.oracle->status)},
              {"iterations", os.oracle->iterations},
              {"joint_limit_violations", os.violations.total()}};
  }
  nlohmann::json plim = nlohmann::json::array();
  for (const auto& l : a.arm.position_limits) plim.push_back({l[0], l[1]});
  const Vector& home = a.arm.home;
  return {{"index", a.index},
          {"name", a.name},
          {"modules", describe_modules(a.arm.modules)},
          {"modules_yaml", modules_to_yaml(a.arm.modules)},
          {"dof", s.dof},
          {"home", std::vector<double>(home.data(), home.data() + home.size())},
          {"reach_m", a.arm.model.reach()},
          {"sigma_min_home", a.arm.sigma_min},
          {"position_limits", plim},
          {"completed", s.completed},
          {"class", a.cls},
          {"oracle", oracle},
          {"ran_to_end", s.ran_to_end},
          {"errors",
           {{"position_m", stats3(s.position_error[3])},
            {"orientation_rad", stats3(s.orientation_error[3])}}},
          {"joint_limit_violations", s.violations.total()},
          {"fallbacks", s.fallbacks},
          {"fallback_reasons", reasons_json(s.fallback_reasons)},
          {"peak", {{"qdot", s.peak_qdot}, {"qddot", s.peak_qddot}, {"jerk", s.peak_jerk}}},
          {"diagnosis", diag}};
}

}  // namespace

std::string sweep_summary_json(const SweepOptions& o, const SweepResult& r, const SweepEcho& echo) {
  nlohmann::json arms = nlohmann::json::array(), timing = nlohmann::json::array();
  for (const SweepArm& a : r.arms) {
    arms.push_back(arm_json(a));
    // Wall-clock figures are kept apart: everything else is reproducible from the seed.
    timing.push_back({{"index", a.index},
                      {"solve_time_us",
                       {{"median", a.summary.solve_time_us.median},
                        {"p99", a.summary.solve_time_us.p99},
                        {"max", a.summary.solve_time_us.max}}}});
  }
  nlohmann::json slowest = nlohmann::json::array();
  for (const auto& [index, us] : r.slowest) slowest.push_back({{"index", index}, {"max_us", us}});
  const nlohmann::json j = {
      {"count", static_cast<int>(o.indices.size())},
      {"indices", echo.indices_given ? nlohmann::json(o.indices) : nlohmann::json(nullptr)},
      {"seed", o.seed},
      {"dof_min", o.arms.dof_min},
      {"dof_max", o.arms.dof_max},
      {"task", o.task ? o.task->name : "spiral_scaled"},
      {"controller", runner_name(o.run)},
      {"plant", to_string(o.run.plant)},
      {"servo", servo_name(o.run.plant, o.run.servo)},
      {"disturbances", detail::disturbances_object(o.run.disturbances, o.run.inform_controller)},
      {"limits", echo.symmetric_limits ? "symmetric" : "random"},
      {"completed", r.completed},
      {"ran_to_end", r.ran_to_end},
      {"joint_limit_violations", r.violations},
      {"fallbacks", r.fallbacks},
      {"fallback_reasons", reasons_json(r.fallback_reasons)},
      {"position_error_m",
       {{"per_arm_median", stats3(r.per_arm_median_error)},
        {"per_arm_max", stats3(r.per_arm_max_error)}}},
      {"arms", arms},
      {"classes", o.oracle ? nlohmann::json{{"completed", r.completed},
                                            {"lost", r.lost},
                                            {"infeasible", r.infeasible}}
                           : nlohmann::json(nullptr)},
      {"timing",
       {{"per_arm_p99_us", stats3(r.per_arm_p99_us)},
        {"per_arm_max_us", stats3(r.per_arm_max_us)},
        {"per_arm_p99_over_median", stats3(r.per_arm_p99_ratio)},
        {"per_arm_max_over_median", stats3(r.per_arm_max_ratio)},
        {"deadline_misses", r.deadline_misses},
        {"slowest", slowest},
        {"arms", timing}}},
  };
  return j.dump(2) + "\n";
}

std::string long_run_json(const LongRunResult& r) {
  const nlohmann::json j = {
      {"robot", r.robot},
      {"controller", r.controller},
      {"plant", r.plant},
      {"servo", r.servo},
      {"steps", r.steps},
      {"dt", r.dt},
      {"task_period_s", r.task_period},
      {"rss_kib", {{"start", r.rss_start}, {"blocks", r.rss_blocks}, {"end", r.rss_end}}},
      {"window", r.window},
      {"solve_median_us", {{"first", r.first_solve_median}, {"last", r.last_solve_median}}},
      {"position_error_median_m", {{"first", r.first_error_median}, {"last", r.last_error_median}}},
      {"position_error_max_m", r.worst_error},
      {"joint_limit_violations", r.violations},
      {"fallbacks", r.fallbacks},
      {"rejected", r.rejected}};
  return j.dump(2) + "\n";
}

namespace {

nlohmann::json scores_json(const std::vector<TuneCase>& cases, const std::vector<CaseScore>& s,
                           const std::vector<double>& bounds) {
  nlohmann::json a = nlohmann::json::array();
  for (std::size_t c = 0; c < cases.size(); ++c)
    a.push_back({{"case", cases[c].label},
                 {"completed", s[c].completed},
                 {"violations", s[c].violations},
                 {"high_median_m", s[c].high_median},
                 {"high_max_m", s[c].high_max},
                 {"low_median_rad", s[c].low_median},
                 {"low_bound_rad", bounds[c]}});
  return a;
}

nlohmann::json set_json(const TuneSetSummary& s) {
  return {{"objective", s.objective},
          {"geomean_high_median_m", s.geomean_high},
          {"geomean_low_median_rad", s.geomean_low},
          {"cases", s.cases},
          {"completed", s.completed},
          {"zero_violations", s.clean},
          {"within_secondary_bound", s.within_bound}};
}

}  // namespace

std::string tune_json(const TuneResult& r, const TuneSettings& ts,
                      const std::vector<TuneCase>& train, const std::vector<TuneCase>& holdout,
                      const HoldoutScores& h, const RunOptions& opt, const std::string& command) {
  const TuneObjective& o = ts.objective;
  const TuneCandidate& start = r.history[0];
  const TuneCandidate& best = r.history[r.best];
  nlohmann::json j;
  j["controller"] = to_string(r.controller);
  j["command"] = command;
  j["seed"] = ts.seed;
  j["budget"] = ts.budget;
  const PlantOptions& d = opt.disturbances;
  j["conditions"] = {
      {"plant", to_string(opt.plant)},
      {"servo", opt.plant == PlantKind::Mujoco ? to_string(opt.servo.profile) : "none"},
      {"command_delay", d.command_delay},
      {"noise_q_rad", d.position_noise},
      {"noise_v_rad_s", d.velocity_noise},
      {"model_error", d.model_error},
      {"payload_kg", d.payload},
      {"controller_informed", opt.inform_controller}};
  j["start"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.parameters.size(); ++k)
    j["start"][r.parameters[k].name] = start.values[k];
  j["objective"] = {{"secondary_slack", o.secondary_slack},
                    {"failure_penalty", o.failure_penalty},
                    {"bound_penalty", o.bound_penalty},
                    {"secondary_penalty", o.secondary_penalty},
                    {"floor_m", o.floor}};
  j["parameters"] = nlohmann::json::array();
  for (const auto& p : r.parameters)
    j["parameters"].push_back({{"name", p.name}, {"lo", p.lo}, {"hi", p.hi}, {"log", p.log_scale}});
  j["best"] = r.best;
  j["tuned"] = nlohmann::json::object();
  for (std::size_t k = 0; k < r.parameters.size(); ++k)
    j["tuned"][r.parameters[k].name] = best.values[k];
  j["training"] = {{"start", set_json(summarise_scores(start.scores, r.bounds, o))},
                   {"tuned", set_json(summarise_scores(best.scores, r.bounds, o))},
                   {"start_cases", scores_json(train, start.scores, r.bounds)},
                   {"tuned_cases", scores_json(train, best.scores, r.bounds)}};
  j["history"] = nlohmann::json::array();
  for (const auto& c : r.history) {
    nlohmann::json e = {{"generation", c.generation}, {"objective", c.objective}};
    for (std::size_t k = 0; k < r.parameters.size(); ++k) e[r.parameters[k].name] = c.values[k];
    j["history"].push_back(e);
  }
  if (!holdout.empty())
    j["holdout"] = {{"start", set_json(summarise_scores(h.start, h.bounds, o))},
                    {"tuned", set_json(summarise_scores(h.tuned, h.bounds, o))},
                    {"start_cases", scores_json(holdout, h.start, h.bounds)},
                    {"tuned_cases", scores_json(holdout, h.tuned, h.bounds)}};
  return j.dump(2) + "\n";
}

std::string tuned_settings_yaml(const TuneResult& r, const TuneSettings& ts,
                                const std::string& command) {
  std::string y = std::string("# hmpc tune: the tuned settings of '") + to_string(r.controller) +
                  "' (docs/tuning.md).\n";
  y += "# Made by: " + command + "\n";
  char line[160];
  const TuneCandidate& best = r.history[r.best];
  std::snprintf(line, sizeof line,
                "# Objective %.6g (start %.6g) over %zu cases, %zu candidates.\n", best.objective,
                r.history[0].objective, best.scores.size(), r.history.size());
  y += line;
  y += "# Loaded over the defaults, this file is the tuned candidate. The searched fields:\n";
  for (std::size_t j = 0; j < r.parameters.size(); ++j) {
    std::snprintf(line, sizeof line, "%s: %.*g\n", r.parameters[j].name.c_str(),
                  ts.significant_digits, best.values[j]);
    y += line;
  }
  // The base's own choices (the fields it sets away from the defaults and
  // the search left alone), so that the file alone gives what was tuned.
  // The searched fields set to what to_settings_yaml compares against (the
  // preset's values when the base has another preset), so that it leaves
  // them out: each key is written once.
  const ControllerSettings defaults;
  ControllerSettings rest = best.settings;
  const ControllerSettings ref =
      rest.preset != defaults.preset ? preset_settings(rest.preset) : defaults;
  for (const TuneParameter& p : r.parameters) {
    const SettingField* f = find_setting_field(p.name);
    assert(f != nullptr && "every tune parameter is a setting field (tune_parameters())");
    f->set_number(rest, f->number(ref));
  }
  const std::string base = to_settings_yaml(rest, defaults);
  if (!base.empty()) y += "# Not searched, as the base set them:\n" + base;
  return y;
}

namespace {
std::vector<double> values(const Vector& v) { return {v.data(), v.data() + v.size()}; }
}  // namespace

std::string robot_info_json(const RobotModel& m) {
  KinematicsData kin(m);
  compute_kinematics(m, kin, m.home(), Vector::Zero(m.nv()));
  nlohmann::json pts = nlohmann::json::array();
  for (const Vector3& pt : chain_points(m, m.home())) pts.push_back({pt.x(), pt.y(), pt.z()});
  const JointLimits& L = m.limits();
  return nlohmann::json{{"robot", m.name()},
                        {"source", m.description().source.string()},
                        {"dof", m.nv()},
                        {"home", values(m.home())},
                        {"home_chosen", m.home_chosen()},
                        {"limits",
                         {{"q_min", values(L.q_min)},
                          {"q_max", values(L.q_max)},
                          {"v_max", values(L.v_max)},
                          {"a_max", values(L.a_max)}}},
                        {"ee_position_home", {kin.p.x(), kin.p.y(), kin.p.z()}},
                        {"reach_m", m.reach()},
                        {"manipulability_position", manipulability(kin.J, 0, 3)},
                        {"sigma_min_position", smallest_singular_value(kin.J, 0, 3)},
                        {"sigma_min_6d", smallest_singular_value(kin.J)},
                        {"chain_points", pts}}
             .dump(2) +
         "\n";
}

std::string reach_out_task_yaml(const ReachOut& r, const RobotModel& m, const ReachOutOptions& o) {
  char b[512];
  std::string y = "# The benchmark's task near a singular configuration (docs/benchmark.md,\n";
  y += "# \"Tasks\"), made by `hmpc robots --reach-out` for " + m.name() + " at its home:\n";
  static const char* const kLines[] = {
      "away from the first joint", "+x", "-x", "+y", "-y", "+z", "-z"};
  std::snprintf(b, sizeof b,
                "# %.4f m along [%.4f, %.4f, %.4f] (line %d: %s) and back;\n"
                "# sigma_min(J_pos) %.4g m/rad at home, %.4g at the far point (fraction %g);\n"
                "# stopped by: %s.\n",
                r.distance, r.direction.x(), r.direction.y(), r.direction.z(), r.candidate,
                r.candidate >= 0 && r.candidate < 7 ? kLines[r.candidate] : "given", r.sigma_home,
                r.sigma_end, o.sigma_fraction, to_string(r.stopped_by));
  y += b;
  const Vector3 p = r.distance * r.direction;
  std::snprintf(b, sizeof b,
                "name: reach_out\n"
                "frame: start\n"
                "priorities: {high: [x, y, z], low: [rx, ry, rz]}\n"
                "max_velocity: %.17g\n"
                "max_acceleration: %.17g\n"
                "waypoints:\n"
                "  - {position: [0, 0, 0]}\n"
                "  - {position: [%.17g, %.17g, %.17g]}\n"
                "  - {position: [0, 0, 0]}\n",
                o.max_velocity, o.max_acceleration, p.x(), p.y(), p.z());
  return y + b;
}

}  // namespace hmpc
