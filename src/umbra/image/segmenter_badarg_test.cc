// Bad input to the segmenters: unknown methods, frames of the wrong size or type, no training
// frames, options out of range, frames out of order for the stateful methods.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/image/segmenter.h"
#include "umbra/testing/shared_data.h"

namespace umbra::image {
namespace {

using ::testing::HasSubstr;
using umbra::testing::InputErrorOf;

std::vector<cv::Mat> Clip(int w = 64, int h = 48) {
  std::vector<cv::Mat> clip;
  for (int i = 0; i < 5; ++i) clip.push_back(cv::Mat(h, w, CV_8UC3, cv::Scalar(90, 100, 110)));
  return clip;
}

TEST(SegmenterBadArg, UnknownMethodNamesTheOptionAndTheChoices) {
  const std::string msg = InputErrorOf([] { MakeSegmenter("grabcut", {}, "--segmentation"); });
  EXPECT_THAT(msg, HasSubstr("--segmentation"));
  EXPECT_THAT(msg, HasSubstr("'grabcut'"));
  EXPECT_THAT(msg, HasSubstr("codebook|median|mog2|knn"));
  EXPECT_THAT(InputErrorOf([] { CheckSegmentationMethod("", "--method"); }), HasSubstr("--method"));
}

TEST(SegmenterBadArg, OptionsOutOfRange) {
  SegmenterOptions o;
  o.fps = 0;
  EXPECT_THAT(InputErrorOf([&] { MakeSegmenter("codebook", o); }), HasSubstr("fps"));
  o = {};
  o.open_radius = -1;
  EXPECT_THAT(InputErrorOf([&] { MakeSegmenter("median", o); }), HasSubstr("open_radius"));
  o = {};
  o.codebook.alpha = 1.2;
  EXPECT_THAT(InputErrorOf([&] { MakeSegmenter("codebook", o); }), HasSubstr("alpha"));
  o = {};
  o.codebook.max_codewords = 1;
  EXPECT_THAT(InputErrorOf([&] { MakeSegmenter("codebook", o); }), HasSubstr("max_codewords"));
  o = {};
  o.absorb_seconds = -1;
  EXPECT_THAT(InputErrorOf([&] { MakeSegmenter("mog2", o); }), HasSubstr("absorb_seconds"));
}

class BadFrames : public ::testing::TestWithParam<const char*> {};

TEST_P(BadFrames, TrainingWithoutFrames) {
  auto s = MakeSegmenter(GetParam());
  EXPECT_THAT(InputErrorOf([&] { s->Train({}, "cam1/background.avi"); }),
              HasSubstr("cam1/background.avi: expected at least one empty-scene frame"));
}

TEST_P(BadFrames, TrainingFramesOfMixedSizeOrType) {
  auto s = MakeSegmenter(GetParam());
  auto clip = Clip();
  clip[3] = cv::Mat(48, 60, CV_8UC3, cv::Scalar::all(0));
  EXPECT_THAT(InputErrorOf([&] { s->Train(clip, "bg"); }), HasSubstr("bg, frame 3: is 60x48"));
  clip = Clip();
  clip[2] = cv::Mat(48, 64, CV_8UC1, cv::Scalar::all(0));
  EXPECT_THAT(InputErrorOf([&] { s->Train(clip, "bg"); }), HasSubstr("CV_8UC1"));
}

TEST_P(BadFrames, SegmentingBeforeTrainingOrAFrameOfAnotherSizeOrType) {
  auto s = MakeSegmenter(GetParam());
  const cv::Mat good(48, 64, CV_8UC3, cv::Scalar(90, 100, 110));
  EXPECT_THAT(InputErrorOf([&] { s->Segment(good, 0, "cam2 frame 0"); }),
              HasSubstr("before training"));
  s->Train(Clip(), "bg");
  EXPECT_THAT(InputErrorOf([&] { s->Segment(cv::Mat(48, 65, CV_8UC3), 0, "cam2 frame 0"); }),
              HasSubstr("is 65x48 CV_8UC3; expected BGR 64x48 CV_8UC3"));
  EXPECT_THAT(InputErrorOf([&] { s->Segment(cv::Mat(48, 64, CV_32FC3), 0, "cam2 frame 0"); }),
              HasSubstr("CV_32FC3"));
  EXPECT_THAT(InputErrorOf([&] { s->Segment(cv::Mat(), 0, "cam2 frame 0"); }),
              HasSubstr("expected BGR 64x48"));
}

TEST_P(BadFrames, StatefulMethodsRefuseFramesOutOfOrder) {
  auto s = MakeSegmenter(GetParam());
  s->Train(Clip(), "bg");
  const cv::Mat good(48, 64, CV_8UC3, cv::Scalar(90, 100, 110));
  s->Segment(good, 7);
  if (s->stateful()) {
    EXPECT_THAT(InputErrorOf([&] { s->Segment(good, 7, "cam1"); }),
                HasSubstr("needs increasing frame numbers, got 7 after 7"));
    EXPECT_THAT(InputErrorOf([&] { s->Segment(good, 3, "cam1"); }), HasSubstr("got 3 after 7"));
  } else {
    EXPECT_NO_THROW(s->Segment(good, 3));
  }
}

INSTANTIATE_TEST_SUITE_P(Segmenter, BadFrames,
                         ::testing::Values("codebook", "median", "mog2", "knn"));

}  // namespace
}  // namespace umbra::image
