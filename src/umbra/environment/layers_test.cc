#include "umbra/environment/layers.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/observe/appearance.h"
#include "umbra/observe/silhouette_error.h"

namespace umbra::environment {
namespace {

image::Mask Rect(int w, int h, int x0, int y0, int x1, int y1) {
  image::Mask m(w, h);
  for (int y = y0; y < y1; ++y) m.Fill(y, x0, x1);
  return m;
}

TEST(PolygonMask, FillsPixelCentresInside) {
  const image::Mask m = PolygonMask({{{1.5, 1.5}, {5.5, 1.5}, {5.5, 4.5}, {1.5, 4.5}}}, 8, 6, "t");
  EXPECT_EQ(m, Rect(8, 6, 2, 2, 6, 5));
}

// Eq. 5.5-5.9 on hand-made masks: a 20x10 image, a table hiding columns 10-19 of rows 5-9, the
// person (human-looking) in columns 2-13 of rows 0-9, a door (not human-looking) in columns
// 16-19 of rows 0-4.
TEST(ApplyLayers, Eq55To59OnHandMadeMasks) {
  const int w = 20, h = 10;
  const image::Mask person = Rect(w, h, 2, 0, 14, 10);
  const image::Mask door = Rect(w, h, 16, 0, 20, 5);
  // The table is background: the segmentation sees the person only above the table and left.
  const image::Mask table = Rect(w, h, 10, 5, 20, 10);
  const image::Mask foreground = image::Or(image::Diff(person, table), door);
  const image::Mask blocking = image::Not(table);  // I_B
  const image::Mask human = person;                // I_H: what looks like the person
  const Layers l = ApplyLayers(foreground, blocking, human);
  // Eq. 5.7: the door is not foreground any more, the visible person is.
  EXPECT_EQ(l.foreground, image::Diff(person, table));
  EXPECT_EQ(l.removed, door);
  // Eq. 5.8-5.9: the door and the table are blocked, everything else is processed, the person's
  // pixels above the table included.
  EXPECT_EQ(l.Blocked(), image::Or(door, image::Diff(table, l.foreground)));
  EXPECT_FALSE(l.Blocked().Get(12, 2));  // the person's arm above the table
  EXPECT_TRUE(l.Blocked().Get(12, 7));   // behind the table
  EXPECT_TRUE(l.Blocked().Get(17, 2));   // the door
  EXPECT_FALSE(l.Blocked().Get(0, 0));   // empty background stays processed
  // Human-looking foreground in front of the table is never blocked (Eq. 5.9).
  const image::Mask arm = Rect(w, h, 10, 6, 13, 8);
  const Layers over = ApplyLayers(image::Or(foreground, arm), blocking, image::Or(human, arm));
  EXPECT_EQ(image::CountAnd(over.Blocked(), arm), 0);
}

TEST(ApplyLayers, NonHumanDoorIsRemovedFromTheForegroundByColour) {
  // A frame of a white-ish door beside a person in a blue shirt and brown trousers; the person's
  // colours are learned into a triangle model, the door's never.
  const int w = 60, h = 40;
  cv::Mat image(h, w, CV_8UC3, cv::Scalar(60, 120, 60));            // green background
  image(cv::Rect(5, 0, 15, 20)).setTo(cv::Scalar(180, 60, 30));     // shirt (BGR)
  image(cv::Rect(5, 20, 15, 20)).setTo(cv::Scalar(30, 50, 100));    // trousers
  image(cv::Rect(35, 0, 20, 40)).setTo(cv::Scalar(215, 225, 230));  // door
  observe::TriangleColours colours;
  for (int i = 0; i < 10; ++i) {
    colours.AddSample(0, observe::BinsOfBgr({180, 60, 30}));
    colours.AddSample(1, observe::BinsOfBgr({30, 50, 100}));
  }
  const observe::ColourLut lut;
  const image::Mask human = HumanMask(observe::VoxelImage(image), colours.HumanLookup(lut));
  const image::Mask person = Rect(w, h, 5, 0, 20, 40), door = Rect(w, h, 35, 0, 55, 40);
  EXPECT_EQ(image::CountAnd(human, person), person.Count());
  EXPECT_EQ(image::CountAnd(human, door), 0);
  const Layers l = ApplyLayers(image::Or(person, door), image::Mask(), human);
  EXPECT_EQ(l.foreground, person);
  EXPECT_EQ(l.removed, door);
  EXPECT_EQ(image::CountAnd(l.Blocked(), door), door.Count());
}

TEST(ApplyLayers, SmallUnknownSpecksStayForeground) {
  const image::Mask fg = Rect(30, 30, 0, 0, 20, 20);
  image::Mask human = Rect(30, 30, 0, 0, 20, 20);
  human = image::Diff(human, Rect(30, 30, 5, 5, 7, 7));  // 4 pixels of the person unknown
  const Layers keep = ApplyLayers(fg, image::Mask(), human, {.min_removed_area = 10});
  EXPECT_EQ(keep.foreground, fg);
  const Layers drop = ApplyLayers(fg, image::Mask(), human);
  EXPECT_EQ(drop.removed.Count(), 4);
}

// Two people seen by one camera, the second nearer: where it covers the first, the first's
// shape error must not count those pixels.
TEST(PersonOcclusion, HiddenPersonIsNotPenalisedWhereTheOtherCoversIt) {
  const body::BodyModel model;
  const body::ParameterSet& set = body::ParameterSet::Get("tracking");
  const camera::Rig rig(std::vector<camera::Camera>{
      camera::Camera::LookAt("c", 320, 240, 330.0, {4500, 0, 1200}, {0, 0, 950}, {0, 0, 1})});
  body::PoseAngles far_angles, near_angles;
  far_angles.root_translation = {0, 0, 1000};
  near_angles.root_translation = {1500, 250, 1000};  // nearer the camera, half in front
  const Eigen::VectorXd far = set.FromAngles(far_angles), near = set.FromAngles(near_angles);
  observe::SilhouetteError shape(model, set, rig, 0.0f);
  const image::Mask far_sil = image::Mask::FromSpans(shape.Render(far, 0));
  const image::Mask near_sil = image::Mask::FromSpans(shape.Render(near, 0));
  ASSERT_GT(image::CountAnd(far_sil, near_sil), 500);  // they do overlap
  // What the camera sees: the union; the far person is hidden behind the near one.
  const image::Mask seen = image::Or(far_sil, near_sil);
  auto error = [&](const std::vector<image::Mask>& blocked) {
    shape.SetFrame({seen}, blocked);
    auto s = shape.NewScratch();
    return shape.Error(far, body::PartMask().set(), *s);
  };
  // Without occlusion reasoning the far person's true pose pays for every pixel of the near one.
  EXPECT_GE(error({}), image::Diff(near_sil, far_sil).Count());
  // With the near person's model as an occluder, the true pose costs nothing.
  const image::Mask block = PersonOcclusion(near_sil, /*other_in_front=*/true, image::Mask(), 0);
  EXPECT_EQ(error({block}), 0);
  // Seen from behind, a person is only blocked where it does not look like the one in front.
  const image::Mask behind = PersonOcclusion(far_sil, /*other_in_front=*/false, near_sil, 0);
  EXPECT_EQ(behind, image::Diff(far_sil, near_sil));
}

}  // namespace
}  // namespace umbra::environment
