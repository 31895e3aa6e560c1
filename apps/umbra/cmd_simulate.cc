// umbra simulate --motion FILE|builtin:NAME --rig PRESET|CALIBRATION --out DIR [...]
#include <chrono>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "cli.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/sim/rig_presets.h"
#include "umbra/sim/studio.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"
#include "umbra/util/progress.h"

namespace umbra::cli {
namespace {

camera::ImageSize ParseResolution(const std::string& text) {
  const auto x = text.find_first_of("xX");
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    std::size_t a = 0, b = 0;
    const int w = std::stoi(text.substr(0, x), &a);
    const int h = std::stoi(text.substr(x + 1), &b);
    if (a != x || b != text.size() - x - 1) throw std::invalid_argument("trailing");
    return {w, h};
  } catch (const std::exception&) {
    throw InputError("--resolution", text, "expected WxH, e.g. 640x480");
  }
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

Runner AddSimulateCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    sim::StudioOptions o;
    std::string out;
    std::string resolution;
    std::string ansur;
  };
  auto args = std::make_shared<Args>();
  sim::StudioOptions& o = args->o;
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Simulate a recording with ground truth (thesis 4.6.1) and write it as a capture folder");
  cmd->add_option("--motion", o.motion,
                  "BVH file (retargeted onto the tracking set), umbra motion file (.json) or "
                  "builtin:NAME (" +
                      Join(sim::BuiltinMotionNames()) + ")")
      ->required();
  cmd->add_option("--rig", o.rig,
                  "Rig preset (" + Join(sim::RigPresetNames()) + ") or a calibration file/folder")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "Output capture folder")->required();
  cmd->add_option("--frames", o.frames, "Number of frames (default: all; builtin: one cycle)")
      ->check(IntInRange(1, 1000000));
  cmd->add_option("--start", o.start, "First frame of the resampled motion")
      ->check(IntInRange(0, 100000000));
  cmd->add_option("--fps", o.fps, "Frame rate (BVH files are resampled)")
      ->capture_default_str()
      ->check(InRange(0.1, 1000));
  cmd->add_option("--seed", o.seed, "Seed of every random choice")
      ->capture_default_str()
      ->check(IntInRange(0, std::numeric_limits<long long>::max()));
  cmd->add_option("--subject", o.subject,
                  "Shape: mean-male, mean-female, ansur:<subjectid>, random, random-male, "
                  "random-female, motion (default: mean-male for clean, random for realistic)");
  cmd->add_option("--ansur", args->ansur,
                  "ANSUR II folder for ansur:<id> (default ../shared/data/anthropometry)");
  cmd->add_option("--realism", o.realism, "clean (binary silhouettes) or realistic (colour)")
      ->capture_default_str();
  cmd->add_option("--resolution", args->resolution, "Image size WxH of a preset (<= 1920x1080)");
  cmd->add_option("--occluder", o.occluder, "Static occluder: table, chair or none")
      ->capture_default_str();
  cmd->add_option("--dynamic", o.dynamic, "Moving object: door, box (carried) or none")
      ->capture_default_str();
  cmd->add_flag("--second-person", o.second_person, "A second person walks through the scene");
  cmd->add_option("--people", o.people,
                  "People to track (1-3): the others replay the motion on their own bodies and "
                  "clothes, passing and crossing the first")
      ->capture_default_str()
      ->check(IntInRange(1, 3));
  cmd->add_option("--background-frames", o.background_frames,
                  "Frames of the empty-scene clip per camera")
      ->capture_default_str()
      ->check(IntInRange(0, 10000));
  cmd->add_option("--start-shape", o.start_shape,
                  "Shape the tracker starts from: true (the subject's) or mean")
      ->capture_default_str();
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "No progress bar or messages");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    // The capture folder written must not hold (or be) the motion or the rig calibration read.
    CheckOutputNotInput("--out", args->out, "--motion", args->o.motion);
    CheckOutputNotInput("--out", args->out, "--rig", args->o.rig);
    for (const auto& [option, input] :
         {std::pair<std::string, std::string>{"--motion", args->o.motion}, {"--rig", args->o.rig}})
      if (IsSameOrInside(input, args->out))
        throw InputError("--out", args->out,
                         "holds " + option + " (" + input +
                             "), which writing the capture would overwrite; choose another folder");
    sim::StudioOptions opts = args->o;
    if (!args->resolution.empty()) opts.resolution = ParseResolution(args->resolution);
    if (!args->ansur.empty()) opts.ansur_dir = args->ansur;
    // The command line without --out, so that runs into different folders write equal files.
    std::string gen = "umbra simulate --motion " + opts.motion + " --rig " + opts.rig +
                      " --realism " + opts.realism + " --fps " + Number(opts.fps) + " --seed " +
                      std::to_string(opts.seed) + " --start " + std::to_string(opts.start);
    if (opts.frames >= 0) gen += " --frames " + std::to_string(opts.frames);
    if (!opts.subject.empty()) gen += " --subject " + opts.subject;
    if (!args->resolution.empty()) gen += " --resolution " + args->resolution;
    if (opts.occluder != "none") gen += " --occluder " + opts.occluder;
    if (opts.dynamic != "none") gen += " --dynamic " + opts.dynamic;
    if (opts.second_person) gen += " --second-person";
    if (opts.people != 1) gen += " --people " + std::to_string(opts.people);
    opts.generator = gen;
    std::unique_ptr<ProgressBar> bar;
    std::string stage;
    opts.progress = [&](const std::string& s, int done, int total) {
      if (s != stage) {
        if (bar) bar->Finish();
        bar = std::make_unique<ProgressBar>(s, total, global.quiet || global.json);
        stage = s;
      }
      bar->Update(done);
    };
    const sim::Studio studio(opts);
    const sim::StudioSummary s = studio.Write(args->out);
    if (bar) bar->Finish();
    const double setup = s.setup_seconds, write = s.write_seconds;
    if (global.json) {
      PrintJson(sim::ToJson(s));
    } else if (!global.quiet) {
      for (const std::string& w : s.warnings) std::cerr << "umbra: warning: " << w << "\n";
      std::cout << "simulated " << s.frames << " frames x " << s.cameras << " cameras (" << s.width
                << "x" << s.height << ", " << opts.realism << "), subject " << s.subject
                << ", stature " << static_cast<int>(s.stature_mm) << " mm\n"
                << "volume in view with a margin of " << static_cast<int>(s.view_margin_px)
                << " px; set-up " << setup << " s, " << s.frames / std::max(1e-9, write)
                << " frames/s\nwrote " << s.capture.string() << "\n";
    }
    return 0;
  };
}

}  // namespace umbra::cli
