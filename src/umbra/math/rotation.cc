#include "umbra/math/rotation.h"

#include <Eigen/SVD>
#include <cmath>

namespace umbra::math {

Eigen::Matrix3d EulerTnbToMatrix(const Eigen::Vector3d& r) {
  const double ct = std::cos(r[0]), st = std::sin(r[0]);
  const double cn = std::cos(r[1]), sn = std::sin(r[1]);
  const double cb = std::cos(r[2]), sb = std::sin(r[2]);
  Eigen::Matrix3d m;
  // Eq. 3.36, written out to avoid three matrix products on the hot path.
  m << cn * cb, st * sn * cb - ct * sb, ct * sn * cb + st * sb,  //
      cn * sb, st * sn * sb + ct * cb, ct * sn * sb - st * cb,   //
      -sn, st * cn, ct * cn;
  return m;
}

Eigen::Vector3d MatrixToEulerTnb(const Eigen::Matrix3d& m, double gimbal_tolerance) {
  const double r31 = m(2, 0);
  if (std::abs(r31) < 1.0 - gimbal_tolerance) {
    // Eq. 3.37-3.39: cos rn > 0 on this branch, so the division by cos rn cancels in atan2.
    const double rn = -std::asin(r31);
    const double rt = std::atan2(m(2, 1), m(2, 2));
    const double rb = std::atan2(m(1, 0), m(0, 0));
    return {rt, rn, rb};
  }
  // Gimbal lock, Eq. 3.40-3.42: rb = 0, rt absorbs the coupled rotation.
  if (r31 < 0) return {std::atan2(m(0, 1), m(0, 2)), 0.5 * kPi, 0.0};
  return {std::atan2(-m(0, 1), -m(0, 2)), -0.5 * kPi, 0.0};
}

double WrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0) a += 2.0 * kPi;
  return a - kPi;
}

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

}  // namespace umbra::math
