// hmpc command-line front end. Thin: every subcommand (apps/cmd_*.cpp)
// parses its flags, validates all inputs before writing anything, and calls
// the library. Exit status: 0 ran, 2 bad input (the message names the file
// and the field), 1 internal error.
#include <cstdio>

#include "cli_common.hpp"
#include "hmpc/log.hpp"

int main(int argc, char** argv) {
  using namespace hmpc::cli;
  // The library's diagnostics (a joint locked at load, ...), one line each.
  hmpc::set_log_handler([](hmpc::LogLevel, std::string_view message) {
    std::fprintf(stderr, "hmpc: %.*s\n", static_cast<int>(message.size()), message.data());
  });
  CLI::App app{"hmpc: hierarchical MPC for modular robot arms of any morphology"};
  app.require_subcommand(1);
  const std::vector<Command> commands = {
      add_run_command(app),  add_compare_command(app), add_robots_command(app),
      add_urdf_command(app), add_bench_command(app),   add_sweep_command(app),
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    for (const auto& c : commands)
      if (*c.app) return c.run();
  } catch (const hmpc::InputError& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hmpc: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmpc: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
