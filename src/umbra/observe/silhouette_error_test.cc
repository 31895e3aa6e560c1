#include "umbra/observe/silhouette_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/util/error.h"

namespace umbra::observe {
namespace {

camera::Rig ThreeCameras() {
  std::vector<camera::Camera> cams;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0 * i;  // about 115 degrees apart
    cams.push_back(camera::Camera::LookAt("cam" + std::to_string(i), 384, 288, 420.0,
                                          {4000 * std::cos(a), 4000 * std::sin(a), 1000},
                                          {0, 0, 900}, {0, 0, 1}));
  }
  return camera::Rig(cams);
}

class SilhouetteErrorTest : public ::testing::Test {
 protected:
  SilhouetteErrorTest() : rig_(ThreeCameras()), error_(model_, set_, rig_) {
    truth_ = set_.NullPose({0, 0, 1000});
    truth_[set_.Find("USL.rn")] = 0.7;
    truth_[set_.Find("OAR.rn")] = 1.1;
    std::vector<image::Mask> masks;
    for (size_t c = 0; c < rig_.size(); ++c)
      masks.push_back(image::Mask::FromSpans(error_.Render(truth_, static_cast<int>(c))));
    error_.SetFrame(masks);
  }
  double Error(const Eigen::VectorXd& pose, body::PartMask parts = body::PartMask().set()) {
    auto scratch = error_.NewScratch();
    return error_.Error(pose, parts, *scratch);
  }

  body::BodyModel model_;
  const body::ParameterSet& set_ = body::ParameterSet::Tracking();
  camera::Rig rig_;
  SilhouetteError error_;
  Eigen::VectorXd truth_;
};

TEST_F(SilhouetteErrorTest, ZeroAtTheTruePose) { EXPECT_EQ(Error(truth_), 0.0); }

TEST_F(SilhouetteErrorTest, GrowsWithDisplacement) {
  double last = 0;
  for (double dx : {10.0, 30.0, 60.0, 120.0}) {
    Eigen::VectorXd p = truth_;
    p[set_.Find("BEC.x")] += dx;
    const double e = Error(p);
    EXPECT_GT(e, last) << dx;
    last = e;
  }
}

TEST_F(SilhouetteErrorTest, ScratchHistoryDoesNotChangeTheResult) {
  auto scratch = error_.NewScratch();
  Eigen::VectorXd p = truth_;
  p[set_.Find("UAL.rn")] = -0.9;
  const double fresh = Error(p);
  error_.Error(truth_, body::PartMask().set(), *scratch);
  EXPECT_EQ(error_.Error(p, body::PartMask().set(), *scratch), fresh);
}

TEST_F(SilhouetteErrorTest, PartialModelCountsUndrawnForegroundAsError) {
  body::PartMask torso;
  torso.set(body::kBEC).set(body::kULW).set(body::kOLW).set(body::kUBW).set(body::kOBW);
  const double partial = Error(truth_, torso);
  EXPECT_GT(partial, 0.0);
  // Moving a part that is not drawn changes nothing.
  Eigen::VectorXd p = truth_;
  p[set_.Find("UAL.rn")] = -1.2;
  EXPECT_EQ(Error(p, torso), partial);
}

TEST_F(SilhouetteErrorTest, BlockedPixelsAreIgnored) {
  Eigen::VectorXd p = truth_;
  p[set_.Find("BEC.x")] += 80;
  const double open = Error(p);
  std::vector<image::Mask> fg, blocked;
  for (size_t c = 0; c < rig_.size(); ++c) {
    fg.push_back(image::Mask::FromSpans(error_.Render(truth_, static_cast<int>(c))));
    blocked.push_back(image::Mask::Full(384, 288));
  }
  error_.SetFrame(fg, blocked);
  EXPECT_EQ(Error(p), 0.0);
  EXPECT_GT(open, 0.0);
}

TEST_F(SilhouetteErrorTest, BadFrameIsInputError) {
  EXPECT_THROW(error_.SetFrame({image::Mask::Full(384, 288)}), InputError);
  std::vector<image::Mask> wrong(3, image::Mask::Full(640, 480));
  try {
    error_.SetFrame(wrong);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("640x480"));
  }
}

}  // namespace
}  // namespace umbra::observe
