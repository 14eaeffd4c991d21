#pragma once
/// \file summary_records.hpp
/// The records of a run's summary as the `hmpc._hmpc` module binds them
/// (bind_summary.cpp): one plain struct per object of summary.json
/// (src/io/run_files.cpp writes it), members named as its keys, values as
/// its values (non-finite numbers stay as they are; the file's nulls by
/// design are empty optionals).
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hmpc/eval/run.hpp"

namespace hmpc::python::record {

/// Per world axis and the norm; m or rad.
struct AxisStats {
  Stats x, y, z, norm;
};
struct LimitExcess {
  double position = 0, velocity = 0, acceleration = 0;  ///< rad, rad/s, rad/s^2
};
struct Violations {
  int position = 0, velocity = 0, acceleration = 0;
  LimitExcess worst_excess;
};
struct Peaks {
  double qdot = 0, qddot = 0, jerk = 0;  ///< rad/s, rad/s^2, rad/s^3
};
struct SolveTimeStats {
  double median = 0, p99 = 0, p999 = 0, max = 0;  ///< us
};
struct StageTimeStats {
  double median = 0, p99 = 0, p999 = 0, max = 0;  ///< us
};
/// Steps degraded to keep the budget, by DeadlineAction.
struct DegradedCounts {
  int skipped_low_level = 0, last_plan = 0;
};
struct DeadlineSummary {
  double budget_s = 0;  ///< s; 0: none
  int misses = 0;
  DegradedCounts degraded;
  int planner_deferred = 0;
};
/// In the order of kStageNames (the file's keys).
struct StageTimes {
  std::array<StageTimeStats, kStageNames.size()> stages{};
};
/// Indexed by FallbackReason (entry 0, None, is not a key of the file).
struct FallbackReasonCounts {
  std::array<int, static_cast<std::size_t>(FallbackReason::Count)> counts{};
};
struct RunLimits {
  std::vector<double> q_min, q_max, v_max, a_max;  ///< size nv; rad, rad, rad/s, rad/s^2
};
struct ControllerLimits {
  std::vector<double> q_min, q_max, v_max;  ///< size nv; rad, rad, rad/s
};
struct OraclePlanInfo {
  std::string status;  ///< to_string(PlanStatus)
  int iterations = 0, accepted = 0, qp_failures = 0, qp_inexact = 0;
  double initial_cost = 0, cost = 0, plan_seconds = 0;  ///< plan_seconds: s
};
struct Disturbances {
  bool delay = false;
  double noise_q_rad = 0, noise_v_rad_s = 0, model_error = 0, payload_kg = 0;
  unsigned seed = 1;
  bool controller_informed = true;
};
struct TorqueSummary {
  double max_ratio = 0, max_demanded_ratio = 0;
  long saturated_steps = 0, clamps = 0;
  std::vector<std::optional<double>> effort_limit_Nm;  ///< size nv; empty: unbounded
};
struct Phase {
  std::string name;
  double t_begin = 0, t_end = 0;  ///< s
  std::string gripper;            ///< "" | "open" | "close"
  int steps = 0;
  bool completed = false;
  double max_high_position_error_m = 0, max_high_orientation_error_rad = 0;
  std::optional<double> first_out_of_tolerance_t;  ///< s; empty: never out
  AxisStats position_error_m, orientation_error_rad;
};
struct GripperEvent {
  std::string phase, event;
  double t = 0, position_error_m = 0, orientation_error_rad = 0;  ///< s, m, rad
};
struct CarriedObject {
  double max_tilt_rad = 0;
  int held_steps = 0;
};
struct Summary {
  std::string robot;
  int dof = 0;
  std::string controller, preset, hierarchy_mode, priority_mode, task;
  double task_speed = 1;
  bool completed = false, ran_to_end = false;
  int steps = 0;
  double dt = 0;  ///< s
  AxisStats position_error_m, orientation_error_rad;
  Violations joint_limit_violations;
  Peaks peak;
  SolveTimeStats solve_time_us;
  int fallbacks = 0;
  int deadline_misses = 0;
  DeadlineSummary deadline;
  StageTimes stage_time_us;
  FallbackReasonCounts fallback_reasons;
  int qp_iterations_max = 0;
  RunLimits limits;
  ControllerLimits controller_limits;
  std::optional<OraclePlanInfo> oracle;
  std::string plant, servo;
  Disturbances disturbances;
  bool plant_diverged = false;
  TorqueSummary torque;
  std::vector<Phase> phases;
  bool all_phases_completed = false;
  std::optional<std::string> failed_phase;
  std::vector<GripperEvent> gripper_events;
  std::optional<double> grasp_position_error_m, place_position_error_m;
  CarriedObject object;
};

/// `s` as summary_json() writes it, key for key.
Summary summary_of(const RunSummary& s);

}  // namespace hmpc::python::record
