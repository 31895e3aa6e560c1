// A calibrated pinhole camera with OpenCV's 5-coefficient distortion model.
//
// Conventions (those of OpenCV's calibrateCamera / projectPoints):
//  * Extrinsics map world to camera: x_cam = R * x_world + t, t in millimetres (world units).
//    The camera looks along +z_cam, x_cam points right in the image, y_cam down.
//  * Pixels: (u, v) with u to the right and v down; integer coordinates are pixel centres, so
//    the image covers [-0.5, width - 0.5) x [-0.5, height - 0.5).
//  * Nothing here assumes a particular world "up" axis.
#pragma once

#include <Eigen/Core>
#include <span>
#include <string>

namespace umbra::camera {

// OpenCV's distortion coefficients (k1, k2, p1, p2, k3): radial k1, k2, k3 and tangential p1, p2.
struct Distortion {
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;
  double k3 = 0.0;

  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
};

// A half-line in world space: origin + s * direction, s >= 0; direction has unit length.
struct Ray {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;

  Eigen::Vector3d At(double s) const { return origin + s * direction; }
  // Euclidean distance from `p` to the (infinite) line of the ray.
  double DistanceTo(const Eigen::Vector3d& p) const;
};

class Camera {
 public:
  // `camera_matrix` is OpenCV's K = [fx 0 cx; 0 fy cy; 0 0 1]; `rotation`/`translation` map world
  // to camera (see the file comment). Throws umbra::InputError (source "camera '<name>'") when
  // the size is not positive, fx or fy is not positive, K has skew or a bottom row other than
  // (0, 0, 1), anything is not finite, or `rotation` is not a rotation (orthonormal to 1e-6,
  // det +1). The calibration readers check the same things first, naming the file and key.
  Camera(std::string name, int width, int height, const Eigen::Matrix3d& camera_matrix,
         const Distortion& distortion, const Eigen::Matrix3d& rotation,
         const Eigen::Vector3d& translation);

  // A distortion-free camera at `eye` looking at `target`, with `up` (any vector not parallel to
  // the view direction) projecting upwards in the image. Focal length `focal_px` in pixels for
  // both axes; principal point at the image centre ((width - 1) / 2, (height - 1) / 2), as
  // OpenCV's getDefaultNewCameraMatrix. Throws InputError when eye == target, up is (nearly)
  // parallel to the view direction, or the size or focal length is not positive.
  static Camera LookAt(std::string name, int width, int height, double focal_px,
                       const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& up);

  const std::string& name() const { return name_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fx() const { return fx_; }
  double fy() const { return fy_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  Eigen::Matrix3d CameraMatrix() const;
  const Distortion& distortion() const { return distortion_; }
  // World -> camera rotation R and translation t (mm).
  const Eigen::Matrix3d& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }
  // R as a Rodrigues vector (OpenCV's rvec), via cv::Rodrigues.
  Eigen::Vector3d RotationVector() const;

  // Replaces the extrinsics; same checks (and InputError) as the constructor.
  void SetPose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);

  // R * world + t.
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& world) const {
    return rotation_ * world + translation_;
  }
  // z of the point in the camera frame (mm); positive in front of the camera.
  double Depth(const Eigen::Vector3d& world) const {
    return rotation_.row(2).dot(world) + translation_.z();
  }
  bool InFront(const Eigen::Vector3d& world) const { return Depth(world) > 0.0; }
  // The normalised radius sqrt(x^2 + y^2) / z at which the radial distortion folds back
  // (d(r * (1 + k1 r^2 + k2 r^4 + k3 r^6)) / dr = 0), or infinity if it never does within
  // r < 4. Beyond it the model is not invertible and its pixels are meaningless: such points,
  // far outside the field of view, can even project into the image. Tangential terms ignored.
  double FoldRadius() const { return fold_radius_; }
  // In front of the camera and inside FoldRadius: where Project means something.
  bool Projectable(const Eigen::Vector3d& world) const;
  // The camera centre in world coordinates, -R^T t.
  Eigen::Vector3d Centre() const { return centre_; }
  // Unit optical axis (+z_cam) in world coordinates.
  Eigen::Vector3d ViewDirection() const { return rotation_.row(2).transpose(); }

  // Pixel of a world point, distortion included; the same arithmetic as cv::projectPoints
  // (including its z == 0 guard). Points behind the camera give meaningless pixels: check
  // InFront or Depth where that can happen.
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const;
  // Pixel of normalised, undistorted image coordinates (x/z, y/z in the camera frame).
  Eigen::Vector2d Distort(const Eigen::Vector2d& normalized) const;

  // Projects n points for the tracking hot path: float arithmetic, no allocation. `xyz` holds
  // x0 y0 z0 x1 ... (3n floats), `uv_out` receives u0 v0 u1 ... (2n floats) and, if given,
  // `depth_out` the n camera-frame depths (so callers can reject points behind the camera).
  // Buffers must not overlap. Agrees with Project to ~1e-4 px over the image at any depth (the
  // point is taken relative to the camera centre, so float error scales with distance, not
  // with world coordinates). Like Project, it does not flag points behind the camera or beyond
  // FoldRadius; unlike it, a point with depth exactly 0 gives a non-finite pixel.
  void ProjectMany(const float* xyz, int n, float* uv_out, float* depth_out = nullptr) const;
  // Span form of the above; UMBRA_CHECKs that uv_out.size() == 2/3 xyz.size().
  void ProjectMany(std::span<const float> xyz, std::span<float> uv_out) const;

  // Normalised undistorted coordinates (x/z, y/z) of a pixel: inverts the distortion with damped
  // Newton iterations (to ~1e-15), staying inside the fold (FoldRadius), so it returns the
  // preimage within the model's valid range. Pixels no such point reaches (possible in image
  // corners when a calibration's k3 is strongly negative) give the closest reachable point.
  Eigen::Vector2d Undistort(const Eigen::Vector2d& pixel) const;
  // The world-space ray from the camera centre through `pixel`.
  Ray RayThrough(const Eigen::Vector2d& pixel) const;
  // The world point seen at `pixel` with camera-frame depth `depth` (mm).
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double depth) const;

  // Whether a pixel lies in the image, [-0.5, width - 0.5) x [-0.5, height - 0.5).
  bool InImage(const Eigen::Vector2d& pixel) const;

  // Same name and size, and each parameter group (fx fy cx cy; distortion; R; t) equal to
  // `rel_tol` relative to the group's norm (absolute where the norm is below 1).
  bool IsApprox(const Camera& other, double rel_tol = 1e-9) const;

 private:
  void Validate() const;
  void UpdateDerived();

  std::string name_;
  int width_ = 0;
  int height_ = 0;
  double fx_ = 0.0;
  double fy_ = 0.0;
  double cx_ = 0.0;
  double cy_ = 0.0;
  Distortion distortion_;
  Eigen::Matrix3d rotation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  double fold_radius_ = 0.0;

  // Float copies for ProjectMany, so its loop touches no doubles and no Eigen objects. The
  // centre is split into float hi + lo parts: (X - c_hi) - c_lo keeps x_cam = R (X - C) accurate
  // to float precision of |X - C| even when X and C are metres from the origin.
  struct Fast {
    float r[9];
    float c_hi[3];
    float c_lo[3];
    float fx, fy, cx, cy;
    float k1, k2, k3, p1, p2;
  } fast_{};
};

}  // namespace umbra::camera
