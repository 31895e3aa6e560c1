#include "umbra/track/tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "umbra/body/shape_space.h"
#include "umbra/estimate/strategy.h"
#include "umbra/eval/joint_error.h"
#include "umbra/io/capture_digest.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/io/run_files.h"
#include "umbra/io/trc.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;

// A short clean recording of a builtin walk, made once for all tests.
const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("tracker_capture", 6, 3);
  return dir;
}

TrackOptions Small() {
  TrackOptions o;
  o.strategy = "bihs";
  o.budget = 1500;
  o.seed = 7;
  return o;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Tracker, WritesEveryOutputAndFollowsTheTruth) {
  const io::Capture capture = io::ReadCapture(Recording());
  const fs::path out = testing::ScratchDir("tracker_out");
  const TrackSummary s = Track(capture, out, Small());
  EXPECT_EQ(s.frames, 6);
  for (const char* f : {"motion.json", "joints.csv", "motion.bvh", "stats.csv", "run.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const io::Motion m = io::ReadMotion(out / "motion.json");
  EXPECT_EQ(m.num_frames(), 6);
  // stats.csv: a header and one row per frame with the documented columns.
  std::ifstream stats(out / "stats.csv");
  std::string header;
  std::getline(stats, header);
  EXPECT_THAT(header, ::testing::StartsWith("frame,evaluations,seconds,survival,best_error"));
  EXPECT_THAT(header, ::testing::EndsWith(",restarts,estimate_error,retried"));
  // Per frame the evaluations, the limb restarts and the retries; their sums are the summary's.
  std::int64_t evaluations = 0;
  int restarts = 0, retries = 0, rows = 0;
  for (std::string line; std::getline(stats, line); ++rows) {
    std::vector<std::string> cells;
    std::stringstream cells_in(line);
    for (std::string cell; std::getline(cells_in, cell, ',');) cells.push_back(cell);
    ASSERT_EQ(cells.size(), 9u) << line;
    evaluations += std::stoll(cells[1]);
    restarts += std::stoi(cells[6]);
    // A pixel count (the polish ran, so it is known), never more than the sampling's best.
    EXPECT_GE(std::stod(cells[7]), 0.0) << line;
    EXPECT_LE(std::stod(cells[7]), std::stod(cells[4])) << line;
    retries += std::stoi(cells[8]);
  }
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(evaluations, s.evaluations);
  EXPECT_EQ(restarts, s.restarts);
  EXPECT_EQ(retries, s.retries);
  // Even a small budget keeps a slow walk within a few centimetres of the truth.
  const auto e =
      eval::CompareJointTracks(io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints)),
                               io::ReadJointTrack(out / "joints.csv"));
  EXPECT_LT(e.mean_mm, 60.0);
}

TEST(Tracker, ResultDoesNotDependOnThreadCount) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions one = Small(), two = Small();
  one.threads = 1;
  two.threads = 2;
  one.frames = two.frames = 2;
  const fs::path a = testing::ScratchDir("tracker_t1"), b = testing::ScratchDir("tracker_t2");
  Track(capture, a, one);
  Track(capture, b, two);
  EXPECT_EQ(Slurp(a / "joints.csv"), Slurp(b / "joints.csv"));
  EXPECT_EQ(Slurp(a / "motion.json"), Slurp(b / "motion.json"));
}

// stats.csv without its wall-time column (the third), which no two runs share.
std::string StatsWithoutSeconds(const fs::path& p) {
  std::ifstream in(p);
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find(',', line.find(',') + 1), b = line.find(',', a + 1);
    out += line.substr(0, a) + line.substr(b) + "\n";
  }
  return out;
}

// Rewrites run.json of a run as a run of `frames` frames would have begun it (its frame count and
// the capture digest of those frames), so that a resume continues a shorter run as if it had
// been interrupted.
void RecordAsLongerRun(const fs::path& out, const io::Capture& capture, int frames) {
  nlohmann::json settings = io::ReadRunSettings(out / "run.json");
  settings["frames"] = frames;
  settings[io::kCaptureDigestKey] =
      io::CaptureDigest(capture, settings["start"].get<int>(), frames);
  io::WriteRunSettings(out / "run.json", settings);
}

// Runs `o` for four frames in one go and as two frames plus a resume; the outputs must be equal.
// Returns the folder of the uninterrupted run.
fs::path ExpectResumedRunEqualsUninterruptedRun(TrackOptions o, const std::string& name) {
  const io::Capture capture = io::ReadCapture(Recording());
  const fs::path whole = testing::ScratchDir(name + "_whole");
  const fs::path parts = testing::ScratchDir(name + "_parts");
  o.frames = 4;
  Track(capture, whole, o);
  // "Interrupted" after two frames: run two, then resume the four-frame run.
  TrackOptions first = o;
  first.frames = 2;
  Track(capture, parts, first);
  // The resume must refuse different settings...
  TrackOptions resume = o;
  resume.resume = true;
  EXPECT_THROW(Track(capture, parts, resume), InputError);  // frames differ: 2 vs 4
  // ...so the interruption is simulated on a run started with the same settings: rewrite its
  // run.json as the four-frame run would have, then resume.
  RecordAsLongerRun(parts, capture, 4);
  const TrackSummary s = Track(capture, parts, resume);
  EXPECT_EQ(s.resumed_frames, 2);
  EXPECT_EQ(Slurp(whole / "joints.csv"), Slurp(parts / "joints.csv"));
  EXPECT_EQ(Slurp(whole / "motion.json"), Slurp(parts / "motion.json"));
  EXPECT_EQ(Slurp(whole / "motion.bvh"), Slurp(parts / "motion.bvh"));
  EXPECT_EQ(StatsWithoutSeconds(whole / "stats.csv"), StatsWithoutSeconds(parts / "stats.csv"));
  return whole;
}

TEST(Tracker, ResumedRunEqualsUninterruptedRun) {
  ExpectResumedRunEqualsUninterruptedRun(Small(), "tracker");
}

TEST(Tracker, ResumeRestoresTheVelocityPrediction) {
  // The prediction of frame 2 needs the estimates of frames 0 and 1: the resume takes them from
  // the checkpoint.
  estimate::StrategyConfig c = estimate::BuiltinStrategy("bihs");
  c.prediction.velocity_damping["*"] = 0.5;
  const fs::path file = testing::ScratchDir("tracker_velocity_strategy") / "bihs_velocity.toml";
  std::ofstream(file) << estimate::ToToml(c);
  TrackOptions o = Small();
  o.strategy = file.string();
  const fs::path velocity = ExpectResumedRunEqualsUninterruptedRun(o, "tracker_velocity");
  // The prediction is on: the result differs from the static model's.
  const fs::path still = testing::ScratchDir("tracker_still");
  TrackOptions s = Small();
  s.frames = 4;
  Track(io::ReadCapture(Recording()), still, s);
  EXPECT_NE(Slurp(still / "joints.csv"), Slurp(velocity / "joints.csv"));
}

TEST(Tracker, ResumeRestoresTheRetriesErrors) {
  // Whether frame 2 or 3 is sampled again depends on the errors of the frames before it: the
  // resume takes them from the checkpoint.
  estimate::StrategyConfig c = estimate::BuiltinStrategy("bihs");
  c.retry = {1.0, 10, {{"lower_torso", 3.0}}};
  const fs::path file = testing::ScratchDir("tracker_retry_strategy") / "bihs_retry.toml";
  std::ofstream(file) << estimate::ToToml(c);
  TrackOptions o = Small();
  o.strategy = file.string();
  const fs::path whole = ExpectResumedRunEqualsUninterruptedRun(o, "tracker_retry");
  // At least one of the resumed frames was retried (retried is the last column).
  std::ifstream stats(whole / "stats.csv");
  int retried_after_resume = 0;
  int row = -1;
  for (std::string line; std::getline(stats, line); ++row)
    if (row >= 2) retried_after_resume += line.back() == '1';
  EXPECT_GT(retried_after_resume, 0);
}

TEST(TrackerBadArg, ResumeRefusesACaptureReplacedAtTheSamePath) {
  const fs::path dir = testing::CleanWalkRecording("tracker_replaced_capture", 3, 3);
  TrackOptions o = Small();
  o.frames = 2;
  const fs::path out = testing::ScratchDir("tracker_replaced_out");
  Track(io::ReadCapture(dir), out, o);
  // Another image for the run's second frame, at the same path.
  const io::Capture capture = io::ReadCapture(dir);
  const auto frame_file = [&](int frame) {
    return capture.Resolve(io::FormatFramePath(capture.cameras[0].images, frame));
  };
  const std::string first = ReadWholeFile(frame_file(capture.first_frame));
  ASSERT_NE(first, ReadWholeFile(frame_file(capture.first_frame + 1)));
  WriteFileAtomically(frame_file(capture.first_frame + 1), first);
  TrackOptions resume = o;
  resume.resume = true;
  const std::string message =
      testing::InputErrorOf([&] { Track(io::ReadCapture(dir), out, resume); });
  EXPECT_THAT(message, ::testing::HasSubstr("run.json, key capture_digest"));
  EXPECT_THAT(message, ::testing::HasSubstr("the capture changed since the run began"));
  // A run.json of an older umbra has no digest: it resumes on the path's word, as it always did.
  nlohmann::json settings = io::ReadRunSettings(out / "run.json");
  settings.erase(io::kCaptureDigestKey);
  io::WriteRunSettings(out / "run.json", settings);
  EXPECT_EQ(Track(io::ReadCapture(dir), out, resume).resumed_frames, 2);
}

TEST(Tracker, WritesOverlaysAndTheTrcWithoutChangingTheResult) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions plain = Small(), drawn = Small();
  plain.frames = drawn.frames = 2;
  drawn.overlays = true;
  const fs::path a = testing::ScratchDir("tracker_plain"), b = testing::ScratchDir("tracker_drawn");
  Track(capture, a, plain);
  const TrackSummary s = Track(capture, b, drawn);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(Slurp(a / "motion.json"), Slurp(b / "motion.json"));
  EXPECT_FALSE(fs::exists(a / "overlays"));
  for (const char* cam : {"cam1", "cam2", "cam3"})
    for (const char* frame : {"000000.png", "000001.png"})
      EXPECT_TRUE(fs::exists(b / "overlays" / cam / frame)) << cam << " " << frame;
  EXPECT_EQ(s.contact_sheet, b / "overlays" / "contact_sheet.png");
  EXPECT_TRUE(fs::exists(s.contact_sheet));
  // motion.trc holds the joints of joints.csv (OpenSim's axes, back in umbra's).
  const io::TrcFile trc = io::ReadTrc(b / "motion.trc");
  const io::JointTrack joints = io::ReadJointTrack(b / "joints.csv");
  ASSERT_EQ(trc.track.num_frames(), 2);
  EXPECT_EQ(trc.track.names, joints.names);
  EXPECT_EQ(trc.data_rate, capture.fps);
  for (int f = 0; f < 2; ++f) {
    EXPECT_EQ(trc.track.frames[f], joints.frames[f]);
    // Both round to their printed resolution: 0.0005 mm (TRC) and 0.005 mm (CSV).
    EXPECT_LE((trc.track.positions[f] - joints.positions[f]).cwiseAbs().maxCoeff(), 0.0055);
  }
}

TEST(Tracker, AnOverlayFailureLosesNoTrackingWork) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions o = Small();
  o.frames = 3;
  o.overlays = true;
  const fs::path out = testing::ScratchDir("tracker_overlay_fails");
  // A folder where frame 1's overlay image of cam2 should go: writing it fails.
  fs::create_directories(out / "overlays" / "cam2" / "000001.png" / "blocker");
  const TrackSummary s = Track(capture, out, o);
  EXPECT_EQ(s.frames, 3);
  EXPECT_EQ(io::ReadMotion(out / "motion.json").num_frames(), 3);
  EXPECT_EQ(io::ReadJointTrack(out / "joints.csv").num_frames(), 3);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_THAT(s.warnings[0], ::testing::StartsWith("overlays turned off: frame 1: "));
  EXPECT_TRUE(fs::exists(out / "overlays" / "cam1" / "000000.png"));
  EXPECT_FALSE(fs::exists(out / "overlays" / "cam1" / "000002.png"));
  EXPECT_TRUE(s.contact_sheet.empty());
}

TEST(TrackerBadArg, UnknownCameraAndBadRange) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions o = Small();
  o.cameras = {"cam1", "nope"};
  EXPECT_THAT([&] { Track(capture, testing::ScratchDir("tracker_bad1"), o); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("nope")));
  o = Small();
  o.start = 1000;
  EXPECT_THAT([&] { Track(capture, testing::ScratchDir("tracker_bad2"), o); },
              ::testing::ThrowsMessage<InputError>(::testing::HasSubstr("--start")));
  o = Small();
  o.strategy = "magic";
  EXPECT_THROW(Track(capture, testing::ScratchDir("tracker_bad3"), o), InputError);
}

TEST(TrackerBadArg, MissingFrameIsRefusedBeforeWork) {
  const fs::path copy = testing::ScratchDir("tracker_missing");
  fs::copy(Recording(), copy, fs::copy_options::recursive);
  const io::Capture original = io::ReadCapture(copy);
  const std::string last =
      io::FormatFramePath(original.cameras[1].images, original.first_frame + 5);
  fs::remove(original.Resolve(last));
  const io::Capture capture = io::ReadCapture(copy);
  const fs::path out = testing::ScratchDir("tracker_missing_out");
  EXPECT_THROW(Track(capture, out, Small()), InputError);
  EXPECT_FALSE(fs::exists(out / "joints.csv"));  // nothing was started
}

}  // namespace
}  // namespace umbra::track

namespace umbra::track {
namespace {

namespace fs = std::filesystem;

// The recording without its subject's initial pose and shape.
fs::path BareRecording() {
  static const fs::path dir = [] {
    const fs::path d = testing::ScratchDir("tracker_bare");
    fs::copy(testing::CleanWalkRecording("tracker_bare_src", 3, 3), d, fs::copy_options::recursive);
    io::Capture c = io::ReadCapture(d);
    c.subjects.clear();
    std::ofstream(d / "capture.toml") << io::CaptureToml(c, d);
    return d;
  }();
  return dir;
}

TEST(Tracker, InitialisesACaptureWithoutInitialPoseAndResumesWithTheSameShape) {
  const io::Capture capture = io::ReadCapture(BareRecording());
  ASSERT_TRUE(capture.subjects.empty());
  TrackOptions o;
  o.budget = 1500;
  o.frames = 1;
  const fs::path out = testing::ScratchDir("tracker_init_out");
  const TrackSummary s = Track(capture, out, o);
  EXPECT_TRUE(s.initialized);
  EXPECT_GT(s.init_seconds, 0.0);
  EXPECT_GT(s.init_mean_iou, 0.8);  // clean silhouettes of three cameras
  ASSERT_TRUE(fs::exists(out / "init.json"));
  const io::Motion init = io::ReadMotion(out / "init.json");
  EXPECT_NEAR(s.init_stature_mm, body::NullPoseStature(body::BodyModel(init.shape)), 1e-6);
  // The tracked first frame follows the truth (the project's 40 mm for the initial pose).
  const auto e =
      eval::CompareJointTracks(io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints)),
                               io::ReadJointTrack(out / "joints.csv"));
  EXPECT_LT(e.mean_mm, 40.0);
  // The motion carries the shape found; a resume keeps it and does not initialise again.
  EXPECT_EQ(io::ReadMotion(out / "motion.json").shape.lengths, init.shape.lengths);
  RecordAsLongerRun(out, capture, 2);
  o.frames = 2;
  o.resume = true;
  const TrackSummary resumed = Track(capture, out, o);
  EXPECT_EQ(resumed.resumed_frames, 1);
  EXPECT_TRUE(resumed.initialized);
  EXPECT_EQ(resumed.init_seconds, 0.0);
  EXPECT_EQ(io::ReadMotion(out / "motion.json").shape.lengths, init.shape.lengths);
}

TEST(TrackerBadArg, WithoutInitialisationACaptureWithoutInitialPoseIsRefused) {
  const io::Capture capture = io::ReadCapture(BareRecording());
  TrackOptions o;
  o.initialize = false;
  const fs::path out = testing::ScratchDir("tracker_noinit_out");
  EXPECT_THROW(Track(capture, out, o), InputError);
  EXPECT_FALSE(fs::exists(out / "joints.csv"));
}

}  // namespace
}  // namespace umbra::track
