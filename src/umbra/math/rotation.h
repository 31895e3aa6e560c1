// Rotations in the RAMSIS Euler convention (thesis 3.1.1).
//
// A rotation vector r = (rt, rn, rb) in radians acts about the part's t, n, b axes, which play
// the roles of x, y, z: R = Rb * Rn * Rt = Rz(rb) * Ry(rn) * Rx(rt) (Eq. 3.3, 3.36), each factor
// the ordinary right-handed rotation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace umbra::math {

constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

// R = Rz(rb) * Ry(rn) * Rx(rt) (Eq. 3.36).
Eigen::Matrix3d EulerTnbToMatrix(const Eigen::Vector3d& r);

// Inverse of EulerTnbToMatrix (Eq. 3.37-3.42). Returns the solution with rn in [-pi/2, pi/2].
// At gimbal lock (|r31| within `gimbal_tolerance` of 1) rt and rb are coupled; rb is set to 0
// and rt carries the whole rotation (Eq. 3.40-3.42).
Eigen::Vector3d MatrixToEulerTnb(const Eigen::Matrix3d& m, double gimbal_tolerance = 1e-9);

// Wraps an angle into (-pi, pi].
double WrapAngle(double a);

// The closest rotation matrix (in the Frobenius sense) to an arbitrary 3x3 matrix, via SVD.
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

}  // namespace umbra::math
