#include "umbra/image/segmenter.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

namespace umbra::image::segmenter_test {
namespace {

constexpr int kWidth = 320, kHeight = 240;

// A textured empty scene, a coloured disc walking across it with a cast shadow beside it.
struct Scene {
  cv::Mat background;  // CV_32FC3

  Scene() {
    cv::RNG rng(7);
    background.create(kHeight, kWidth, CV_32FC3);
    rng.fill(background, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(200));
    cv::GaussianBlur(background, background, {0, 0}, 1.5);  // texture, not salt
  }
  cv::Mat Disc(int frame) const {
    cv::Mat m = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::circle(m, {80 + 3 * frame, 110}, 45, cv::Scalar(255), cv::FILLED);
    return m;
  }
  cv::Mat Shadow(int frame) const {
    cv::Mat m = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::ellipse(m, {120 + 3 * frame, 185}, {60, 25}, 0, 0, 360, cv::Scalar(255), cv::FILLED);
    m.setTo(0, Disc(frame));
    return m;
  }
  cv::Mat Frame(int frame, cv::RNG& rng, bool with_object = true) const {
    cv::Mat img = background.clone();
    if (with_object) {
      cv::Mat darker = img * 0.6;
      darker.copyTo(img, Shadow(frame));
      img.setTo(cv::Scalar(20, 230, 40), Disc(frame));
    }
    cv::Mat noise(img.size(), CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(3.0));
    cv::Mat out;
    cv::Mat(img + noise).convertTo(out, CV_8UC3);
    return out;
  }
  std::vector<cv::Mat> Clip(int frames = 30) const {
    cv::RNG rng(11);
    std::vector<cv::Mat> clip;
    for (int i = 0; i < frames; ++i) clip.push_back(Frame(0, rng, false));
    return clip;
  }
};

double Iou(const Mask& a, const Mask& b) {
  return static_cast<double>(CountAnd(a, b)) / static_cast<double>(Or(a, b).Count());
}

class EveryMethod : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryMethod, FindsTheDiscNotItsShadow) {
  const Scene scene;
  auto segmenter = MakeSegmenter(GetParam());
  EXPECT_EQ(segmenter->name(), GetParam());
  segmenter->Train(scene.Clip());
  cv::RNG rng(12);
  for (int f = 0; f < 20; ++f) {
    SCOPED_TRACE(f);
    const Mask fg = segmenter->Segment(scene.Frame(f, rng), f);
    const Mask disc = Mask::FromMat(scene.Disc(f));
    const Mask shadow = Mask::FromMat(scene.Shadow(f));
    // The disc differs from every background colour by far more than any threshold: only its
    // rim (JPEG-free here) can be lost to the opening/closing.
    EXPECT_GT(Iou(fg, disc), 0.95);
    // A shadow at 0.6 of the brightness (within every method's shadow range, >= 0.45).
    EXPECT_LT(static_cast<double>(CountAnd(fg, shadow)) / shadow.Count(), 0.05);
  }
}

TEST_P(EveryMethod, TheSameFramesInTheSameOrderGiveTheSameMasks) {
  const Scene scene;
  auto a = MakeSegmenter(GetParam());
  auto b = MakeSegmenter(GetParam());
  a->Train(scene.Clip());
  b->Train(scene.Clip());
  cv::RNG rng(13);
  std::vector<cv::Mat> frames;
  for (int f = 0; f < 15; ++f) frames.push_back(scene.Frame(f, rng));
  std::vector<Mask> first;
  for (int f = 0; f < 15; ++f) {
    first.push_back(a->Segment(frames[f], f));
    ASSERT_EQ(first.back(), b->Segment(frames[f], f)) << "frame " << f;
  }
  // Trained again, the replay gives the same masks.
  a->Train(scene.Clip());
  for (int f = 0; f < 15; ++f) ASSERT_EQ(a->Segment(frames[f], f), first[f]) << "frame " << f;
}

TEST_P(EveryMethod, WithoutUpdateAMaskDependsOnItsFrameAlone) {
  const Scene scene;
  SegmenterOptions o;
  o.update = false;
  auto a = MakeSegmenter(GetParam(), o);
  EXPECT_FALSE(a->stateful());
  a->Train(scene.Clip());
  cv::RNG rng(14);
  const cv::Mat frame = scene.Frame(5, rng);
  const Mask once = a->Segment(frame, 5);
  for (int f = 0; f < 5; ++f) a->Segment(scene.Frame(f, rng), f);
  if (std::string(GetParam()) == "knn") {
    // KNN cannot stop learning altogether (its rate sets update periods through log(1 - rate));
    // at 1e-7 a few samples still change.
    EXPECT_GT(Iou(a->Segment(frame, 5), once), 0.99);
  } else {
    EXPECT_EQ(a->Segment(frame, 5), once);
  }
}

INSTANTIATE_TEST_SUITE_P(Segmenter, EveryMethod,
                         ::testing::Values("codebook", "median", "mog2", "knn"));

TEST(Segmenter, StatefulMethodsAreTheUpdatingOnes) {
  EXPECT_TRUE(MakeSegmenter("codebook")->stateful());
  EXPECT_FALSE(MakeSegmenter("median")->stateful());
  EXPECT_TRUE(MakeSegmenter("mog2")->stateful());
  EXPECT_TRUE(MakeSegmenter("knn")->stateful());
}

TEST(Segmenter, TheCleanUpRemovesSpecksAndFillsPinholes) {
  Mask raw(100, 80);
  for (int y = 20; y < 60; ++y) raw.Fill(y, 20, 70);  // a 50 x 40 blob ...
  Mask hole(100, 80);
  hole.Fill(40, 45, 46);  // ... with a one-pixel hole
  raw = Diff(raw, hole);
  raw.Fill(5, 90, 91);  // and a speck
  SegmenterOptions o;
  o.min_area_fraction = 0.01;  // 80 pixels
  const Mask clean = CleanForeground(raw, o);
  EXPECT_TRUE(clean.Get(45, 40));
  EXPECT_FALSE(clean.Get(90, 5));
  EXPECT_EQ(clean.Count(), 50 * 40);
}

}  // namespace
}  // namespace umbra::image::segmenter_test
