#include "umbra/observe/foreground.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "umbra/observe/segment_capture.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"

namespace umbra::observe {
namespace {

namespace fs = std::filesystem;
constexpr int kFrames = 8;

// A short realistic recording (random subject, JPEG colour frames, 30 background frames), made
// once for all tests.
const io::Capture& Recording() {
  static const io::Capture capture =
      io::ReadCapture(testing::RealisticWalkRecording("foreground_capture", kFrames, 3));
  return capture;
}

std::vector<int> AllCameras() {
  std::vector<int> c;
  for (size_t i = 0; i < Recording().cameras.size(); ++i) c.push_back(static_cast<int>(i));
  return c;
}

image::Mask Truth(int frame, int camera) {
  const io::Capture& capture = Recording();
  return BinaryImageToMask(
      cv::imread(capture.Resolve(io::FormatFramePath(capture.cameras[camera].silhouettes, frame)),
                 cv::IMREAD_UNCHANGED),
      "truth");
}

double Iou(const image::Mask& a, const image::Mask& b) {
  return static_cast<double>(image::CountAnd(a, b)) / image::Or(a, b).Count();
}

// Pixels within one pixel of the true outline (a 3x3 morphological gradient).
double BoundaryShare(const image::Mask& truth) {
  cv::Mat gradient;
  cv::morphologyEx(truth.ToMat(), gradient, cv::MORPH_GRADIENT,
                   cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return static_cast<double>(cv::countNonZero(gradient)) / truth.Count();
}

class EveryMethod : public ::testing::TestWithParam<const char*> {};

// The studio's images blur the outline (a 3x3 Gaussian, then JPEG with 4:2:0 chroma), so the
// pixels next to it are mixtures that no method can call for certain. The bound: a mask that is
// right everywhere except in the band of pixels within one pixel of the true outline, and wrong
// in all of that band (the inner half missed, the outer half added), has IoU
// (1 - b/2) / (1 + b/2), b the band's share of the silhouette (0.19..0.27 for these
// 3000-6000-pixel people at 384x288, a bound of 0.76..0.83). Every method must do better.
TEST_P(EveryMethod, MatchesTheTrueSilhouettesOfARealisticRecording) {
  const io::Capture& capture = Recording();
  ForegroundSource source(capture, AllCameras(), GetParam());
  EXPECT_TRUE(source.segmented());
  double sum = 0;
  int n = 0;
  for (int f = capture.first_frame; f < capture.first_frame + kFrames; ++f) {
    const auto masks = source.Read(f);
    for (size_t c = 0; c < masks.size(); ++c) {
      const image::Mask truth = Truth(f, static_cast<int>(c));
      const double b = BoundaryShare(truth);
      const double bound = (1 - b / 2) / (1 + b / 2);
      const double iou = Iou(masks[c], truth);
      EXPECT_GT(iou, bound) << "frame " << f << " camera " << c << " boundary share " << b;
      sum += iou;
      ++n;
    }
  }
  std::printf("%s: mean IoU %.3f over %d views\n", GetParam(), sum / n, n);
}

INSTANTIATE_TEST_SUITE_P(ForegroundSource, EveryMethod,
                         ::testing::Values("codebook", "median", "mog2", "knn"));

TEST(ForegroundSource, StatefulMasksDependOnTheFrameNumberOnly) {
  // The codebook's layered update: whatever order frames are asked for in, each mask is the one
  // of an in-order run from the first frame.
  const io::Capture& capture = Recording();
  image::SegmenterOptions o;
  o.absorb_seconds = 0.12;  // 3 frames at 25 fps: the layered model absorbs within the clip
  o.cache_seconds = 0.08;
  ForegroundSource in_order(capture, AllCameras(), "codebook", o);
  std::vector<std::vector<image::Mask>> expected;
  for (int f = 0; f < kFrames; ++f) expected.push_back(in_order.Read(capture.first_frame + f));
  ForegroundSource jumping(capture, AllCameras(), "codebook", o);
  for (int f : {5, 2, 7, 3, 4}) {
    SCOPED_TRACE(f);
    EXPECT_EQ(jumping.Read(capture.first_frame + f), expected[f]);
  }
  // And the update matters here: absorbing after 3 frames loses part of the slowly moving
  // person, so the last frame differs from a stateless segmentation.
  o.update = false;
  ForegroundSource stateless(capture, AllCameras(), "codebook", o);
  EXPECT_NE(stateless.Read(capture.first_frame + kFrames - 1), expected[kFrames - 1]);
}

TEST(ForegroundSource, AnUnknownMethodNamesTheOption) {
  EXPECT_THAT(testing::InputErrorOf([] { ForegroundSource(Recording(), AllCameras(), "otsu"); }),
              ::testing::HasSubstr("--segmentation: unknown segmentation method 'otsu'"));
}

TEST(SegmentCapture, WritesMasksAContactSheetAndTheIou) {
  const fs::path out = testing::ScratchDir("segment_capture_out");
  SegmentCaptureOptions o;
  o.frames = 3;
  o.cameras = {Recording().cameras[1].name};
  const SegmentCaptureSummary s = SegmentCapture(Recording(), out, o);
  ASSERT_TRUE(s.has_truth);
  ASSERT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.frames, 3);
  EXPECT_GT(s.iou_mean, 0.8);
  EXPECT_EQ(s.iou_mean, s.cameras[0].iou_mean);
  EXPECT_LE(s.cameras[0].iou_min, s.cameras[0].iou_mean);
  // The masks are ForegroundSource's.
  ForegroundSource source(Recording(), {1});
  for (int f = 0; f < 3; ++f) {
    const int frame = Recording().first_frame + f;
    const fs::path png =
        out / "masks" / Recording().cameras[1].name / io::FormatFramePath("%06d.png", frame);
    ASSERT_TRUE(fs::exists(png)) << png;
    const cv::Mat m = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
    EXPECT_EQ(m.type(), CV_8UC1);
    EXPECT_EQ(image::Mask::FromMat(m), source.Read(frame)[0]);
  }
  const cv::Mat sheet = cv::imread(s.contact_sheet.string());
  EXPECT_EQ(sheet.cols, o.sheet_cell_width);
  EXPECT_GT(sheet.rows, 2 * o.sheet_cell_width / 2);  // 3 rows of 4:3 cells
  std::ifstream in(out / "segment.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["method"], "codebook");
  EXPECT_DOUBLE_EQ(j["iou_mean"].get<double>(), s.iou_mean);
  EXPECT_EQ(j["cameras"].size(), 1u);
  EXPECT_TRUE(fs::exists(out / "iou.csv"));
}

}  // namespace
}  // namespace umbra::observe
