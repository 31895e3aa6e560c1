// umbra track --motion-model (thesis 6.1.2, Alg. 6.1): each frame's case in stats.csv, the
// grown graph written, known motion tracked with a fraction of the evaluations, labels.csv from
// a labelled graph, and no resume.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "umbra/eval/joint_error.h"
#include "umbra/io/joint_track.h"
#include "umbra/learn/labels.h"
#include "umbra/learn/motion_graph.h"
#include "umbra/sim/builtin_motion.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/track/tracker.h"

namespace umbra::track::tracker_motion_model_test {
namespace {

namespace fs = std::filesystem;
constexpr int kFrames = 18;

const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("motion_model_capture", kFrames, 3);
  return dir;
}

TrackOptions Small() {
  TrackOptions o;
  o.strategy = "bihs";
  o.budget = 1500;
  o.seed = 7;
  o.thesis_only = true;
  return o;
}

std::vector<std::string> Cases(const fs::path& stats) {
  std::ifstream in(stats);
  std::string line;
  std::getline(in, line);
  EXPECT_THAT(line, ::testing::EndsWith(",retried,motion_case"));
  std::vector<std::string> out;
  while (std::getline(in, line)) out.push_back(line.substr(line.rfind(',') + 1));
  return out;
}

// A labelled graph of the truth's motion (the walk the recording shows).
fs::path WalkGraph(const std::string& name) {
  learn::MotionGraph g;
  const io::Motion walk = sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  learn::SequenceLabels labels;
  labels.tracks = {"trunk"};
  labels.labels = {std::vector<std::string>(walk.num_frames(), "walk")};
  learn::AddMotion(g, walk, "walk", &labels);
  const fs::path path = testing::ScratchDir(name) / "walk.umg";
  g.Save(path);
  return path;
}

TEST(TrackerMotionModel, StartsEmptyAndGrowsTheGraph) {
  const io::Capture capture = io::ReadCapture(Recording());
  const fs::path out = testing::ScratchDir("mm_empty");
  TrackOptions o = Small();
  o.motion_model = (out / "none.umg").string();  // missing: an empty graph
  o.update_delay_s = 0.2;
  const TrackSummary s = Track(capture, out, o);
  EXPECT_TRUE(s.motion_model);
  const auto cases = Cases(out / "stats.csv");
  ASSERT_EQ(static_cast<int>(cases.size()), kFrames);
  EXPECT_EQ(cases[0], "unknown");
  for (const auto& c : cases) EXPECT_THAT(c, ::testing::AnyOf("unknown", "known", "no_motion"));
  EXPECT_EQ(s.known_frames + s.no_motion_frames + s.unknown_frames, kFrames);
  // Every unknown frame whose estimate moved and had a full history became a vertex.
  const learn::MotionGraph g = learn::MotionGraph::Load(out / "motion_graph.umg");
  EXPECT_EQ(g.size(), s.graph_vertices);
  EXPECT_GT(g.size(), 0);
  EXPECT_LE(g.size(), s.unknown_frames);
  EXPECT_EQ(g.sequences().size(), 1u);
  EXPECT_FALSE(fs::exists(out / "labels.csv"));  // the graph has no labels
}

TEST(TrackerMotionModel, KnownMotionNeedsFarFewerEvaluations) {
  const io::Capture capture = io::ReadCapture(Recording());
  const fs::path graph = WalkGraph("mm_known_graph");
  const fs::path plain_out = testing::ScratchDir("mm_plain"), out = testing::ScratchDir("mm_known");
  const TrackSummary plain = Track(capture, plain_out, Small());
  TrackOptions o = Small();
  o.motion_model = graph.string();
  o.learn = false;
  const TrackSummary s = Track(capture, out, o);
  // Once the history holds the walk's last poses, the graph knows the motion.
  EXPECT_GE(s.known_frames, kFrames - 9);
  // A known frame costs a quarter of the particles plus the predicted poses.
  EXPECT_LT(s.evaluations, 0.8 * plain.evaluations);
  const auto truth = io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints));
  const auto ep = eval::CompareJointTracks(truth, io::ReadJointTrack(plain_out / "joints.csv"));
  const auto es = eval::CompareJointTracks(truth, io::ReadJointTrack(out / "joints.csv"));
  // The predictions come from the true motion: the reduced steps stay as accurate.
  EXPECT_LT(es.mean_mm, ep.mean_mm + 15.0);
  // learn = false: the graph is written as loaded.
  EXPECT_EQ(learn::MotionGraph::Load(out / "motion_graph.umg").size(),
            learn::MotionGraph::Load(graph).size());
  // Labels: every frame labelled; once matched, "walk".
  const learn::FrameLabels labels = learn::ReadFrameLabels(out / "labels.csv");
  ASSERT_EQ(labels.num_frames(), kFrames);
  EXPECT_EQ(labels.tracks, std::vector<std::string>{"trunk"});
  EXPECT_EQ(labels.labels[0].back(), "walk");
  EXPECT_TRUE(fs::exists(out / "labels_raw.csv"));
}

TEST(TrackerMotionModel, ResumeIsRefused) {
  const io::Capture capture = io::ReadCapture(Recording());
  TrackOptions o = Small();
  o.motion_model = "x.umg";
  o.resume = true;
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, testing::ScratchDir("mm_resume"), o); }),
              ::testing::HasSubstr("cannot be resumed"));
}

TEST(TrackerMotionModel, AGraphOfAnotherSetIsRefused) {
  learn::GraphSettings s;
  s.set = "full";
  learn::MotionGraph g(s);
  const fs::path dir = testing::ScratchDir("mm_set");
  g.Save(dir / "full.umg");
  TrackOptions o = Small();
  o.motion_model = (dir / "full.umg").string();
  const io::Capture capture = io::ReadCapture(Recording());
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, dir / "out", o); }),
              ::testing::HasSubstr("the graph's set is full, the run's tracking"));
}

}  // namespace
}  // namespace umbra::track::tracker_motion_model_test
