// umbra recognize MOTION --graph G.umg [--out labels.csv] [--truth L.csv]
// umbra eval-labels --truth A.csv --estimate B.csv [--track T] [--image C.png]
// Activity recognition on a labelled motion graph and its scores (thesis 6.1.3, 6.2.3;
// docs/activities.md).
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "umbra/learn/activity.h"
#include "umbra/learn/label_metrics.h"
#include "umbra/learn/training.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {
namespace {

namespace fs = std::filesystem;

void PrintEvaluation(const learn::LabelEvaluation& e) {
  std::printf("track %s: accuracy %.1f %% over %d labelled frames\n\n", e.track.c_str(),
              100 * e.accuracy(), e.frames);
  std::cout << learn::ScoreTable(e) << "\n" << learn::ConfusionTable(e);
}

}  // namespace

Runner AddLabelCommands(CLI::App& app, GlobalOptions& global) {
  struct RecognizeArgs {
    std::string motion, graph, out, raw, truth, labels;
    double fps = 25;
    double radius_factor = 3;
    bool no_hmm = false;
  };
  auto r = std::make_shared<RecognizeArgs>();
  CLI::App* recognize = app.add_subcommand(
      "recognize", "Label every frame of a motion with the activities of a labelled motion graph");
  recognize->add_option("MOTION", r->motion, "Motion file (.json), BVH file or builtin:NAME")
      ->required();
  recognize->add_option("--graph", r->graph, "Labelled motion graph (.umg)")->required();
  recognize->add_option("--out", r->out, "Frame labels CSV to write (frame,<track>...)");
  recognize->add_option("--raw", r->raw,
                        "Also write the nearest-neighbour labels before HMM smoothing");
  recognize->add_option("--truth", r->truth,
                        "Score against these labels (range or frame file; for a BVH MOTION in "
                        "the file's frames)");
  recognize->add_option("--fps", r->fps, "Frame rate a BVH MOTION is retargeted at")
      ->capture_default_str()
      ->check(InRange(0, 1000));
  recognize
      ->add_option("--radius", r->radius_factor,
                   "Match radius in units of the graph's eps_sn (thesis: 3)")
      ->capture_default_str()
      ->check(NonNegative());
  recognize->add_flag("--no-hmm", r->no_hmm, "Nearest-neighbour labels only (the thesis's rule)");
  recognize->add_flag("--json", global.json, "Print a JSON summary");
  recognize->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  struct EvalArgs {
    std::string truth, estimate, image, track;
  };
  auto e = std::make_shared<EvalArgs>();
  CLI::App* eval = app.add_subcommand(
      "eval-labels",
      "Per-class precision and recall (Eq. 6.12), frame accuracy and confusion matrix of a "
      "labelling");
  eval->add_option("--truth", e->truth, "True labels (range or frame labels file)")->required();
  eval->add_option("--estimate", e->estimate, "Estimated labels (frame labels file)")->required();
  eval->add_option("--track", e->track, "Label track to score (default: every track of the truth)");
  eval->add_option("--image", e->image,
                   "Write the confusion matrix as PNG (one per track: <stem>_<track>.png when "
                   "the truth has several)");
  eval->add_flag("--json", global.json, "Print a JSON document");
  eval->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (recognize->parsed()) {
      for (const auto& [option, path] :
           {std::pair<std::string, std::string>{"--out", r->out}, {"--raw", r->raw}}) {
        CheckOutputNotInput(option, path, "MOTION", r->motion);
        CheckOutputNotInput(option, path, "--graph", r->graph);
        CheckOutputNotInput(option, path, "--truth", r->truth);
      }
      CheckOutputNotInput("--raw", r->raw, "--out", r->out);
      const learn::MotionGraph graph = learn::MotionGraph::Load(r->graph);
      if (!graph.has_labels()) throw InputError(r->graph, "", "the motion graph carries no labels");
      learn::TrainingOptions t;
      t.fps = r->fps > 0 ? r->fps : 25;
      t.set = graph.settings().set;
      if (!r->motion.starts_with("builtin:") && !fs::exists(r->motion))
        throw InputError(r->motion, "", "no such file");
      const learn::LabelledMotion clip = learn::LoadClip(r->motion, r->truth, t);
      learn::RecognitionOptions o;
      o.radius_factor = r->radius_factor;
      o.smooth = !r->no_hmm;
      const learn::Recognition rec = learn::RecognizeMotion(graph, clip.motion, o);
      if (!r->out.empty()) learn::WriteFrameLabels(r->out, rec.labels);
      if (!r->raw.empty()) learn::WriteFrameLabels(r->raw, rec.raw);
      nlohmann::json j;
      j["frames"] = rec.labels.num_frames();
      j["tracks"] = rec.labels.tracks;
      int matched = 0;
      for (double d : rec.best_distance) matched += d >= 0;
      j["matched_frames"] = matched;
      if (!r->out.empty()) j["labels"] = r->out;
      j["segments"] = nlohmann::json::array();
      for (const auto& s : learn::FramesToRanges(rec.labels))
        j["segments"].push_back(
            {{"track", s.track}, {"label", s.label}, {"first", s.first}, {"last", s.last}});
      std::vector<learn::LabelEvaluation> scores;
      if (!r->truth.empty())
        for (const auto& track : clip.labels.tracks)
          if (rec.labels.FindTrack(track) >= 0)
            scores.push_back(learn::EvaluateFrameLabels(clip.labels, rec.labels, track, r->truth));
      if (!scores.empty()) {
        j["accuracy"] = scores[0].accuracy();
        j["evaluation"] = nlohmann::json::array();
        for (const auto& s : scores) j["evaluation"].push_back(learn::ToJson(s));
      }
      if (global.json) {
        PrintJson(j);
      } else if (!global.quiet) {
        std::printf("%d frames, %d matched within %.0f mm\n", rec.labels.num_frames(), matched,
                    o.radius_factor * graph.settings().eps_sn_mm);
        for (const auto& s : learn::FramesToRanges(rec.labels))
          std::printf("  %s: %s frames %d-%d\n", s.track.c_str(), s.label.c_str(), s.first, s.last);
        for (const auto& s : scores) PrintEvaluation(s);
        if (!r->out.empty()) std::cout << "wrote " << r->out << "\n";
      }
      return 0;
    }
    if (eval->parsed()) {
      CheckOutputNotInput("--image", e->image, "--truth", e->truth);
      CheckOutputNotInput("--image", e->image, "--estimate", e->estimate);
      const learn::FrameLabels truth = learn::ReadAnyLabels(e->truth);
      const learn::FrameLabels estimate = learn::ReadAnyLabels(e->estimate);
      std::vector<std::string> tracks = truth.tracks;
      if (!e->track.empty()) {
        if (truth.FindTrack(e->track) < 0)
          throw InputError(e->truth, "line 1", "no label track '" + e->track + "'");
        tracks = {e->track};
      }
      if (tracks.empty()) throw InputError(e->truth, "", "no labels");
      std::vector<learn::LabelEvaluation> scores;
      for (const auto& t : tracks)
        scores.push_back(learn::EvaluateFrameLabels(truth, estimate, t, e->estimate));
      if (!e->image.empty()) {
        const fs::path image(e->image);
        for (const auto& s : scores) {
          fs::path p = image;
          if (scores.size() > 1)
            p = image.parent_path() /
                (image.stem().string() + "_" + s.track + image.extension().string());
          learn::WriteConfusionImage(s, p);
        }
      }
      if (global.json) {
        nlohmann::json j;
        j["accuracy"] = scores[0].accuracy();
        j["frames"] = scores[0].frames;
        j["tracks"] = nlohmann::json::array();
        for (const auto& s : scores) j["tracks"].push_back(learn::ToJson(s));
        j["classes"] = j["tracks"][0]["classes"];
        j["confusion"] = j["tracks"][0]["confusion"];
        PrintJson(j);
      } else if (!global.quiet) {
        for (const auto& s : scores) PrintEvaluation(s);
      }
      return 0;
    }
    return -1;
  };
}

}  // namespace umbra::cli
