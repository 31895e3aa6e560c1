#include "umbra/track/offline.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "umbra/eval/joint_error.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/run_files.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track::offline_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const body::ParameterSet& Set() { return body::ParameterSet::Tracking(); }

// A slow motion well within the velocity limits: every parameter moves by a tenth of its
// inter-frame limit per frame (at most 12.5 degrees a frame, so no root angle wraps).
std::vector<Eigen::VectorXd> SlowMotion(int n, double fps) {
  const Eigen::VectorXd limit = Set().InterFrameSigma(fps);
  std::vector<Eigen::VectorXd> poses;
  Eigen::VectorXd x = Set().NullPose();
  for (int t = 0; t < n; ++t) {
    poses.push_back(x);
    x += 0.1 * limit;
    Set().Clamp(x);
  }
  return poses;
}

TEST(CountVelocityViolations, MotionWithinTheLimitsHasNone) {
  EXPECT_EQ(CountVelocityViolations(Set(), 25, SlowMotion(20, 25)), 0);
}

TEST(CountVelocityViolations, AJumpBeyondALimitIsOneViolation) {
  std::vector<Eigen::VectorXd> poses(5, Set().NullPose());
  const Eigen::VectorXd limit = Set().InterFrameSigma(25, 1e9, 1e9);
  // The first parameter jumps by twice its limit into frame 2 and stays: one violation (2).
  for (int t = 2; t < 5; ++t) poses[t][0] += 2 * limit[0];
  EXPECT_EQ(CountVelocityViolations(Set(), 25, poses), 1);
  // At 50 fps the limit per frame halves: a motion at the 25 fps limit breaks it.
  std::vector<Eigen::VectorXd> at_limit(3, Set().NullPose());
  at_limit[1][0] += limit[0];
  at_limit[2][0] += 2 * limit[0];
  EXPECT_EQ(CountVelocityViolations(Set(), 25, at_limit), 0);
  EXPECT_EQ(CountVelocityViolations(Set(), 50, at_limit), 2);
}

TEST(CountVelocityViolations, RootRotationIsComparedOnTheCircle) {
  // The pelvis turning from +179 to -179 degrees is a turn of 2 degrees, not of 358.
  int yaw = -1;
  for (int i = 0; i < Set().size(); ++i)
    if (Set().parameter(i).kind == body::Parameter::Kind::kRotation &&
        Set().parameter(i).part == body::kBEC)
      yaw = i;
  ASSERT_GE(yaw, 0);
  std::vector<Eigen::VectorXd> poses(2, Set().NullPose());
  poses[0][yaw] = 179.0 * std::numbers::pi / 180;
  poses[1][yaw] = -179.0 * std::numbers::pi / 180;
  EXPECT_EQ(CountVelocityViolations(Set(), 25, poses), 0);
}

TEST(MergePasses, TakesTheBetterExplainedEstimateAndSmoothsOnlyTheSeams) {
  const body::BodyModel model(body::Shape::MeanMale());
  const std::vector<Eigen::VectorXd> truth = SlowMotion(16, 25);
  // The forward pass is lost in frames 8..15 (the left knee bent where the truth is straight,
  // and the silhouettes say so: a higher error); the backward pass is lost in frames 0..3.
  int knee = -1;
  for (int i = 0; i < Set().size(); ++i)
    if (knee < 0 && Set().parameter(i).kind == body::Parameter::Kind::kRotation &&
        Set().parameter(i).part == body::kUSL)
      knee = i;
  ASSERT_GE(knee, 0);
  PassEstimates forward{truth, std::vector<double>(16, 100.0)};
  PassEstimates backward{truth, std::vector<double>(16, 100.0)};
  for (int t = 8; t < 16; ++t) {
    forward.poses[t][knee] += 0.6;
    forward.errors[t] = 900;
    backward.errors[t] = 120;
  }
  for (int t = 0; t < 4; ++t) {
    backward.poses[t][knee] += 0.6;
    backward.errors[t] = 900;
  }
  const MergedMotion m = MergePasses(model, Set(), 25, forward, backward);
  ASSERT_EQ(m.poses.size(), 16u);
  for (int t = 0; t < 16; ++t) {
    // Frames 4..7 tie (the forward pass is taken), 8..15 are the backward pass's.
    EXPECT_EQ(m.from_backward[t], t >= 8) << t;
    EXPECT_EQ(m.errors[t], t >= 8 ? 120.0 : 100.0) << t;
    // One seam, between frames 7 and 8: the two frames either side of frame 8 are smoothed.
    EXPECT_EQ(m.smoothed[t], t >= 6 && t <= 10) << t;
    // Both passes agree with the truth on every chosen frame, so smoothing a seam between two
    // equal motions changes nothing beyond the smoothing of the slow motion itself (the window
    // of 5 frames averages a linear motion to itself, up to the angle refit).
    if (!m.smoothed[t]) {
      EXPECT_EQ(m.poses[t], truth[t]) << t;
    }
  }
  // Parameters that may not move (vmax 0) keep their value through the smoothing, and the
  // result of two passes that agree with a motion within the limits stays within them.
  const Eigen::VectorXd limit = Set().InterFrameSigma(25, 1e9, 1e9);
  for (int t = 0; t < 16; ++t) {
    for (int j = 0; j < Set().size(); ++j) {
      if (limit[j] == 0) {
        EXPECT_EQ(m.poses[t][j], truth[t][j]) << Set().parameter(j).name;
      }
    }
  }
  EXPECT_EQ(m.velocity_violations, 0);
  // The lost forward frames are gone: no frame of the result carries the bent knee.
  for (int t = 0; t < 16; ++t) EXPECT_NEAR(m.poses[t][knee], truth[t][knee], 0.05) << t;
}

TEST(MergePasses, ClosesAJumpBeyondTheVelocityLimits) {
  const body::BodyModel model(body::Shape::MeanMale());
  std::vector<Eigen::VectorXd> poses(12, Set().NullPose());
  const Eigen::VectorXd limit = Set().InterFrameSigma(25, 1e9, 1e9);
  // One frame thrown 240 mm sideways (4 times the pelvis's limit per frame at 25 fps) and back.
  const int x = Set().Find("BEC.x");
  ASSERT_GE(x, 0);
  const double jump = 4 * limit[x];
  poses[6][x] += jump;
  const PassEstimates pass{poses, std::vector<double>(12, 50.0)};
  const MergedMotion m = MergePasses(model, Set(), 25, pass, pass);
  EXPECT_EQ(m.velocity_violations_before, 2);  // out at frame 6, back at frame 7
  EXPECT_TRUE(m.smoothed[6]);
  // The window's Gaussian weights (sigma 1 frame) leave exp(0)/sum of e^{-k^2/2}, k = -2..2,
  // of the jump at frame 6: 0.403 of it.
  double sum = 0;
  for (int k = -2; k <= 2; ++k) sum += std::exp(-0.5 * k * k);
  EXPECT_NEAR(m.poses[6][x] - poses[0][x], jump / sum, 1e-6 * jump);
  EXPECT_LT(m.velocity_violations, m.velocity_violations_before);
}

// --- The whole offline run on a short simulated recording.

const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("offline_capture", 6, 3);
  return dir;
}

TrackOptions Small() {
  TrackOptions o;
  o.budget = 1500;
  o.seed = 7;
  o.offline = true;
  return o;
}

TEST(TrackOffline, WritesBothPassesAndTakesTheLowerErrorPerFrame) {
  const io::Capture capture = io::ReadCapture(Recording());
  const fs::path out = testing::ScratchDir("offline_out");
  std::vector<int> frames;
  const TrackSummary s = Track(capture, out, Small(), [&](const FrameReport& r) {
    frames.push_back(r.frame);
    EXPECT_EQ(r.total, 12);
    EXPECT_EQ(r.done, static_cast<int>(frames.size()));
  });
  // Forward 0..5, then backward 5..0.
  EXPECT_EQ(frames, (std::vector<int>{0, 1, 2, 3, 4, 5, 5, 4, 3, 2, 1, 0}));
  EXPECT_TRUE(s.offline);
  EXPECT_EQ(s.frames, 6);
  for (const char* f : {"joints.csv", "estimates.bin", "stats.csv", "motion.json", "motion.bvh",
                        "motion.trc", "offline.csv", "run.json", "forward/joints.csv",
                        "backward/joints.csv", "backward/motion.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // The backward pass's motion file runs forwards in time, like every motion file.
  const io::Motion back = io::ReadMotion(out / "backward" / "motion.json");
  EXPECT_EQ(back.first_frame, 0);
  EXPECT_EQ(back.num_frames(), 6);
  // Per frame the lower of the two passes' errors.
  const auto fwd = io::ReadFrameStats(out / "forward" / "stats.csv");
  const auto bwd = io::ReadFrameStats(out / "backward" / "stats.csv");
  const auto merged = io::ReadFrameStats(out / "stats.csv");
  ASSERT_EQ(merged.size(), 6u);
  std::int64_t evaluations = 0;
  for (int t = 0; t < 6; ++t) {
    const io::FrameStats& b = bwd[5 - t];  // written from the last frame down
    ASSERT_EQ(b.frame, t);
    EXPECT_EQ(merged[t].frame, t);
    EXPECT_EQ(merged[t].estimate_error, std::min(fwd[t].estimate_error, b.estimate_error)) << t;
    EXPECT_EQ(merged[t].evaluations, fwd[t].evaluations + b.evaluations);
    evaluations += merged[t].evaluations;
  }
  EXPECT_EQ(evaluations, s.evaluations);
  // The backward pass starts from the forward estimate of the last frame, so its error there can
  // only be lower or equal after a search (the start pose is among the polish's starts).
  EXPECT_LE(bwd[0].estimate_error, fwd[5].estimate_error);
  // The joints follow the truth as the forward pass alone does.
  const auto e =
      eval::CompareJointTracks(io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints)),
                               io::ReadJointTrack(out / "joints.csv"));
  EXPECT_LT(e.mean_mm, 60.0);
  // offline.csv: a row per frame naming the pass taken.
  std::istringstream table(ReadWholeFile(out / "offline.csv"));
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "frame,forward_error,backward_error,pass,restarted_from_forward,smoothed");
  int rows = 0;
  while (std::getline(table, line)) ++rows;
  EXPECT_EQ(rows, 6);
}

// Interrupted after `reports` frames of the passes (a kill after a frame's files are written),
// then resumed: the result equals the uninterrupted run's.
void ExpectResumeEqualsWholeRun(int reports, const std::string& name) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions o = Small();
  o.frames = 4;
  const fs::path whole = testing::ScratchDir(name + "_whole");
  Track(capture, whole, o);
  const fs::path parts = testing::ScratchDir(name + "_parts");
  int seen = 0;
  struct Interrupted {};
  EXPECT_THROW(Track(capture, parts, o,
                     [&](const FrameReport&) {
                       if (++seen == reports) throw Interrupted{};
                     }),
               Interrupted);
  TrackOptions resume = o;
  resume.resume = true;
  Track(capture, parts, resume);
  for (const char* f : {"joints.csv", "motion.json", "motion.bvh", "offline.csv", "estimates.bin",
                        "backward/joints.csv"})
    EXPECT_EQ(ReadWholeFile(whole / f), ReadWholeFile(parts / f)) << f;
}

TEST(TrackOffline, ResumeInTheForwardPassEqualsTheWholeRun) {
  ExpectResumeEqualsWholeRun(2, "offline_resume_forward");
}

TEST(TrackOffline, ResumeInTheBackwardPassEqualsTheWholeRun) {
  ExpectResumeEqualsWholeRun(6, "offline_resume_backward");
}

TEST(TrackOfflineBadArg, RefusesWhatItDoesNotDo) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions o = Small();
  o.motion_model = (testing::ScratchDir("offline_bad") / "graph.umg").string();
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, testing::ScratchDir("offline_b1"), o); }),
              HasSubstr("--offline: cannot be combined with --motion-model"));
  o = Small();
  o.layers = true;
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, testing::ScratchDir("offline_b2"), o); }),
              HasSubstr("--offline: works for one person"));
  // A normal run's folder is not resumed as an offline run.
  const fs::path plain = testing::ScratchDir("offline_b3");
  TrackOptions p = Small();
  p.offline = false;
  p.frames = 2;
  Track(capture, plain, p);
  o = Small();
  o.frames = 2;
  o.resume = true;
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, plain, o); }), HasSubstr("offline"));
}

}  // namespace
}  // namespace umbra::track::offline_test
