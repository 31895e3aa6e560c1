// umbra overlay RUN [--capture CAP] --out DIR [--cameras a,b] [--frames 0-9,15] [--every N]
#include <spdlog/spdlog.h>

#include <filesystem>
#include <iostream>

#include "cli.h"
#include "umbra/export/overlay.h"
#include "umbra/io/capture.h"
#include "umbra/io/run_files.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {

Runner AddOverlayCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string run, capture, out, frames;
    exporting::OverlayOptions options;
    bool no_foreground = false, no_video = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "overlay",
      "Draw a tracked motion over the camera images: the model's outline and its skeleton "
      "(left side blue, right red), PNG frames, a video per camera and a contact sheet");
  cmd->add_option("RUN", args->run, "Tracking output folder (its motion.json) or a motion file")
      ->required();
  cmd->add_option("--capture", args->capture,
                  "Capture folder (default: the capture named in RUN/run.json)");
  cmd->add_option("--out", args->out,
                  "Folder for <camera>/<frame>.png, the videos and "
                  "contact_sheet.png")
      ->required();
  cmd->add_option("--cameras", args->options.cameras, "Cameras to draw (default: all)")
      ->delimiter(',');
  cmd->add_option("--frames", args->frames,
                  "Frames to draw, e.g. 0-99 or 10,20,30-40 (default: all of the motion's)");
  cmd->add_option("--every", args->options.every, "Draw every N-th of those frames")
      ->capture_default_str()
      ->check(IntInRange(1, 1000000));
  cmd->add_option("--sheet-rows", args->options.sheet_rows, "Frames in the contact sheet")
      ->capture_default_str()
      ->check(IntInRange(1, 100));
  cmd->add_flag("--no-foreground", args->no_foreground,
                "Do not outline the observed foreground (magenta)");
  cmd->add_flag("--no-video", args->no_video, "Write only the PNG frames and the contact sheet");
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    namespace fs = std::filesystem;
    const fs::path run(args->run);
    const fs::path motion_path = fs::is_directory(run) ? run / "motion.json" : run;
    if (!fs::exists(motion_path))
      throw InputError(motion_path.string(), "",
                       "missing: expected a tracking output folder holding motion.json, or a "
                       "motion file");
    std::string capture_path = args->capture;
    if (capture_path.empty()) {
      const fs::path settings = motion_path.parent_path() / "run.json";
      if (!fs::exists(settings))
        throw InputError(
            "--capture", "",
            "missing, and there is no " + settings.string() + " naming the run's capture");
      const auto j = io::ReadRunSettings(settings);
      if (!j.contains("capture") || !j["capture"].is_string())
        throw InputError(settings.string(), "key capture", "expected the capture folder");
      capture_path = j["capture"].get<std::string>();
    }
    CheckOutputNotInput("--out", args->out, "--capture", CaptureFolder(capture_path));
    CheckOutputNotInput("--out", args->out, "RUN", motion_path);
    const io::Capture capture = io::ReadCapture(capture_path);
    CreateOutputFolder("--out", args->out);
    io::ValidateOptions validate;
    validate.cameras = args->options.cameras;
    validate.require_initial_pose = false;
    validate.check_optional = false;
    io::ValidateCapture(capture, validate);
    const io::Motion motion = io::ReadMotion(motion_path);

    exporting::OverlayOptions options = args->options;
    if (!args->frames.empty()) options.frames = exporting::ParseFrameList(args->frames);
    options.foreground = !args->no_foreground;
    options.video = !args->no_video;
    std::unique_ptr<ProgressBar> bar;
    const exporting::OverlayFiles files =
        exporting::WriteOverlays(capture, motion, args->out, options, [&](int done, int total) {
          if (!bar)
            bar = std::make_unique<ProgressBar>("drawing", total, global.quiet || global.json);
          bar->Update(done);
        });
    if (bar) bar->Finish();
    for (const auto& w : files.warnings) spdlog::warn("{}", w);
    if (global.json) {
      nlohmann::json j = exporting::ToJson(files);
      j["out"] = args->out;
      PrintJson(j);
    } else if (!global.quiet) {
      std::printf("drew %d frames x %zu cameras into %s/<camera>/\n", files.frames,
                  files.cameras.size(), args->out.c_str());
      for (const auto& v : files.videos) std::printf("video %s\n", v.c_str());
      if (!files.contact_sheet.empty())
        std::printf("contact sheet %s\n", files.contact_sheet.c_str());
    }
    return 0;
  };
}

}  // namespace umbra::cli
