// umbra eval --truth A.csv --estimate B.csv [--capture CAP] [--out DIR] [--json]
// umbra eval --capture CAP --motion RUN/motion.json --camera cam4 [--out DIR] [--json]
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli.h"
#include "umbra/eval/head_orientation.h"
#include "umbra/eval/held_out.h"
#include "umbra/eval/joint_error.h"
#include "umbra/eval/silhouette_fit.h"
#include "umbra/image/segmenter.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {
namespace {
// The worst-frame threshold of the accuracy targets (README).
constexpr double kFailureMm = 80.0;

// `umbra eval --capture CAP --motion M --camera C`: the held-out camera check.
template <class Args>
int RunHeldOut(const Args& a, const GlobalOptions& global) {
  namespace fs = std::filesystem;
  if (a.camera.empty()) throw InputError("--camera", "", "required with --motion");
  if (a.motion.empty()) throw InputError("--motion", "", "required with --camera");
  if (a.capture.empty()) throw InputError("--capture", "", "required with --camera");
  if (!a.truth.empty() || !a.estimate.empty())
    throw InputError(a.truth.empty() ? "--estimate" : "--truth", "",
                     "not used by the held-out camera check (--camera); run the joint errors "
                     "separately");
  fs::path out = a.out.empty() ? fs::path(a.motion).parent_path() : fs::path(a.out);
  if (out.empty()) out = ".";
  CheckOutputNotInput("--out", out, "--capture", CaptureFolder(a.capture));
  const io::Capture capture = io::ReadCapture(a.capture);
  io::ValidateOptions validate;
  validate.cameras = {a.camera};
  validate.cameras_source = "--camera";
  validate.require_initial_pose = false;
  io::ValidateCapture(capture, validate);
  eval::HeldOutOptions options;
  options.camera = a.camera;
  options.segmentation = a.segmentation;
  options.tracking_cameras = eval::TrackingCameras(a.motion);
  const eval::HeldOutResult r =
      eval::HeldOutIoU(capture, io::ReadMotion(a.motion), options, a.motion);
  CreateOutputFolder("--out", out);
  const fs::path csv = out / ("iou_" + a.camera + ".csv");
  const fs::path plot = out / ("iou_" + a.camera + ".png");
  eval::WriteHeldOutCsv(csv, r);
  eval::WriteHeldOutPlot(plot, r);
  const std::string note =
      r.used_by_tracking
          ? "camera " + a.camera + " was used by tracking: this IoU is not an independent check"
          : "";
  if (!note.empty() && !global.json) spdlog::warn("{}", note);
  if (global.json) {
    nlohmann::json j = eval::ToJson(r);
    j["tracking_cameras"] = options.tracking_cameras;
    if (!note.empty()) j["note"] = note;
    j["csv"] = csv.string();
    j["plot"] = plot.string();
    PrintJson(j);
  } else if (!global.quiet) {
    std::printf("%s, %zu frames: mean IoU of the model with the foreground %.3f", a.camera.c_str(),
                r.frames.size(), r.iou_mean);
    if (r.worst_frame >= 0) std::printf(", lowest %.3f in frame %d", r.iou_min, r.worst_frame);
    std::printf("\n");
    if (r.scored_frames < static_cast<int>(r.frames.size()))
      std::printf("%d frames with neither model nor foreground in view are not scored\n",
                  static_cast<int>(r.frames.size()) - r.scored_frames);
    std::printf("wrote %s and %s\n", csv.c_str(), plot.c_str());
  }
  return 0;
}
}  // namespace

Runner AddEvalCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string truth, estimate, out, capture, estimate_motion;
    std::string segmentation = image::kDefaultSegmentation;
    std::vector<std::string> joints, cameras;
    std::string motion, camera;  // the held-out camera check
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "3D joint errors of an estimate against the truth (per frame mean and maximum); with "
      "--camera, the IoU of the tracked body with the foreground of a camera tracking did not "
      "use");
  cmd->add_option("--truth", args->truth, "True joints CSV (joint errors)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--estimate", args->estimate, "Estimated joints CSV (joint errors)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--motion", args->motion,
                  "Held-out check: the tracked motion (RUN/motion.json), drawn into --camera of "
                  "--capture")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", args->camera,
                  "Held-out check: the camera to compare with (one tracking did not use; a used "
                  "one is allowed and noted): writes iou_<camera>.csv and .png");
  cmd->add_option("--out", args->out,
                  "Folder for errors.csv and errors.png (default: next to the estimate), or for "
                  "iou_<camera>.csv and .png (default: next to the motion)");
  cmd->add_option("--joints", args->joints,
                  "Joints to evaluate (default: BEC OSL OSR USL USR FUL FUR OAL OAR UAL UAR HAL "
                  "HAR OHW KO0, the HumanEva set)");
  cmd->add_option("--capture", args->capture,
                  "Held-out check: the capture holding --camera. Joint errors: also score the "
                  "estimated and the true poses against this capture's silhouettes "
                  "(Eq. 4.26; the truth from its groundtruth motion): errors.csv gains "
                  "estimate_px and truth_px, and frames above 80 mm are told apart into search "
                  "failures (the truth fits better) and ambiguities")
      ->check(CLI::ExistingPath);
  cmd->add_option("--estimate-motion", args->estimate_motion,
                  "The estimate's motion file for --capture (default: motion.json next to "
                  "--estimate)");
  cmd->add_option("--cameras", args->cameras,
                  "Cameras of --capture to score (default: all; give the tracking run's)");
  cmd->add_option("--segmentation", args->segmentation,
                  "Background subtraction of a colour --capture: codebook, median, mog2 or knn "
                  "(give the tracking run's); also the held-out camera's foreground")
      ->capture_default_str();
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    image::CheckSegmentationMethod(args->segmentation, "--segmentation");
    if (!args->camera.empty() || !args->motion.empty()) return RunHeldOut(*args, global);
    if (args->truth.empty())
      throw InputError("--truth", "",
                       "required (or --capture, --motion and --camera for the "
                       "held-out camera check)");
    if (args->estimate.empty()) throw InputError("--estimate", "", "required with --truth");
    std::filesystem::path out = args->out.empty()
                                    ? std::filesystem::path(args->estimate).parent_path()
                                    : std::filesystem::path(args->out);
    if (out.empty()) out = ".";
    for (const char* file : {"errors.csv", "errors.png"}) {
      CheckOutputNotInput("--out", out / file, "--truth", args->truth);
      CheckOutputNotInput("--out", out / file, "--estimate", args->estimate);
    }
    if (!args->capture.empty())
      CheckOutputNotInput("--out", out, "--capture", CaptureFolder(args->capture));
    const auto truth = io::ReadJointTrack(args->truth);
    const auto estimate = io::ReadJointTrack(args->estimate);
    const auto joints = args->joints.empty() ? eval::EvaluationJoints() : args->joints;
    auto s = eval::CompareJointTracks(truth, estimate, joints, args->truth, args->estimate);
    std::optional<eval::FitSummary> fit;
    if (!args->capture.empty()) {
      const std::filesystem::path estimate_motion =
          args->estimate_motion.empty()
              ? std::filesystem::path(args->estimate).parent_path() / "motion.json"
              : std::filesystem::path(args->estimate_motion);
      const auto fits = eval::FitAgainstCapture(args->capture, estimate_motion, args->cameras,
                                                args->segmentation);
      eval::AttachSilhouetteFit(fits, s);
      fit = eval::SummarizeFit(s, kFailureMm);
    }
    CreateOutputFolder("--out", out);
    eval::WriteErrorCsv(out / "errors.csv", s);
    eval::WriteErrorPlot(out / "errors.png", s,
                         std::filesystem::path(args->estimate).filename().string());
    // How far the head is turned from the truth's (thesis 5.1), when both tracks have it.
    std::optional<eval::HeadOrientationSummary> head;
    try {
      head = eval::CompareHeadOrientation(truth, estimate, args->truth, args->estimate);
    } catch (const InputError&) {
      // joint CSVs of other skeletons have no eyes: no head orientation
    }
    if (global.json) {
      nlohmann::json j = eval::ToJson(s);
      if (head) {
        j["head_orientation_mean_deg"] = head->mean_deg;
        j["head_orientation_median_deg"] = head->median_deg;
        j["head_orientation_max_deg"] = head->max_deg;
      }
      j["csv"] = (out / "errors.csv").string();
      j["plot"] = (out / "errors.png").string();
      if (fit) j.update(eval::ToJson(*fit));
      PrintJson(j);
    } else if (!global.quiet) {
      std::printf(
          "%zu frames: mean joint error %.1f mm (median %.1f), worst frame %d with %.1f mm\n",
          s.frames.size(), s.mean_mm, s.median_mm, s.worst_frame, s.max_mm);
      for (size_t j = 0; j < s.joints.size(); ++j)
        std::printf("  %-4s %6.1f mm\n", s.joints[j].c_str(), s.joint_mean_mm[j]);
      if (head)
        std::printf("head orientation error: mean %.1f deg (median %.1f, max %.1f)\n",
                    head->mean_deg, head->median_deg, head->max_deg);
      if (fit) {
        std::printf("silhouette error per frame (Eq. 4.26): estimate %.0f px, truth %.0f px\n",
                    fit->estimate_px_mean, fit->truth_px_mean);
        if (fit->frames_above == 0)
          std::printf("no frame above %.0f mm\n", kFailureMm);
        else
          std::printf(
              "frames above %.0f mm: %d, of which the truth fits the silhouettes better than the "
              "estimate in %d (search failures) and no better in %d (ambiguities)\n",
              kFailureMm, fit->frames_above, fit->search_failures,
              fit->frames_above - fit->search_failures);
      }
      std::printf("wrote %s and %s\n", (out / "errors.csv").c_str(), (out / "errors.png").c_str());
    }
    return 0;
  };
}

}  // namespace umbra::cli
