#include "umbra/experiment/motion_model.h"

#include <charconv>
#include <cstdio>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "umbra/eval/joint_error.h"
#include "umbra/image/image_file.h"
#include "umbra/io/capture.h"
#include "umbra/io/joint_track.h"
#include "umbra/learn/sequence.h"
#include "umbra/learn/training.h"
#include "umbra/sim/studio.h"
#include "umbra/track/tracker.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::experiment {
namespace {

namespace fs = std::filesystem;

// The motion_case column of a run's stats.csv.
std::vector<std::string> Cases(const fs::path& stats) {
  std::ifstream in(stats);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> out;
  while (std::getline(in, line)) out.push_back(line.substr(line.rfind(',') + 1));
  return out;
}

// Sums of stats.csv columns: evaluations (1) and seconds (2).
double SumColumn(const fs::path& stats, int column) {
  std::ifstream in(stats);
  std::string line;
  std::getline(in, line);
  double sum = 0;
  int line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string c; std::getline(row, c, ',');) cells.push_back(c);
    const std::string cell = column < static_cast<int>(cells.size()) ? cells[column] : "";
    double v = 0;
    const auto [ptr, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
    if (ec != std::errc() || ptr != cell.data() + cell.size() || cell.empty())
      throw InputError(stats.string(), "line " + std::to_string(line_number),
                       "column " + std::to_string(column + 1) + " is '" + cell +
                           "', expected a number (a torn or foreign stats.csv)");
    sum += v;
  }
  return sum;
}
std::int64_t Evaluations(const fs::path& stats) {
  return static_cast<std::int64_t>(SumColumn(stats, 1));
}
double Seconds(const fs::path& stats) { return SumColumn(stats, 2); }

void Plot(const eval::ErrorSummary& plain, const eval::ErrorSummary& self,
          const std::vector<std::string>& cases, const fs::path& path) {
  constexpr int kW = 1000, kH = 460, kLeft = 60, kRight = 180, kTop = 40, kBottom = 70;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const size_t n = std::max<size_t>(2, plain.frames.size());
  double ymax = 20;
  for (const auto* s : {&plain, &self})
    for (const auto& f : s->frames) ymax = std::max(ymax, f.mean_mm);
  ymax = std::ceil(std::min(ymax, 300.0) / 10) * 10;
  auto px = [&](size_t i) { return kLeft + static_cast<int>(i * (kW - kLeft - kRight) / (n - 1)); };
  auto py = [&](double v) {
    return kTop + static_cast<int>((1 - std::min(v, ymax) / ymax) * (kH - kTop - kBottom));
  };
  for (int k = 0; k <= 4; ++k) {
    const double v = ymax * k / 4;
    cv::line(img, {kLeft, py(v)}, {kW - kRight, py(v)}, {220, 220, 220}, 1);
    cv::putText(img, std::to_string(int(v)), {12, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
                {0, 0, 0}, 1, cv::LINE_AA);
  }
  // The case of every frame as a band under the plot.
  for (size_t i = 0; i < cases.size() && i < n; ++i) {
    const cv::Scalar c = cases[i] == "known"       ? cv::Scalar(80, 170, 80)
                         : cases[i] == "no_motion" ? cv::Scalar(170, 170, 170)
                                                   : cv::Scalar(60, 60, 210);
    cv::rectangle(img, {px(i), kH - kBottom + 15},
                  {px(i + 1 < n ? i + 1 : i) + 1, kH - kBottom + 30}, c, cv::FILLED);
  }
  const std::pair<const eval::ErrorSummary*, cv::Scalar> lines[] = {{&plain, {200, 110, 30}},
                                                                    {&self, {30, 30, 30}}};
  for (const auto& [s, colour] : lines)
    for (size_t i = 0; i + 1 < s->frames.size(); ++i)
      cv::line(img, {px(i), py(s->frames[i].mean_mm)}, {px(i + 1), py(s->frames[i + 1].mean_mm)},
               colour, 2, cv::LINE_AA);
  cv::putText(img, "plain BIHS", {kW - kRight + 10, kTop + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              lines[0].second, 1, cv::LINE_AA);
  cv::putText(img, "self-trained", {kW - kRight + 10, kTop + 42}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              lines[1].second, 1, cv::LINE_AA);
  cv::putText(img, "band: known (green), no motion (grey), unknown (red)",
              {kLeft, kH - kBottom + 50}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1,
              cv::LINE_AA);
  cv::putText(img, "mean joint error (mm) per frame", {kLeft, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              {0, 0, 0}, 1, cv::LINE_AA);
  image::WriteImageAtomically(path, img);
}

}  // namespace

MotionModelResult RunMotionModel(const MotionModelOptions& o) {
  if (o.clips.empty()) throw InputError("--clips", "", "expected at least one clip");
  if (o.repeat < 1) throw InputError("--repeat", "", "expected at least 1");
  fs::create_directories(o.out);
  auto say = [&](const std::string& s) {
    if (o.progress) o.progress(s);
  };
  // The recording: the clips, `repeat` times, with smooth transitions.
  learn::TrainingOptions t;
  t.fps = 25;
  t.cache = o.cache.empty() ? o.out / "motions" : o.cache;
  t.progress = [&](const std::string& clip) { say("retargeting " + clip); };
  std::vector<learn::LabelledMotion> clips;
  for (const auto& c : o.clips) {
    if (c.rfind("builtin:", 0) != 0 && !fs::exists(c))
      throw InputError("--clips", "", "no such file: " + c);
    clips.push_back(learn::LoadClip(c, "", t));
  }
  std::vector<learn::LabelledMotion> order;
  for (int r = 0; r < o.repeat; ++r) order.insert(order.end(), clips.begin(), clips.end());
  learn::ConcatOptions co;
  co.fps = 25;
  co.blend_seconds = o.blend_seconds;
  const learn::LabelledMotion sequence = learn::Concatenate(order, co);
  io::WriteMotion(o.out / "sequence.json", sequence.motion);
  learn::WriteLabelRanges(o.out / "sequence.labels.csv", learn::FramesToRanges(sequence.labels));

  say("simulating " + std::to_string(sequence.motion.num_frames()) + " frames");
  sim::StudioOptions s;
  s.motion = (o.out / "sequence.json").string();
  s.rig = o.rig;
  s.realism = "clean";
  s.seed = o.seed;
  s.background_frames = 0;
  const sim::StudioSummary studio = sim::Simulate(s, o.out / "capture");
  const io::Capture capture = io::ReadCapture(studio.capture);
  const fs::path truth = capture.Resolve(capture.groundtruth.joints);

  track::TrackOptions base;
  base.strategy = o.strategy;
  base.seed = o.seed;
  base.threads = o.threads;
  base.thesis_only = o.thesis_only;
  // The plain run depends on the recording and the strategy only: a rerun into the same folder
  // (e.g. with another eps_sn) continues or reuses it.
  base.resume = true;
  say("tracking with plain BIHS");
  const track::TrackSummary plain = track::Track(capture, o.out / "plain", base);
  track::TrackOptions self = base;
  self.resume = false;
  char name[64];
  std::snprintf(name, sizeof name, "self_trained_eps%g", o.eps_sn_mm);
  const fs::path self_dir = o.out / name;
  fs::create_directories(self_dir);
  fs::remove(self_dir / "start.umg");
  self.motion_model = (self_dir / "start.umg").string();  // missing: an empty graph
  self.motion_model_out = (self_dir / "motion_graph.umg").string();
  self.new_graph_eps_sn_mm = o.eps_sn_mm;
  say("tracking with the self-trained motion model");
  const track::TrackSummary learned = track::Track(capture, self_dir, self);

  const auto truth_track = io::ReadJointTrack(truth);
  const auto ep =
      eval::CompareJointTracks(truth_track, io::ReadJointTrack(o.out / "plain" / "joints.csv"));
  const auto es =
      eval::CompareJointTracks(truth_track, io::ReadJointTrack(self_dir / "joints.csv"));

  MotionModelResult r;
  r.frames = learned.frames;
  r.known = learned.known_frames;
  r.no_motion = learned.no_motion_frames;
  r.unknown = learned.unknown_frames;
  r.reduced_fraction = r.frames > 0 ? double(r.known + r.no_motion) / r.frames : 0;
  // From stats.csv: a reused plain run evaluated nothing in this call.
  r.plain_evaluations = Evaluations(o.out / "plain" / "stats.csv");
  r.self_evaluations = Evaluations(self_dir / "stats.csv");
  r.evaluations_ratio = double(r.self_evaluations) / std::max<std::int64_t>(1, r.plain_evaluations);
  r.plain_mean_mm = ep.mean_mm;
  r.self_mean_mm = es.mean_mm;
  r.plain_max_mm = ep.max_mm;
  r.self_max_mm = es.max_mm;
  r.error_ratio = es.mean_mm / std::max(1e-9, ep.mean_mm);
  r.plain_seconds = Seconds(o.out / "plain" / "stats.csv");
  r.self_seconds = learned.seconds;
  r.graph_vertices = learned.graph_vertices;
  r.eps_sn_mm = o.eps_sn_mm;

  Plot(ep, es, Cases(self_dir / "stats.csv"), self_dir / "motion_model.png");
  std::ostringstream md;
  char line[512];
  md << "# Self-trained motion model (thesis 6.2.1)\n\nclips:";
  for (const auto& c : o.clips) md << " " << c;
  std::snprintf(line, sizeof line,
                "\n\nrepeated %d times, %d frames at 25 fps, clean silhouettes, rig %s, strategy "
                "%s%s, seed %llu; the self-trained run starts with an empty "
                "graph, eps_sn %.0f mm\n\n",
                o.repeat, r.frames, o.rig.c_str(), o.strategy.c_str(),
                o.thesis_only ? " as in the thesis" : " with umbra's additions",
                static_cast<unsigned long long>(o.seed), o.eps_sn_mm);
  md << line;
  md << "| run | mean joint error (mm) | max (mm) | evaluations | s |\n|---|---|---|---|---|\n";
  std::snprintf(line, sizeof line, "| plain BIHS | %.1f | %.1f | %lld | %.0f |\n", r.plain_mean_mm,
                r.plain_max_mm, static_cast<long long>(r.plain_evaluations), r.plain_seconds);
  md << line;
  std::snprintf(line, sizeof line, "| self-trained | %.1f | %.1f | %lld | %.0f |\n", r.self_mean_mm,
                r.self_max_mm, static_cast<long long>(r.self_evaluations), r.self_seconds);
  md << line;
  std::snprintf(line, sizeof line,
                "\nframes: %d known, %d without motion, %d unknown; reduced fraction %.3f, "
                "evaluations ratio %.3f, error ratio %.3f; the graph grew to %d vertices\n",
                r.known, r.no_motion, r.unknown, r.reduced_fraction, r.evaluations_ratio,
                r.error_ratio, r.graph_vertices);
  md << line;
  WriteFileAtomically(self_dir / "results.md", md.str());
  WriteFileAtomically(self_dir / "results.json", ToJson(r).dump(1) + "\n");
  (void)plain;
  return r;
}

nlohmann::json ToJson(const MotionModelResult& r) {
  return {{"frames", r.frames},
          {"known_frames", r.known},
          {"no_motion_frames", r.no_motion},
          {"unknown_frames", r.unknown},
          {"reduced_fraction", r.reduced_fraction},
          {"plain_evaluations", r.plain_evaluations},
          {"self_trained_evaluations", r.self_evaluations},
          {"evaluations_ratio", r.evaluations_ratio},
          {"plain_mean_mm", r.plain_mean_mm},
          {"self_trained_mean_mm", r.self_mean_mm},
          {"plain_max_mm", r.plain_max_mm},
          {"self_trained_max_mm", r.self_max_mm},
          {"error_ratio", r.error_ratio},
          {"plain_seconds", r.plain_seconds},
          {"self_trained_seconds", r.self_seconds},
          {"graph_vertices", r.graph_vertices},
          {"eps_sn_mm", r.eps_sn_mm}};
}

}  // namespace umbra::experiment
