// umbra sequence --clips A.bvh,B.bvh --repeat N --out S.json
// A labelled sequence in which activities recur: the clips in order, N times, joined by smooth
// transitions (learn/sequence.h), written as a motion file plus its labels (range file).
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "umbra/learn/sequence.h"
#include "umbra/learn/training.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {

Runner AddSequenceCommand(CLI::App& app, GlobalOptions& global) {
  struct Args {
    std::vector<std::string> clips, labels;
    int repeat = 1;
    double blend = 0.5, fps = 25;
    std::string out, labels_out, cache;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "sequence",
      "Concatenate clips (repeated) with smooth transitions into one labelled motion, e.g. to "
      "simulate a recording in which activities recur");
  cmd->add_option("--clips", a->clips,
                  "Clips in order: BVH files (retargeted; a clip of a labelled folder brings its "
                  "labels), motion files or builtin:NAME")
      ->required()
      ->delimiter(',');
  cmd->add_option("--labels", a->labels, "Labels file per clip, in order (optional)")
      ->delimiter(',');
  cmd->add_option("--repeat", a->repeat, "How often the clips recur")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--blend", a->blend, "Transition time between clips, s")
      ->capture_default_str()
      ->check(InRange(0, 60));
  cmd->add_option("--fps", a->fps, "Frame rate of the sequence")
      ->capture_default_str()
      ->check(InRange(1, 1000));
  cmd->add_option("--cache", a->cache, "Folder keeping retargeted BVH files");
  cmd->add_option("--out", a->out, "Motion file to write (.json)")->required();
  cmd->add_option("--labels-out", a->labels_out,
                  "Labels of the sequence (default: <out without .json>.labels.csv)");
  cmd->add_flag("--json", global.json, "Print a JSON summary");
  cmd->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (!cmd->parsed()) return -1;
    if (a->labels.size() > a->clips.size())
      throw InputError("--labels", "", "more labels files than clips");
    std::string labels_out = a->labels_out;
    if (labels_out.empty()) {
      labels_out = a->out;
      if (labels_out.size() > 5 && labels_out.ends_with(".json"))
        labels_out.resize(labels_out.size() - 5);
      labels_out += ".labels.csv";
    }
    // Neither output may overwrite a clip, a labels file or the other output.
    const std::string labels_option = a->labels_out.empty() ? "the labels file" : "--labels-out";
    for (const std::string& input : a->clips) {
      CheckOutputNotInput("--out", a->out, "--clips", input);
      CheckOutputNotInput(labels_option, labels_out, "--clips", input);
    }
    for (const std::string& input : a->labels) {
      CheckOutputNotInput("--out", a->out, "--labels", input);
      CheckOutputNotInput(labels_option, labels_out, "--labels", input);
    }
    CheckOutputNotInput(labels_option, labels_out, "--out", a->out);
    learn::TrainingOptions t;
    t.fps = a->fps;
    t.cache = a->cache;
    t.progress = [&](const std::string& clip) {
      if (!global.quiet && !global.json) std::fprintf(stderr, "retargeting %s\n", clip.c_str());
    };
    std::vector<learn::LabelledMotion> clips;
    for (size_t i = 0; i < a->clips.size(); ++i) {
      const std::string& c = a->clips[i];
      if (!c.starts_with("builtin:") && !std::filesystem::exists(c))
        throw InputError("--clips", "", "no such file: " + c);
      clips.push_back(learn::LoadClip(c, i < a->labels.size() ? a->labels[i] : "", t));
    }
    std::vector<learn::LabelledMotion> order;
    for (int r = 0; r < a->repeat; ++r) order.insert(order.end(), clips.begin(), clips.end());
    learn::ConcatOptions o;
    o.fps = a->fps;
    o.blend_seconds = a->blend;
    const learn::LabelledMotion s = learn::Concatenate(order, o);
    io::WriteMotion(a->out, s.motion);
    const auto ranges = learn::FramesToRanges(s.labels);
    learn::WriteLabelRanges(labels_out, ranges);
    if (global.json) {
      nlohmann::json j;
      j["motion"] = a->out;
      j["labels"] = labels_out;
      j["frames"] = s.motion.num_frames();
      j["fps"] = s.motion.fps;
      j["segments"] = ranges.size();
      PrintJson(j);
    } else if (!global.quiet) {
      std::printf("%d frames (%.1f s) at %g fps from %zu clips x %d\n", s.motion.num_frames(),
                  s.motion.num_frames() / s.motion.fps, s.motion.fps, clips.size(), a->repeat);
      for (const auto& r : ranges)
        std::printf("  %s: %s frames %d-%d\n", r.track.c_str(), r.label.c_str(), r.first, r.last);
      std::cout << "wrote " << a->out << " and " << labels_out << "\n";
    }
    return 0;
  };
}

}  // namespace umbra::cli
