#include "umbra/body/pose_builder.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "umbra/body/pose.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {

int TrackingParam(const char* name) {
  const int i = ParameterSet::Tracking().Find(name);
  UMBRA_CHECK(i >= 0, std::string("tracking set lacks ") + name);
  return i;
}

PoseBuilder::PoseBuilder(double knee_deg, double arm_abduct_deg)
    : pose_(ParameterSet::Tracking().NullPose(Eigen::Vector3d::Zero())) {
  Leg(true, 0, knee_deg);
  Leg(false, 0, knee_deg);
  Arm(true, 0, arm_abduct_deg, 12);
  Arm(false, 0, arm_abduct_deg, 12);
}

PoseBuilder& PoseBuilder::Set(const char* name, double value) {
  pose_[TrackingParam(name)] = value;
  return *this;
}

PoseBuilder& PoseBuilder::SetDeg(const char* name, double deg) {
  return Set(name, math::DegToRad(deg));
}

PoseBuilder& PoseBuilder::Leg(bool left, double hip, double knee, double abduct) {
  SetDeg(left ? "OSL.rb" : "OSR.rb", hip);
  SetDeg(left ? "USL.rn" : "USR.rn", knee);
  SetDeg(left ? "OSL.rn" : "OSR.rn", left ? abduct : -abduct);
  return *this;
}

PoseBuilder& PoseBuilder::Arm(bool left, double forward, double abduct, double elbow) {
  // The upper arm direction d in the clavicle frame (t out, n forward, b down) fixes rn and rb:
  // d = (cos rb cos rn, sin rb cos rn, -sin rn) for R = Rz(rb) Ry(rn) Rx(rt), Eq. 3.36.
  const double a = math::DegToRad(forward), b = math::DegToRad(abduct);
  const Eigen::Vector3d d(std::sin(b) * std::cos(a), std::sin(a), std::cos(b) * std::cos(a));
  const double rn = -std::asin(std::clamp(d.z(), -1.0, 1.0));
  const double rb = std::atan2(d.y(), d.x());
  Set(left ? "OAL.rn" : "OAR.rn", left ? rn : -rn);
  Set(left ? "OAL.rb" : "OAR.rb", rb);
  SetDeg(left ? "UAL.rn" : "UAR.rn", -elbow);
  return *this;
}

Eigen::VectorXd PoseBuilder::Clamped() const {
  Eigen::VectorXd p = pose_;
  ParameterSet::Tracking().Clamp(p);
  return p;
}

}  // namespace umbra::body
