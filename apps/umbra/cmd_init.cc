// umbra init CAPTURE [--cameras a,b] [--start N] [--frames N] [--sex auto|male|female] [--force]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "cli.h"
#include "umbra/image/segmenter.h"
#include "umbra/initialize/initializer.h"
#include "umbra/io/capture.h"
#include "umbra/io/motion_file.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {

Runner AddInitCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string capture, motion;
    initialize::InitOptions options;
    bool force = false, dry_run = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "init",
      "Find the subject's shape and first pose from the silhouettes alone and write them into "
      "capture.toml (automatic initialisation; not in the thesis)");
  cmd->add_option("CAPTURE", args->capture, "Capture folder (or its capture.toml)")->required();
  cmd->add_option("--cameras", args->options.cameras, "Cameras to use (default: all), by name")
      ->delimiter(',');
  cmd->add_option("--start", args->options.frame,
                  "Frame to initialise (default: the capture's first)")
      ->check(IntInRange(0, 1000000000));
  cmd->add_option("--frames", args->options.shape_frames,
                  "Frames the shape is fitted over (the first and later ones "
                  "0.2 s apart)")
      ->capture_default_str()
      ->check(IntInRange(1, 1000));
  cmd->add_option("--sex", args->options.sex,
                  "auto (both shape spaces fitted, the better wins), male or female")
      ->capture_default_str();
  cmd->add_flag("--force", args->force,
                "Replace an initial pose and shape the capture already has (by default they are "
                "kept: a hand-given pose or shape wins)");
  cmd->add_flag("--dry-run", args->dry_run, "Print the result, write nothing into the capture");
  cmd->add_option("--motion", args->motion,
                  "Also write the first pose and the shape as a one-frame motion file (for "
                  "umbra joints, export-bvh, eval)");
  cmd->add_option("--segmentation", args->options.segmentation,
                  "Background subtraction of a colour capture: codebook, median, mog2 or knn")
      ->capture_default_str();
  cmd->add_option("--seed", args->options.seed, "Random seed")
      ->capture_default_str()
      ->check(IntInRange(0, std::numeric_limits<long long>::max()));
  cmd->add_option("--threads", args->options.threads, "Worker threads (default: all cores)")
      ->check(IntInRange(0, 1024));
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    const io::Capture capture = io::ReadCapture(args->capture);
    image::CheckSegmentationMethod(args->options.segmentation, "--segmentation");
    initialize::InitOptions options = args->options;
    const bool keep_pose = initialize::HasInitialPose(capture) && !args->force;
    const bool keep_shape = initialize::HasShape(capture) && !args->force;
    if (keep_shape) options.shape = *capture.subjects[0].shape;
    if (keep_pose) {
      const io::CaptureSubject& s = capture.subjects[0];
      const body::ParameterSet& set =
          body::ParameterSet::Get(s.initial_set, "subjects.initial_pose.set");
      options.pose = set.ConvertTo(io::PoseFromFileUnits(set, s.initial_values),
                                   body::ParameterSet::Tracking());
    }
    if (!global.quiet && !global.json)
      options.progress = [start = std::chrono::steady_clock::now()](const std::string& stage) {
        std::fprintf(
            stderr, "init: %5.1f s  %s\n",
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
            stage.c_str());
      };
    // init writes the capture's own capture.toml and nothing else into it.
    CheckOutputNotInput("--motion", args->motion, "CAPTURE", CaptureFolder(args->capture));
    const initialize::InitResult r = initialize::Initialize(capture, options);
    initialize::WriteReport w;
    if (!args->dry_run) w = initialize::WriteInitialization(capture, r, args->force);
    if (!args->motion.empty()) {
      io::Motion m;
      m.set = &body::ParameterSet::Tracking();
      m.fps = capture.fps;
      m.first_frame = r.frame;
      m.shape = r.shape;
      m.poses = {r.pose};
      io::WriteMotion(args->motion + ".tmp", m);
      std::filesystem::rename(args->motion + ".tmp", args->motion);
    }
    const double fraction = r.foreground_px > 0 ? r.error_px / r.foreground_px : 0.0;

    if (global.json) {
      nlohmann::json j;
      j["frame"] = r.frame;
      j["seconds"] = r.seconds;
      j["evaluations"] = r.evaluations;
      j["stature_mm"] = r.stature_mm;
      j["scale_warning"] = r.scale_warning;
      j["shape_at_bound"] = r.shape_at_bound;
      j["sex"] = r.sex;
      j["coefficients"] =
          std::vector<double>(r.coefficients.data(), r.coefficients.data() + r.coefficients.size());
      j["key_pose"] = r.key_pose;
      j["heading_deg"] = r.heading_deg;
      j["shape_frames"] = r.shape_frames;
      j["error_px"] = r.error_px;
      j["foreground_px"] = r.foreground_px;
      j["error_fraction"] = fraction;
      j["mean_iou"] = r.mean_iou;
      nlohmann::json cams = nlohmann::json::array();
      for (const auto& c : r.cameras)
        cams.push_back(
            {{"camera", c.camera},
             {"error_px", c.error_px},
             {"foreground_px", c.foreground_px},
             {"model_px", c.model_px},
             {"error_fraction",
              c.foreground_px > 0 ? static_cast<double>(c.error_px) / c.foreground_px : 0.0},
             {"iou", c.iou}});
      j["cameras"] = cams;
      j["footprint"] = {{"x_mm", r.footprint.centre.x()},
                        {"y_mm", r.footprint.centre.y()},
                        {"top_mm", r.footprint.top_z},
                        {"volume_l", r.footprint.volume_l}};
      j["pose"] = std::vector<double>(r.pose.data(), r.pose.data() + r.pose.size());
      j["wrote_pose"] = w.wrote_pose;
      j["wrote_shape"] = w.wrote_shape;
      j["kept_pose"] = keep_pose;
      j["kept_shape"] = keep_shape;
      j["shape_file"] = w.shape_file;
      PrintJson(j);
    } else if (!global.quiet) {
      std::printf(
          "initialised frame %d in %.1f s (%lld evaluations): key pose %s, heading %.0f deg\n",
          r.frame, r.seconds, static_cast<long long>(r.evaluations), r.key_pose.c_str(),
          r.heading_deg);
      std::printf("stature %.3f m, %s", r.stature_mm / 1000.0, r.sex.c_str());
      if (!r.shape_frames.empty()) {
        std::printf(" (shape fitted over frames");
        for (const int f : r.shape_frames) std::printf(" %d", f);
        std::printf(")");
      }
      std::printf("\n");
      for (const auto& c : r.cameras)
        std::printf("  %-8s silhouette error %7lld px (%5.1f %% of %lld foreground px), IoU %.3f\n",
                    c.camera.c_str(), static_cast<long long>(c.error_px),
                    c.foreground_px > 0 ? 100.0 * c.error_px / c.foreground_px : 0.0,
                    static_cast<long long>(c.foreground_px), c.iou);
      std::printf(
          "  all      silhouette error %7.0f px (%5.1f %% of the foreground), mean IoU %.3f\n",
          r.error_px, 100.0 * fraction, r.mean_iou);
      if (r.scale_warning && !r.shape_at_bound)
        std::printf(
            "warning: stature %.2f m is outside %.2f-%.2f m: likely calibration scale error\n",
            r.stature_mm / 1000.0, initialize::kMinPlausibleStatureMm / 1000.0,
            initialize::kMaxPlausibleStatureMm / 1000.0);
      if (r.shape_at_bound)
        std::printf(
            "warning: the fitted shape ends on the edge of the shape space (%.0f standard "
            "deviations; stature %.2f m): no body of the anthropometric survey explains these "
            "silhouettes, likely calibration scale error (umbra calibrate check measures it)\n",
            initialize::kShapeBoundSd, r.stature_mm / 1000.0);
      if (args->dry_run) {
        std::printf("dry run: capture.toml unchanged\n");
      } else {
        if (w.kept_pose) std::printf("kept the capture's initial pose (--force replaces it)\n");
        if (w.kept_shape) std::printf("kept the capture's shape (--force replaces it)\n");
        if (w.wrote_pose || w.wrote_shape)
          std::printf("wrote %s: %s%s%s\n", capture.Resolve("capture.toml").c_str(),
                      w.wrote_pose ? "initial pose" : "", w.wrote_pose && w.wrote_shape ? ", " : "",
                      w.wrote_shape ? ("shape " + w.shape_file).c_str() : "");
      }
    }
    return 0;
  };
}

}  // namespace umbra::cli
