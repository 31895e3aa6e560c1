// umbra export-bvh | joints | smooth: conversions of umbra motion files.
#include <iostream>

#include "cli.h"
#include "umbra/body/kinematics.h"
#include "umbra/body/smoothing.h"
#include "umbra/io/retarget.h"

namespace umbra::cli {

Runner AddExportCommands(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string motion;
    std::string out;
    int window = 5;
    double sigma = 1.0;
  };
  auto bvh_args = std::make_shared<Args>();
  CLI::App* bvh = app.add_subcommand(
      "export-bvh", "Write an umbra motion file as BVH (umbra's skeleton, y up, millimetres)");
  bvh->add_option("MOTION", bvh_args->motion, "umbra motion file")->required();
  bvh->add_option("--out", bvh_args->out, "BVH file to write")->required();

  auto joints_args = std::make_shared<Args>();
  CLI::App* joints = app.add_subcommand(
      "joints", "Write the joint positions of a motion file as CSV (mm, world frame)");
  joints->add_option("MOTION", joints_args->motion, "umbra motion file")->required();
  joints->add_option("--out", joints_args->out, "CSV file to write")->required();

  auto smooth_args = std::make_shared<Args>();
  CLI::App* smooth = app.add_subcommand(
      "smooth", "Temporal smoothing of a motion (thesis 3.4: mean part frames, analytic refit)");
  smooth->add_option("MOTION", smooth_args->motion, "umbra motion file")->required();
  smooth->add_option("--out", smooth_args->out, "Smoothed motion file to write")->required();
  smooth->add_option("--window", smooth_args->window, "Window in frames (odd)")
      ->capture_default_str();
  smooth->add_option("--sigma", smooth_args->sigma, "Gaussian sigma in frames")
      ->capture_default_str();

  return [=, &global]() -> int {
    if (bvh->parsed()) {
      const io::Motion m = io::ReadMotion(bvh_args->motion);
      io::WriteBvh(bvh_args->out, io::MotionToBvh(m));
      if (!global.quiet) std::cout << "wrote " << bvh_args->out << "\n";
      return 0;
    }
    if (joints->parsed()) {
      io::WriteJointTrack(joints_args->out,
                          io::ComputeJointTrack(io::ReadMotion(joints_args->motion)));
      if (!global.quiet) std::cout << "wrote " << joints_args->out << "\n";
      return 0;
    }
    if (smooth->parsed()) {
      io::Motion m = io::ReadMotion(smooth_args->motion);
      body::SmoothingOptions options;
      options.window = smooth_args->window;
      options.sigma_frames = smooth_args->sigma;
      const body::BodyModel model(m.shape);
      m.poses = body::SmoothPoseVectors(model, *m.set, m.poses, options);
      io::WriteMotion(smooth_args->out, m);
      if (!global.quiet) std::cout << "wrote " << smooth_args->out << "\n";
      return 0;
    }
    return -1;
  };
}

}  // namespace umbra::cli
