// The files of a run: summary.json (nlohmann::json) and log.csv.
#include "hmpc/io/run_files.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "json_objects.hpp"

namespace hmpc {

namespace {

nlohmann::json stats_json(const Stats& st) {
  return {{"median", st.median},
          {"p25", st.p25},
          {"p75", st.p75},
          {"p95", st.p95},
          {"max", st.max},
          {"rms", st.rms},
          {"whisker_low", st.whisker_low},
          {"whisker_high", st.whisker_high},
          {"outliers", st.outliers}};
}

nlohmann::json axes_json(const std::array<Stats, 4>& a) {
  return {{"x", stats_json(a[0])},
          {"y", stats_json(a[1])},
          {"z", stats_json(a[2])},
          {"norm", stats_json(a[3])}};
}

std::vector<double> to_std(const Vector& v) { return {v.data(), v.data() + v.size()}; }

nlohmann::json number_or_null(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

}  // namespace

namespace detail {

nlohmann::json disturbances_object(const PlantOptions& d, bool controller_informed) {
  return {{"delay", d.command_delay},
          {"noise_q_rad", d.position_noise},
          {"noise_v_rad_s", d.velocity_noise},
          {"model_error", d.model_error},
          {"payload_kg", d.payload},
          {"seed", d.seed},
          {"controller_informed", controller_informed}};
}

}  // namespace detail

std::string disturbances_json(const PlantOptions& d, bool controller_informed) {
  return detail::disturbances_object(d, controller_informed).dump();
}

nlohmann::json detail::summary_object(const RunSummary& s) {
  nlohmann::json reasons = nlohmann::json::object();
  for (int r = 1; r < static_cast<int>(FallbackReason::Count); ++r)
    if (s.fallback_reasons[r] > 0)
      reasons[to_string(static_cast<FallbackReason>(r))] = s.fallback_reasons[r];
  nlohmann::json stages = nlohmann::json::object();
  for (std::size_t i = 0; i < kStageNames.size(); ++i)
    stages[kStageNames[i]] = {{"median", s.stage_time_us[i].median},
                              {"p99", s.stage_time_us[i].p99},
                              {"p999", s.stage_time_us[i].p999},
                              {"max", s.stage_time_us[i].max}};
  nlohmann::json j = {
      {"robot", s.robot},
      {"dof", s.dof},
      {"controller", s.controller},
      {"preset", s.preset},
      {"hierarchy_mode", s.hierarchy_mode},
      {"priority_mode", s.priority_mode},
      {"task", s.task},
      {"task_speed", s.task_speed},
      {"completed", s.completed},
      {"ran_to_end", s.ran_to_end},
      {"steps", s.steps},
      {"dt", s.dt},
      {"position_error_m", axes_json(s.position_error)},
      {"orientation_error_rad", axes_json(s.orientation_error)},
      {"joint_limit_violations",
       {{"position", s.violations.position},
        {"velocity", s.violations.velocity},
        {"acceleration", s.violations.acceleration},
        {"worst_excess",
         {{"position", s.violations.worst_position},
          {"velocity", s.violations.worst_velocity},
          {"acceleration", s.violations.worst_acceleration}}}}},
      {"peak", {{"qdot", s.peak_qdot}, {"qddot", s.peak_qddot}, {"jerk", s.peak_jerk}}},
      {"solve_time_us",
       {{"median", s.solve_time_us.median},
        {"p99", s.solve_time_us.p99},
        {"p999", s.solve_time_us.p999},
        {"max", s.solve_time_us.max}}},
      {"fallbacks", s.fallbacks},
      {"deadline_misses", s.deadline_misses},
      {"deadline",
       {{"budget_s", s.deadline_budget},
        {"misses", s.deadline_misses},
        {"degraded",
         {{"skipped_low_level", s.degraded_skipped_low_level},
          {"last_plan", s.degraded_last_plan}}},
        {"planner_deferred", s.planner_deferred}}},
      {"stage_time_us", stages},
      {"fallback_reasons", reasons},
      {"qp_iterations_max", s.qp_iterations_max},
      {"limits",
       {{"q_min", to_std(s.limits.q_min)},
        {"q_max", to_std(s.limits.q_max)},
        {"v_max", to_std(s.limits.v_max)},
        {"a_max", to_std(s.limits.a_max)}}},
  };
  j["controller_limits"] = {{"q_min", to_std(s.controller_limits.q_min)},
                            {"q_max", to_std(s.controller_limits.q_max)},
                            {"v_max", to_std(s.controller_limits.v_max)}};
  if (s.oracle) {
    const PlanInfo& o = *s.oracle;
    j["oracle"] = {{"status", to_string(o.status)},
                   {"iterations", o.iterations},
                   {"accepted", o.accepted},
                   {"qp_failures", o.qp_failures},
                   {"qp_inexact", o.qp_inexact},
                   {"initial_cost", o.initial_cost},
                   {"cost", o.cost},
                   {"plan_seconds", o.plan_seconds}};
  }
  j["plant"] = s.plant;
  j["servo"] = s.servo;
  j["disturbances"] = disturbances_object(s.disturbances, s.controller_informed);
  j["plant_diverged"] = s.plant_diverged;
  nlohmann::json effort = nlohmann::json::array();
  for (Eigen::Index i = 0; i < s.effort_limit.size(); ++i)
    effort.push_back(number_or_null(s.effort_limit[i]));
  j["torque"] = {{"max_ratio", s.torque_max_ratio},
                 {"max_demanded_ratio", s.torque_max_demanded_ratio},
                 {"saturated_steps", s.torque_saturated_steps},
                 {"clamps", s.torque_clamps},
                 {"effort_limit_Nm", effort}};
  nlohmann::json phases = nlohmann::json::array();
  for (const PhaseSummary& p : s.phases)
    phases.push_back(
        {{"name", p.name},
         {"t_begin", p.t_begin},
         {"t_end", p.t_end},
         {"gripper", p.gripper_event},
         {"steps", p.steps},
         {"completed", p.completed},
         {"max_high_position_error_m", p.max_high_position_error},
         {"max_high_orientation_error_rad", p.max_high_orientation_error},
         {"first_out_of_tolerance_t",
          number_or_null(p.first_violation_t < 0 ? std::nan("") : p.first_violation_t)},
         {"position_error_m", axes_json(p.position_error)},
         {"orientation_error_rad", axes_json(p.orientation_error)}});
  nlohmann::json events = nlohmann::json::array();
  for (const GripperEventRecord& e : s.gripper_events)
    events.push_back({{"phase", e.phase},
                      {"event", e.event},
                      {"t", e.t},
                      {"position_error_m", e.position_error},
                      {"orientation_error_rad", e.orientation_error}});
  j["phases"] = phases;
  j["all_phases_completed"] = s.all_phases_completed;
  j["failed_phase"] =
      s.failed_phase.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.failed_phase);
  j["gripper_events"] = events;
  j["grasp_position_error_m"] = number_or_null(s.grasp_position_error);
  j["place_position_error_m"] = number_or_null(s.place_position_error);
  j["object"] = {{"max_tilt_rad", s.max_tilt}, {"held_steps", s.held_steps}};
  return j;
}

std::string summary_json(const RunSummary& s, int indent) {
  return detail::summary_object(s).dump(indent);
}

void write_log_csv(const RunLog& log, const std::filesystem::path& file, const StopFlag* stop) {
  AtomicFile f(file, stop);
  const auto& cols = log.columns;
  for (std::size_t c = 0; c < cols.size(); ++c) f.print(c ? ",%s" : "%s", cols[c].c_str());
  f.print("\n");
  for (int k = 0; k < log.steps; ++k) {
    if (k % 1024 == 0) throw_if_stopped(stop);
    for (Eigen::Index c = 0; c < log.data.cols(); ++c)
      f.print(c ? ",%.9g" : "%.9g", log.data(k, c));
    f.print("\n");
  }
  f.commit();
}

void write_run(const RunResult& run, const std::filesystem::path& dir, const StopFlag* stop) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw WriteError(dir, ec);
  remove_file(dir / "summary.json");
  write_log_csv(run.log, dir / "log.csv", stop);
  write_file_atomic(dir / "summary.json", summary_json(run.summary) + "\n", stop);
}

}  // namespace hmpc
