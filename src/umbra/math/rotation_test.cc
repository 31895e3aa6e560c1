#include "umbra/math/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace umbra::math {
namespace {

Eigen::Matrix3d Rx(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }
Eigen::Matrix3d Ry(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d Rz(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

TEST(EulerTnb, MatchesProductOfAxisRotations) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d r(u(rng), u(rng), u(rng));
    const Eigen::Matrix3d expected = Rz(r[2]) * Ry(r[1]) * Rx(r[0]);
    EXPECT_LT((EulerTnbToMatrix(r) - expected).norm(), 1e-14);
  }
}

TEST(EulerTnb, RoundTripRandomAngles) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::uniform_real_distribution<double> half(-0.5 * kPi + 1e-3, 0.5 * kPi - 1e-3);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d r(u(rng), half(rng), u(rng));
    const Eigen::Vector3d back = MatrixToEulerTnb(EulerTnbToMatrix(r));
    // Angles agree up to 2 pi wrapping; the matrix is the real invariant.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(WrapAngle(back[k] - r[k]), 0.0, 1e-9);
  }
}

TEST(EulerTnb, RoundTripAtGimbalLock) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (double rn : {0.5 * kPi, -0.5 * kPi}) {
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d r(u(rng), rn, u(rng));
      const Eigen::Matrix3d m = EulerTnbToMatrix(r);
      const Eigen::Vector3d back = MatrixToEulerTnb(m);
      EXPECT_EQ(back[2], 0.0);  // Eq. 3.40: rb is set to zero.
      EXPECT_NEAR(back[1], rn, 1e-12);
      // The extracted angles must reproduce the same rotation.
      EXPECT_LT((EulerTnbToMatrix(back) - m).norm(), 1e-9);
    }
  }
}

TEST(EulerTnb, RoundTripPreservesMatrixForAnyRotation) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    const Eigen::Matrix3d m = q.normalized().toRotationMatrix();
    EXPECT_LT((EulerTnbToMatrix(MatrixToEulerTnb(m)) - m).norm(), 1e-9);
  }
}

TEST(NearestRotation, ProjectsPerturbedRotation) {
  const Eigen::Matrix3d r = EulerTnbToMatrix({0.3, -0.2, 1.0});
  Eigen::Matrix3d noisy = r;
  noisy(0, 1) += 1e-3;
  const Eigen::Matrix3d p = NearestRotation(noisy);
  EXPECT_NEAR(p.determinant(), 1.0, 1e-12);
  EXPECT_LT((p * p.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_LT((p - r).norm(), 2e-3);
}

TEST(WrapAngle, StaysInHalfOpenInterval) {
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 1e-15);
}

}  // namespace
}  // namespace umbra::math
