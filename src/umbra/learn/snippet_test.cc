// Motion snippets (Eq. 6.1-6.5): invariant to a rigid motion of the whole body, the distance a
// metric, the 2 cm filter and the padding of a short history.
#include "umbra/learn/snippet.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "umbra/math/rotation.h"
#include "umbra/sim/builtin_motion.h"

namespace umbra::learn {
namespace {

// Applies the rigid motion x -> q x + shift to a pose (through its root).
Eigen::VectorXd MoveRigidly(const body::ParameterSet& set, const Eigen::VectorXd& pose,
                            const Eigen::Matrix3d& q, const Eigen::Vector3d& shift) {
  Eigen::VectorXd out = pose;
  int r[3], t[3];
  for (int a = 0; a < 3; ++a) {
    r[a] = set.Find(std::string("BEC.r") + "tnb"[a]);
    t[a] = set.Find(std::string("BEC.") + "xyz"[a]);
  }
  const Eigen::Matrix3d& base = body::PelvisBaseOrientation();
  const Eigen::Matrix3d world = base * math::EulerTnbToMatrix({pose[r[0]], pose[r[1]], pose[r[2]]});
  const Eigen::Vector3d e = math::MatrixToEulerTnb(base.transpose() * q * world);
  const Eigen::Vector3d x = q * Eigen::Vector3d(pose[t[0]], pose[t[1]], pose[t[2]]) + shift;
  for (int a = 0; a < 3; ++a) out[r[a]] = e[a], out[t[a]] = x[a];
  return out;
}

std::vector<std::vector<float>> Snippets(const io::Motion& m, int length = 7) {
  const JointComputer joints(*m.set);
  MotionHistory history(length);
  std::vector<std::vector<float>> out;
  for (const auto& p : m.poses)
    if (history.Add(joints.Compute(p)) && history.full()) out.push_back(history.Snippet());
  return out;
}

TEST(Snippet, InvariantToARigidMotionOfTheWholeBody) {
  const io::Motion walk = sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  const Eigen::Matrix3d q = (Eigen::AngleAxisd(2.1, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 1, 0).normalized()))
                                .toRotationMatrix();
  io::Motion moved = walk;
  for (auto& p : moved.poses) p = MoveRigidly(*walk.set, p, q, {3000, -1200, 250});
  const auto a = Snippets(walk), b = Snippets(moved);
  ASSERT_EQ(a.size(), b.size());  // the 2 cm filter sees the same steps
  ASSERT_GT(a.size(), 20u);
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, SnippetDistance(a[i].data(), b[i].data(), SnippetSize(7)));
  // Float storage of coordinates up to ~2 m: a few micrometres.
  EXPECT_LT(worst, 0.01);
  // The world positions themselves did move.
  const JointComputer joints(*walk.set);
  EXPECT_GT(MeanJointStep(joints.Compute(walk.poses[0]), joints.Compute(moved.poses[0])), 1000);
}

TEST(Snippet, NewestPelvisAtTheOriginOfItsOwnFrame) {
  const io::Motion walk = sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  const auto s = Snippets(walk);
  const int n = kSnippetJoints * 7;
  const int bec = 6 * kSnippetJoints + body::kBEC;  // newest pose, part BEC
  for (const auto& v : s) {
    EXPECT_NEAR(v[bec], 0, 1e-3);
    EXPECT_NEAR(v[n + bec], 0, 1e-3);
    EXPECT_NEAR(v[2 * n + bec], 0, 1e-3);
  }
}

TEST(Snippet, DistanceIsAMetric) {
  std::vector<std::vector<float>> all;
  for (const char* name : {"walk-circle", "wave", "bend", "turn"}) {
    const auto s = Snippets(sim::MakeBuiltinMotion(name, body::Shape::MeanMale()));
    all.insert(all.end(), s.begin(), s.end());
  }
  ASSERT_GT(all.size(), 60u);
  const int size = SnippetSize(7);
  auto d = [&](size_t i, size_t j) { return SnippetDistance(all[i].data(), all[j].data(), size); };
  for (size_t i = 0; i < all.size(); i += 3) {
    EXPECT_EQ(d(i, i), 0.0);
    for (size_t j = 1; j < all.size(); j += 7) {
      EXPECT_NEAR(d(i, j), d(j, i), 1e-9 * (1 + d(i, j)));
      for (size_t k = 2; k < all.size(); k += 11)
        EXPECT_LE(d(i, k), d(i, j) + d(j, k) + 1e-6) << i << " " << j << " " << k;
    }
  }
}

TEST(Snippet, DistanceIsTheMeanJointDistance) {
  // Two snippets that differ by a shift of one joint of one pose by 196 mm: mean 1 mm.
  std::vector<float> a(SnippetSize(7), 0.0f), b = a;
  const int n = kSnippetJoints * 7;
  b[5] = 120, b[n + 5] = -80, b[2 * n + 5] = std::sqrt(196.0 * 196 - 120 * 120 - 80 * 80);
  EXPECT_NEAR(SnippetDistance(a.data(), b.data(), SnippetSize(7)), 1.0, 1e-6);
  // The bounded variant agrees below its bound and exceeds it otherwise.
  EXPECT_NEAR(SnippetDistanceBounded(a.data(), b.data(), SnippetSize(7), 2.0), 1.0, 1e-6);
  EXPECT_GT(SnippetDistanceBounded(a.data(), b.data(), SnippetSize(7), 0.5), 0.5);
}

TEST(Snippet, Avx2AndSse2DistancesAgreeBitForBit) {
  if (!detail::HaveAvx2()) GTEST_SKIP() << "no AVX2 on this processor";
  std::vector<float> a(3 * 200), b(3 * 200);
  for (size_t i = 0; i < a.size(); ++i) {
    a[i] = std::sin(0.37 * i) * 900.0f;
    b[i] = std::cos(0.11 * i) * 700.0f;
  }
  for (int begin : {0, 3, 56})
    for (int end : {200, 140, 61})
      EXPECT_EQ(detail::JointDistanceSum(a.data(), b.data(), 200, begin, end, true),
                detail::JointDistanceSum(a.data(), b.data(), 200, begin, end, false));
}

TEST(MotionHistory, DropsPosesThatMovedLessThanTwoCentimetres) {
  const io::Motion walk = sim::MakeBuiltinMotion("walk-circle", body::Shape::MeanMale());
  const JointComputer joints(*walk.set);
  MotionHistory history(7, 20.0);
  const PoseJoints p0 = joints.Compute(walk.poses[0]);
  EXPECT_TRUE(history.Add(p0));
  EXPECT_FALSE(history.Add(p0));  // did not move
  // A pure pelvis shift of 15 mm moves every joint 15 mm: dropped; 25 mm: kept.
  Eigen::VectorXd shifted = walk.poses[0];
  shifted[walk.set->Find("BEC.x")] += 15;
  EXPECT_FALSE(history.Add(joints.Compute(shifted)));
  shifted[walk.set->Find("BEC.x")] += 10;
  EXPECT_TRUE(history.Add(joints.Compute(shifted)));
  EXPECT_EQ(history.kept(), 2);
  EXPECT_FALSE(history.full());
  // Padding: the five missing poses are copies of the oldest, so the snippet's first six pose
  // blocks are equal.
  const auto s = history.Snippet();
  const int n = kSnippetJoints * 7;
  for (int j = 1; j < 6; ++j)
    for (int p = 0; p < kSnippetJoints; ++p)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(s[c * n + j * kSnippetJoints + p], s[c * n + p]);
}

}  // namespace
}  // namespace umbra::learn
