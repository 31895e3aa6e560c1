#include "umbra/track/scene_tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "umbra/eval/joint_error.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/run_files.h"
#include "umbra/sim/studio.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::track::scene_tracker_test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Two people walking the builtin line against each other (thesis-low3), simulated into a
// scratch folder.
fs::path SimulateTwoPeople(const std::string& name, camera::ImageSize resolution, int frames,
                           int seed, const std::string& realism, int background_frames) {
  const fs::path d = testing::ScratchDir(name);
  sim::StudioOptions o;
  o.motion = "builtin:walk-line";
  o.rig = "thesis-low3";
  o.resolution = resolution;
  o.frames = frames;
  o.seed = seed;
  o.people = 2;
  o.realism = realism;
  o.background_frames = background_frames;
  sim::Simulate(o, d);
  return d;
}

// Two people walking against each other 0.7 m apart, passing at mid-clip (clean silhouettes:
// they merge into one blob in the cameras looking along the gap).
const fs::path& TwoPeople() {
  static const fs::path dir =
      SimulateTwoPeople("scene_two_people", camera::ImageSize{256, 192}, 14, 4, "clean", 0);
  return dir;
}

TrackOptions Small() {
  TrackOptions o;
  o.budget = 1500;
  o.seed = 7;
  return o;
}

TEST(SceneTracker, IdentitiesSurviveACrossing) {
  const io::Capture capture = io::ReadCapture(TwoPeople());
  ASSERT_EQ(capture.subjects.size(), 2u);
  const fs::path out = testing::ScratchDir("scene_two_people_run");
  ASSERT_TRUE(UsesSceneTracker(capture, Small()));
  const TrackSummary s = Track(capture, out, Small());
  EXPECT_EQ(s.frames, 14);
  EXPECT_THAT(s.subjects, ::testing::ElementsAre("person1", "person2"));
  auto error = [&](const std::string& estimate, const std::string& truth) {
    return eval::CompareJointTracks(
               io::ReadJointTrack(TwoPeople() / "groundtruth" / truth / "joints.csv"),
               io::ReadJointTrack(out / estimate / "joints.csv"))
        .max_mm;
  };
  for (const char* f : {"joints.csv", "stats.csv", "motion.json", "run.json"}) {
    EXPECT_TRUE(fs::exists(out / "person1" / f)) << f;
    EXPECT_TRUE(fs::exists(out / "person2" / f)) << f;
  }
  // Each estimate stays with its own person in every frame: its worst frame is closer to its own
  // truth than the people ever come to each other (0.7 m at the pelvis).
  EXPECT_LT(error("person1", "person1"), 300.0);
  EXPECT_LT(error("person2", "person2"), 300.0);
  EXPECT_GT(error("person1", "person2"), 600.0);
  EXPECT_GT(error("person2", "person1"), 600.0);
}

// --coarse-layers reaches every person's estimator: the first layers of each step score at half
// resolution, which changes the run (not its accuracy: each person stays on their own truth).
TEST(SceneTracker, CoarseLayersApplyToEveryPerson) {
  const io::Capture capture = io::ReadCapture(TwoPeople());
  TrackOptions fine = Small();
  fine.frames = 4;
  TrackOptions coarse = fine;
  coarse.coarse_layers = 2;
  const fs::path out_fine = testing::ScratchDir("scene_coarse_fine");
  const fs::path out_coarse = testing::ScratchDir("scene_coarse_coarse");
  Track(capture, out_fine, fine);
  Track(capture, out_coarse, coarse);
  for (const char* person : {"person1", "person2"}) {
    EXPECT_NE(ReadWholeFile(out_fine / person / "joints.csv"),
              ReadWholeFile(out_coarse / person / "joints.csv"))
        << person;
    EXPECT_THAT(ReadWholeFile(out_coarse / person / "run.json"), HasSubstr("\"coarse_layers\": 2"));
    const double max_mm =
        eval::CompareJointTracks(
            io::ReadJointTrack(TwoPeople() / "groundtruth" / person / "joints.csv"),
            io::ReadJointTrack(out_coarse / person / "joints.csv"))
            .max_mm;
    EXPECT_LT(max_mm, 300.0) << person;  // as for IdentitiesSurviveACrossing
  }
}

TEST(SceneTrackerBadArg, SubjectsWithoutShapesAndUnknownNames) {
  const io::Capture good = io::ReadCapture(TwoPeople());
  const fs::path out = testing::ScratchDir("scene_bad");
  io::Capture no_shape = good;
  no_shape.subjects[1].shape.reset();
  EXPECT_THAT([&] { Track(no_shape, out, Small()); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("person2 has no shape")));
  TrackOptions o = Small();
  o.subjects = {"person1", "nobody"};
  EXPECT_THAT([&] { Track(good, out, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("nobody")));
  o.subjects = {"person2", "person2"};
  EXPECT_THAT([&] { Track(good, out, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("twice")));
  o = Small();
  o.appearance = true;  // a clean capture has no colours to learn
  EXPECT_THAT([&] { Track(good, out, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("colour")));
  // Each person learns a graph of their own: one --save-graph path cannot hold them.
  o = Small();
  o.motion_model = (out / "graph.umg").string();
  o.motion_model_out = (out / "saved.umg").string();
  EXPECT_THAT([&] { Track(good, out, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("their own")));
  o.motion_model_out.clear();
  o.resume = true;
  EXPECT_THAT([&] { Track(good, out, o); },
              ::testing::ThrowsMessage<InputError>(HasSubstr("cannot be resumed")));
}

// The self-trained motion model (Alg. 6.1) for several people: each learns a graph of their own
// motion, saved in their folder. A second run that starts from one person's graph predicts most
// of that person's frames from it (the same walk again) and needs fewer evaluations; every
// person stays on their own truth.
TEST(SceneTracker, EveryPersonLearnsAndUsesAMotionGraph) {
  const io::Capture capture = io::ReadCapture(TwoPeople());
  const fs::path first_out = testing::ScratchDir("scene_motion_first");
  TrackOptions first = Small();
  first.motion_model = (first_out / "none.umg").string();  // no file: start empty
  const TrackSummary learned = Track(capture, first_out, first);
  EXPECT_TRUE(learned.motion_model);
  EXPECT_EQ(learned.known_frames + learned.no_motion_frames + learned.unknown_frames, 2 * 14);
  for (const char* person : {"person1", "person2"}) {
    EXPECT_TRUE(fs::exists(first_out / person / "motion_graph.umg")) << person;
    EXPECT_THAT(ReadWholeFile(first_out / person / "stats.csv"), HasSubstr(",motion_case\n"));
  }
  // Again, both people starting from person1's graph: person1 retraces its walk, and most of
  // its frames are predicted.
  const fs::path again_out = testing::ScratchDir("scene_motion_again");
  TrackOptions again = Small();
  again.motion_model = (first_out / "person1" / "motion_graph.umg").string();
  const TrackSummary s = Track(capture, again_out, again);
  std::istringstream stats(ReadWholeFile(again_out / "person1" / "stats.csv"));
  int known = 0;
  for (std::string row; std::getline(stats, row);) known += row.ends_with(",known");
  EXPECT_GT(known, 7);
  EXPECT_LT(s.evaluations, learned.evaluations);
  // Fewer particles on the predicted frames, and still each estimate keeps its identity: in
  // every frame it lies closer to its own person than to the other.
  auto errors = [&](const std::string& estimate, const std::string& truth) {
    return eval::CompareJointTracks(
               io::ReadJointTrack(TwoPeople() / "groundtruth" / truth / "joints.csv"),
               io::ReadJointTrack(again_out / estimate / "joints.csv"))
        .frames;
  };
  for (const auto& [person, other] :
       {std::pair{"person1", "person2"}, std::pair{"person2", "person1"}}) {
    const auto own = errors(person, person), others = errors(person, other);
    ASSERT_EQ(own.size(), 14u);
    for (size_t f = 0; f < own.size(); ++f)
      EXPECT_LT(own[f].mean_mm, others[f].mean_mm) << person << " frame " << f;
  }
}

// The two people in colour (realistic images, segmented against a short background clip), 12
// frames: the colour models are learned at frame 0 and refined at frame 10.
const fs::path& TwoPeopleInColour() {
  static const fs::path dir = SimulateTwoPeople("scene_two_people_colour",
                                                camera::ImageSize{192, 144}, 12, 5, "realistic", 8);
  return dir;
}

TrackOptions SmallInColour() {
  TrackOptions o;
  o.budget = 600;
  o.seed = 11;
  return o;
}

// stats.csv without its wall-time column (the third), which no two runs share.
std::string StatsWithoutSeconds(const fs::path& p) {
  std::istringstream in(ReadWholeFile(p));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    const size_t a = line.find(',', line.find(',') + 1), b = line.find(',', a + 1);
    out += line.substr(0, a) + line.substr(b) + "\n";
  }
  return out;
}

// The last `n` bytes of a file.
std::string Tail(const fs::path& p, size_t n) {
  const std::string bytes = ReadWholeFile(p);
  return bytes.substr(bytes.size() - n);
}

// The line of frame `frame` of a per-frame CSV (with its newline).
std::string RowOf(const fs::path& p, int frame) {
  std::istringstream in(ReadWholeFile(p));
  const std::string key = std::to_string(frame) + ",";
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key, 0) == 0) return line + "\n";
  return "";
}

struct Interrupted {};

// Tracks the colour capture with `o` in one go, and again interrupted twice: after frame 4 (a
// kill after the frame's commit point) and, on the first resume, in frame 11 after the first
// person's rows were written but before the checkpoint (a kill between the two people), then
// resumed to the end. The second resume replays the colour refinement of frame 10, the first
// only that of frame 0. Every output of every person equals the uninterrupted run's.
void ExpectInterruptedRunsEqualTheWholeRun(const TrackOptions& o, const std::string& name) {
  const io::Capture capture = io::ReadCapture(TwoPeopleInColour());
  const fs::path whole = testing::ScratchDir(name + "_whole");
  Track(capture, whole, o);
  const fs::path parts = testing::ScratchDir(name + "_parts");
  EXPECT_THROW(Track(capture, parts, o,
                     [&](const FrameReport& r) {
                       if (r.frame == 4) throw Interrupted{};
                     }),
               Interrupted);
  EXPECT_FALSE(fs::exists(parts / "person1" / "motion.json"));  // as after a kill
  TrackOptions resume = o;
  resume.resume = true;
  EXPECT_THROW(Track(capture, parts, resume,
                     [&](const FrameReport& r) {
                       if (r.frame == 10) throw Interrupted{};
                     }),
               Interrupted);
  // Frame 11 of person1 written, of person2 torn, and the checkpoint not yet: what a kill between
  // the two people leaves (person1's rows taken from the whole run, byte for byte).
  const fs::path p1 = parts / "person1", p2 = parts / "person2";
  const size_t record = (fs::file_size(whole / "person1" / "estimates.bin") - 12) / 12;
  {
    std::ofstream(p1 / "joints.csv", std::ios::app) << RowOf(whole / "person1" / "joints.csv", 11);
    std::ofstream(p1 / "stats.csv", std::ios::app) << RowOf(whole / "person1" / "stats.csv", 11);
    std::ofstream(p1 / "estimates.bin", std::ios::app | std::ios::binary)
        << Tail(whole / "person1" / "estimates.bin", record);
    std::ofstream(p2 / "joints.csv", std::ios::app) << "11,0.44";
    std::ofstream(p2 / "estimates.bin", std::ios::app | std::ios::binary)
        << Tail(whole / "person2" / "estimates.bin", record).substr(0, 9);
  }
  ASSERT_EQ(fs::file_size(p1 / "estimates.bin"),
            fs::file_size(whole / "person1" / "estimates.bin"));
  const TrackSummary s = Track(capture, parts, resume);
  EXPECT_EQ(s.resumed_frames, 11);
  EXPECT_EQ(s.frames, 12);
  for (const char* person : {"person1", "person2"}) {
    for (const char* f :
         {"joints.csv", "estimates.bin", "motion.json", "motion.bvh", "motion.trc", "run.json"})
      // (EXPECT_TRUE: binary files would print as pages of escapes.)
      EXPECT_TRUE(ReadWholeFile(whole / person / f) == ReadWholeFile(parts / person / f))
          << person << "/" << f << " differs";
    EXPECT_EQ(StatsWithoutSeconds(whole / person / "stats.csv"),
              StatsWithoutSeconds(parts / person / "stats.csv"))
        << person;
    EXPECT_FALSE(fs::exists(parts / person / "checkpoint.bin")) << person;
  }
  EXPECT_TRUE(ReadWholeFile(whole / "checkpoint.bin") == ReadWholeFile(parts / "checkpoint.bin"))
      << "checkpoint.bin differs";
}

TEST(SceneTracker, ResumedRunsEqualTheUninterruptedRunWithColourModels) {
  // Two people with colour images: each is told from the other by its learned colours.
  ExpectInterruptedRunsEqualTheWholeRun(SmallInColour(), "scene_resume");
}

TEST(SceneTracker, ResumedRunsEqualTheUninterruptedRunWithLayersAndAppearance) {
  TrackOptions o = SmallInColour();
  o.layers = true;
  o.appearance = true;
  ExpectInterruptedRunsEqualTheWholeRun(o, "scene_resume_layers");
}

TEST(SceneTrackerBadArg, ResumeRefusesAnotherSubjectListOrAMissingFolder) {
  const io::Capture capture = io::ReadCapture(TwoPeople());
  TrackOptions o = Small();
  o.frames = 2;
  o.budget = 300;
  const fs::path out = testing::ScratchDir("scene_resume_bad");
  Track(capture, out, o);
  TrackOptions resume = o;
  resume.resume = true;
  // The same people in another order: another run (each person's seed and the order of the
  // estimation differ).
  resume.subjects = {"person2", "person1"};
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, out, resume); }),
              ::testing::AllOf(HasSubstr((out / "checkpoint.bin").string()),
                               HasSubstr("holds the subjects person1, person2, this run tracks "
                                         "person2, person1")));
  // One of them only (a one-person run, outside the scene tracker): its checkpoint says so.
  resume.subjects = {"person1"};
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, out, resume); }),
              ::testing::AllOf(HasSubstr((out / "checkpoint.bin").string()),
                               HasSubstr("the checkpoint of a scene run")));
  // Another setting of one person's run.json, named by key.
  resume.subjects = {};
  nlohmann::json settings = io::ReadRunSettings(out / "person2" / "run.json");
  settings["budget"] = 301;
  io::WriteRunSettings(out / "person2" / "run.json", settings);
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, out, resume); }),
              ::testing::AllOf(HasSubstr((out / "person2" / "run.json").string() + ", key budget"),
                               HasSubstr("cannot resume")));
  // A person's folder gone.
  fs::remove_all(out / "person2");
  EXPECT_THAT(testing::InputErrorOf([&] { Track(capture, out, resume); }),
              ::testing::AllOf(HasSubstr((out / "person2" / "run.json").string()),
                               HasSubstr("folder of subject person2 is gone")));
  // Nothing of person1's was touched by the refusals.
  EXPECT_EQ(io::ReadJointTrack(out / "person1" / "joints.csv").num_frames(), 2);
}

TEST(SceneTracker, ResumeWithoutACheckpointStartsAfresh) {
  const io::Capture capture = io::ReadCapture(TwoPeople());
  TrackOptions o = Small();
  o.frames = 1;
  o.budget = 300;
  o.resume = true;
  const fs::path out = testing::ScratchDir("scene_resume_fresh");
  EXPECT_EQ(Track(capture, out, o).resumed_frames, 0);
  EXPECT_EQ(io::ReadJointTrack(out / "person2" / "joints.csv").num_frames(), 1);
  // And a finished run resumes to the same files.
  const std::string joints = ReadWholeFile(out / "person2" / "joints.csv");
  EXPECT_EQ(Track(capture, out, o).resumed_frames, 1);
  EXPECT_EQ(ReadWholeFile(out / "person2" / "joints.csv"), joints);
}

}  // namespace
}  // namespace umbra::track::scene_tracker_test
