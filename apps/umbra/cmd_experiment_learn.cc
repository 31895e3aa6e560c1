// umbra experiment activities --train DIR [--test DIR] --out OUT [--json]
// The chapter-6 experiments (docs/activities.md, docs/motion-graph.md).
#include <iostream>

#include "cli.h"
#include "umbra/experiment/activities.h"
#include "umbra/util/error.h"

namespace umbra::cli {

Runner AddLearnExperiments(CLI::App* experiment, GlobalOptions& global) {
  auto a = std::make_shared<experiment::ActivitiesOptions>();
  auto a_out = std::make_shared<std::string>();
  CLI::App* activities = experiment->add_subcommand(
      "activities",
      "Activity recognition (thesis 6.2.3): a motion graph from the labelled BVH clips of "
      "--train recognises every clip of --test (or, without --test, each clip of --train on a "
      "graph of the others)");
  activities->add_option("--train", a->train, "Folder of BVH clips and a labels.csv clip table")
      ->required();
  activities->add_option("--test", a->test,
                         "Folder of test clips (default: leave-one-out over --train)");
  activities->add_option("--out", *a_out, "Output folder")->required();
  activities->add_option("--cache", a->cache,
                         "Folder keeping retargeted clips between runs (default: OUT/motions)");
  activities->add_option("--fps", a->fps, "Frame rate the clips are retargeted at")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  activities->add_option("--radius", a->radius_factor, "Match radius in eps_sn (thesis: 3)")
      ->capture_default_str()
      ->check(NonNegative());
  activities->add_option("--eps-sn", a->eps_sn_mm, "eps_sn of the graph, mm")
      ->capture_default_str()
      ->check(NonNegative());
  activities->add_option("--threads", a->threads, "Clips retargeted in parallel")
      ->check(NonNegative());
  activities->add_flag("--json", global.json, "Print a JSON summary");
  activities->add_flag("--quiet,-q", global.quiet, "No progress output");

  return [=, &global]() -> int {
    if (activities->parsed()) {
      a->out = *a_out;
      a->progress = [&](const std::string& what) {
        if (!global.quiet && !global.json) std::fprintf(stderr, "%s\n", what.c_str());
      };
      const auto r = experiment::RunActivities(*a);
      if (global.json) {
        PrintJson(experiment::ToJson(r));
      } else if (!global.quiet) {
        std::printf(
            "%s: frame accuracy %.1f %% (HMM), %.1f %% (nearest neighbour) over %d "
            "labelled frames of %zu clips\n",
            r.mode.c_str(), 100 * r.smoothed.accuracy(), 100 * r.raw.accuracy(), r.smoothed.frames,
            r.clips.size());
        std::cout << learn::ScoreTable(r.smoothed) << "\nwrote " << *a_out << "/results.md\n";
      }
      return 0;
    }
    return -1;
  };
}

}  // namespace umbra::cli
