#include "umbra/observe/silhouette_error.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "umbra/observe/pyramid.h"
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

namespace umbra::observe {
namespace {

// The coarse levels of detail (half and quarter resolution) of the same observation.
class CoarseLevelTest : public ::testing::Test {
 protected:
  CoarseLevelTest()
      : rig_(ThreeCameras()),
        full_only_(model_, set_, rig_),
        levels_(model_, set_, rig_, SilhouetteError::kDefaultDetailTolerancePx, 3) {
    truth_ = set_.NullPose({0, 0, 1000});
    truth_[set_.Find("USL.rn")] = 0.7;
    truth_[set_.Find("OAR.rn")] = 1.1;
    for (size_t c = 0; c < rig_.size(); ++c)
      masks_.push_back(image::Mask::FromSpans(full_only_.Render(truth_, static_cast<int>(c))));
    full_only_.SetFrame(masks_);
    levels_.SetFrame(masks_);
  }
  static double Error(const SilhouetteError& e, const Eigen::VectorXd& pose, int level) {
    auto scratch = e.NewScratch();
    scratch->level = level;
    return e.Error(pose, body::PartMask().set(), *scratch);
  }
  Eigen::VectorXd Offset(double dx) const {
    Eigen::VectorXd p = truth_;
    p[set_.Find("BEC.x")] += dx;
    return p;
  }

  body::BodyModel model_;
  const body::ParameterSet& set_ = body::ParameterSet::Tracking();
  camera::Rig rig_;
  SilhouetteError full_only_, levels_;
  Eigen::VectorXd truth_;
  std::vector<image::Mask> masks_;
};

TEST_F(CoarseLevelTest, FullLevelIsUnchangedAndLevelsAreIgnoredWithoutThem) {
  EXPECT_EQ(full_only_.Levels(), 1);
  EXPECT_EQ(levels_.Levels(), 3);
  for (double dx : {0.0, 40.0, 150.0}) {
    const Eigen::VectorXd p = Offset(dx);
    EXPECT_EQ(Error(levels_, p, 0), Error(full_only_, p, 0));     // byte-identical
    EXPECT_EQ(Error(full_only_, p, 1), Error(full_only_, p, 0));  // no level 1: ignored
    EXPECT_EQ(Error(full_only_, p, 2), Error(full_only_, p, 0));
  }
  EXPECT_EQ(levels_.rig(1)[0].width(), 192);
  EXPECT_EQ(levels_.rig(2)[0].width(), 96);
  EXPECT_THROW(SilhouetteError(model_, set_, rig_, 1.0f, 0), InputError);
  EXPECT_THROW(SilhouetteError(model_, set_, rig_, 1.0f, 4), InputError);
}

TEST_F(CoarseLevelTest, CoarseErrorIsTheXorOfTheCoarseRenderWithTheHalvedMask) {
  const Eigen::VectorXd p = Offset(60);
  for (int level : {1, 2}) {
    int64_t sum = 0;
    for (size_t c = 0; c < rig_.size(); ++c) {
      image::Mask f = masks_[c];
      for (int l = 0; l < level; ++l) f = HalfMask(f);
      sum +=
          image::CountXor(image::Mask::FromSpans(levels_.Render(p, static_cast<int>(c), level)), f);
    }
    EXPECT_EQ(Error(levels_, p, level), static_cast<double>(sum)) << level;
  }
}

TEST_F(CoarseLevelTest, CoarseErrorGrowsWithDisplacementOnAQuarterOfThePixels) {
  for (int level : {1, 2}) {
    // At the true pose only the outline differs (pixels half in and half out, coarser pieces,
    // decimated rings): fewer pixels than the band one pixel either side of the coarse
    // foreground's outline (its 3 x 3 dilation minus its erosion).
    int64_t outline = 0;
    for (const image::Mask& m : masks_) {
      image::Mask f = m;
      for (int l = 0; l < level; ++l) f = HalfMask(f);
      cv::Mat grown, shrunk;
      cv::dilate(f.ToMat(), grown, cv::Mat());
      cv::erode(f.ToMat(), shrunk, cv::Mat());
      outline += cv::countNonZero(grown - shrunk);
    }
    const double at_truth = Error(levels_, truth_, level);
    EXPECT_LT(at_truth, outline) << level;
    double last = at_truth;
    for (double dx : {40.0, 80.0, 160.0, 320.0}) {
      const double e = Error(levels_, Offset(dx), level);
      EXPECT_GT(e, last) << "level " << level << ", " << dx << " mm";
      last = e;
      // A pixel of level l covers 4^l full pixels: the XOR area shrinks by about that.
      if (dx >= 160) {
        const double ratio = e / Error(levels_, Offset(dx), 0);
        EXPECT_GT(ratio, 0.5 / std::pow(4.0, level)) << level;
        EXPECT_LT(ratio, 2.0 / std::pow(4.0, level)) << level;
      }
    }
  }
}

}  // namespace
}  // namespace umbra::observe
