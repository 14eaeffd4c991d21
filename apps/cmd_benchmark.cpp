// hmpc benchmark: the controllers at the edge of what each arm can do, on a
// training and a held-out split, with statistics over seeds
// (docs/benchmark.md). The driver is Python (python/benchmark.py, run by
// the project's .venv/bin/python), which runs this executable (`hmpc run`,
// `hmpc sweep`, `hmpc robots`) for every case; this command documents the
// flags and hands those that were given to the script, with this
// executable and the shipped data folder. The script's exit status is the
// command's: 0 done, 2 bad input (one line naming the flag or file), 1
// internal error; a stop request (SIGINT / SIGTERM) stops the script, which
// leaves no output, and exits 128 + the signal.
#include <memory>

#include "cli_common.hpp"
#include "hmpc/io/data.hpp"

namespace hmpc::cli {

namespace {

struct BenchmarkArgs {
  std::string out = "results/benchmark", seeds, jobs, splits, tuned, servo, resamples, edges,
              runners;
  bool quick = false;
};

}  // namespace

Command add_benchmark_command(CLI::App& app) {
  auto a = std::make_shared<BenchmarkArgs>();
  auto* c = app.add_subcommand("benchmark",
                               "every controller at each arm's edge speed, on a training and a "
                               "held-out split, N seeds per case (docs/benchmark.md)");
  // Each flag: (option, script flag). Types and ranges are checked by the
  // script (exit 2 naming the flag).
  std::vector<std::pair<CLI::Option*, std::string>> flags;
  const auto add = [&](const std::string& name, std::string& target, const std::string& help) {
    flags.emplace_back(c->add_option(name, target, help), name);
    return flags.back().first;
  };
  flags.emplace_back(c->add_flag("--quick", a->quick,
                                 "the short version of make demo: fewer arms, tasks and seeds "
                                 "(docs/benchmark.md, \"Quick\")"),
                     "--quick");
  flags.emplace_back(add_out_option(c, a->out,
                                    "output directory: summary.json, report.md, figures (needed "
                                    "with --edges)")
                         ->capture_default_str(),
                     "--out");
  add("--seeds", a->seeds, "seeds per case (noise, model error, home; default 5, --quick 3)");
  add("--jobs", a->jobs, "runs at a time (default: the cores)");
  add("--splits", a->splits,
      "YAML of the splits (arms, random arms, tasks) instead of the shipped ones");
  add("--tuned", a->tuned,
      "settings/tuned (default: each controller's shipped tuned file, as compare) | none | DIR");
  add("--servo", a->servo, "the MuJoCo plant's servo of the main table: module (default) | ideal");
  add("--resamples", a->resamples, "bootstrap resamples per interval (default 4000)");
  add("--edges", a->edges,
      "a benchmark's folder or summary.json: its arms, tasks, seeds and edge speeds, no "
      "bisection (docs/benchmark.md, \"Re-running on known edges\")");
  add("--runners", a->runners,
      "with --edges: the runners to run, of hmpc,mpc,hqp,oracle (default all); the others' "
      "figures are carried over from --edges");
  return {c, [a, flags] {
            std::vector<std::string> args = {"--data", data_dir().string()};
            for (const auto& [opt, name] : flags) {
              if (opt->count() == 0) continue;
              if (name == "--quick")
                args.push_back(name);
              else
                args.insert(args.end(), {name, opt->as<std::string>()});
            }
            return run_driver("hmpc benchmark", "python/benchmark.py", args);
          }};
}

}  // namespace hmpc::cli
