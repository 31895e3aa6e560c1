#include "umbra/image/codebook_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "umbra/image/segmenter.h"

namespace umbra::image::codebook_model_test {
namespace {

constexpr int kWidth = 240, kHeight = 180;

// A textured empty scene: every pixel its own colour, channels in [60, high] so that noise of a
// few grey levels never clips.
cv::Mat Texture(uint64_t seed, double high = 200) {
  cv::Mat t(kHeight, kWidth, CV_32FC3);
  cv::RNG rng(seed);
  rng.fill(t, cv::RNG::UNIFORM, cv::Scalar::all(60), cv::Scalar::all(high));
  return t;
}

cv::Mat WithNoise(const cv::Mat& scene, double sigma, cv::RNG& rng) {
  cv::Mat noise(scene.size(), CV_32FC3);
  rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(sigma));
  cv::Mat out;
  cv::Mat(scene + noise).convertTo(out, CV_8UC3);
  return out;
}

std::vector<cv::Mat> Clip(const cv::Mat& scene, int frames, double sigma, uint64_t seed) {
  cv::RNG rng(seed);
  std::vector<cv::Mat> clip;
  for (int i = 0; i < frames; ++i) clip.push_back(WithNoise(scene, sigma, rng));
  return clip;
}

Mask Region(const cv::Rect& r) {
  cv::Mat m = cv::Mat::zeros(kHeight, kWidth, CV_8UC1);
  m(r).setTo(255);
  return Mask::FromMat(m);
}

// Kim et al.'s per-pixel model without the layered update and without this implementation's
// additions (neighbour matching, the colour bound scaled for darker samples): the maths of one
// pixel as the paper has it. eps = 12, beta = 1.2 (Kim: 1.1..1.5).
CodebookModel::Options PerPixel() {
  CodebookModel::Options o;
  o.layered = false;
  o.neighbours = false;
  o.scale_darker = false;
  o.epsilon_detect = 12;
  o.beta = 1.2;
  return o;
}

// The colour distortion of a background sample is the part of the noise orthogonal to v: two
// Gaussian components, so Rayleigh distributed, and it exceeds eps with probability
// exp(-eps^2 / (2 s^2)). s^2 = sigma^2 (1 + 1/30) + 1/12: the sample's noise, the codeword mean's
// (30 training frames) and the rounding to 8 bits.
double ColourTail(double eps, double sigma, int training_frames = 30) {
  const double s_sq = sigma * sigma * (1.0 + 1.0 / training_frames) + 1.0 / 12.0;
  return std::exp(-eps * eps / (2 * s_sq));
}

TEST(CodebookModel, NoisyStaticBackgroundFollowsTheColourDistortionTail) {
  // The brightness test (I_hi = 1.2 I_max >= |x| + 5 sigma for |x| >= 104 here) adds next to
  // nothing, so the false foreground rate is the colour tail: e^-5.3 = 0.5 % at sigma = 3 (4300
  // of the 864000 samples), e^-4.3 = 1.3 % at sigma = 4.
  const cv::Mat scene = Texture(1);
  for (const double sigma : {3.0, 4.0}) {
    SCOPED_TRACE(sigma);
    CodebookModel model(PerPixel());
    model.Train(Clip(scene, 30, sigma, 2));
    CodebookModel::Options o = PerPixel();
    o.neighbours = true;
    CodebookModel with_neighbours(o);
    with_neighbours.Train(Clip(scene, 30, sigma, 2));
    cv::RNG rng(3);
    int64_t foreground = 0, foreground_nb = 0, samples = 0;
    for (int f = 0; f < 20; ++f) {
      const cv::Mat frame = WithNoise(scene, sigma, rng);
      foreground += model.Segment(frame, f).Count();
      foreground_nb += with_neighbours.Segment(frame, f).Count();
      samples += int64_t{kWidth} * kHeight;
    }
    const double tail = ColourTail(model.options().epsilon_detect, sigma);
    const double rate = static_cast<double>(foreground) / samples;
    EXPECT_GT(rate, 0.8 * tail);
    EXPECT_LT(rate, 1.25 * tail);
    // Matching the neighbours too only ever removes foreground.
    EXPECT_LT(foreground_nb, foreground);
  }
}

TEST(CodebookModel, DarkeningOfTheSameColourIsShadowAColourChangeIsForeground) {
  const cv::Mat scene = Texture(4);
  CodebookModel model(PerPixel());  // alpha 0.45, beta 1.2, gain compensation on
  model.Train(Clip(scene, 30, 2.0, 5));
  const double alpha = model.options().alpha;
  const cv::Rect patch(60, 50, 60, 40);  // 5.6 % of the image
  const Mask region = Region(patch);
  cv::RNG rng(6);
  int frame = 0;
  // Noise beyond eps = 12 = 6 sigma: e^-17 per sample, none expected in these frames.
  // Darkening by a factor in [alpha, 1) (the darkest pixels, |x| >= 104 with I_max about |x| +
  // 2 sigma, keep 4 sigma from I_low at alpha + 0.1): shadow, background.
  for (const double factor : {alpha + 0.1, 0.65, 0.8, 0.9}) {
    SCOPED_TRACE(factor);
    cv::Mat s = scene.clone();
    s(patch) *= factor;
    CodebookModel::Stats stats;
    const Mask fg = model.Segment(WithNoise(s, 2.0, rng), ++frame, &stats);
    EXPECT_EQ(fg.Count(), 0);
    EXPECT_GE(stats.shadow, region.Count() * 95 / 100);
  }
  // Darker than alpha: foreground.
  {
    cv::Mat s = scene.clone();
    s(patch) *= alpha - 0.1;
    const Mask fg = model.Segment(WithNoise(s, 2.0, rng), ++frame);
    EXPECT_EQ(CountAnd(fg, region), region.Count());
    EXPECT_EQ(fg.Count(), region.Count());
  }
  // A highlight within beta: background; beyond it: foreground.
  {
    cv::Mat s = scene.clone();
    s(patch) *= 1.1;
    CodebookModel::Stats stats;
    EXPECT_EQ(model.Segment(WithNoise(s, 2.0, rng), ++frame, &stats).Count(), 0);
    EXPECT_GT(stats.highlight, region.Count() / 2);
    s = scene.clone();
    s(patch) *= 1.4;
    EXPECT_EQ(model.Segment(WithNoise(s, 2.0, rng), ++frame).Count(), region.Count());
  }
  // The same brightness in another colour (channels rotated): foreground. Rotating (b, g, r)
  // keeps |x| but moves x by at least the texture's spread; a few pixels whose channels happen
  // to be nearly equal stay within eps.
  {
    cv::Mat s = scene.clone();
    std::vector<cv::Mat> channels;
    cv::split(scene(patch), channels);
    cv::Mat rotated;
    cv::merge(std::vector<cv::Mat>{channels[2], channels[0], channels[1]}, rotated);
    rotated.copyTo(s(patch));
    const Mask fg = model.Segment(WithNoise(s, 2.0, rng), ++frame);
    EXPECT_EQ(Diff(fg, region).Count(), 0);
    EXPECT_GT(CountAnd(fg, region), region.Count() * 95 / 100);
  }
}

TEST(CodebookModel, ADarkObjectOfANearbyHueIsNotAShadow) {
  // x = 0.4 v + d with d orthogonal to v, |d| = 12: within Kim's absolute bound eps = 20, so the
  // paper's test calls it a shadow; the bound scaled to the sample's brightness, eps |x| / |v| =
  // 8, does not. Noise sigma = 1 keeps both 4 sigma away.
  const cv::Mat scene = Texture(23);
  CodebookModel::Options o = PerPixel();
  o.epsilon_detect = 20;
  o.epsilon_train = 8;
  o.alpha = 0.3;
  const cv::Rect patch(100, 60, 60, 40);
  cv::Mat s = scene.clone();
  for (int y = patch.y; y < patch.br().y; ++y)
    for (int x = patch.x; x < patch.br().x; ++x) {
      const cv::Vec3f v = scene.at<cv::Vec3f>(y, x);
      cv::Vec3f d = v.cross(cv::Vec3f(1, 0, 0));
      d *= 12.0f / static_cast<float>(cv::norm(d));
      s.at<cv::Vec3f>(y, x) = 0.4f * v + d;
    }
  const Mask region = Region(patch);
  for (const bool scaled : {true, false}) {
    SCOPED_TRACE(scaled);
    o.scale_darker = scaled;
    CodebookModel model(o);
    model.Train(Clip(scene, 30, 1.0, 24));
    cv::RNG rng(25);
    const Mask fg = model.Segment(WithNoise(s, 1.0, rng), 0);
    if (scaled) {
      EXPECT_GT(CountAnd(fg, region), region.Count() * 98 / 100);
    } else {
      EXPECT_LT(CountAnd(fg, region), region.Count() * 2 / 100);
    }
    EXPECT_EQ(Diff(fg, region).Count(), 0);
  }
}

// x = ratio v + d with d orthogonal to v, |d| = tint, over `patch` of `scene`.
cv::Mat Tinted(const cv::Mat& scene, const cv::Rect& patch, float ratio, float tint) {
  cv::Mat s = scene.clone();
  for (int y = patch.y; y < patch.br().y; ++y)
    for (int x = patch.x; x < patch.br().x; ++x) {
      const cv::Vec3f v = scene.at<cv::Vec3f>(y, x);
      cv::Vec3f d = v.cross(cv::Vec3f(1, 0, 0));
      d *= tint / static_cast<float>(cv::norm(d));
      s.at<cv::Vec3f>(y, x) = ratio * v + d;
    }
  return s;
}

TEST(CodebookModel, UnshadowedColourChangesBeyondEpsilonAreForegroundShadowsStayBackground) {
  // The default bound colordist <= min(eps2, eps_s |x| / |v|) = min(6.5, 10 |x| / |v|), per
  // pixel (no neighbours, no cache). Noise sigma 0.7 (the studio cameras' colordist of ~1): a
  // margin of 1.5 grey levels is 2 sigma, of 2.5 is 3.6 sigma (Q = 2e-4 per sample).
  const cv::Mat scene = Texture(29);
  CodebookModel::Options o;
  o.layered = false;
  o.neighbours = false;
  o.epsilon_detect = 6.5;  // the two-bound variant (the default is one bound, eps2 = eps_s)
  const cv::Rect patch(80, 60, 60, 40);
  const Mask region = Region(patch);
  const int64_t n = region.Count();
  CodebookModel model(o);
  model.Train(Clip(scene, 30, 0.7, 30));
  o.epsilon_detect = o.epsilon_shadow;  // one epsilon, eps2 min(1, |x| / |v|): the default
  CodebookModel one_epsilon(o);
  one_epsilon.Train(Clip(scene, 30, 0.7, 30));
  cv::RNG rng(31);
  int frame = 0;
  // Shadows of an unchanged chromaticity at ratios in [alpha, 1): background.
  for (const float ratio : {0.55f, 0.65f, 0.8f, 0.95f}) {
    SCOPED_TRACE(ratio);
    const Mask fg = model.Segment(WithNoise(Tinted(scene, patch, ratio, 0), 0.7, rng), ++frame);
    EXPECT_EQ(fg.Count(), 0);
  }
  // A deep shadow with a tint of 3 (the ambient light's colour): bound 10 * 0.55 = 5.5 there,
  // 2.5 to spare: background.
  {
    const Mask fg = model.Segment(WithNoise(Tinted(scene, patch, 0.55f, 3), 0.7, rng), ++frame);
    EXPECT_LE(fg.Count(), n / 200);
  }
  // The same brightness in a colour 8.25 grey levels off (a grey shirt before a grey wall):
  // beyond eps2 = 6.5 by 1.75, foreground; within the single epsilon 10 by 1.75, background
  // there. 1.75 grey levels are 2.4 s (s = 0.74: the sample's noise, the codeword mean's and the
  // rounding), Q = 0.9 % per pixel on the wrong side, allowed 3 %.
  const cv::Mat shirt = WithNoise(Tinted(scene, patch, 1, 8.25f), 0.7, rng);
  const Mask fg = model.Segment(shirt, ++frame);
  EXPECT_GE(CountAnd(fg, region), n * 97 / 100);
  EXPECT_EQ(Diff(fg, region).Count(), 0);
  EXPECT_LE(one_epsilon.Segment(shirt, frame).Count(), n * 3 / 100);
}

TEST(CodebookModel, TheNeighboursCodewordsAbsorbAOnePixelCameraShift) {
  // The camera moved by a pixel after the empty-scene clip: every pixel now shows what its
  // neighbour saw. Each pixel is its own random colour, so without the neighbours almost all are
  // foreground; with them none (beyond the noise tail, e^-17 at eps 12, sigma 2).
  const cv::Mat scene = Texture(26);
  cv::Mat shifted;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 1, 0, 1, -1);
  cv::warpAffine(scene, shifted, m, scene.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
  for (const bool neighbours : {true, false}) {
    SCOPED_TRACE(neighbours);
    CodebookModel::Options o = PerPixel();
    o.neighbours = neighbours;
    CodebookModel model(o);
    model.Train(Clip(scene, 30, 2.0, 27));
    cv::RNG rng(28);
    const int64_t fg = model.Segment(WithNoise(shifted, 2.0, rng), 0).Count();
    if (neighbours) {
      EXPECT_EQ(fg, 0);
    } else {
      EXPECT_GT(fg, int64_t{kWidth} * kHeight * 9 / 10);
    }
  }
}

TEST(CodebookModel, TheGainIsMeasuredAndDividedOut) {
  const cv::Mat scene = Texture(7, 180);  // 1.3 * 180 + noise stays below 255
  std::vector<cv::Mat> clip = Clip(scene, 30, 2.0, 8);
  // Noise of sigma 2 (more than the default eps 6.5 is made for): eps 10 leaves a colour tail of
  // e^-20 at the gain-scaled bound 13.
  CodebookModel::Options o;
  o.epsilon_detect = 10;
  CodebookModel with(o);
  with.Train(clip);
  o.compensate_gain = false;
  CodebookModel without(o);
  without.Train(clip);
  cv::RNG rng(9);
  // 30 % brighter: beyond beta = 1.2, all foreground unless the gain is divided out.
  const cv::Mat bright = WithNoise(scene * 1.3, 2.0, rng);
  CodebookModel::Stats stats;
  EXPECT_EQ(with.Segment(bright, 1, &stats).Count(), 0);
  // The median ratio of |x| to |v|: noise of sigma 2 on |x| >= 104 averages out over ~2700
  // samples; the histogram bins are 0.0005 wide.
  EXPECT_NEAR(stats.gain, 1.3, 0.005);
  EXPECT_GT(without.Segment(bright, 1).Count(), int64_t{kWidth} * kHeight * 9 / 10);
}

// An object that comes to rest is absorbed after T_add frames; it leaves, the empty scene is
// background at once (the trained codewords stay) and its codeword is deleted after T_delete.
TEST(CodebookModel, AnObjectAtRestIsAbsorbedAfterTAdd) {
  const cv::Mat scene = Texture(10);
  CodebookModel::Options o;
  o.epsilon_detect = 12;  // the noise tail of the strays below
  o.epsilon_shadow = 12;
  o.absorb_frames = 20;
  o.cache_frames = 5;
  o.delete_frames = 30;
  CodebookModel model(o);
  model.Train(Clip(scene, 30, 2.0, 11));
  const cv::Rect box(100, 80, 40, 30);
  const Mask region = Region(box);
  cv::Mat with_box = scene.clone();
  with_box(box).setTo(cv::Scalar(30, 160, 220));
  cv::RNG rng(12);
  int64_t strays = 0;  // noise beyond eps: ColourTail(12, 2) = 4e-8, 0.2 expected in 4.3M samples
  // The object arrives at frame 100 and stays: its cache codeword, created at frame 100, has
  // been there T_add = 20 frames at frame 120 and moves into M after that frame's test: foreground
  // for frames 100..120, background from frame 121 on.
  for (int f = 100; f < 160; ++f) {
    SCOPED_TRACE(f);
    CodebookModel::Stats stats;
    const Mask fg = model.Segment(WithNoise(with_box, 2.0, rng), f, &stats);
    const Mask expected = f <= 120 ? region : Mask(kWidth, kHeight);
    EXPECT_EQ(CountAnd(fg, expected), expected.Count());
    strays += Diff(fg, expected).Count();
    EXPECT_EQ(stats.absorbed, f == 120 ? region.Count() : 0);
  }
  EXPECT_EQ(model.NumCodewords(110, 90), model.NumTrainedCodewords(110, 90) + 1);
  // It leaves: the empty scene matches its trained codewords at once.
  for (int f = 160; f < 200; ++f) {
    SCOPED_TRACE(f);
    const Mask fg = model.Segment(WithNoise(scene, 2.0, rng), f);
    EXPECT_EQ(CountAnd(fg, region), 0);
    strays += fg.Count();
  }
  EXPECT_LE(strays, 2);
  // Last matched at frame 159: deleted once more than T_delete = 30 frames passed (when the
  // pixel is next visited, from frame 190 on).
  EXPECT_EQ(model.NumCodewords(110, 90), model.NumTrainedCodewords(110, 90));
}

TEST(CodebookModel, AMovingObjectIsNeverAbsorbed) {
  const cv::Mat scene = Texture(13);
  CodebookModel::Options o;
  o.epsilon_detect = 12;  // the noise tail of the strays below
  o.epsilon_shadow = 12;
  o.absorb_frames = 20;
  o.cache_frames = 5;
  CodebookModel model(o);
  model.Train(Clip(scene, 30, 2.0, 14));
  cv::RNG rng(15);
  // A box crossing the image at 4 pixels per frame, again and again: any pixel sees it for 10
  // frames, then not for 50 (> T_H), so no cache codeword lives T_add = 20 frames.
  int64_t strays = 0;
  for (int f = 0; f < 300; ++f) {
    SCOPED_TRACE(f);
    const cv::Rect box((4 * f) % kWidth, 70, 40, 30);
    const Mask region = Region(box & cv::Rect(0, 0, kWidth, kHeight));
    cv::Mat s = scene.clone();
    s(box & cv::Rect(0, 0, kWidth, kHeight)).setTo(cv::Scalar(30, 160, 220));
    CodebookModel::Stats stats;
    const Mask fg = model.Segment(WithNoise(s, 2.0, rng), f, &stats);
    EXPECT_EQ(CountAnd(fg, region), region.Count());
    strays += Diff(fg, region).Count();
    EXPECT_EQ(stats.absorbed, 0);
  }
  // Noise beyond eps: ColourTail(12, 2) = 4e-8 per sample, 0.5 expected in 13M samples.
  EXPECT_LE(strays, 3);
}

TEST(CodebookModel, TheTemporalFilterDropsATransientObjectOfTheTrainingClip) {
  const cv::Mat scene = Texture(16);
  std::vector<cv::Mat> clip = Clip(scene, 30, 2.0, 17);
  // Something crosses the region in frames 10..19 (a third of the clip): its codeword's MNRL is
  // at least 20 > N/2 = 15.
  const cv::Rect box(50, 50, 30, 30);
  const cv::Scalar colour(200, 40, 90);
  for (int i = 10; i < 20; ++i) clip[i](box).setTo(colour);
  CodebookModel model(PerPixel());
  model.Train(clip);
  EXPECT_EQ(model.NumCodewords(60, 60), 1);
  cv::RNG rng(18);
  EXPECT_EQ(model.Segment(WithNoise(scene, 2.0, rng), 1).Count(), 0);
  cv::Mat s = scene.clone();
  s(box).setTo(colour);
  EXPECT_EQ(model.Segment(WithNoise(s, 2.0, rng), 2), Region(box));
  // Present for two thirds of the clip (frames 0..19): now the object is the steady codeword
  // and the empty scene, seen for the last 10 frames only (MNRL 20), is dropped.
  std::vector<cv::Mat> clip2 = Clip(scene, 30, 2.0, 19);
  for (int i = 0; i < 20; ++i) clip2[i](box).setTo(colour);
  CodebookModel model2(PerPixel());
  model2.Train(clip2);
  EXPECT_EQ(model2.NumCodewords(60, 60), 1);
  EXPECT_EQ(model2.Segment(WithNoise(s, 2.0, rng), 1).Count(), 0);
}

TEST(CodebookModel, TheSameFramesInTheSameOrderGiveTheSameMasks) {
  const cv::Mat scene = Texture(20);
  CodebookModel::Options o;
  o.absorb_frames = 15;
  o.cache_frames = 4;
  o.delete_frames = 15;
  o.adapt = true;
  const std::vector<cv::Mat> clip = Clip(scene, 20, 3.0, 21);
  std::vector<cv::Mat> frames;
  cv::RNG rng(22);
  for (int f = 0; f < 60; ++f) {
    cv::Mat s = scene.clone();
    s(cv::Rect((3 * f) % 200, 40, 40, 60)).setTo(cv::Scalar(20, 200, 90));    // moving
    if (f > 10) s(cv::Rect(10, 120, 30, 30)).setTo(cv::Scalar(150, 30, 30));  // at rest
    frames.push_back(WithNoise(s * (1.0 + 0.03 * std::sin(f / 9.0)), 3.0, rng));
  }
  CodebookModel a(o), b(o);
  a.Train(clip);
  b.Train(clip);
  for (int f = 0; f < 60; ++f) {
    const Mask ma = a.Segment(frames[f], f);
    const Mask mb = b.Segment(frames[f], f);
    ASSERT_EQ(ma, mb) << "frame " << f;
  }
  // Training again resets the layered state: the replay gives the same masks.
  a.Train(clip);
  CodebookModel c(o);
  c.Train(clip);
  for (int f = 0; f < 60; ++f) ASSERT_EQ(a.Segment(frames[f], f), c.Segment(frames[f], f));
}

}  // namespace
}  // namespace umbra::image::codebook_model_test
