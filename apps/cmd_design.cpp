// hmpc design: which arm for this task? A morphology search with hmpc as
// the judge (docs/design.md). The search is Python (python/design.py, run
// by the project's .venv/bin/python); this command documents the flags,
// resolves the input files as the other commands do (working directory,
// then the installed data), and hands the flags that were given to the
// script with this executable as the judge. The script's exit status is
// the command's: 0 done, 2 bad input, 1 internal error; a stop request
// (SIGINT / SIGTERM) stops the script, which leaves no output, and exits
// 128 + the signal; so does this process's death by any signal, SIGKILL
// included (the script asks for SIGTERM then, PR_SET_PDEATHSIG).
#include <unistd.h>

#include <memory>
#include <string>

#include "cli_common.hpp"

namespace hmpc::cli {

namespace {

struct DesignArgs {
  std::vector<std::string> tasks, speeds, seeds;
  std::string modules, dof, budget, out, engine, workers, ray_address, plant, servo, method,
      population, top, retries;
};

}  // namespace

Command add_design_command(CLI::App& app) {
  auto a = std::make_shared<DesignArgs>();
  auto* c = app.add_subcommand("design",
                               "search modular arms (modules, mounting, home) for tasks, "
                               "hmpc as the judge (docs/design.md)");
  // Each flag: (option, script flag). Types and ranges are checked by the
  // script (exit 2 naming the flag).
  std::vector<std::pair<CLI::Option*, std::string>> flags;
  const auto add = [&](const std::string& name, auto& target, const std::string& help) {
    flags.emplace_back(c->add_option(name, target, help), name);
    return flags.back().first;
  };
  add("--task", a->tasks, "task YAML; repeat for several tasks")->required();
  add("--speeds", a->speeds,
      "comma-separated speeds (hmpc run --speed) to score each task at: once for every task or "
      "once per --task (default 1,2.5)");
  add("--modules", a->modules, "module catalogue YAML (catalogues/modules.yaml)")->required();
  add("--dof", a->dof, "active modules: N or MIN..MAX (default 4..7)");
  add("--budget", a->budget, "candidates per search, one search per method and seed (default 200)");
  add("--seed", a->seeds, "seeds, one search each (default 1)");
  add_out_option(c, a->out,
                 "output directory (ranking.md/json, search.json, convergence.png, best/)")
      ->required();
  add("--engine", a->engine, "local (process pool, default) | ray (a Ray cluster)");
  add("--workers", a->workers,
      "local pool size (default: cores); ray: CPUs of a new local cluster");
  add("--ray-address", a->ray_address,
      "address of a running Ray cluster (default: the one on this machine, else a new one)");
  add("--plant", a->plant, "kinematic (default) | mujoco: the plant hmpc is scored on");
  add("--servo", a->servo, "passed to hmpc run --servo, when hmpc run has that option");
  add("--method", a->method, "both (default: CatCMAwM and the random baseline) | cma | random");
  add("--population", a->population, "CMA population size (default: the cmaes package's)");
  add("--top", a->top, "best arms exported with robot files and figures (default 3)");
  add("--retries", a->retries, "attempts after a worker dies (default 2)");
  return {c, [a, flags] {
            std::vector<std::string> argv = {"--out", a->out};
            for (const auto& [opt, name] : flags) {
              if (opt->count() == 0) continue;
              if (name == "--task") {
                for (const auto& t : a->tasks)
                  argv.insert(argv.end(), {name, shipped_path(t).string()});
              } else if (name == "--speeds") {
                for (const auto& s : a->speeds) argv.insert(argv.end(), {name, s});
              } else if (name == "--seed") {
                argv.push_back(name);
                argv.insert(argv.end(), a->seeds.begin(), a->seeds.end());
              } else if (name == "--modules") {
                argv.insert(argv.end(), {name, shipped_path(a->modules).string()});
              } else {
                argv.insert(argv.end(), {name, opt->as<std::string>()});
              }
            }
            // The script stops (SIGTERM) when this process dies, however it
            // dies: it is told whose child it is (design.py, stop_with_launcher).
            const std::string parent = "HMPC_DESIGN_PARENT=" + std::to_string(getpid());
            return run_driver("hmpc design", "python/design.py", argv, {parent});
          }};
}

}  // namespace hmpc::cli
