// umbra experiment activities --train DIR [--test DIR] --out OUT [--json]
// umbra experiment motion-model --clips A.bvh,B.bvh --repeat N --out OUT [--json]
// The chapter-6 experiments (docs/activities.md, docs/motion-graph.md).
#include <iostream>
#include <limits>

#include "cli.h"
#include "umbra/experiment/activities.h"
#include "umbra/experiment/motion_model.h"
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
      ->check(InRange(1, 1000));
  activities->add_option("--radius", a->radius_factor, "Match radius in eps_sn (thesis: 3)")
      ->capture_default_str()
      ->check(NonNegative());
  activities->add_option("--eps-sn", a->eps_sn_mm, "eps_sn of the graph, mm")
      ->capture_default_str()
      ->check(NonNegative());
  activities->add_option("--threads", a->threads, "Clips retargeted in parallel")
      ->check(IntInRange(0, 1024));
  activities->add_flag("--json", global.json, "Print a JSON summary");
  activities->add_flag("--quiet,-q", global.quiet, "No progress output");

  auto m = std::make_shared<experiment::MotionModelOptions>();
  auto m_out = std::make_shared<std::string>();
  CLI::App* motion = experiment->add_subcommand(
      "motion-model",
      "Self-trained motion model (thesis 6.2.1): a recording in which the clips recur, simulated "
      "(clean, 3 cameras), tracked with plain BIHS and with the self-trained model starting "
      "empty");
  motion->add_option("--clips", m->clips, "Clips (BVH, motion file or builtin:NAME), in order")
      ->required()
      ->delimiter(',');
  motion->add_option("--repeat", m->repeat, "How often the clips recur")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  motion->add_option("--blend", m->blend_seconds, "Transition time between clips, s")
      ->capture_default_str()
      ->check(InRange(0, 60));
  motion->add_option("--rig", m->rig, "Rig preset")->capture_default_str();
  motion->add_option("--strategy", m->strategy, "Strategy (thesis settings, no additions)")
      ->capture_default_str();
  motion->add_option("--seed", m->seed, "Random seed")
      ->capture_default_str()
      ->check(IntInRange(0, std::numeric_limits<long long>::max()));
  motion->add_option("--threads", m->threads, "Worker threads")->check(IntInRange(0, 1024));
  motion->add_option("--cache", m->cache, "Folder keeping retargeted clips");
  motion->add_flag("--thesis-only", m->thesis_only,
                   "Both runs without umbra's additions to BIHS (polish, restarts, retries)");
  motion->add_option("--eps-sn", m->eps_sn_mm, "eps_sn of the self-trained graph, mm")
      ->capture_default_str()
      ->check(NonNegative());
  motion->add_option("--out", *m_out, "Output folder")->required();
  motion->add_flag("--json", global.json, "Print a JSON summary");
  motion->add_flag("--quiet,-q", global.quiet, "No progress output");

  return [=, &global]() -> int {
    if (motion->parsed()) {
      m->out = *m_out;
      m->progress = [&](const std::string& what) {
        if (!global.quiet && !global.json) std::fprintf(stderr, "%s\n", what.c_str());
      };
      const auto r = experiment::RunMotionModel(*m);
      if (global.json) {
        PrintJson(experiment::ToJson(r));
      } else if (!global.quiet) {
        std::printf(
            "%d frames: %.1f %% reduced (%d known, %d without motion); evaluations "
            "ratio %.3f; mean joint error %.1f mm against %.1f mm (ratio %.3f)\n",
            r.frames, 100 * r.reduced_fraction, r.known, r.no_motion, r.evaluations_ratio,
            r.self_mean_mm, r.plain_mean_mm, r.error_ratio);
        std::printf("wrote %s/self_trained_eps%g/results.md\n", m_out->c_str(), m->eps_sn_mm);
      }
      return 0;
    }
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
