// Poses of the tracking set from a few intuitive angles (degrees): hip flexion (thigh
// forwards), knee flexion, and arms by their swing forwards and sideways. The studio's builtin
// motions and the initialiser's key poses are built this way.
#pragma once

#include <Eigen/Core>

namespace umbra::body {

class PoseBuilder {
 public:
  // The tracking set's null pose at the origin, knees flexed `knee_deg`, arms hanging
  // `arm_abduct_deg` out to the side with elbows flexed 12 degrees.
  explicit PoseBuilder(double knee_deg = 2, double arm_abduct_deg = 25);

  // A parameter of the tracking set by name (internal units: radians, mm); UMBRA_CHECKs the name.
  PoseBuilder& Set(const char* name, double value);
  PoseBuilder& SetDeg(const char* name, double deg);
  // Hip flexion (thigh forwards), knee flexion and hip abduction (outwards), degrees.
  PoseBuilder& Leg(bool left, double hip, double knee, double abduct = 2);
  // The upper arm swung `forward` degrees in the sagittal plane and `abduct` degrees sideways
  // (in the clavicle frame, whose t axis slopes 10 degrees down), elbow flexed `elbow`.
  PoseBuilder& Arm(bool left, double forward, double abduct, double elbow);

  const Eigen::VectorXd& pose() const { return pose_; }
  // The pose clamped to the tracking set's joint limits.
  Eigen::VectorXd Clamped() const;

 private:
  Eigen::VectorXd pose_;
};

// Index of a tracking-set parameter by name; UMBRA_CHECKs that it exists.
int TrackingParam(const char* name);

}  // namespace umbra::body
