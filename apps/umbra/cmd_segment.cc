// umbra segment CAPTURE --out DIR [--method codebook|median|mog2|knn] [--cameras a,b]
//               [--frames N] [--json] [--quiet]
#include <memory>

#include "cli.h"
#include "umbra/image/segmenter.h"
#include "umbra/io/capture.h"
#include "umbra/observe/segment_capture.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {

Runner AddSegmentCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::string capture, out;
    observe::SegmentCaptureOptions options;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "segment",
      "Segment a colour capture's foreground (background subtraction, thesis 4.3): masks, a "
      "contact sheet and, with ground truth, the IoU per camera");
  cmd->add_option("CAPTURE", args->capture, "Capture folder (or its capture.toml)")->required();
  cmd->add_option("--out", args->out, "Output folder (outside the capture)")->required();
  cmd->add_option("--method", args->options.method,
                  "codebook (Kim et al. 2005, the thesis's), median, mog2 or knn")
      ->capture_default_str();
  cmd->add_option("--cameras", args->options.cameras, "Cameras to segment, by name (default: all)")
      ->delimiter(',');
  cmd->add_option("--frames", args->options.frames,
                  "Number of frames from the first (default: all)")
      ->check(IntInRange(1, 1000000000));
  cmd->add_option("--sheet-rows", args->options.sheet_rows, "Frames sampled on the contact sheet")
      ->capture_default_str()
      ->check(IntInRange(1, 100));
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No progress bar or messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    image::CheckSegmentationMethod(args->options.method, "--method");
    CheckOutputNotInput("--out", args->out, "CAPTURE", CaptureFolder(args->capture));
    const io::Capture capture = io::ReadCapture(args->capture);
    std::unique_ptr<ProgressBar> bar;
    const auto s =
        observe::SegmentCapture(capture, args->out, args->options, [&](int done, int total) {
          if (!bar)
            bar = std::make_unique<ProgressBar>("segmenting", total, global.quiet || global.json);
          bar->Update(done);
        });
    if (bar) bar->Finish();
    if (global.json) {
      nlohmann::json j;
      j["method"] = s.method;
      j["frames"] = s.frames;
      j["has_truth"] = s.has_truth;
      if (s.has_truth) j["iou_mean"] = s.iou_mean;
      nlohmann::json cams = nlohmann::json::array();
      for (const auto& c : s.cameras) {
        nlohmann::json jc;
        jc["name"] = c.name;
        if (s.has_truth) {
          jc["iou_mean"] = c.iou_mean;
          jc["iou_min"] = c.iou_min;
        }
        jc["foreground_fraction"] = c.foreground_fraction;
        jc["largest_component_share"] = c.largest_component_share;
        jc["outside_main_box"] = c.outside_main_box;
        jc["ms_per_frame"] = s.frames > 0 ? 1000.0 * c.seconds / s.frames : 0.0;
        cams.push_back(jc);
      }
      j["cameras"] = cams;
      j["out"] = s.out.string();
      j["contact_sheet"] = s.contact_sheet.string();
      PrintJson(j);
    } else if (!global.quiet) {
      std::printf("segmented %d frames of %zu cameras with %s\n", s.frames, s.cameras.size(),
                  s.method.c_str());
      for (const auto& c : s.cameras) {
        std::printf("  %-8s", c.name.c_str());
        if (s.has_truth) std::printf(" IoU %.3f (worst %.3f)", c.iou_mean, c.iou_min);
        std::printf(
            " foreground %.2f %% of the image, %.1f %% in the largest blob, %.2f ms/frame\n",
            100 * c.foreground_fraction, 100 * c.largest_component_share,
            s.frames > 0 ? 1000.0 * c.seconds / s.frames : 0.0);
      }
      if (s.has_truth) std::printf("mean IoU %.3f\n", s.iou_mean);
      std::printf("wrote %s/masks/, %s\n", s.out.c_str(), s.contact_sheet.c_str());
    }
    return 0;
  };
}

}  // namespace umbra::cli
