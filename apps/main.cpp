// hmpc command-line front end (subcommands are added as the layers land).
#include <CLI/CLI.hpp>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"hmpc: hierarchical MPC for modular robot arms"};
  app.require_subcommand(1);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
