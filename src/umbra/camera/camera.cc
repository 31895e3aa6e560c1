#include "umbra/camera/camera.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>
#include <utility>

#include "umbra/util/error.h"

namespace umbra::camera {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// ||a - b|| <= tol * max(1, ||a||, ||b||): relative for large groups, absolute for tiny ones
// (distortion and rotation entries hover near zero, where a purely relative test means nothing).
template <typename A, typename B>
bool GroupClose(const A& a, const B& b, double tol) {
  const double scale = std::max({1.0, a.norm(), b.norm()});
  return (a - b).norm() <= tol * scale;
}

Eigen::Matrix<double, 5, 1> AsVector(const Distortion& d) {
  Eigen::Matrix<double, 5, 1> v;
  v << d.k1, d.k2, d.p1, d.p2, d.k3;
  return v;
}

// Smallest r in (0, 4) where d(r c(r)) / dr = 1 + 3 k1 s + 5 k2 s^2 + 7 k3 s^3 (s = r^2) reaches
// zero, by a scan and bisection; infinity if none.
double ComputeFoldRadius(const Distortion& d) {
  auto slope = [&](double s) { return 1 + s * (3 * d.k1 + s * (5 * d.k2 + s * 7 * d.k3)); };
  constexpr double kMaxS = 16.0, kStep = 1e-3;
  for (double lo = 0.0; lo < kMaxS; lo += kStep) {
    double hi = lo + kStep;
    if (slope(hi) > 0.0) continue;
    double a = lo;
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (a + hi);
      (slope(mid) > 0.0 ? a : hi) = mid;
    }
    return std::sqrt(a);
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

double Ray::DistanceTo(const Eigen::Vector3d& p) const {
  return direction.cross(p - origin).norm() / direction.norm();
}

Camera::Camera(std::string name, int width, int height, const Eigen::Matrix3d& camera_matrix,
               const Distortion& distortion, const Eigen::Matrix3d& rotation,
               const Eigen::Vector3d& translation)
    : name_(std::move(name)),
      width_(width),
      height_(height),
      fx_(camera_matrix(0, 0)),
      fy_(camera_matrix(1, 1)),
      cx_(camera_matrix(0, 2)),
      cy_(camera_matrix(1, 2)),
      distortion_(distortion),
      rotation_(rotation),
      translation_(translation) {
  const std::string source = "camera '" + name_ + "'";
  if (!camera_matrix.allFinite()) throw InputError(source, "camera matrix", "not finite");
  // cv::projectPoints ignores skew and K's bottom row; accepting them would make Project and
  // OpenCV silently disagree.
  if (camera_matrix(0, 1) != 0.0 || camera_matrix(1, 0) != 0.0 || camera_matrix(2, 0) != 0.0 ||
      camera_matrix(2, 1) != 0.0 || camera_matrix(2, 2) != 1.0) {
    throw InputError(source, "camera matrix", "expected [fx 0 cx; 0 fy cy; 0 0 1] (no skew)");
  }
  Validate();
  UpdateDerived();
  fold_radius_ = ComputeFoldRadius(distortion_);
}

Camera Camera::LookAt(std::string name, int width, int height, double focal_px,
                      const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                      const Eigen::Vector3d& up) {
  const std::string source = "Camera::LookAt";
  const std::string where = "camera '" + name + "'";
  if (!(focal_px > 0.0) || !std::isfinite(focal_px)) {
    throw InputError(source, where, "focal length must be positive, got " + Num(focal_px));
  }
  if (!eye.allFinite() || !target.allFinite() || !up.allFinite()) {
    throw InputError(source, where, "eye, target and up must be finite");
  }
  const Eigen::Vector3d forward = target - eye;
  if (!(forward.norm() > 0.0)) throw InputError(source, where, "eye and target coincide");
  const Eigen::Vector3d z = forward.normalized();
  // Image y points down, so y_cam is minus the part of `up` orthogonal to the view.
  const Eigen::Vector3d up_perp = up - up.dot(z) * z;
  if (!(up_perp.norm() > 1e-9 * up.norm())) {
    throw InputError(source, where, "up is zero or parallel to the view direction");
  }
  const Eigen::Vector3d y = -up_perp.normalized();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Matrix3d r;
  r.row(0) = x.transpose();
  r.row(1) = y.transpose();
  r.row(2) = z.transpose();
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = focal_px;
  k(1, 1) = focal_px;
  k(0, 2) = 0.5 * (width - 1);
  k(1, 2) = 0.5 * (height - 1);
  return Camera(std::move(name), width, height, k, Distortion{}, r, -r * eye);
}

Eigen::Matrix3d Camera::CameraMatrix() const {
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = fx_;
  k(1, 1) = fy_;
  k(0, 2) = cx_;
  k(1, 2) = cy_;
  return k;
}

Eigen::Vector3d Camera::RotationVector() const {
  cv::Matx33d r;
  cv::eigen2cv(rotation_, r);
  cv::Vec3d rvec;
  cv::Rodrigues(r, rvec);
  return Eigen::Vector3d(rvec[0], rvec[1], rvec[2]);
}

void Camera::SetPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) {
  const Eigen::Matrix3d old_r = rotation_;
  const Eigen::Vector3d old_t = translation_;
  rotation_ = rotation;
  translation_ = translation;
  try {
    Validate();
  } catch (...) {
    rotation_ = old_r;
    translation_ = old_t;
    throw;
  }
  UpdateDerived();
}

void Camera::Validate() const {
  const std::string source = "camera '" + name_ + "'";
  if (width_ <= 0 || height_ <= 0) {
    throw InputError(
        source, "image size",
        "must be positive, got " + std::to_string(width_) + "x" + std::to_string(height_));
  }
  if (!(fx_ > 0.0) || !(fy_ > 0.0)) {
    throw InputError(source, "focal length",
                     "fx and fy must be positive, got " + Num(fx_) + ", " + Num(fy_));
  }
  if (!std::isfinite(fx_) || !std::isfinite(fy_) || !std::isfinite(cx_) || !std::isfinite(cy_)) {
    throw InputError(source, "camera matrix", "not finite");
  }
  if (!AsVector(distortion_).allFinite()) throw InputError(source, "distortion", "not finite");
  if (!rotation_.allFinite() || !translation_.allFinite()) {
    throw InputError(source, "extrinsics", "rotation or translation not finite");
  }
  const double ortho = (rotation_.transpose() * rotation_ - Eigen::Matrix3d::Identity()).norm();
  if (ortho > 1e-6 || rotation_.determinant() < 0.0) {
    throw InputError(source, "rotation",
                     "not a rotation matrix (|R^T R - I| = " + Num(ortho) +
                         ", det = " + Num(rotation_.determinant()) + ")");
  }
}

void Camera::UpdateDerived() {
  centre_ = -rotation_.transpose() * translation_;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) fast_.r[3 * i + j] = static_cast<float>(rotation_(i, j));
    fast_.c_hi[i] = static_cast<float>(centre_[i]);
    fast_.c_lo[i] = static_cast<float>(centre_[i] - static_cast<double>(fast_.c_hi[i]));
  }
  fast_.fx = static_cast<float>(fx_);
  fast_.fy = static_cast<float>(fy_);
  fast_.cx = static_cast<float>(cx_);
  fast_.cy = static_cast<float>(cy_);
  fast_.k1 = static_cast<float>(distortion_.k1);
  fast_.k2 = static_cast<float>(distortion_.k2);
  fast_.k3 = static_cast<float>(distortion_.k3);
  fast_.p1 = static_cast<float>(distortion_.p1);
  fast_.p2 = static_cast<float>(distortion_.p2);
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& normalized) const {
  // Term by term as OpenCV's projectPoints (calibration.cpp), so results agree to the last bits.
  const double x = normalized.x();
  const double y = normalized.y();
  const double r2 = x * x + y * y;
  const double r4 = r2 * r2;
  const double r6 = r4 * r2;
  const double a1 = 2 * x * y;
  const double a2 = r2 + 2 * x * x;
  const double a3 = r2 + 2 * y * y;
  const Distortion& d = distortion_;
  const double cdist = 1 + d.k1 * r2 + d.k2 * r4 + d.k3 * r6;
  const double xd = x * cdist + d.p1 * a1 + d.p2 * a2;
  const double yd = y * cdist + d.p1 * a3 + d.p2 * a1;
  return Eigen::Vector2d(xd * fx_ + cx_, yd * fy_ + cy_);
}

Eigen::Vector2d Camera::Project(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = ToCamera(world);
  const double iz = c.z() != 0.0 ? 1.0 / c.z() : 1.0;  // OpenCV's guard
  return Distort(Eigen::Vector2d(c.x() * iz, c.y() * iz));
}

namespace {

// An AVX2 clone chosen at load time; clang (14) cannot multiversion function templates, so its
// builds (the fuzz preset) take the default code.
#if defined(__clang__)
#define UMBRA_PROJECT_CLONES
#else
#define UMBRA_PROJECT_CLONES __attribute__((target_clones("avx2", "default")))
#endif

template <bool kWithDepth>
UMBRA_PROJECT_CLONES void ProjectManyImpl(const float* __restrict xyz, int n, float* __restrict uv,
                                          float* __restrict depth, const float* r,
                                          const float* c_hi, const float* c_lo, float fx, float fy,
                                          float cx, float cy, float k1, float k2, float k3,
                                          float p1, float p2) {
  // Locals rather than struct members: lets the compiler keep everything in registers.
  const float r0 = r[0], r1 = r[1], r2 = r[2], r3 = r[3], r4 = r[4], r5 = r[5], r6 = r[6],
              r7 = r[7], r8 = r[8];
  const float ch0 = c_hi[0], ch1 = c_hi[1], ch2 = c_hi[2];
  const float cl0 = c_lo[0], cl1 = c_lo[1], cl2 = c_lo[2];
  const float two_p1 = 2.f * p1, two_p2 = 2.f * p2;
  for (int i = 0; i < n; ++i) {
    // Relative to the centre: R X + t in float loses ~1e-3 mm to the cancellation of metre-sized
    // terms, which is 1e-3 px for points 1 m away.
    const float wx = (xyz[3 * i] - ch0) - cl0;
    const float wy = (xyz[3 * i + 1] - ch1) - cl1;
    const float wz = (xyz[3 * i + 2] - ch2) - cl2;
    const float x = r0 * wx + r1 * wy + r2 * wz;
    const float y = r3 * wx + r4 * wy + r5 * wz;
    const float z = r6 * wx + r7 * wy + r8 * wz;
    // No z == 0 guard (OpenCV's): a select here stops GCC vectorising the loop, and points in
    // the camera plane have no meaningful pixel anyway (they come out non-finite).
    const float iz = 1.f / z;
    const float a = x * iz, b = y * iz;
    const float aa = a * a, bb = b * b, ab = a * b;
    const float rr = aa + bb;
    const float radial = 1.f + rr * (k1 + rr * (k2 + rr * k3));
    const float xd = a * radial + two_p1 * ab + p2 * (rr + 2.f * aa);
    const float yd = b * radial + p1 * (rr + 2.f * bb) + two_p2 * ab;
    uv[2 * i] = fx * xd + cx;
    uv[2 * i + 1] = fy * yd + cy;
    if constexpr (kWithDepth) depth[i] = z;
  }
}

}  // namespace

void Camera::ProjectMany(const float* xyz, int n, float* uv_out, float* depth_out) const {
  const Fast& f = fast_;
  if (depth_out != nullptr) {
    ProjectManyImpl<true>(xyz, n, uv_out, depth_out, f.r, f.c_hi, f.c_lo, f.fx, f.fy, f.cx, f.cy,
                          f.k1, f.k2, f.k3, f.p1, f.p2);
  } else {
    ProjectManyImpl<false>(xyz, n, uv_out, nullptr, f.r, f.c_hi, f.c_lo, f.fx, f.fy, f.cx, f.cy,
                           f.k1, f.k2, f.k3, f.p1, f.p2);
  }
}

void Camera::ProjectMany(std::span<const float> xyz, std::span<float> uv_out) const {
  UMBRA_CHECK(xyz.size() % 3 == 0, "ProjectMany: xyz size must be a multiple of 3");
  UMBRA_CHECK(uv_out.size() == xyz.size() / 3 * 2, "ProjectMany: uv_out must hold 2 per point");
  ProjectMany(xyz.data(), static_cast<int>(xyz.size() / 3), uv_out.data());
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d target((pixel.x() - cx_) / fx_, (pixel.y() - cy_) / fy_);
  if (distortion_.IsZero()) return target;
  const Distortion& d = distortion_;
  // Distortion in normalised coordinates and its Jacobian.
  auto residual = [&](const Eigen::Vector2d& p, Eigen::Matrix2d* jac) {
    const double x = p.x(), y = p.y();
    const double r2 = x * x + y * y;
    const double c = 1 + r2 * (d.k1 + r2 * (d.k2 + r2 * d.k3));
    const double dc = d.k1 + r2 * (2 * d.k2 + 3 * r2 * d.k3);  // dc / d(r2)
    const Eigen::Vector2d dist(x * c + 2 * d.p1 * x * y + d.p2 * (r2 + 2 * x * x),
                               y * c + d.p1 * (r2 + 2 * y * y) + 2 * d.p2 * x * y);
    if (jac != nullptr) {
      (*jac)(0, 0) = c + 2 * x * x * dc + 2 * d.p1 * y + 6 * d.p2 * x;
      (*jac)(0, 1) = 2 * x * y * dc + 2 * d.p1 * x + 2 * d.p2 * y;
      (*jac)(1, 0) = 2 * x * y * dc + 2 * d.p1 * x + 2 * d.p2 * y;
      (*jac)(1, 1) = c + 2 * y * y * dc + 6 * d.p1 * y + 2 * d.p2 * x;
    }
    return Eigen::Vector2d(dist - target);
  };
  // Newton from the distorted point; halve the step while it does not reduce the residual,
  // which keeps it from jumping across a fold of the polynomial.
  Eigen::Vector2d p = target;
  Eigen::Matrix2d jac;
  Eigen::Vector2d res = residual(p, &jac);
  for (int iter = 0; iter < 50 && res.norm() > 1e-16; ++iter) {
    if (!(std::abs(jac.determinant()) > 1e-12)) break;
    const Eigen::Vector2d step = jac.inverse() * res;
    double scale = 1.0;
    bool improved = false;
    for (int h = 0; h < 30; ++h, scale *= 0.5) {
      const Eigen::Vector2d q = p - scale * step;
      Eigen::Matrix2d jq;
      const Eigen::Vector2d rq = residual(q, &jq);
      // det > 0: stay on the inner sheet, inside the fold, where the model is invertible.
      if (rq.norm() < res.norm() && jq.determinant() > 0.0) {
        p = q;
        res = rq;
        jac = jq;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  return p;
}

Ray Camera::RayThrough(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d n = Undistort(pixel);
  const Eigen::Vector3d dir_cam(n.x(), n.y(), 1.0);
  return Ray{centre_, (rotation_.transpose() * dir_cam).normalized()};
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel, double depth) const {
  const Eigen::Vector2d n = Undistort(pixel);
  const Eigen::Vector3d cam(n.x() * depth, n.y() * depth, depth);
  return rotation_.transpose() * (cam - translation_);
}

bool Camera::Projectable(const Eigen::Vector3d& world) const {
  const Eigen::Vector3d c = ToCamera(world);
  return c.z() > 0.0 && c.x() * c.x() + c.y() * c.y() < fold_radius_ * fold_radius_ * c.z() * c.z();
}

bool Camera::InImage(const Eigen::Vector2d& pixel) const {
  return pixel.x() >= -0.5 && pixel.x() < width_ - 0.5 && pixel.y() >= -0.5 &&
         pixel.y() < height_ - 0.5;
}

bool Camera::IsApprox(const Camera& other, double rel_tol) const {
  if (name_ != other.name_ || width_ != other.width_ || height_ != other.height_) return false;
  const Eigen::Vector4d ka(fx_, fy_, cx_, cy_), kb(other.fx_, other.fy_, other.cx_, other.cy_);
  return GroupClose(ka, kb, rel_tol) &&
         GroupClose(AsVector(distortion_), AsVector(other.distortion_), rel_tol) &&
         GroupClose(rotation_, other.rotation_, rel_tol) &&
         GroupClose(translation_, other.translation_, rel_tol);
}

}  // namespace umbra::camera
