#include "cli_common.hpp"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

extern char** environ;

namespace hmpc::cli {

ControllerSettings settings_from(const std::string& file, const std::string& preset) {
  Preset p = Preset::Default;
  if (!preset.empty()) {
    try {
      p = preset_from_string(preset);
    } catch (const std::invalid_argument& e) {
      throw InputError("hmpc", "--preset", e.what());
    }
  }
  const ControllerSettings base = preset_settings(p);
  if (file.empty()) return base;
  const fs::path path = shipped_path(file);
  ControllerSettings s = load_controller_settings(path, base);
  if (!preset.empty() && s.preset != p)
    throw InputError(path.string(), "preset",
                     std::string("the file's preset '") + to_string(s.preset) +
                         "' contradicts --preset " + preset);
  return s;
}

void add_preset_option(CLI::App* cmd, std::string& target) {
  cmd->add_option("--preset", target,
                  "settings preset: default (hmpc's own variant) | paper (Algorithm 1 as "
                  "written; docs/formulation.md); --settings overrides it")
      // An empty value would read as "not given": refuse it here, where it
      // still can be told apart from an absent flag.
      ->check(
          [](const std::string& v) {
            return v.empty() ? std::string("expected 'default' or 'paper', got ''") : std::string();
          },
          "PRESET");
}

CLI::Option* add_out_option(CLI::App* cmd, std::string& target, const std::string& help,
                            const std::string& name) {
  return cmd->add_option(name, target, help)
      ->check(
          [](const std::string& v) {
            return v.empty() ? std::string("must name a path, got ''") : std::string();
          },
          "PATH");
}

void check_outputs(const std::vector<fs::path>& files, const std::string& flag) {
  for (const fs::path& f : files) check_output_file(f, flag);
}

void add_qp_backend_option(CLI::App* cmd, std::string& target) {
  target = to_string(RunOptions{}.backend);
  cmd->add_option("--qp-backend", target, "QP solver: dual_active_set | qpoases | proxsuite")
      ->capture_default_str();
}

void add_plant_options(CLI::App* cmd, PlantArgs& a, bool with_seed) {
  cmd->add_option("--plant", a.plant,
                  "kinematic (joint double integrator) | mujoco (physics with 1 kHz joint servos)")
      ->capture_default_str();
  cmd->add_option("--servo", a.servo,
                  "mujoco: the joint servo, ideal (reads the true state, knows the physics) | "
                  "module (the modules' position loop: their gains, encoder, estimated velocity, "
                  "bus delay; docs/plant.md)")
      ->capture_default_str();
  cmd->add_flag("--delay", a.disturbances.command_delay, "apply each command one period late");
  cmd->add_option("--noise-q", a.disturbances.position_noise,
                  "std of measured joint position noise, rad, in [0, 1]");
  cmd->add_option("--noise-v", a.disturbances.velocity_noise,
                  "std of measured joint velocity noise, rad/s, in [0, 10]");
  cmd->add_option("--model-error", a.disturbances.model_error,
                  "mujoco: scale every body's mass and inertia by a seeded factor in [1-F, 1+F], "
                  "F in [0, 0.9]");
  cmd->add_option("--payload", a.disturbances.payload,
                  "mujoco: extra mass at the end effector, kg, in [0, 100]");
  if (with_seed)
    cmd->add_option("--seed", a.disturbances.seed, "seed of the noise and the model error");
  cmd->add_flag("--uninformed", a.uninformed,
                "do not tell the controller the delay and noise (no compensation, no margins)");
}

void apply_plant_options(const std::string& command, const PlantArgs& a, RunOptions& opt) {
  const auto refuse = [&command](const char* flag, const std::string& what, double got) {
    char g[32];
    std::snprintf(g, sizeof g, "%g", got);
    throw InputError(command, flag, what + ", got " + g);
  };
  const PlantOptions& d = a.disturbances;
  if (!(d.position_noise >= 0 && d.position_noise <= kMaxPositionNoise))
    refuse("--noise-q", "must be in [0, 1] rad", d.position_noise);
  if (!(d.velocity_noise >= 0 && d.velocity_noise <= kMaxVelocityNoise))
    refuse("--noise-v", "must be in [0, 10] rad/s", d.velocity_noise);
  if (!(d.model_error >= 0 && d.model_error <= 0.9))
    refuse("--model-error", "must be in [0, 0.9]", d.model_error);
  if (!(d.payload >= 0 && d.payload <= 100))
    refuse("--payload", "must be in [0, 100] kg", d.payload);
  try {
    opt.plant = plant_kind_from_string(a.plant);
  } catch (const std::invalid_argument&) {
    throw InputError(command, "--plant", "expected kinematic or mujoco, got '" + a.plant + "'");
  }
  try {
    opt.servo.profile = servo_profile_from_string(a.servo);
  } catch (const std::invalid_argument&) {
    throw InputError(command, "--servo", "expected ideal or module, got '" + a.servo + "'");
  }
  if (opt.plant == PlantKind::Kinematic) {
    if (opt.servo.profile != ServoProfile::Ideal)
      throw InputError(command, "--servo",
                       "the kinematic plant has no joint servo; add --plant mujoco");
    if (d.model_error != 0)
      throw InputError(command, "--model-error",
                       "the kinematic plant has no masses to get wrong; add --plant mujoco");
    if (d.payload != 0)
      throw InputError(command, "--payload",
                       "the kinematic plant has no dynamics to carry it; add --plant mujoco");
  }
  opt.disturbances = d;
  opt.inform_controller = !a.uninformed;
}

void add_speed_option(CLI::App* cmd, double& target) {
  cmd->add_option("--speed", target,
                  "run the task this many times faster than its file, in (0, 100] (time-scaled: "
                  "velocities x S, accelerations x S^2)")
      ->capture_default_str();
}

TaskSpec at_speed(const std::string& command, const TaskSpec& task, double speed) {
  if (speed == 1.0) return task;
  try {
    return time_scaled(task, speed);
  } catch (const InputError& e) {
    throw InputError(command, "--speed", e.message());
  }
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

StopFlag& stop_flag() {
  static StopFlag flag{0};
  return flag;
}

namespace {
extern "C" void on_stop_signal(int sig) {
  // Only a lock-free atomic store: async-signal-safe.
  int expected = 0;
  stop_flag().compare_exchange_strong(expected, sig);
}
}  // namespace

void install_stop_handlers() {
  static_assert(StopFlag::is_always_lock_free, "the signal handler stores into StopFlag");
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a wait for a helper program returns EINTR
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

int run_program(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<std::string> env_strings(env);
  for (char** e = environ; *e != nullptr; ++e) env_strings.emplace_back(*e);
  std::vector<char*> envp;
  for (auto& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = 0;
  // posix_spawnp: argv as given (no shell, nothing in it is interpreted).
  if (posix_spawnp(&pid, args[0], nullptr, nullptr, args.data(), envp.data()) != 0) return -1;
  int status = 0;
  bool terminated = false;
  for (;;) {
    const pid_t r = waitpid(pid, &status, 0);
    if (r == pid) break;
    if (r < 0 && errno != EINTR) return -1;
    if (stop_flag().load() != 0 && !terminated) {
      kill(pid, SIGTERM);
      terminated = true;
    }
  }
  throw_if_stopped(&stop_flag());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_driver(const std::string& command, const std::string& script,
               const std::vector<std::string>& args, const std::vector<std::string>& env) {
  const fs::path py = shipped_path(".venv/bin/python");
  const fs::path file = shipped_path(script);
  std::error_code ec;
  if (!fs::exists(py, ec) || !fs::exists(file, ec)) {
    std::fprintf(stderr,
                 "%s: internal error: needs %s and %s (make setup creates the .venv from "
                 "requirements.txt)\n",
                 command.c_str(), py.c_str(), file.c_str());
    return 1;
  }
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error(command + ": cannot read /proc/self/exe: " + ec.message());
  std::vector<std::string> argv = {py.string(), file.string(), "--hmpc", self.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<std::string> environment = {"MPLBACKEND=Agg"};
  environment.insert(environment.end(), env.begin(), env.end());
  const int rc = run_program(argv, environment);
  if (rc < 0) {
    std::fprintf(stderr, "%s: internal error: %s did not exit normally\n", command.c_str(),
                 file.c_str());
    return 1;
  }
  return rc;
}

}  // namespace hmpc::cli
