// umbra export | export-bvh | joints | smooth: conversions of umbra motion files.
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "umbra/body/kinematics.h"
#include "umbra/body/smoothing.h"
#include "umbra/io/retarget.h"
#include "umbra/io/trc.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {
namespace {

// The frame rate of a joint track whose time_s is frame / fps (umbra's joint CSV).
double TrackFps(const io::JointTrack& track, const std::string& file) {
  const int n = track.num_frames();
  if (n >= 2 && track.times[n - 1] > track.times[0])
    return (track.frames[n - 1] - track.frames[0]) / (track.times[n - 1] - track.times[0]);
  if (n == 1 && track.times[0] > 0) return track.frames[0] / track.times[0];
  throw InputError(file, "",
                   "the frame rate cannot be told from its frame and time_s columns; give --fps");
}

}  // namespace

Runner AddExportCommands(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string motion;
    std::string out;
    int window = 5;
    double sigma = 1.0;
  };
  struct ExportArgs {
    std::string input, format, out;
    double fps = 0;
  };
  auto export_args = std::make_shared<ExportArgs>();
  CLI::App* exp = app.add_subcommand(
      "export",
      "Write a motion for other tools: bvh (umbra's skeleton, y up, mm), trc (OpenSim markers: "
      "the 37 joint points, y up, mm), csv (umbra's joint CSV) or json (umbra's motion file)");
  exp->add_option("MOTION", export_args->input,
                  "umbra motion file (.json), joint CSV (.csv) or TRC file (.trc); the joint "
                  "files hold no poses, so they give only trc and csv")
      ->required();
  exp->add_option("--format", export_args->format, "bvh, trc, csv or json")
      ->required()
      ->check(CLI::IsMember({"bvh", "trc", "csv", "json"}));
  exp->add_option("--out", export_args->out, "File to write")->required();
  exp->add_option("--fps", export_args->fps,
                  "Frame rate for a joint CSV's TRC (default: from its frame and time_s columns)")
      ->check(CLI::PositiveNumber);
  exp->add_flag("--json", global.json, "Print a JSON summary");
  exp->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  auto bvh_args = std::make_shared<Args>();
  CLI::App* bvh = app.add_subcommand(
      "export-bvh", "Write an umbra motion file as BVH (umbra's skeleton, y up, millimetres)");
  bvh->add_option("MOTION", bvh_args->motion, "umbra motion file")->required();
  bvh->add_option("--out", bvh_args->out, "BVH file to write")->required();
  bvh->add_flag("--json", global.json, "Print a JSON summary");
  bvh->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  auto joints_args = std::make_shared<Args>();
  CLI::App* joints = app.add_subcommand(
      "joints", "Write the joint positions of a motion file as CSV (mm, world frame)");
  joints->add_option("MOTION", joints_args->motion, "umbra motion file")->required();
  joints->add_option("--out", joints_args->out, "CSV file to write")->required();
  joints->add_flag("--json", global.json, "Print a JSON summary");
  joints->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  auto smooth_args = std::make_shared<Args>();
  CLI::App* smooth = app.add_subcommand(
      "smooth", "Temporal smoothing of a motion (thesis 3.4: mean part frames, analytic refit)");
  smooth->add_option("MOTION", smooth_args->motion, "umbra motion file")->required();
  smooth->add_option("--out", smooth_args->out, "Smoothed motion file to write")->required();
  smooth->add_option("--window", smooth_args->window, "Window in frames (odd)")
      ->capture_default_str()
      ->check(IntInRange(1, 10001));
  smooth->add_option("--sigma", smooth_args->sigma, "Gaussian sigma in frames")
      ->capture_default_str()
      ->check(InRange(0, 10000));
  smooth->add_flag("--json", global.json, "Print a JSON summary");
  smooth->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  // `--out` may name neither the input nor lie inside it (a folder given as MOTION).
  auto done = [&global](const std::string& out, int frames) {
    if (global.json) {
      nlohmann::json j;
      j["out"] = out;
      j["frames"] = frames;
      PrintJson(j);
    } else if (!global.quiet) {
      std::cout << "wrote " << out << "\n";
    }
    return 0;
  };

  return [=, &global]() -> int {
    if (exp->parsed()) {
      const ExportArgs& a = *export_args;
      CheckOutputNotInput("--out", a.out, "MOTION", a.input);
      const std::filesystem::path input(a.input);
      const std::string ext = input.extension().string();
      if (ext != ".json" && ext != ".csv" && ext != ".trc")
        throw InputError(a.input, "",
                         "expected an umbra motion file (.json), a joint CSV (.csv) or a TRC "
                         "file (.trc)");
      int frames = 0;
      if (ext == ".json") {
        const io::Motion m = io::ReadMotion(input);
        frames = m.num_frames();
        if (a.format == "bvh") io::WriteBvh(a.out, io::MotionToBvh(m));
        if (a.format == "trc")
          io::WriteTrc(a.out, io::ComputeJointTrack(m), a.fps > 0 ? a.fps : m.fps);
        if (a.format == "csv") io::WriteJointTrack(a.out, io::ComputeJointTrack(m));
        if (a.format == "json") io::WriteMotion(a.out, m);
      } else {
        if (a.format == "bvh" || a.format == "json")
          throw InputError(a.input, "",
                           "a joint file holds joint positions, not the poses --format " +
                               a.format + " needs: give an umbra motion file (.json)");
        double fps = a.fps;
        io::JointTrack track;
        if (ext == ".trc") {
          io::TrcFile trc = io::ReadTrc(input);
          track = std::move(trc.track);
          if (fps <= 0) fps = trc.data_rate;
        } else {
          track = io::ReadJointTrack(input);
        }
        frames = track.num_frames();
        if (a.format == "trc") io::WriteTrc(a.out, track, fps > 0 ? fps : TrackFps(track, a.input));
        if (a.format == "csv") io::WriteJointTrack(a.out, track);
      }
      if (global.json) {
        nlohmann::json j;
        j["format"] = a.format;
        j["out"] = a.out;
        j["frames"] = frames;
        PrintJson(j);
      } else if (!global.quiet) {
        std::cout << "wrote " << a.out << " (" << frames << " frames, " << a.format << ")\n";
      }
      return 0;
    }
    if (bvh->parsed()) {
      CheckOutputNotInput("--out", bvh_args->out, "MOTION", bvh_args->motion);
      const io::Motion m = io::ReadMotion(bvh_args->motion);
      io::WriteBvh(bvh_args->out, io::MotionToBvh(m));
      return done(bvh_args->out, m.num_frames());
    }
    if (joints->parsed()) {
      CheckOutputNotInput("--out", joints_args->out, "MOTION", joints_args->motion);
      const io::Motion m = io::ReadMotion(joints_args->motion);
      io::WriteJointTrack(joints_args->out, io::ComputeJointTrack(m));
      return done(joints_args->out, m.num_frames());
    }
    if (smooth->parsed()) {
      CheckOutputNotInput("--out", smooth_args->out, "MOTION", smooth_args->motion);
      io::Motion m = io::ReadMotion(smooth_args->motion);
      body::SmoothingOptions options;
      options.window = smooth_args->window;
      options.sigma_frames = smooth_args->sigma;
      const body::BodyModel model(m.shape);
      m.poses = body::SmoothPoseVectors(model, *m.set, m.poses, options);
      io::WriteMotion(smooth_args->out, m);
      return done(smooth_args->out, m.num_frames());
    }
    return -1;
  };
}

}  // namespace umbra::cli
