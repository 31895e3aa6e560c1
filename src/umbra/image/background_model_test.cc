#include "umbra/image/background_model.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <vector>

#include "umbra/util/error.h"

namespace umbra::image {
namespace {

constexpr int kWidth = 320, kHeight = 240;
constexpr double kNoise = 3.0;

// A synthetic studio: a textured background, a coloured disc, a cast shadow beside it.
struct Scene {
  cv::Mat background;  // CV_32FC3, the empty scene
  cv::Mat disc;        // CV_8UC1, 255 inside the disc
  cv::Mat shadow;      // CV_8UC1, 255 in the shadow (outside the disc)

  Scene() {
    cv::RNG rng(7);
    background.create(kHeight, kWidth, CV_32FC3);
    rng.fill(background, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(200));
    disc = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::circle(disc, {140, 120}, 50, cv::Scalar(255), cv::FILLED);
    shadow = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
    cv::ellipse(shadow, {230, 160}, {60, 30}, 20, 0, 360, cv::Scalar(255), cv::FILLED);
    shadow.setTo(0, disc);
  }

  // One camera frame: gain, object and shadow (when `with_object`), noise sigma 3.
  cv::Mat Frame(cv::RNG& rng, double gain, bool with_object) const {
    cv::Mat img = background.clone();
    if (with_object) {
      img.setTo(cv::Scalar(20, 230, 40), disc);
      cv::Mat darker = img * 0.6;
      darker.copyTo(img, shadow);
    }
    img *= gain;
    cv::Mat noise(img.size(), CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(kNoise));
    img += noise;
    cv::Mat out;
    img.convertTo(out, CV_8UC3);
    return out;
  }

  BackgroundModel Trained(int frames = 25) const {
    cv::RNG rng(11);
    std::vector<cv::Mat> clip;
    for (int i = 0; i < frames; ++i) clip.push_back(Frame(rng, 1.0, false));
    BackgroundModel model;
    model.Train(clip);
    return model;
  }
};

TEST(BackgroundModel, RecoversObjectIgnoresShadowAndGain) {
  const Scene scene;
  const BackgroundModel model = scene.Trained();
  cv::RNG rng(12);
  BackgroundModel::SegmentStats stats;
  const Mask fg = model.Segment(scene.Frame(rng, 1.03, true), &stats);
  const Mask disc = Mask::FromMat(scene.disc);
  const Mask shadow = Mask::FromMat(scene.shadow);
  const Mask rest = Diff(Not(disc), shadow);

  const double iou = static_cast<double>(CountAnd(fg, disc)) / Or(fg, disc).Count();
  EXPECT_GT(iou, 0.9);
  EXPECT_LT(static_cast<double>(CountAnd(fg, shadow)) / shadow.Count(), 0.01);
  EXPECT_LT(static_cast<double>(CountAnd(fg, rest)) / rest.Count(), 0.005);
  EXPECT_NEAR(stats.gain, 1.03, 0.01);
  EXPECT_GT(stats.shadow_pixels, shadow.Count() / 2);
}

TEST(BackgroundModel, WithoutGainCompensationTheDriftLeaks) {
  // A 10 % gain: compensation keeps the background clean, its absence not.
  const Scene scene;
  BackgroundModel::Options no_gain;
  no_gain.compensate_gain = false;
  cv::RNG train_rng(11);
  std::vector<cv::Mat> clip;
  for (int i = 0; i < 25; ++i) clip.push_back(scene.Frame(train_rng, 1.0, false));
  BackgroundModel with, without(no_gain);
  with.Train(clip);
  without.Train(clip);
  cv::RNG rng(13);
  const cv::Mat frame = scene.Frame(rng, 1.10, true);
  const Mask rest = Diff(Not(Mask::FromMat(scene.disc)), Mask::FromMat(scene.shadow));
  const double leak_with = static_cast<double>(CountAnd(with.Segment(frame), rest)) / rest.Count();
  const double leak_without =
      static_cast<double>(CountAnd(without.Segment(frame), rest)) / rest.Count();
  EXPECT_LT(leak_with, 0.005);
  EXPECT_GT(leak_without, 10 * leak_with + 0.01);
}

TEST(BackgroundModel, EmptySceneGivesEmptyMask) {
  const Scene scene;
  const BackgroundModel model = scene.Trained();
  cv::RNG rng(14);
  EXPECT_TRUE(model.Segment(scene.Frame(rng, 0.98, false)).None());
}

TEST(BackgroundModel, SpreadIsRobustAndFloored) {
  const Scene scene;
  const BackgroundModel model = scene.Trained();
  const cv::Scalar mean_spread = cv::mean(model.spread());
  for (int c = 0; c < 3; ++c) {
    EXPECT_GE(mean_spread[c], 3.0);         // the floor
    EXPECT_LT(mean_spread[c], kNoise + 1);  // MAD * 1.4826 ~ sigma
  }
  cv::Mat diff;
  cv::absdiff(model.median(), scene.background, diff);
  EXPECT_LT(cv::mean(diff)[0], 1.5);
}

TEST(BackgroundModel, RefusesBadInput) {
  BackgroundModel model;
  EXPECT_THROW(model.Train({}), InputError);
  try {
    model.Train({});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("background"), std::string::npos) << e.what();
  }
  const cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar::all(100));
  EXPECT_THROW(model.Segment(frame), InputError);  // not trained
  EXPECT_THROW(model.Train({frame, cv::Mat(kHeight, kWidth + 1, CV_8UC3)}), InputError);
  EXPECT_THROW(model.Train({cv::Mat(kHeight, kWidth, CV_8UC1)}), InputError);
  model.Train({frame});
  EXPECT_THROW(model.Segment(cv::Mat(kHeight / 2, kWidth, CV_8UC3, cv::Scalar::all(100))),
               InputError);
  try {
    model.Segment(cv::Mat(kHeight, kWidth, CV_8UC1), nullptr, "background of cam2");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CV_8UC3"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(model.Segment(frame).None());
}

}  // namespace
}  // namespace umbra::image
