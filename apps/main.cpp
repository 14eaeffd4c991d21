// hmpc command-line front end. Thin: every subcommand (apps/cmd_*.cpp)
// parses its flags, validates all inputs before writing anything, and calls
// the library. Exit status: 0 ran, 2 bad input (the message names the file
// and the field), 1 internal error or a file that could not be written,
// 128 + N when stopped by signal N (130 SIGINT, 143 SIGTERM), with no
// partial output file left.
#include <csignal>
#include <cstdio>
#include <string>

#include "cli_common.hpp"
#include "hmpc/log.hpp"

int main(int argc, char** argv) {
  using namespace hmpc::cli;
  install_stop_handlers();
  // The library's diagnostics (a joint locked at load, ...), one line each.
  hmpc::set_log_handler([](hmpc::LogLevel, std::string_view message) {
    std::fprintf(stderr, "hmpc: %.*s\n", static_cast<int>(message.size()), message.data());
  });
  CLI::App app{"hmpc: hierarchical MPC for modular robot arms of any morphology"};
  app.require_subcommand(1);
  const std::vector<Command> commands = {
      add_run_command(app),       add_compare_command(app),  add_robots_command(app),
      add_urdf_command(app),      add_bench_command(app),    add_sweep_command(app),
      add_tune_command(app),      add_settings_command(app), add_view_command(app),
      add_benchmark_command(app), add_design_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    // The refusal names the command it was given to ("hmpc run: error: ...").
    std::string command = "hmpc";
    for (const auto& c : commands)
      if (argc > 1 && c.app->get_name() == argv[1]) command += " " + c.app->get_name();
    std::fprintf(stderr, "%s: error: %s\nRun with --help for more information.\n", command.c_str(),
                 e.what());
    return 2;
  }
  int status = 0;
  // No output of the command overwrites one of its inputs (check_output_file).
  const hmpc::InputGuard inputs;
  try {
    for (const auto& c : commands)
      if (*c.app) {
        status = c.run();
        break;
      }
  } catch (const hmpc::Interrupted& e) {
    std::fprintf(stderr, "hmpc: %s\n", e.what());
    return 128 + e.signal();
  } catch (const hmpc::InputError& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const hmpc::WriteError& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmpc: internal error: %s\n", e.what());
    return 1;
  }
  // A signal after the last file was in place: the output is complete, the
  // status still says the process was asked to stop.
  if (const int sig = stop_flag().load()) {
    std::fprintf(stderr, "hmpc: %s arrived after the output was complete\n",
                 sig == SIGINT ? "SIGINT" : "SIGTERM");
    return 128 + sig;
  }
  return status;
}
