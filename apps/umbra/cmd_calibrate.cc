// umbra calibrate intrinsics | extrinsics | check: camera calibration from checkerboards
// (docs/calibration.md). Every path option takes {cam} for the camera name.
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cli.h"
#include "umbra/camera/board_calibration.h"
#include "umbra/camera/calibration_io.h"
#include "umbra/io/capture_builder.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {
namespace {

namespace fs = std::filesystem;

// The cameras the options name: --cameras, else those {cam} in `video` finds, else one camera
// without a name ("").
std::vector<std::string> CameraNames(const std::string& video,
                                     const std::vector<std::string>& given) {
  if (!given.empty()) return given;
  if (io::HasCamPlaceholder(video)) return io::DiscoverCameras(video, "--video");
  return {""};
}

// `pattern` for camera `name`; with several cameras it must hold {cam}.
std::string ForCamera(const std::string& pattern, const std::string& name,
                      const std::vector<std::string>& names, const std::string& option) {
  if (names.size() > 1 && !io::HasCamPlaceholder(pattern))
    throw InputError(option, "",
                     "'" + pattern + "' has no {cam}, but there are " +
                         std::to_string(names.size()) +
                         " cameras: write where the camera name "
                         "goes, e.g. calib/{cam}.xml");
  return io::SubstituteCam(pattern, name);
}

// Camera `name` (or the only one) of a calibration file, for images of `size`.
camera::Camera ReadCamera(const std::string& file, const std::string& name, camera::ImageSize size,
                          const std::string& option) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(option, "", "file not found: " + file);
  // Without the clip's size first, so that a file for other images says both sizes below.
  camera::Rig rig;
  try {
    rig = camera::ReadRig(file);
  } catch (const InputError&) {
    rig = camera::ReadRig(file, size);
  }
  const camera::Camera* c = rig.size() == 1 ? &rig[0] : rig.Find(name);
  if (!c) throw InputError(option, file, "holds no camera named '" + name + "'");
  if (c->width() != size.width || c->height() != size.height)
    throw InputError(option, file,
                     "is for " + std::to_string(c->width()) + "x" + std::to_string(c->height()) +
                         " images, the clip is " + std::to_string(size.width) + "x" +
                         std::to_string(size.height));
  return *c;
}

std::string Label(const std::string& name) { return name.empty() ? std::string("camera") : name; }

std::string OutName(const std::string& name, const std::string& out) {
  return name.empty() ? fs::path(out).stem().string() : name;
}

io::ClipBoard StillBoardOrThrow(const std::string& clip, const camera::BoardSpec& spec,
                                const std::string& option) {
  io::ClipBoard b = io::FindStillBoard(clip, spec, option, 5);
  if (b.corners.empty())
    throw InputError(option, b.clip,
                     "the board (" + camera::ToString(spec) +
                         " inner corners:square mm) was not "
                         "found in any of the " +
                         std::to_string(b.searched) +
                         " frames searched (is the whole board in view, and the size right?)");
  return b;
}

}  // namespace

Runner AddCalibrateCommands(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string video, board, out, intrinsics, reference, calibration;
    std::vector<std::string> cameras;
    int max_views = 30;
    int step = 0;
    bool fix_k3 = false;
    double tolerance = 0.05;
  };
  auto in = std::make_shared<Args>(), ex = std::make_shared<Args>(), ck = std::make_shared<Args>();
  CLI::App* group = app.add_subcommand(
      "calibrate", "Camera calibration from checkerboards (intrinsics, extrinsics, checks)");
  group->require_subcommand(1);

  CLI::App* intr = group->add_subcommand(
      "intrinsics",
      "Intrinsics (camera matrix, distortion) from a clip in which a checkerboard moves");
  intr->add_option("--video", in->video, "The clip ({cam} for each camera)")->required();
  intr->add_option("--board", in->board, "Inner corners per row x rows : square mm, e.g. 8x6:115")
      ->required();
  intr->add_option("--out", in->out, "Calibration to write, OpenCV XML ({cam})")->required();
  intr->add_option("--cameras", in->cameras, "Camera names (default: found by {cam})")
      ->delimiter(',');
  intr->add_option("--max-views", in->max_views, "Most views given to the calibration")
      ->capture_default_str()
      ->check(CLI::Range(3, 1000));
  intr->add_option("--step", in->step, "Search every N-th frame (default: at most 200 frames)")
      ->check(CLI::Range(0, 100000));
  intr->add_flag("--fix-k3", in->fix_k3, "Do not estimate the distortion's k3");

  CLI::App* extr = group->add_subcommand(
      "extrinsics",
      "Camera poses from a checkerboard lying on the floor: its plane becomes z = 0 (z up), "
      "its corner 0 the origin");
  extr->add_option("--video", ex->video, "Clip of the board on the floor ({cam})")->required();
  extr->add_option("--board", ex->board, "e.g. 8x6:115")->required();
  extr->add_option("--intrinsics", ex->intrinsics,
                   "Calibration with the intrinsics ({cam}; any format umbra reads; its "
                   "extrinsics are ignored)")
      ->required();
  extr->add_option("--out", ex->out, "Calibration to write, OpenCV XML ({cam})")->required();
  extr->add_option("--cameras", ex->cameras, "Camera names (default: found by {cam})")
      ->delimiter(',');
  extr->add_option("--reference", ex->reference,
                   "An earlier calibration of the same rig ({cam}; any world, origin or scale): "
                   "tells which of a half-turn-symmetric board's two corners is each camera's "
                   "corner 0");

  CLI::App* check = group->add_subcommand(
      "check",
      "Measure a board lying on the calibration's floor (z = 0) through the calibration: "
      "metric scale error, tilt, reprojection. Exit code 1 when the scale is off");
  check->add_option("--board", ck->board, "e.g. 8x6:115")->required();
  check->add_option("--calibration", ck->calibration, "The calibration to check ({cam})")
      ->required();
  check->add_option("--video", ck->video, "Clip of the board on the floor ({cam})")->required();
  check->add_option("--cameras", ck->cameras, "Camera names (default: found by {cam})")
      ->delimiter(',');
  check
      ->add_option("--tolerance", ck->tolerance,
                   "Largest |scale_error| (measured / true square size - 1) that passes")
      ->capture_default_str()
      ->check(NonNegative());
  for (CLI::App* c : {intr, extr, check}) {
    c->add_flag("--json", global.json, "Print a JSON summary");
    c->add_flag("--quiet,-q", global.quiet, "No progress messages");
  }

  return [=, &global]() -> int {
    const bool talk = !global.quiet && !global.json;
    if (intr->parsed()) {
      const camera::BoardSpec spec = camera::ParseBoardSpec(in->board, "--board");
      const auto names = CameraNames(in->video, in->cameras);
      nlohmann::json j;
      for (const auto& name : names) {
        const std::string video = ForCamera(in->video, name, names, "--video");
        const std::string out = ForCamera(in->out, name, names, "--out");
        CheckOutputNotInput("--out", out, "--video", video);
        int step = in->step;
        if (step <= 0) step = std::max(1, (io::ProbeSource(video, "--video").frames + 199) / 200);
        std::unique_ptr<ProgressBar> bar;
        const io::ClipViews views =
            io::FindBoardViews(video, spec, "--video", step, [&](int done, int total) {
              if (!bar) bar = std::make_unique<ProgressBar>(Label(name) + ": board", total, !talk);
              bar->Update(done);
            });
        if (bar) bar->Finish();
        camera::IntrinsicsOptions options;
        options.max_views = in->max_views;
        options.fix_k3 = in->fix_k3;
        const camera::IntrinsicsCalibration cal = camera::CalibrateIntrinsics(
            views.views, spec, views.width, views.height, OutName(name, out), views.clip, options);
        CreateOutputFolder("--out", fs::path(out).parent_path());
        camera::WriteOpenCvCalibration(out, cal.camera);
        const camera::Camera& c = cal.camera;
        const camera::Distortion& d = c.distortion();
        if (global.json) {
          nlohmann::json cj = {{"camera", OutName(name, out)},
                               {"video", views.clip},
                               {"out", out},
                               {"searched", views.searched},
                               {"found", views.views.size()},
                               {"views_used", cal.views.size()},
                               {"rms_px", cal.rms_px},
                               {"fx", c.fx()},
                               {"fy", c.fy()},
                               {"cx", c.cx()},
                               {"cy", c.cy()},
                               {"distortion", {d.k1, d.k2, d.p1, d.p2, d.k3}},
                               {"std_dev", cal.std_dev},
                               {"view_rms_px", cal.view_rms_px}};
          j["cameras"].push_back(cj);
        } else if (!global.quiet) {
          std::printf(
              "%s: board found in %zu of %d frames, %zu views used: fx %.2f fy %.2f cx %.2f cy "
              "%.2f, k1 %.4f k2 %.4f p1 %.5f p2 %.5f k3 %.4f; RMS %.3f px\n",
              Label(name).c_str(), views.views.size(), views.searched, cal.views.size(), c.fx(),
              c.fy(), c.cx(), c.cy(), d.k1, d.k2, d.p1, d.p2, d.k3, cal.rms_px);
          std::printf("  wrote %s (intrinsics; identity pose: run umbra calibrate extrinsics)\n",
                      out.c_str());
        }
      }
      if (global.json) PrintJson(j);
      return 0;
    }

    if (extr->parsed()) {
      const camera::BoardSpec spec = camera::ParseBoardSpec(ex->board, "--board");
      const auto names = CameraNames(ex->video, ex->cameras);
      std::vector<camera::Camera> intrinsics;
      std::vector<std::vector<Eigen::Vector2d>> corners;
      std::vector<io::ClipBoard> boards;
      for (const auto& name : names) {
        const std::string video = ForCamera(ex->video, name, names, "--video");
        if (talk)
          std::fprintf(stderr, "%s: looking for the board in %s\n", Label(name).c_str(),
                       video.c_str());
        io::ClipBoard b = StillBoardOrThrow(video, spec, "--video");
        camera::Camera c = ReadCamera(ForCamera(ex->intrinsics, name, names, "--intrinsics"), name,
                                      {b.width, b.height}, "--intrinsics");
        // Seen from the board's +z side (the side facing up).
        corners.push_back(camera::CameraOnFloorBoard(c, b.corners, spec).pose.corners);
        intrinsics.push_back(std::move(c));
        boards.push_back(std::move(b));
      }
      std::vector<std::string> warnings;
      if (names.size() > 1 && spec.HalfTurnSymmetric()) {
        if (!ex->reference.empty()) {
          std::vector<camera::Camera> ref;
          for (std::size_t i = 0; i < names.size(); ++i) {
            const camera::Camera r =
                ReadCamera(ForCamera(ex->reference, names[i], names, "--reference"), names[i],
                           {boards[i].width, boards[i].height}, "--reference");
            ref.emplace_back(names[i].empty() ? "camera" : names[i], r.width(), r.height(),
                             r.CameraMatrix(), r.distortion(), r.rotation(), r.translation());
          }
          corners = camera::AgreeWithReference(camera::Rig(ref), corners, spec, "--reference");
        } else {
          warnings.push_back(
              "the board " + camera::ToString(spec) +
              " looks the same after a half turn, so each camera's corner 0 may be either of two "
              "opposite corners and the cameras may disagree by a half turn about the board's "
              "centre. Give --reference (an earlier calibration of the rig, any world or scale) "
              "or use a board with one even and one odd count (e.g. 9x6)");
        }
      }
      nlohmann::json j;
      for (std::size_t i = 0; i < names.size(); ++i) {
        const std::string out = ForCamera(ex->out, names[i], names, "--out");
        CheckOutputNotInput("--out", out, "--video",
                            ForCamera(ex->video, names[i], names, "--video"));
        CheckOutputNotInput("--out", out, "--intrinsics",
                            ForCamera(ex->intrinsics, names[i], names, "--intrinsics"));
        if (!ex->reference.empty())
          CheckOutputNotInput("--out", out, "--reference",
                              ForCamera(ex->reference, names[i], names, "--reference"));
        const camera::FloorBoardCamera fb =
            camera::CameraOnFloorBoard(intrinsics[i], corners[i], spec);
        const camera::Camera named(OutName(names[i], out), fb.camera.width(), fb.camera.height(),
                                   fb.camera.CameraMatrix(), fb.camera.distortion(),
                                   fb.camera.rotation(), fb.camera.translation());
        CreateOutputFolder("--out", fs::path(out).parent_path());
        camera::WriteOpenCvCalibration(out, named);
        const Eigen::Vector3d centre = named.Centre();
        if (global.json) {
          j["cameras"].push_back({{"camera", named.name()},
                                  {"video", boards[i].clip},
                                  {"out", out},
                                  {"found", boards[i].detections},
                                  {"searched", boards[i].searched},
                                  {"method", boards[i].method},
                                  {"rms_px", fb.pose.rms_px},
                                  {"centre_mm", JsonVec(centre)}});
        } else if (!global.quiet) {
          std::printf(
              "%s: board found in %d of %d frames (%s); camera at (%.0f, %.0f, %.0f) mm, %.2f m "
              "above the board; corners reproject %.2f px RMS; wrote %s\n",
              named.name().c_str(), boards[i].detections, boards[i].searched,
              boards[i].method.c_str(), centre.x(), centre.y(), centre.z(), centre.z() / 1000,
              fb.pose.rms_px, out.c_str());
        }
      }
      if (global.json) {
        j["warnings"] = warnings;
        PrintJson(j);
      } else {
        for (const auto& w : warnings) spdlog::warn("{}", w);
      }
      return 0;
    }

    if (check->parsed()) {
      const camera::BoardSpec spec = camera::ParseBoardSpec(ck->board, "--board");
      const auto names = CameraNames(ck->video, ck->cameras);
      nlohmann::json j;
      bool ok = true;
      bool input_error = false;  // a file could not be read: exit 2, not the check's 1
      std::vector<std::string> problems;
      if (!global.json && !global.quiet)
        std::printf("board %s, tolerance %.1f %%\n  %-7s %-22s %-10s %-10s %-12s %-10s %s\n",
                    camera::ToString(spec).c_str(), 100 * ck->tolerance, "camera",
                    "squares mm (min..max)", "scale", "tilt", "reprojected", "pose", "camera z");
      for (const auto& name : names) {
        const std::string video = ForCamera(ck->video, name, names, "--video");
        const std::string file = ForCamera(ck->calibration, name, names, "--calibration");
        if (talk)
          std::fprintf(stderr, "%s: looking for the board in %s\n", Label(name).c_str(),
                       video.c_str());
        nlohmann::json cj = {{"camera", Label(name)}, {"video", video}, {"calibration", file}};
        try {
          const io::ClipBoard b = StillBoardOrThrow(video, spec, "--video");
          const camera::Camera c = ReadCamera(file, name, {b.width, b.height}, "--calibration");
          const camera::FloorBoardCheck r = camera::CheckBoardOnFloor(c, b.corners, spec, file);
          const bool pass = std::abs(r.scale_error) <= ck->tolerance;
          ok = ok && pass;
          if (!pass)
            problems.push_back(Label(name) + " measures the squares " +
                               std::to_string(static_cast<int>(std::lround(100 * r.scale_error))) +
                               " % off");
          cj.update({{"ok", pass},
                     {"scale_error", r.scale_error},
                     {"square_mean_mm", r.square_mean_mm},
                     {"square_min_mm", r.square_min_mm},
                     {"square_max_mm", r.square_max_mm},
                     {"tilt_deg", r.tilt_deg},
                     {"reprojection_rms_px", r.reprojection_rms_px},
                     {"pose_rms_px", r.pose_rms_px},
                     {"camera_centre_mm", JsonVec(r.camera_centre)},
                     {"found", b.detections},
                     {"searched", b.searched},
                     {"method", b.method}});
          if (!global.json && !global.quiet) {
            char squares[64], scale[32], tilt[32], reprojected[32], pose[32];
            std::snprintf(squares, sizeof squares, "%.1f (%.1f..%.1f)", r.square_mean_mm,
                          r.square_min_mm, r.square_max_mm);
            std::snprintf(scale, sizeof scale, "%+.1f %%", 100 * r.scale_error);
            std::snprintf(tilt, sizeof tilt, "%.2f deg", r.tilt_deg);
            std::snprintf(reprojected, sizeof reprojected, "%.2f px", r.reprojection_rms_px);
            std::snprintf(pose, sizeof pose, "%.2f px", r.pose_rms_px);
            std::printf("  %-7s %-22s %-10s %-10s %-12s %-10s %+.2f m%s\n", Label(name).c_str(),
                        squares, scale, tilt, reprojected, pose, r.camera_centre.z() / 1000,
                        pass ? "" : "  <- scale off");
          }
          if (r.camera_centre.z() < 0)
            cj["note"] = "the camera is below z = 0: this world's z points down";
        } catch (const InputError& e) {
          ok = false;
          input_error = true;
          problems.push_back(Label(name) + ": " + e.what());
          cj.update({{"ok", false}, {"error", e.what()}});
          if (!global.json && !global.quiet)
            std::printf("  %-7s %s\n", Label(name).c_str(), e.what());
        }
        j["cameras"].push_back(cj);
      }
      j["ok"] = ok;
      j["tolerance"] = ck->tolerance;
      j["board"] = camera::ToString(spec);
      if (global.json) {
        PrintJson(j);
      } else if (!ok) {
        std::string all;
        for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
        spdlog::warn("the calibration fails the board check: {}", all);
      } else if (!global.quiet) {
        std::printf("ok: the calibration measures the board's squares within %.1f %%\n",
                    100 * ck->tolerance);
      }
      if (input_error) {
        std::string all;
        for (const auto& p : problems) all += (all.empty() ? "" : "; ") + p;
        if (global.json || global.quiet) std::fprintf(stderr, "umbra: error: %s\n", all.c_str());
        return 2;
      }
      return ok ? 0 : 1;
    }
    return -1;
  };
}

}  // namespace umbra::cli
