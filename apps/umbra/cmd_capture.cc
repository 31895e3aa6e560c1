// umbra capture new --out CAP --video PATTERN --calibration PATTERN [--background PATTERN]
//   [--cameras a,b] [--fps F] [--offset cam2=3] [--board-video PATTERN --board 8x6:115]
// Assembles a capture directory from a real recording (docs/capture-new.md).
#include <spdlog/spdlog.h>

#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "umbra/io/capture_builder.h"
#include "umbra/util/error.h"

namespace umbra::cli {
namespace {

std::string Fmt(const char* format, double a) {
  char buf[96];
  std::snprintf(buf, sizeof buf, format, a);
  return buf;
}

}  // namespace

Runner AddCaptureCommands(CLI::App& app, GlobalOptions& global) {
  struct Args {
    io::CaptureNewOptions o;
    std::string out;
    double fps = 0;
    std::vector<std::string> offsets;
    std::string board;
    bool force = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* group = app.add_subcommand("capture", "Capture directories of real recordings");
  CLI::App* cmd = group->add_subcommand(
      "new",
      "Make a capture directory from a recording's videos and calibrations: finds the cameras, "
      "the frames that decode, the frame rate, and turns the calibration's world into umbra's "
      "(z up, floor z = 0, mm), refusing rigs that make no sense (docs/capture-new.md)");
  group->require_subcommand(1);
  io::CaptureNewOptions& o = args->o;
  cmd->add_option("--out", args->out, "Capture folder to write")->required();
  cmd->add_option("--video", o.video,
                  "Each camera's recording: a video file or a frame pattern (%06d), with {cam} "
                  "for the camera name, e.g. 'rec/{cam}/video.avi'")
      ->required();
  cmd->add_option("--calibration", o.calibration,
                  "Each camera's calibration with {cam} (any format umbra reads), or one file or "
                  "folder holding the whole rig")
      ->required();
  cmd->add_option("--background", o.background, "Each camera's clip of the empty scene ({cam})");
  cmd->add_option("--cameras", o.cameras,
                  "Camera names (default: those {cam} in --video finds, in natural order)")
      ->delimiter(',');
  cmd->add_option("--fps", args->fps, "Frame rate (default: the videos', which must agree)")
      ->check(NonNegative());
  cmd->add_option("--offset", args->offsets,
                  "CAM=K: camera CAM's frame K shows the moment of the other cameras' frame 0 "
                  "(repeat or separate by commas)")
      ->delimiter(',');
  cmd->add_option("--board-video", o.board_video,
                  "Each camera's clip of a checkerboard lying on the floor ({cam}): its plane "
                  "becomes the floor and its squares check the metric scale");
  cmd->add_option("--board", args->board,
                  "The board: inner corners per row x rows : square size in mm, e.g. 8x6:115");
  cmd->add_flag("--fix-scale", o.fix_scale,
                "When the board measures the calibration's scale off by more than 5 %, scale its "
                "world by the board instead of refusing");
  cmd->add_flag("--force", args->force, "Replace an existing capture.toml in --out");
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No progress messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    namespace fs = std::filesystem;
    io::CaptureNewOptions options = args->o;
    if (args->fps > 0) options.fps = args->fps;
    if (cmd->count("--fps") && !(args->fps > 0))
      throw InputError("--fps", "", "expected a positive frame rate");
    options.offsets = io::ParseFrameOffsets(args->offsets);
    if (!args->board.empty()) options.board = camera::ParseBoardSpec(args->board, "--board");
    const fs::path out(args->out);
    std::error_code ec;
    if (fs::exists(out / "capture.toml", ec) && !args->force)
      throw InputError("--out", out.string(),
                       "already holds a capture.toml (perhaps with an initial pose from umbra "
                       "init): choose another folder, or give --force to replace it");
    const bool talk = !global.quiet && !global.json;
    if (talk)
      options.progress = [](const std::string& m) { std::fprintf(stderr, "%s\n", m.c_str()); };
    const io::CaptureNewReport r = io::BuildCapture(options);
    const io::Capture written = io::WriteNewCapture(r, out);
    const io::Capture& c = r.capture;
    const camera::RigGeometry& g = r.alignment.geometry;

    if (global.json) {
      nlohmann::json j;
      j["out"] = out.string();
      j["fps"] = c.fps;
      j["image_size"] = {c.width, c.height};
      j["frames"] = {{"start", c.first_frame}, {"count", c.frame_count}};
      for (std::size_t i = 0; i < c.cameras.size(); ++i) {
        const io::SourceInfo& s = r.sources[i];
        nlohmann::json cam = {{"name", c.cameras[i].name},
                              {"images", s.path},
                              {"video", s.video},
                              {"decoded_frames", s.frames},
                              {"header_frames", s.header_frames},
                              {"frame_offset", c.cameras[i].frame_offset},
                              {"calibration", c.cameras[i].original_calibration},
                              {"height_mm", g.heights_mm[i]},
                              {"elevation_deg", g.elevation_deg[i]},
                              {"centre_mm", JsonVec(c.rig[i].Centre())}};
        if (!r.backgrounds.empty()) cam["background_frames"] = r.backgrounds[i].frames;
        j["cameras"].push_back(cam);
      }
      const camera::WorldTransform& t = r.alignment.transform;
      j["transform"] = {
          {"rotation",
           {JsonVec(t.rotation.row(0)), JsonVec(t.rotation.row(1)), JsonVec(t.rotation.row(2))}},
          {"translation", JsonVec(t.translation)},
          {"scale", t.scale}};
      j["floor"] = r.alignment.floor_source;
      j["notes"] = r.alignment.notes;
      j["rig"] = {{"diameter_mm", g.diameter_mm},
                  {"column_cameras", g.column_cameras},
                  {"column_area_m2", g.column_area_m2},
                  {"column_centre_mm", JsonVec(g.column_centre)},
                  {"point_cameras", g.point_cameras}};
      j["scale_verified"] = r.scale_verified;
      if (r.board) {
        nlohmann::json b = {{"scale_error", r.board_scale_error},
                            {"square_mm", r.board->square_mean * t.scale},
                            {"plane_rms_mm", r.board->plane_rms * t.scale}};
        for (std::size_t k = 0; k < r.board->cameras.size(); ++k)
          b["reprojection_rms_px"][c.cameras[r.board->cameras[k]].name] = r.board->camera_rms_px[k];
        for (std::size_t i = 0; i < r.board_cameras.size(); ++i)
          b["detections"][r.board_camera_names[i]] = {{"found", r.board_cameras[i].detections},
                                                      {"searched", r.board_cameras[i].searched},
                                                      {"method", r.board_cameras[i].method}};
        j["board"] = b;
      }
      j["warnings"] = r.warnings;
      PrintJson(j);
      return 0;
    }
    if (global.quiet) {
      for (const auto& w : r.warnings) spdlog::warn("{}", w);
      return 0;
    }
    std::printf("capture %s: %zu cameras, %dx%d at %g fps, %d frames (0..%d)\n", out.c_str(),
                c.cameras.size(), c.width, c.height, c.fps, c.frame_count, c.frame_count - 1);
    for (std::size_t i = 0; i < c.cameras.size(); ++i) {
      const io::SourceInfo& s = r.sources[i];
      std::string frames = std::to_string(s.frames) + (s.video ? " frames decode" : " images");
      if (s.video && s.header_frames != s.frames)
        frames += " (header: " + std::to_string(s.header_frames) + ")";
      std::printf("  %-6s %s: %s, offset %d", c.cameras[i].name.c_str(), s.path.c_str(),
                  frames.c_str(), c.cameras[i].frame_offset);
      if (!r.backgrounds.empty()) std::printf(", background %d frames", r.backgrounds[i].frames);
      std::printf("\n");
    }
    std::printf("world (z up, floor z = 0, mm), floor from %s:\n",
                r.alignment.floor_source.c_str());
    for (const auto& n : r.alignment.notes) std::printf("  %s\n", n.c_str());
    if (r.board) {
      double worst = 0;
      for (double e : r.board->camera_rms_px) worst = std::max(worst, e);
      std::printf(
          "  board %s found by %zu cameras: squares measure %.1f mm (%+.1f %%), corners "
          "reproject within %.2f px, plane fit %.1f mm rms\n",
          camera::ToString(*options.board).c_str(), r.board->cameras.size(),
          r.board->square_mean * r.alignment.transform.scale, 100 * r.board_scale_error, worst,
          r.board->plane_rms * r.alignment.transform.scale);
    }
    std::string heights;
    for (std::size_t i = 0; i < c.cameras.size(); ++i)
      heights += (i ? ", " : "") + c.cameras[i].name + " " + Fmt("%.2f", g.heights_mm[i] / 1000) +
                 " m (axis " + Fmt("%.0f", std::abs(g.elevation_deg[i])) +
                 (g.elevation_deg[i] > 0 ? " deg up)" : " deg down)");
    std::printf("  cameras above the floor: %s; rig diameter %.1f m\n", heights.c_str(),
                g.diameter_mm / 1000);
    std::printf(
        "  common view: a 1.8 m column is seen whole by %d cameras over %.1f m^2 around (%.2f, "
        "%.2f) m\n",
        g.column_cameras, g.column_area_m2, g.column_centre.x() / 1000, g.column_centre.y() / 1000);
    for (const auto& w : r.warnings) spdlog::warn("{}", w);
    std::printf(
        "wrote %s/capture.toml and %s/calibration/*.xml (%zu cameras); read back and "
        "validated\n",
        out.c_str(), out.c_str(), written.cameras.size());
    std::printf("next: umbra init %s (the subject's initial pose), then umbra track %s --out RUN\n",
                out.c_str(), out.c_str());
    return 0;
  };
}

}  // namespace umbra::cli
