#include "umbra/initialize/visual_hull.h"

#include <gtest/gtest.h>

#include "umbra/io/capture.h"
#include "umbra/io/joint_track.h"
#include "umbra/observe/foreground.h"
#include "umbra/testing/recording.h"

namespace umbra::initialize {
namespace {

namespace fs = std::filesystem;

const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("hull_capture", 1, 5);
  return dir;
}

TEST(VisualHull, FootprintOfACleanCaptureIsUnderThePelvis) {
  const io::Capture capture = io::ReadCapture(Recording());
  observe::ForegroundSource source(capture, {0, 1, 2});
  const Footprint f = FindFootprint(capture.rig, source.Read(capture.first_frame));
  ASSERT_TRUE(f.found);
  const io::JointTrack truth = io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints));
  const Eigen::Vector3d pelvis = truth.positions[0].col(truth.Find("BEC"));
  const Eigen::Vector3d head = truth.positions[0].col(truth.Find("KO0"));
  // The hull of three cameras is the body plus the wedges no camera carves away; they lie round
  // the body on every side, so the centre of the upper body's voxels stays within a few
  // centimetres of the pelvis of a person walking upright (the swinging arms and the stride
  // move the body's own centroid by less than that).
  EXPECT_LT((f.upper_centre - pelvis.head<2>()).norm(), 50.0);
  EXPECT_LT((f.centre - pelvis.head<2>()).norm(), 80.0);
  // The top: the skull's top point is covered by the top voxel; the voxel edge (30 mm) and the
  // tolerance of half its projected diagonal bound how far above it reaches. The hull's top is
  // never below the head by more than a voxel.
  EXPECT_GT(f.top_z, head.z() - 30.0);
  EXPECT_LT(f.top_z, head.z() + 90.0);
  // A person is some 60-90 litres; the hull of three cameras more, but not ten times more.
  EXPECT_GT(f.volume_l, 50.0);
  EXPECT_LT(f.volume_l, 400.0);
  EXPECT_EQ(f.cameras_seeing, 3);
}

TEST(VisualHull, NothingWithoutForegroundOrWithOneCameraOnly) {
  const io::Capture capture = io::ReadCapture(Recording());
  observe::ForegroundSource source(capture, {0, 1, 2});
  std::vector<image::Mask> masks = source.Read(capture.first_frame);
  std::vector<image::Mask> empty;
  for (const image::Mask& m : masks) empty.emplace_back(m.width(), m.height());
  EXPECT_FALSE(FindFootprint(capture.rig, empty).found);
  // One camera alone sees nothing in common with the others.
  empty[1] = masks[1];
  EXPECT_FALSE(FindFootprint(capture.rig, empty).found);
}

}  // namespace
}  // namespace umbra::initialize
