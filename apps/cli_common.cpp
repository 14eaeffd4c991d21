#include "cli_common.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace hmpc::cli {

fs::path shipped(const fs::path& p) {
  if (fs::exists(p) || p.is_absolute()) return p;
  const fs::path alt = fs::path(HMPC_SOURCE_DIR) / p;
  return fs::exists(alt) ? alt : p;
}

void check_writable_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  const fs::path probe = dir / ".hmpc_write_probe";
  std::ofstream f(probe);
  if (ec || !f) throw InputError(dir.string(), "--out", "output directory cannot be written");
  f.close();
  fs::remove(probe, ec);
}

ControllerSettings settings_from(const std::string& file) {
  return file.empty() ? ControllerSettings{} : load_controller_settings(shipped(file));
}

void add_qp_backend_option(CLI::App* cmd, std::string& target) {
  target = to_string(RunOptions{}.backend);
  cmd->add_option("--qp-backend", target, "QP solver: dual_active_set | qpoases | proxsuite")
      ->capture_default_str();
}

void print_summary_line(const RunSummary& s) {
  std::printf(
      "%-10s %-5s %-12s dof=%d steps=%d completed=%s  |ep| median %.3f mm p75 %.3f max %.3f"
      "  |eo| median %.2f deg  violations %d  fallbacks %d  solve median %.0f us p99 %.0f\n",
      s.robot.c_str(), s.controller.c_str(), s.task.c_str(), s.dof, s.steps,
      s.completed ? "yes" : "no", 1e3 * s.position_error[3].median, 1e3 * s.position_error[3].p75,
      1e3 * s.position_error[3].max, s.orientation_error[3].median * 180 / M_PI,
      s.violations.total(), s.fallbacks, s.solve_time_us.median, s.solve_time_us.p99);
  if (s.phases.size() > 1 || s.held_steps > 0) {
    int done = 0;
    for (const auto& ph : s.phases) done += ph.completed ? 1 : 0;
    std::printf("%-10s   phases %d/%zu completed%s%s", "", done, s.phases.size(),
                s.failed_phase.empty() ? "" : ", first failed: ", s.failed_phase.c_str());
    if (s.held_steps > 0)
      std::printf(
          ", object held %d steps, max tilt %.2f deg, grasp error %.3f mm, place error "
          "%.3f mm",
          s.held_steps, s.max_tilt * 180 / M_PI, 1e3 * s.grasp_position_error,
          1e3 * s.place_position_error);
    std::printf("\n");
  }
  std::fflush(stdout);
}

}  // namespace hmpc::cli
