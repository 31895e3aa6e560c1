// umbra experiment [thesis] --out DIR [--clips A.bvh,B.bvh] [--experiments cameras,upper,...]
// umbra experiment activities ... | motion-model ...   (cmd_experiment_learn.cc)
#include <iostream>
#include <limits>

#include "cli.h"
#include "umbra/experiment/experiment.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {

Runner AddExperimentCommand(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<experiment::ExperimentOptions>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "experiment",
      "Reproduce the thesis's simulation experiments (4.6.1): camera count, sampling strategies "
      "at equal budgets on upper-body and full-body motion, adaptive sample sets");
  // Without a subcommand (or with "thesis") the chapter-4 experiments run; --out is then required.
  cmd->add_option("--out", *out, "Output folder (results.md, results.csv, plots/)");
  cmd->add_option("--clips", o->clips,
                  "Full-body clips (BVH, motion file or builtin:NAME), comma separated")
      ->delimiter(',')
      ->default_val(std::vector<std::string>{"builtin:walk-circle"});
  cmd->add_option("--upper-clip", o->upper_clip,
                  "Clip whose upper-body motion drives the 21 d.o.f. experiment (default: first)");
  cmd->add_option("--experiments", o->experiments, "Any of cameras, upper, full, adaptive")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--frames", o->frames, "Frames per recording")
      ->capture_default_str()
      ->check(IntInRange(1, 1000000));
  cmd->add_option("--budget", o->budget, "Particle evaluations per frame for every run")
      ->capture_default_str()
      ->check(IntInRange(1, 1000000));
  cmd->add_option("--seed", o->seed, "Random seed")
      ->capture_default_str()
      ->check(IntInRange(0, std::numeric_limits<long long>::max()));
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(IntInRange(0, 1024));
  cmd->add_flag("--quiet,-q", global.quiet, "No progress output");
  cmd->add_flag("--json", global.json, "Print a JSON summary (the output files)");
  CLI::App* thesis = cmd->add_subcommand(
      "thesis", "The chapter-4 simulation experiments (the default; takes the options above)");
  thesis->fallthrough();  // its options are the parent's
  const Runner learn_experiments = AddLearnExperiments(cmd, global);

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    if (const int rc = learn_experiments(); rc >= 0) return rc;
    if (out->empty()) throw InputError("--out", "", "expected an output folder");
    o->out = *out;
    CreateOutputFolder("--out", *out);
    o->progress = [&](const std::string& run, int done, int total) {
      if (!global.quiet && !global.json)
        std::fprintf(stderr, "[%d/%d] %s\n", done + (run != "done"), total, run.c_str());
    };
    const auto results = experiment::RunExperiments(*o);
    if (global.json) {
      PrintJson({{"out", *out},
                 {"results_md", *out + "/results.md"},
                 {"results_csv", *out + "/results.csv"},
                 {"plots", *out + "/plots"}});
      return 0;
    }
    if (!global.quiet) std::cout << experiment::ResultsTable(results);
    if (!global.quiet) std::cout << "wrote " << *out << "/results.md, results.csv and plots/\n";
    return 0;
  };
}

}  // namespace umbra::cli
