#include "umbra/experiment/experiment.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "umbra/eval/joint_error.h"
#include "umbra/image/image_file.h"
#include "umbra/io/load_motion.h"
#include "umbra/io/motion_file.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/sim/studio.h"
#include "umbra/track/tracker.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::experiment {
namespace {

namespace fs = std::filesystem;

std::string Stem(const std::string& clip) {
  std::string s = clip;
  if (s.rfind("builtin:", 0) == 0) s = s.substr(8);
  s = fs::path(s).stem().string();
  return s;
}

// The truth motion of a clip in the tracking set at 25 fps.
io::Motion LoadMotion(const std::string& clip) {
  if (sim::IsBuiltinMotion(clip)) {
    sim::BuiltinMotionOptions o;
    return sim::MakeBuiltinMotion(clip, body::Shape::MeanMale(), o);
  }
  io::MotionLoadOptions o;
  o.fps = 25;
  o.source = "--clips";
  return io::LoadMotionFile(clip, o);
}

// Upper-body motion (4.6.1.2): the pelvis stays where it is in the first frame except for its
// turn about the vertical, the legs stand straight, the lower spine in its null position.
io::Motion UpperBodyMotion(const io::Motion& m) {
  const body::ParameterSet& upper = body::ParameterSet::Upper();
  io::Motion out = m;
  out.set = &upper;
  out.poses.clear();
  Eigen::VectorXd first;
  for (const auto& pose : m.poses) {
    Eigen::VectorXd p = m.set->ConvertTo(pose, upper);
    if (first.size() == 0) first = p;
    for (int i = 0; i < upper.size(); ++i)
      if (upper.parameter(i).vmax == 0) p[i] = first[i];
    out.poses.push_back(p);
  }
  return out;
}

struct Recording {
  fs::path capture;
  fs::path truth_joints;
};

Recording Simulate(const std::string& motion, const std::string& rig, const fs::path& dir,
                   const ExperimentOptions& o, int frames) {
  sim::StudioOptions s;
  s.motion = motion;
  s.rig = rig;
  s.frames = frames;
  s.start = 0;
  s.seed = o.seed;
  s.realism = "clean";
  s.background_frames = 0;
  const sim::StudioSummary summary = sim::Simulate(s, dir);
  const io::Capture c = io::ReadCapture(summary.capture);
  return {summary.capture.parent_path(), c.Resolve(c.groundtruth.joints)};
}

RunResult TrackAndScore(const std::string& experiment, const std::string& clip,
                        const Recording& rec, const std::string& strategy, const std::string& set,
                        const std::vector<std::string>& cameras, const fs::path& out,
                        const ExperimentOptions& o) {
  const io::Capture capture = io::ReadCapture(rec.capture);
  track::TrackOptions t;
  t.strategy = strategy;
  t.set = set;
  t.cameras = cameras;
  t.seed = o.seed;
  t.threads = o.threads;
  t.budget = o.budget;
  t.thesis_only = true;  // the thesis's strategies as they are, at equal budgets
  const auto summary = track::Track(capture, out, t);
  const auto s = eval::CompareJointTracks(
      io::ReadJointTrack(rec.truth_joints), io::ReadJointTrack(out / "joints.csv"),
      eval::EvaluationJoints(), rec.truth_joints.string(), (out / "joints.csv").string());
  RunResult r;
  r.experiment = experiment;
  r.clip = clip;
  r.strategy = strategy;
  r.set = set;
  r.cameras =
      cameras.empty() ? static_cast<int>(capture.cameras.size()) : static_cast<int>(cameras.size());
  r.frames = summary.frames;
  r.mean_mm = s.mean_mm;
  r.max_mm = s.max_mm;
  r.evaluations_per_frame = static_cast<double>(summary.evaluations) / summary.frames;
  r.seconds_per_frame = summary.seconds / summary.frames;
  for (const auto& f : s.frames) {
    r.frame_mean_mm.push_back(f.mean_mm);
    r.frame_max_mm.push_back(f.max_mm);
  }
  return r;
}

void Plot(const std::vector<const RunResult*>& runs, const std::string& title, bool use_max,
          const fs::path& path) {
  constexpr int kW = 900, kH = 420, kLeft = 60, kRight = 200, kTop = 40, kBottom = 40;
  cv::Mat img(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  double ymax = 10;
  size_t n = 2;
  for (const auto* r : runs) {
    const auto& v = use_max ? r->frame_max_mm : r->frame_mean_mm;
    for (double e : v) ymax = std::max(ymax, e);
    n = std::max(n, v.size());
  }
  ymax = std::ceil(std::min(ymax, 500.0) / 20.0) * 20.0;
  auto px = [&](size_t i) { return kLeft + static_cast<int>(i * (kW - kLeft - kRight) / (n - 1)); };
  auto py = [&](double v) {
    return kTop + static_cast<int>((1.0 - std::min(v, ymax) / ymax) * (kH - kTop - kBottom));
  };
  for (int k = 0; k <= 4; ++k) {
    const double v = ymax * k / 4;
    cv::line(img, {kLeft, py(v)}, {kW - kRight, py(v)}, cv::Scalar(220, 220, 220), 1);
    cv::putText(img, std::to_string(static_cast<int>(v)), {10, py(v) + 5}, cv::FONT_HERSHEY_SIMPLEX,
                0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  const cv::Scalar colours[] = {{200, 110, 30}, {60, 60, 220}, {60, 160, 60}, {160, 60, 160},
                                {30, 160, 200}, {90, 90, 90},  {0, 0, 0}};
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& v = use_max ? runs[k]->frame_max_mm : runs[k]->frame_mean_mm;
    const cv::Scalar c = colours[k % 7];
    for (size_t i = 0; i + 1 < v.size(); ++i)
      cv::line(img, {px(i), py(v[i])}, {px(i + 1), py(v[i + 1])}, c, 2, cv::LINE_AA);
    std::string label = runs[k]->strategy;
    if (runs[k]->experiment == "cameras") label = std::to_string(runs[k]->cameras) + " cameras";
    cv::putText(img, label, {kW - kRight + 10, kTop + 20 + 22 * static_cast<int>(k)},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  }
  cv::putText(img, title + (use_max ? ": max joint error (mm)" : ": mean joint error (mm)"),
              {kLeft, 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  image::WriteImageAtomically(path, img);
}

}  // namespace

std::string ResultsTable(const std::vector<RunResult>& results) {
  std::string t =
      "| experiment | clip | strategy | set | cameras | mean error (mm) | max error (mm) | "
      "evaluations / frame | s / frame |\n|---|---|---|---|---|---|---|---|---|\n";
  char row[256];
  for (const auto& r : results) {
    std::snprintf(row, sizeof row, "| %s | %s | %s | %s | %d | %.1f | %.1f | %.0f | %.2f |\n",
                  r.experiment.c_str(), r.clip.c_str(), r.strategy.c_str(), r.set.c_str(),
                  r.cameras, r.mean_mm, r.max_mm, r.evaluations_per_frame, r.seconds_per_frame);
    t += row;
  }
  return t;
}

std::vector<RunResult> RunExperiments(const ExperimentOptions& o) {
  for (const auto& e : o.experiments)
    if (e != "cameras" && e != "upper" && e != "full" && e != "adaptive")
      throw InputError("--experiments", "",
                       "unknown experiment '" + e + "'; expected cameras, upper, full, adaptive");
  if (o.clips.empty()) throw InputError("--clips", "", "expected at least one clip");
  const fs::path captures = o.out / "captures", runs = o.out / "runs", plots = o.out / "plots";
  fs::create_directories(captures);
  fs::create_directories(runs);
  fs::create_directories(plots);
  auto has = [&](const char* e) {
    return std::find(o.experiments.begin(), o.experiments.end(), e) != o.experiments.end();
  };
  std::vector<RunResult> results;
  struct Job {
    std::string experiment, clip, strategy, set, rig;
    std::vector<std::string> cameras;
  };
  std::vector<Job> jobs;
  const std::string first = o.clips.front();
  if (has("cameras"))
    for (int n = 1; n <= 6; ++n) {
      // thesis-6: cam1..3 at hip height, cam4..6 in the ceiling corners; take them in an order
      // that mixes both heights and keeps viewpoints apart.
      const std::vector<std::string> order = {"cam1", "cam2", "cam3", "cam4", "cam5", "cam6"};
      jobs.push_back({"cameras", first, "ps", "tracking", "thesis-6",
                      std::vector<std::string>(order.begin(), order.begin() + n)});
    }
  if (has("upper"))
    for (const char* s : {"sir", "apf", "ps", "ihs", "bihs"})
      jobs.push_back(
          {"upper", o.upper_clip.empty() ? first : o.upper_clip, s, "upper", "thesis-low3", {}});
  if (has("full"))
    for (const auto& clip : o.clips)
      for (const char* s : {"apf", "apf_csd", "ps", "ihs", "bihs"})
        jobs.push_back({"full", clip, s, "tracking", "thesis-low3", {}});
  if (has("adaptive"))
    for (const char* s : {"apf_csd", "bihs", "bihs_adaptive"})
      jobs.push_back({"adaptive", first, s, "tracking", "thesis-low3", {}});

  std::map<std::string, Recording> recordings;
  int done = 0;
  for (const Job& job : jobs) {
    const std::string key = job.clip + "|" + job.set + "|" + job.rig;
    if (!recordings.count(key)) {
      const std::string name = Stem(job.clip) + "_" + job.set + "_" + job.rig;
      std::string motion = job.clip;
      if (job.set == "upper") {
        const fs::path file = captures / (name + ".motion.json");
        io::WriteMotion(file, UpperBodyMotion(LoadMotion(job.clip)));
        motion = file.string();
      }
      recordings[key] = Simulate(motion, job.rig, captures / name, o, o.frames);
    }
    std::string run_name = job.experiment + "_" + Stem(job.clip) + "_" + job.strategy;
    if (job.experiment == "cameras") run_name += "_" + std::to_string(job.cameras.size());
    if (o.progress) o.progress(run_name, done, static_cast<int>(jobs.size()));
    results.push_back(TrackAndScore(job.experiment, Stem(job.clip), recordings[key], job.strategy,
                                    job.set, job.cameras, runs / run_name, o));
    ++done;
  }
  if (o.progress) o.progress("done", done, static_cast<int>(jobs.size()));

  // Report: table, CSV, plots per experiment and clip.
  std::ostringstream md;
  md << "# umbra experiments (thesis 4.6.1)\n\n"
     << o.frames << " frames, " << o.budget << " evaluations per frame, seed " << o.seed << "\n\n"
     << ResultsTable(results);
  WriteFileAtomically(o.out / "results.md", md.str());
  std::ostringstream csv;
  csv << "experiment,clip,strategy,set,cameras,frames,mean_mm,max_mm,evaluations_per_frame,"
         "seconds_per_frame\n";
  for (const auto& r : results)
    csv << r.experiment << ',' << r.clip << ',' << r.strategy << ',' << r.set << ',' << r.cameras
        << ',' << r.frames << ',' << r.mean_mm << ',' << r.max_mm << ',' << r.evaluations_per_frame
        << ',' << r.seconds_per_frame << '\n';
  WriteFileAtomically(o.out / "results.csv", csv.str());
  std::map<std::string, std::vector<const RunResult*>> groups;
  for (const auto& r : results) groups[r.experiment + "_" + r.clip].push_back(&r);
  for (const auto& [name, group] : groups) {
    Plot(group, name, false, plots / (name + "_mean.png"));
    Plot(group, name, true, plots / (name + "_max.png"));
  }
  return results;
}

}  // namespace umbra::experiment
