// umbra import-bvh FILE --set tracking --fps 25 --out MOTION
#include <iostream>

#include "cli.h"
#include "umbra/io/retarget.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {

Runner AddImportBvhCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string file;
    std::string set = "tracking";
    double fps = 25;
    std::string out;
    std::string joints;
    std::string targets;
    double unit_mm = 0;
    int start = 0;
    int frames = -1;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "import-bvh",
      "Retarget a BVH recording onto umbra's body: lengths once, then every frame's pose");
  cmd->add_option("FILE", args->file, "BVH file (CMU MotionBuilder, ASF or DAZ-style names)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--set", args->set, "Parameter set: raw, full, tracking, upright")
      ->capture_default_str();
  cmd->add_option("--fps", args->fps, "Output frame rate (0 keeps the file's)")
      ->capture_default_str()
      ->check(InRange(0, 1000));
  cmd->add_option("--out", args->out, "Output motion file (JSON)")->required();
  cmd->add_option("--joints", args->joints,
                  "Joints CSV of the fitted motion (default: <out without .json>.joints.csv)");
  cmd->add_option("--targets", args->targets,
                  "Also write the BVH joints used as targets (umbra frame, mm) as CSV");
  cmd->add_option("--unit-mm", args->unit_mm,
                  "Millimetres per BVH unit (default: fitted to the mean male size)")
      ->check(InRange(0, 1e6));
  cmd->add_option("--start", args->start, "First frame (after resampling)")
      ->check(IntInRange(0, 100000000));
  cmd->add_option("--frames", args->frames, "Number of frames (default: all)")
      ->check(IntInRange(1, 100000000));
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No progress bar or messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    std::string joints = args->joints;
    if (joints.empty()) {
      joints = args->out;
      if (joints.size() > 5 && joints.substr(joints.size() - 5) == ".json")
        joints.resize(joints.size() - 5);
      joints += ".joints.csv";
    }
    // No output may overwrite the BVH or another output of this run.
    CheckOutputNotInput("--out", args->out, "FILE", args->file);
    CheckOutputNotInput(args->joints.empty() ? "the joints CSV" : "--joints", joints, "FILE",
                        args->file);
    CheckOutputNotInput(args->joints.empty() ? "the joints CSV" : "--joints", joints, "--out",
                        args->out);
    CheckOutputNotInput("--targets", args->targets, "FILE", args->file);
    CheckOutputNotInput("--targets", args->targets, "--out", args->out);
    CheckOutputNotInput("--targets", args->targets, "--joints", joints);
    const io::BvhMotion bvh = io::ReadBvh(args->file);
    io::RetargetOptions options;
    options.set = &body::ParameterSet::Get(args->set);
    options.fps = args->fps;
    options.unit_mm = args->unit_mm;
    options.start = args->start;
    options.count = args->frames;
    // One bar for the whole run: created on the first callback with the right total.
    std::unique_ptr<ProgressBar> progress;
    options.progress = [&](int done, int total) {
      if (!progress)
        progress = std::make_unique<ProgressBar>("retargeting", total, global.quiet || global.json);
      progress->Update(done);
    };
    const io::RetargetResult r = io::Retarget(bvh, args->file, options);
    if (progress) progress->Finish();

    io::WriteMotion(args->out, r.motion);
    io::WriteJointTrack(joints, io::ComputeJointTrack(r.motion));
    if (!args->targets.empty()) io::WriteJointTrack(args->targets, r.targets);

    double worst = 0;
    for (double m : r.max_residual_mm) worst = std::max(worst, m);
    if (global.json) {
      nlohmann::json j = io::ToJson(r);
      j["motion"] = args->out;
      j["joints"] = joints;
      PrintJson(j);
    } else if (!global.quiet) {
      std::cout << "retargeted " << r.motion.num_frames() << " frames at " << r.motion.fps
                << " fps onto the '" << r.motion.set->name() << "' set ("
                << r.correspondences.size() << " matched joints, " << r.unit_mm
                << " mm per file unit)\n"
                << "mean joint residual " << r.MeanResidual() << " mm, worst " << worst << " mm\n"
                << "wrote " << args->out << " and " << joints << "\n";
    }
    return 0;
  };
}

}  // namespace umbra::cli
