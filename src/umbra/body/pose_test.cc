#include "umbra/body/pose.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>

#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

using math::DegToRad;

Eigen::VectorXd RandomPose(const ParameterSet& set, std::mt19937& rng) {
  Eigen::VectorXd p(set.size());
  for (int i = 0; i < set.size(); ++i) {
    const Parameter& q = set.parameter(i);
    if (q.kind == Parameter::Kind::kTranslation) {
      p[i] = std::uniform_real_distribution<double>(-2000, 2000)(rng);
    } else if (q.kind == Parameter::Kind::kRotation && q.part == kBEC) {
      p[i] = std::uniform_real_distribution<double>(-3.1, 3.1)(rng);
    } else {
      p[i] = std::uniform_real_distribution<double>(q.min, q.max)(rng);
    }
  }
  return p;
}

TEST(ParameterSet, Sizes) {
  EXPECT_EQ(ParameterSet::Raw().size(), 65);
  EXPECT_EQ(ParameterSet::Full().size(), 51);
  EXPECT_EQ(ParameterSet::Tracking().size(), 41);
  EXPECT_EQ(ParameterSet::Upright().size(), 38);
  EXPECT_EQ(ParameterSet::Upper().FreeCount(), 21);
  EXPECT_EQ(ParameterSet::Tracking().FreeCount(), ParameterSet::Tracking().size() - 2);
}

TEST(ParameterSet, RawCoversEveryFreeAxis) {
  int free_axes = 0;
  for (int p = 0; p < kNumParts; ++p)
    for (int a = 0; a < 3; ++a) free_axes += Part(p).IsFree(a);
  EXPECT_EQ(ParameterSet::Raw().size(), free_axes + 3);
}

TEST(ParameterSet, FullKeepsToesAndThoraxFixed) {
  const ParameterSet& full = ParameterSet::Full();
  EXPECT_EQ(full.Find("FBL.rb"), -1);
  EXPECT_EQ(full.Find("BRK.rb"), -1);
  EXPECT_GE(full.Find("HAL.rn"), 0);
  EXPECT_GE(full.Find("LS.qt"), 0);
  const ParameterSet& tracking = ParameterSet::Tracking();
  EXPECT_EQ(tracking.Find("HAL.rn"), -1);
  EXPECT_EQ(tracking.Find("FUL.rb"), -1);
  EXPECT_EQ(tracking.Find("FIR.rn"), -1);
  EXPECT_GE(tracking.Find("UAR.rn"), 0);
  EXPECT_EQ(ParameterSet::Upright().Find("LS.qn"), -1);
  EXPECT_GE(ParameterSet::Upright().Find("US.qn"), 0);
}

TEST(ParameterSet, UnknownNameIsInputError) {
  EXPECT_THROW(ParameterSet::Get("fancy"), InputError);
  try {
    ParameterSet::Get("fancy", "--set");
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("--set"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("tracking"));
  }
}

TEST(ParameterSet, CoupledSpineFollowsEq322To328) {
  const ParameterSet& full = ParameterSet::Full();
  Eigen::VectorXd p = full.NullPose();
  p[full.Find("US.qn")] = 1.0;
  p[full.Find("LS.qb")] = 0.0;
  const PoseAngles a = full.ToAngles(p);
  for (int part : {kUBW, kOBW, kUHW})
    EXPECT_NEAR(a.rotation[part][1], DegToRad(Part(part).max_deg[1]), 1e-12);
  for (int part : {kULW, kOLW})
    EXPECT_NEAR(a.rotation[part][2], DegToRad(Part(part).min_deg[2]), 1e-12);
  // q = 0.5 is the middle of each range.
  for (int part : {kOHW, kKO})
    EXPECT_NEAR(a.rotation[part][0],
                DegToRad(0.5 * (Part(part).min_deg[0] + Part(part).max_deg[0])), 1e-12);
}

TEST(ParameterSet, RoundTripThroughAnglesIsExact) {
  std::mt19937 rng(7);
  for (const auto& name : ParameterSet::Names()) {
    const ParameterSet& set = ParameterSet::Get(name);
    for (int i = 0; i < 50; ++i) {
      const Eigen::VectorXd p = RandomPose(set, rng);
      const Eigen::VectorXd back = set.FromAngles(set.ToAngles(p));
      EXPECT_LT((back - p).cwiseAbs().maxCoeff(), 1e-12) << name;
    }
  }
}

TEST(ParameterSet, ConversionBetweenSets) {
  std::mt19937 rng(8);
  const ParameterSet& tracking = ParameterSet::Tracking();
  const ParameterSet& full = ParameterSet::Full();
  const ParameterSet& raw = ParameterSet::Raw();
  for (int i = 0; i < 20; ++i) {
    const Eigen::VectorXd p = RandomPose(tracking, rng);
    // Going up to a larger set and back loses nothing.
    const Eigen::VectorXd up = tracking.ConvertTo(p, full);
    EXPECT_LT((full.ConvertTo(up, tracking) - p).cwiseAbs().maxCoeff(), 1e-12);
    const Eigen::VectorXd r = tracking.ConvertTo(p, raw);
    EXPECT_LT((raw.ConvertTo(r, tracking) - p).cwiseAbs().maxCoeff(), 1e-12);
    // The same angles come out of every representation.
    EXPECT_TRUE(raw.ToAngles(r).rotation[kUAL].isApprox(tracking.ToAngles(p).rotation[kUAL]));
  }
}

TEST(ParameterSet, ClampRespectsLimitsAndWrapsRoot) {
  const ParameterSet& set = ParameterSet::Tracking();
  Eigen::VectorXd p = set.NullPose();
  p[set.Find("USL.rn")] = DegToRad(400);
  p[set.Find("UAL.rn")] = DegToRad(-400);
  p[set.Find("US.qt")] = 1.7;
  p[set.Find("BEC.rt")] = DegToRad(270);
  set.Clamp(p);
  EXPECT_NEAR(p[set.Find("USL.rn")], DegToRad(160), 1e-12);
  EXPECT_NEAR(p[set.Find("UAL.rn")], DegToRad(-158), 1e-12);
  EXPECT_DOUBLE_EQ(p[set.Find("US.qt")], 1.0);
  EXPECT_NEAR(p[set.Find("BEC.rt")], DegToRad(-90), 1e-12);
  EXPECT_TRUE(set.WithinLimits(p));
}

TEST(ParameterSet, InterFrameSigmaFromVelocityLimits) {
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd s25 = set.InterFrameSigma(25.0);
  // Knee n: 280 deg/s at 25 fps = 11.2 deg, under the cap.
  EXPECT_NEAR(s25[set.Find("USL.rn")], DegToRad(280.0 / 25.0), 1e-12);
  // Forearm t: 945 deg/s / 25 = 37.8 deg, capped at 12.5 deg (4.2).
  EXPECT_NEAR(s25[set.Find("UAL.rt")], DegToRad(12.5), 1e-12);
  // Pelvis translation: 1500 mm/s / 25 = 60 mm.
  EXPECT_NEAR(s25[set.Find("BEC.x")], 60.0, 1e-12);
  // Halving the frame rate doubles uncapped sigmas.
  const Eigen::VectorXd s50 = set.InterFrameSigma(50.0);
  EXPECT_NEAR(s25[set.Find("OSL.rn")], 2 * s50[set.Find("OSL.rn")], 1e-12);
  // No linked spine joint moves more than the cap per frame.
  for (int i = 0; i < set.size(); ++i) {
    const Parameter& p = set.parameter(i);
    if (p.kind != Parameter::Kind::kSpine) continue;
    for (int part : SpineGroupParts(p.group)) {
      const double range = DegToRad(Part(part).max_deg[p.axis] - Part(part).min_deg[p.axis]);
      EXPECT_LE(s25[i] * range, DegToRad(12.5) + 1e-12) << p.name;
    }
  }
}

}  // namespace
}  // namespace umbra::body
