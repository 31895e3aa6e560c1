#include "umbra/initialize/initializer.h"

#include <gtest/gtest.h>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"
#include "umbra/body/shape_space.h"
#include "umbra/eval/joint_error.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"
#include "umbra/testing/recording.h"
#include "umbra/testing/shared_data.h"
#include "umbra/util/atomic_file.h"

namespace umbra::initialize::initializer_test {
namespace {

namespace fs = std::filesystem;
using body::ParameterSet;

// A short clean recording of the builtin walk (mean man, three cameras), made once.
const fs::path& Recording() {
  static const fs::path dir = testing::CleanWalkRecording("init_capture", 6, 2);
  return dir;
}

// The mean error over the evaluation joints of `pose` drawn with `shape` against the truth's
// first frame.
double FirstFrameJointError(const io::Capture& capture, const body::Shape& shape,
                            const Eigen::VectorXd& pose) {
  const io::JointTrack truth = io::ReadJointTrack(capture.Resolve(capture.groundtruth.joints));
  const body::BodyModel model(shape);
  body::PoseState state(model);
  state.Update(ParameterSet::Tracking().ToAngles(pose));
  const auto points = state.JointPoints();
  io::JointTrack estimate;
  estimate.names = io::UmbraJointNames();
  Eigen::Matrix3Xd m(3, points.size());
  for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
  estimate.AddFrame(truth.frames[0], truth.times[0], m);
  return eval::CompareJointTracks(truth, estimate).mean_mm;
}

TEST(Initialize, FindsTheFirstPoseAndTheStatureOfACleanCapture) {
  const io::Capture capture = io::ReadCapture(Recording());
  InitOptions o;
  o.shape_frames = 2;
  const InitResult r = Initialize(capture, o);
  ASSERT_EQ(r.pose.size(), ParameterSet::Tracking().size());
  EXPECT_TRUE(ParameterSet::Tracking().WithinLimits(r.pose));
  // The project's targets for the first pose (40 mm) and the stature (3 %); clean silhouettes
  // of three cameras leave less doubt than realistic recordings.
  EXPECT_LT(FirstFrameJointError(capture, r.shape, r.pose), 40.0);
  const double true_stature = body::NullPoseStature(
      body::BodyModel(io::ReadShapeFile(capture.Resolve(capture.groundtruth.shape))));
  EXPECT_NEAR(r.stature_mm, true_stature, 0.03 * true_stature);
  EXPECT_FALSE(r.scale_warning);
  // The report: per camera the fit, IoU in (0, 1], the sum over cameras.
  ASSERT_EQ(r.cameras.size(), 3u);
  double error = 0;
  for (const CameraFit& c : r.cameras) {
    EXPECT_GT(c.iou, 0.8) << c.camera;
    EXPECT_LE(c.iou, 1.0);
    error += static_cast<double>(c.error_px);
  }
  EXPECT_DOUBLE_EQ(error, r.error_px);
  EXPECT_EQ(r.shape_frames.size(), 2u);
  EXPECT_TRUE(r.sex == "male" || r.sex == "female");
}

TEST(Initialize, WritesIntoCaptureTomlKeepingAHandGivenPoseUnlessForced) {
  const fs::path dir = testing::ScratchDir("init_write");
  fs::copy(Recording(), dir, fs::copy_options::recursive);
  const io::Capture given = io::ReadCapture(dir);
  ASSERT_TRUE(HasInitialPose(given) && HasShape(given));  // the studio writes both
  InitResult r;
  r.pose = ParameterSet::Tracking().NullPose({100, 200, 950});
  r.shape = body::ShapeSpace::Builtin("female").MeanShape();
  r.sex = "female";
  // Not forced: both stay, nothing is written.
  const WriteReport kept = WriteInitialization(given, r, false);
  EXPECT_TRUE(kept.kept_pose && kept.kept_shape);
  EXPECT_FALSE(kept.wrote_pose || kept.wrote_shape);
  const io::Capture same = io::ReadCapture(dir);
  EXPECT_EQ(same.subjects[0].initial_values, given.subjects[0].initial_values);
  // Forced: both are replaced; the shape goes to its own file, the ground truth stays.
  const std::string truth_shape = ReadWholeFile(dir / "groundtruth/shape.json");
  const WriteReport forced = WriteInitialization(given, r, true);
  EXPECT_TRUE(forced.wrote_pose && forced.wrote_shape);
  const io::Capture now = io::ReadCapture(dir);
  EXPECT_EQ(now.subjects[0].shape_file, "subject/shape.json");
  EXPECT_TRUE(now.subjects[0].shape->lengths.isApprox(r.shape.lengths, 1e-6));
  const Eigen::VectorXd values = io::PoseToFileUnits(ParameterSet::Tracking(), r.pose);
  EXPECT_TRUE(now.subjects[0].initial_values.isApprox(values, 1e-6));
  EXPECT_EQ(ReadWholeFile(dir / "groundtruth/shape.json"), truth_shape);
  // Calibrations and the rest of the capture are unchanged.
  EXPECT_TRUE(now.rig.IsApprox(given.rig, 1e-9));
  EXPECT_EQ(now.frame_count, given.frame_count);
  EXPECT_EQ(now.groundtruth.joints, given.groundtruth.joints);
  // A capture without a subject gets one.
  io::Capture bare = given;
  bare.subjects.clear();
  const WriteReport fresh = WriteInitialization(bare, r, false);
  EXPECT_TRUE(fresh.wrote_pose && fresh.wrote_shape);
  EXPECT_TRUE(HasInitialPose(io::ReadCapture(dir)));
}

}  // namespace
}  // namespace umbra::initialize::initializer_test
