// umbra track CAPTURE --out DIR [--strategy bihs] [--set tracking] [--frames N] [--cameras a,b]
#include <spdlog/spdlog.h>

#include <csignal>
#include <iostream>
#include <limits>

#include "cli.h"
#include "umbra/estimate/strategy.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"
#include "umbra/track/tracker.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {

Runner AddTrackCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string capture, out;
    track::TrackOptions options;
    bool old_refine_flag = false;
    bool retries = true;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "track", "Track the person in a capture directory (analysis-by-synthesis, thesis ch. 4)");
  cmd->add_option("CAPTURE", args->capture, "Capture folder (or its capture.toml)")->required();
  cmd->add_option("--out", args->out, "Output folder")->required();
  std::string strategies;
  for (const std::string& name : estimate::BuiltinStrategyNames())
    strategies += (strategies.empty() ? "" : ", ") + name;
  cmd->add_option("--strategy", args->options.strategy,
                  "Sampling strategy: " + strategies + ", or a strategy .toml file")
      ->capture_default_str();
  cmd->add_option("--config", args->options.strategy,
                  "Strategy file (TOML: schedules and partitions), same as --strategy FILE");
  cmd->add_option("--set", args->options.set, "Parameter set: full, tracking, upright")
      ->capture_default_str();
  cmd->add_option("--start", args->options.start, "First frame number (default: the capture's)")
      ->check(IntInRange(0, 100000000));
  cmd->add_option("--frames", args->options.frames, "Number of frames (default: all)")
      ->check(IntInRange(1, 100000000));
  cmd->add_option("--cameras", args->options.cameras,
                  "Cameras to use (e.g. to hold one out), by name")
      ->delimiter(',');
  cmd->add_option("--threads", args->options.threads, "Worker threads (default: all cores)")
      ->check(IntInRange(0, 1024));
  cmd->add_option("--seed", args->options.seed, "Random seed")
      ->capture_default_str()
      ->check(IntInRange(0, std::numeric_limits<long long>::max()));
  cmd->add_option(
         "--budget", args->options.budget,
         "Particle evaluations per frame (scales the strategy's particle counts; a retried "
         "frame costs about twice that)")
      ->check(IntInRange(0, 1000000));
  cmd->add_flag("--thesis-only", args->options.thesis_only,
                "Run the thesis's sampler alone, without the strategy's additions to it: the "
                "velocity prediction ([prediction]), the mixture motion model ([mixture]), the "
                "compass-search polish ([polish]), the limb restarts ([restart]) and the retries "
                "([retry])");
  cmd->add_flag("--refine,--no-refine", args->old_refine_flag)->group("");  // the old spelling
  cmd->add_option("--detail", args->options.detail_px,
                  "Level of detail of the model silhouettes: slices within this many pixels of "
                  "the band joining their neighbours are not drawn (0 = every slice)")
      ->capture_default_str()
      ->check(NonNegative());
  cmd->add_option("--segmentation", args->options.segmentation,
                  "Background subtraction of colour captures: codebook (Kim et al. 2005, the "
                  "thesis's), median, mog2 or knn (docs/segmentation.md)")
      ->capture_default_str();
  cmd->add_flag("--init,!--no-init", args->options.initialize,
                "Initialise a capture without an initial pose or shape first (umbra init; "
                "default on)");
  cmd->add_flag("--resume", args->options.resume,
                "Continue an interrupted run from its last finished frame");
  cmd->add_flag("--offline", args->options.offline,
                "Two passes over the finished recording: forward, then backward from the last "
                "frame; per frame the estimate that explains the silhouettes better, seams "
                "smoothed (out/forward/, out/backward/, offline.csv; docs/tracking.md)");
  CLI::Option* retries =
      cmd->add_flag("--retries,!--no-retries", args->retries,
                    "Sample a frame whose error stands out a second time ([retry]; default: on, "
                    "off in the --offline passes)");
  cmd->add_option("--offline-restart-ratio", args->options.offline_restart_ratio,
                  "--offline: the backward pass restarts from the forward estimate when the "
                  "forward error is below this fraction of its own")
      ->capture_default_str()
      ->check(InRange(0.0, 1.0));
  cmd->add_flag("--overlays", args->options.overlays,
                "Draw the estimate over the tracking cameras' images as the run goes "
                "(overlays/<camera>/<frame>.png, a video per camera and contact_sheet.png)");
  cmd->add_option("--motion-model", args->options.motion_model,
                  "Self-trained motion model (thesis 6.1.2): a motion graph file to predict "
                  "from and grow (a missing file starts an empty graph); the grown graph is "
                  "written to --save-graph; labels.csv when the graph carries labels");
  cmd->add_option("--save-graph", args->options.motion_model_out,
                  "Where the grown motion graph goes (default: OUT/motion_graph.umg)");
  cmd->add_flag("--learn,!--no-learn", args->options.learn,
                "Grow the motion graph with the unknown motion of the run (default on)");
  cmd->add_option("--eps-sn", args->options.new_graph_eps_sn_mm,
                  "eps_sn (mm) of a graph that --motion-model starts empty (thesis: 50)")
      ->capture_default_str()
      ->check(NonNegative());
  cmd->add_option("--update-delay", args->options.update_delay_s,
                  "Seconds before new graph vertices are searched (thesis: about 2)")
      ->capture_default_str()
      ->check(NonNegative());
  cmd->add_flag("--appearance", args->options.appearance,
                "Colour appearance term for the head (thesis 5.1; colour captures)");
  cmd->add_flag("--layers", args->options.layers,
                "Layered environment model: blocking polygons/occluder boxes and foreground that "
                "does not look human filtered out (thesis 5.2; colour captures)");
  cmd->add_option("--subjects", args->options.subjects,
                  "Subjects of capture.toml to track (default: all; several are tracked "
                  "together, one output folder each)")
      ->delimiter(',');
  cmd->add_option("--coarse-layers", args->options.coarse_layers,
                  "Coarse to fine: score the first N layers of every annealing step (never its "
                  "last) at half resolution (default: the strategy's coarse_layers, 0)")
      ->check(IntInRange(0, 1000));
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No progress bar or messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    if (args->old_refine_flag)
      throw InputError("--no-refine", "",
                       "--refine and --no-refine are gone: the additions to the thesis are on by "
                       "default, and --thesis-only switches them off");
    if (retries->count() > 0) args->options.retries = args->retries;
    image::CheckSegmentationMethod(args->options.segmentation, "--segmentation");
    // A capture folder is never written into (its groundtruth/ would be overwritten).
    CheckOutputNotInput("--out", args->out, "CAPTURE", CaptureFolder(args->capture));
    const io::Capture capture = io::ReadCapture(args->capture);
    // An unknown --subjects name would otherwise be ignored by the one-person tracker.
    for (const std::string& name : args->options.subjects) {
      std::string known;
      bool found = false;
      for (const io::CaptureSubject& subject : capture.subjects) {
        found = found || subject.name == name;
        known += (known.empty() ? "" : ", ") + subject.name;
      }
      if (!found)
        throw InputError("--subjects", name, "no such subject in the capture; it has: " + known);
    }
    CreateOutputFolder("--out", args->out);
    std::unique_ptr<ProgressBar> bar;
    const auto summary =
        track::Track(capture, args->out, args->options, [&](const track::FrameReport& r) {
          if (!bar)
            bar = std::make_unique<ProgressBar>("tracking", r.total, global.quiet || global.json);
          bar->Update(r.done);
        });
    if (bar) bar->Finish();
    for (const auto& w : summary.warnings) spdlog::warn("{}", w);
    if (global.json) {
      PrintJson(track::ToJson(summary));
    } else if (!global.quiet) {
      if (summary.initialized)
        std::printf(
            "the capture had no initial pose or shape: initialised in %.1f s (stature %.3f m, "
            "mean IoU %.3f), wrote %s/init.json\n",
            summary.init_seconds, summary.init_stature_mm / 1000.0, summary.init_mean_iou,
            summary.out.c_str());
      const int tracked = summary.frames - summary.resumed_frames;
      std::printf(
          "tracked %d frames (%d resumed) in %.1f s, %.2f s per frame, %lld evaluations, %d limb "
          "restarts, %d retried frames\n",
          summary.frames, summary.resumed_frames, summary.seconds,
          tracked > 0 ? summary.seconds / tracked : 0.0,
          static_cast<long long>(summary.evaluations), summary.restarts, summary.retries);
      if (summary.offline)
        std::printf(
            "offline: %d of %d frames from the backward pass, which restarted from the forward "
            "estimate before %d frames; %d frames beyond the velocity limits (%d before "
            "smoothing); per frame: %s/offline.csv\n",
            summary.backward_frames, summary.frames, summary.reseeded, summary.velocity_violations,
            summary.velocity_violations_merged, summary.out.c_str());
      // Several people: every count is over all of them, and each has a folder of their own.
      const bool several = summary.subjects.size() > 1;
      std::string folders = summary.out.string();
      if (several) {
        folders += "/{";
        for (size_t k = 0; k < summary.subjects.size(); ++k)
          folders += (k ? "," : "") + summary.subjects[k];
        folders += "}";
      }
      if (summary.motion_model)
        std::printf(
            "motion model: %d %sframes known, %d without motion, %d unknown; %s %d "
            "vertices%s%s\n",
            summary.known_frames, several ? "person-" : "", summary.no_motion_frames,
            summary.unknown_frames, several ? "the graphs have" : "the graph has",
            summary.graph_vertices, several ? " in all" : "",
            summary.labels ? "; wrote labels.csv" : "");
      std::printf("wrote %s/{motion.json,joints.csv,motion.bvh,motion.trc,stats.csv}\n",
                  folders.c_str());
      if (!summary.contact_sheet.empty())
        std::printf("overlays in %s/overlays/, contact sheet %s\n", summary.out.c_str(),
                    summary.contact_sheet.c_str());
    }
    return 0;
  };
}

}  // namespace umbra::cli
