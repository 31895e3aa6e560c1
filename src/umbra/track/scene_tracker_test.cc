#include "umbra/track/scene_tracker.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/eval/joint_error.h"
#include "umbra/io/joint_track.h"
#include "umbra/sim/studio.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/error.h"

namespace umbra::track {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Two people walking against each other 0.7 m apart, passing at mid-clip (clean silhouettes:
// they merge into one blob in the cameras looking along the gap).
const fs::path& TwoPeople() {
  static const fs::path dir = [] {
    const fs::path d = testing::ScratchDir("scene_two_people");
    sim::StudioOptions o;
    o.motion = "builtin:walk-line";
    o.rig = "thesis-low3";
    o.resolution = camera::ImageSize{256, 192};
    o.frames = 14;
    o.seed = 4;
    o.people = 2;
    o.background_frames = 0;
    sim::Simulate(o, d);
    return d;
  }();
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
  o = Small();
  o.resume = true;
  EXPECT_THROW(Track(good, out, o), InputError);
  EXPECT_FALSE(fs::exists(out / "person1" / "joints.csv"));  // nothing was started
}

}  // namespace
}  // namespace umbra::track
