#include "umbra/track/offline.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>

#include "umbra/body/kinematics.h"
#include "umbra/body/smoothing.h"
#include "umbra/estimate/motion_model.h"
#include "umbra/export/overlay.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/retarget.h"
#include "umbra/io/run_files.h"
#include "umbra/io/trc.h"
#include "umbra/observe/foreground.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;

// Frames within this many of a seam are smoothed: the half width of the thesis's window (3.4).
constexpr int kSeamReach = 2;

std::vector<bool> VelocityViolations(const body::ParameterSet& set, double fps,
                                     const std::vector<Eigen::VectorXd>& poses) {
  // Uncapped: the limits themselves, not the motion model's capped diffusion.
  const double uncapped = std::numeric_limits<double>::infinity();
  const estimate::MotionModel limits(set, fps, uncapped, uncapped);
  std::vector<bool> broken(poses.size(), false);
  for (size_t t = 1; t < poses.size(); ++t) {
    const Eigen::VectorXd step = limits.Velocity(poses[t], poses[t - 1]).cwiseAbs();
    // A relative margin for rounding: a motion exactly at the limit is within it.
    broken[t] = ((step.array() - limits.sigma().array() * (1 + 1e-9)) > 1e-12).any();
  }
  return broken;
}

// A pass's estimates in frame order (the backward pass's log runs from the last frame down).
PassEstimates ReadPass(const fs::path& log, int dim, int start, int count, bool backward) {
  const int first = backward ? start + count - 1 : start;
  const int last = backward ? start : start + count - 1;
  std::vector<io::EstimateRecord> records = io::ReadEstimateLog(log, dim, first, last, backward);
  if (backward) std::reverse(records.begin(), records.end());
  PassEstimates p;
  for (io::EstimateRecord& r : records) {
    p.poses.push_back(std::move(r.pose));
    p.errors.push_back(r.error);
  }
  return p;
}

std::map<int, io::FrameStats> StatsByFrame(const fs::path& path) {
  std::map<int, io::FrameStats> rows;
  for (io::FrameStats& s : io::ReadFrameStats(path)) rows[s.frame] = std::move(s);
  return rows;
}

}  // namespace

int CountVelocityViolations(const body::ParameterSet& set, double fps,
                            const std::vector<Eigen::VectorXd>& poses) {
  const std::vector<bool> broken = VelocityViolations(set, fps, poses);
  return static_cast<int>(std::count(broken.begin(), broken.end(), true));
}

MergedMotion MergePasses(const body::BodyModel& model, const body::ParameterSet& set, double fps,
                         const PassEstimates& forward, const PassEstimates& backward) {
  const int n = static_cast<int>(forward.poses.size());
  UMBRA_CHECK(n > 0 && static_cast<int>(forward.errors.size()) == n &&
                  static_cast<int>(backward.poses.size()) == n &&
                  static_cast<int>(backward.errors.size()) == n,
              "MergePasses: both passes must hold the same frames");
  MergedMotion m;
  for (int t = 0; t < n; ++t) {
    const bool take_backward = backward.errors[t] < forward.errors[t];
    m.from_backward.push_back(take_backward);
    m.poses.push_back(take_backward ? backward.poses[t] : forward.poses[t]);
    m.errors.push_back(take_backward ? backward.errors[t] : forward.errors[t]);
  }
  // Where the estimate switches pass, or jumps faster than a body can move, the motion has a
  // seam; the thesis's smoothing (3.4) closes it. Elsewhere each frame keeps its estimate: it
  // explains its own silhouettes best.
  const std::vector<bool> broken = VelocityViolations(set, fps, m.poses);
  m.velocity_violations_before = static_cast<int>(std::count(broken.begin(), broken.end(), true));
  m.smoothed.assign(n, false);
  auto mark = [&](int t) {
    for (int k = std::max(0, t - kSeamReach); k <= std::min(n - 1, t + kSeamReach); ++k)
      m.smoothed[k] = true;
  };
  for (int t = 1; t < n; ++t)
    if (broken[t] || m.from_backward[t] != m.from_backward[t - 1]) mark(t);
  if (std::find(m.smoothed.begin(), m.smoothed.end(), true) != m.smoothed.end()) {
    const std::vector<Eigen::VectorXd> smooth = body::SmoothPoseVectors(model, set, m.poses);
    // Parameters that may not move (vmax 0, e.g. the shoulder blades' twist) keep their value:
    // the refit of the mean part frames would otherwise nudge them by hundredths of a degree.
    const Eigen::VectorXd limit = set.InterFrameSigma(fps, std::numeric_limits<double>::infinity(),
                                                      std::numeric_limits<double>::infinity());
    for (int t = 0; t < n; ++t) {
      if (!m.smoothed[t]) continue;
      for (int j = 0; j < set.size(); ++j)
        if (limit[j] > 0) m.poses[t][j] = smooth[t][j];
    }
  }
  m.velocity_violations = CountVelocityViolations(set, fps, m.poses);
  return m;
}

TrackSummary TrackOffline(const io::Capture& capture, const fs::path& out,
                          const TrackOptions& options,
                          const std::function<void(const FrameReport&)>& progress) {
  if (!options.motion_model.empty())
    throw InputError("--offline", "", "cannot be combined with --motion-model yet");
  const auto [start, count] = ResolveFrameRange(capture, options);
  std::vector<std::string> names = options.cameras;
  if (names.empty())
    for (const auto& c : capture.cameras) names.push_back(c.name);
  std::vector<int> camera_index;
  for (const auto& n : names) camera_index.push_back(capture.FindCamera(n));
  const body::ParameterSet& set = body::ParameterSet::Get(options.set);

  fs::create_directories(out);
  nlohmann::json settings = RunSettings(capture, options, start, count, names);
  settings["offline"] = true;
  settings["offline_restart_ratio"] = options.offline_restart_ratio;
  if (options.resume && fs::exists(out / "run.json"))
    io::CheckSameRunSettings(out / "run.json", io::ReadRunSettings(out / "run.json"), settings);
  else
    io::WriteRunSettings(out / "run.json", settings);

  TrackOptions pass_options = options;
  pass_options.offline = false;
  pass_options.retries = options.retries.value_or(false);
  pass_options.overlays = false;  // drawn once, of the merged motion
  auto report = [&](int offset) {
    return [&progress, offset, count](const FrameReport& r) {
      if (progress) progress({r.frame, offset + r.done, 2 * count, r.result});
    };
  };
  // 1. Forward.
  const TrackSummary fwd = TrackPass(capture, out / "forward", pass_options, {}, report(0));
  const PassEstimates forward =
      ReadPass(out / "forward" / "estimates.bin", set.size(), start, count, false);
  const io::Motion forward_motion = io::ReadMotion(out / "forward" / "motion.json");

  // 2. Backward, from the forward estimate of the last frame, restarting from the forward pass
  // wherever that explained a frame better.
  PassOptions back;
  back.backward = true;
  back.initial_pose = forward.poses.back();
  back.shape = forward_motion.shape;
  back.reference_poses = forward.poses;
  back.reference_errors = forward.errors;
  back.restart_ratio = options.offline_restart_ratio;
  TrackOptions back_options = pass_options;
  back_options.initialize = false;
  const TrackSummary bwd = TrackPass(capture, out / "backward", back_options, back, report(count));
  const PassEstimates backward =
      ReadPass(out / "backward" / "estimates.bin", set.size(), start, count, true);

  // 3. Per frame the better explained estimate, seams smoothed.
  const body::BodyModel model(forward_motion.shape);
  const MergedMotion merged = MergePasses(model, set, capture.fps, forward, backward);
  io::Motion motion = forward_motion;
  motion.poses = merged.poses;

  const std::map<int, io::FrameStats> fstats = StatsByFrame(out / "forward" / "stats.csv");
  const std::map<int, io::FrameStats> bstats = StatsByFrame(out / "backward" / "stats.csv");
  {
    body::PoseState state(model);
    io::JointTrackWriter joints(out / "joints.csv.tmp", io::UmbraJointNames());
    io::EstimateLogWriter estimates(out / "estimates.bin.tmp", set.size(), /*append=*/false);
    io::FrameStatsWriter stats(out / "stats.csv.tmp", /*append=*/false);
    std::string table = "frame,forward_error,backward_error,pass,restarted_from_forward,smoothed\n";
    for (int t = 0; t < count; ++t) {
      const int frame = start + t;
      state.Update(set.ToAngles(merged.poses[t]));
      const auto points = state.JointPoints();
      Eigen::Matrix3Xd p(3, points.size());
      for (size_t i = 0; i < points.size(); ++i) p.col(i) = points[i];
      joints.Write(frame, frame / capture.fps, p);
      estimates.Write({.frame = frame, .error = merged.errors[t], .pose = merged.poses[t]});
      // The chosen pass's row, with the work of both passes.
      const io::FrameStats& f = fstats.at(frame);
      const io::FrameStats& b = bstats.at(frame);
      io::FrameStats row = merged.from_backward[t] ? b : f;
      row.evaluations = f.evaluations + b.evaluations;
      row.seconds = f.seconds + b.seconds;
      row.retried = f.retried || b.retried;
      stats.Write(row);
      // The backward pass restarted from the forward estimate of frame + 1 before this frame.
      const bool restarted =
          t + 1 < count &&
          forward.errors[t + 1] < options.offline_restart_ratio * backward.errors[t + 1];
      char line[160];
      std::snprintf(line, sizeof line, "%d,%.1f,%.1f,%s,%d,%d\n", frame, forward.errors[t],
                    backward.errors[t], merged.from_backward[t] ? "backward" : "forward",
                    restarted ? 1 : 0, merged.smoothed[t] ? 1 : 0);
      table += line;
    }
    WriteFileAtomically(out / "offline.csv", table);
  }
  for (const char* name : {"joints.csv", "estimates.bin", "stats.csv"})
    fs::rename(out / (std::string(name) + ".tmp"), out / name);
  io::WriteMotion(out / "motion.json", motion);  // atomically
  io::WriteBvh(out / "motion.bvh", io::MotionToBvh(motion));
  io::WriteTrc(out / "motion.trc", io::ComputeJointTrack(motion), motion.fps);

  TrackSummary summary;
  summary.frames = count;
  // Frames with nothing left to do when this run began: the backward pass runs last.
  summary.resumed_frames = fwd.resumed_frames == count ? bwd.resumed_frames : 0;
  summary.seconds = fwd.seconds + bwd.seconds;
  summary.evaluations = fwd.evaluations + bwd.evaluations;
  summary.restarts = fwd.restarts + bwd.restarts;
  summary.retries = fwd.retries + bwd.retries;
  summary.initialized = fwd.initialized;
  summary.init_seconds = fwd.init_seconds;
  summary.init_stature_mm = fwd.init_stature_mm;
  summary.init_mean_iou = fwd.init_mean_iou;
  summary.out = out;
  summary.warnings = fwd.warnings;
  summary.warnings.insert(summary.warnings.end(), bwd.warnings.begin(), bwd.warnings.end());
  summary.offline = true;
  summary.backward_frames =
      static_cast<int>(std::count(merged.from_backward.begin(), merged.from_backward.end(), true));
  for (int t = 0; t + 1 < count; ++t)
    summary.reseeded +=
        forward.errors[t + 1] < options.offline_restart_ratio * backward.errors[t + 1] ? 1 : 0;
  summary.velocity_violations_merged = merged.velocity_violations_before;
  summary.velocity_violations = merged.velocity_violations;

  if (options.overlays) {
    // Overlays are a view of the work, never a reason to lose it (as in TrackPass).
    try {
      observe::ForegroundSource foreground(capture, camera_index, options.segmentation);
      exporting::OverlayWriter overlays(capture, camera_index, motion.shape, set, out / "overlays");
      std::vector<int> frames;
      for (int t = 0; t < count; ++t) {
        const std::vector<image::Mask> masks = foreground.Read(start + t);
        overlays.WriteFrame(start + t, merged.poses[t], &masks);
        frames.push_back(start + t);
      }
      const exporting::OverlayFiles files = overlays.Finish(frames, capture.fps);
      summary.contact_sheet = files.contact_sheet;
      for (const auto& w : files.warnings) summary.warnings.push_back("overlays: " + w);
    } catch (const std::exception& e) {
      summary.warnings.push_back(std::string("overlays turned off: ") + e.what());
    }
  }
  return summary;
}

}  // namespace umbra::track
