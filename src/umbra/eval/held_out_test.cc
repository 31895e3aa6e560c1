#include "umbra/eval/held_out.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "umbra/observe/foreground.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"

namespace umbra::eval::held_out_test {
namespace {

namespace fs = std::filesystem;

const io::Capture& Recording() {
  static const io::Capture capture =
      io::ReadCapture(testing::CleanWalkRecording("held_out_capture", 4, 7));
  return capture;
}

io::Motion Truth() { return io::ReadMotion(Recording().Resolve(Recording().groundtruth.motion)); }

// The options of a check of `camera`.
HeldOutOptions Options(const std::string& camera, const std::string& segmentation = "",
                       const std::vector<std::string>& tracking_cameras = {}) {
  HeldOutOptions o;
  o.camera = camera;
  o.segmentation = segmentation;
  o.tracking_cameras = tracking_cameras;
  return o;
}

// Pixels next to the boundary of camera c's foreground, on either side (3x3 morphological
// gradient): where the studio's triangle rasteriser and the renderer's ring hulls may disagree.
double BoundaryPixels(int c, int frame) {
  observe::ForegroundSource source(Recording(), {c});
  cv::Mat gradient;
  cv::morphologyEx(source.Read(frame).front().ToMat(), gradient, cv::MORPH_GRADIENT,
                   cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  return cv::countNonZero(gradient);
}

TEST(HeldOut, TheTruthCoversItsOwnSilhouettesUpToTheirBoundary) {
  const io::Motion truth = Truth();
  for (int c = 0; c < 3; ++c) {
    const std::string camera = Recording().cameras[c].name;
    SCOPED_TRACE(camera);
    const HeldOutResult r = HeldOutIoU(Recording(), truth, Options(camera));
    ASSERT_EQ(r.frames.size(), 4u);
    EXPECT_EQ(r.scored_frames, 4);
    EXPECT_FALSE(r.used_by_tracking);
    double sum = 0;
    for (const HeldOutFrame& f : r.frames) {
      SCOPED_TRACE(f.frame);
      ASSERT_GT(f.foreground_px, 0);
      // The two rasterisations differ only in the boundary band B, so XOR <= B; with
      // union >= foreground, IoU = 1 - XOR / union >= 1 - B / foreground.
      const double bound = 1.0 - BoundaryPixels(c, f.frame) / f.foreground_px;
      EXPECT_GE(f.iou, bound);
      EXPECT_LE(f.iou, 1.0);
      EXPECT_GT(bound, 0.5);  // the bound says something at this size
      EXPECT_LE(f.intersection_px, std::min(f.model_px, f.foreground_px));
      EXPECT_NEAR(f.iou,
                  double(f.intersection_px) / (f.model_px + f.foreground_px - f.intersection_px),
                  1e-12);
      sum += f.iou;
    }
    EXPECT_NEAR(r.iou_mean, sum / 4, 1e-12);
    ASSERT_GE(r.worst_frame, 0);
    for (const HeldOutFrame& f : r.frames) EXPECT_GE(f.iou, r.iou_min);
    EXPECT_EQ(r.frames[r.worst_frame].iou, r.iou_min);
  }
}

TEST(HeldOut, APoseShifted20CmScoresClearlyLower) {
  const io::Capture& capture = Recording();
  const io::Motion truth = Truth();
  const camera::Camera& camera = capture.rig[1];
  // Sideways for this camera: horizontal and across its line of sight, so the whole shift shows
  // in the image.
  const Eigen::Vector3d across =
      Eigen::Vector3d::UnitZ().cross(camera.ViewDirection()).normalized();
  io::Motion shifted = truth;
  const int tx = truth.set->Find("BEC.x"), ty = truth.set->Find("BEC.y");
  ASSERT_GE(tx, 0);
  ASSERT_GE(ty, 0);
  for (auto& pose : shifted.poses) {
    pose[tx] += 200 * across.x();
    pose[ty] += 200 * across.y();
  }
  const HeldOutResult good = HeldOutIoU(capture, truth, Options(camera.name()));
  const HeldOutResult bad = HeldOutIoU(capture, shifted, Options(camera.name()));
  for (size_t i = 0; i < good.frames.size(); ++i) {
    SCOPED_TRACE(good.frames[i].frame);
    // 200 mm is wider than any limb, so only the torso (about 350 mm wide) still overlaps its
    // old place, by at most 150 of 550 mm: IoU well below 0.5.
    EXPECT_LT(bad.frames[i].iou, 0.5);
    EXPECT_GT(good.frames[i].iou, 0.8);
  }
  EXPECT_LT(bad.iou_mean, good.iou_mean - 0.3);
}

TEST(HeldOut, WritesCsvAndPlot) {
  const HeldOutResult r = HeldOutIoU(Recording(), Truth(), Options("cam3"));
  const fs::path dir = testing::ScratchDir("held_out_files");
  WriteHeldOutCsv(dir / "iou.csv", r);
  WriteHeldOutPlot(dir / "iou.png", r);
  std::ifstream in(dir / "iou.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "frame,iou,model_px,foreground_px,intersection_px");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 4);
  EXPECT_GT(fs::file_size(dir / "iou.png"), 1000u);
}

}  // namespace
}  // namespace umbra::eval::held_out_test
