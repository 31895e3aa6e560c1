#include "umbra/initialize/key_poses.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"
#include "umbra/body/shape_space.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::initialize {
namespace {

using body::ParameterSet;
using math::DegToRad;

int Param(const char* name) {
  const int i = ParameterSet::Tracking().Find(name);
  UMBRA_CHECK(i >= 0, std::string("tracking set lacks ") + name);
  return i;
}

// Key poses from a few intuitive angles (degrees), as the builtin motions of the studio build
// theirs: hip flexion (thigh forwards), knee flexion, and arms by their swing forwards and
// sideways.
class Builder {
 public:
  Builder() : pose_(ParameterSet::Tracking().NullPose(Eigen::Vector3d::Zero())) {
    Leg(true, 0, 3);
    Leg(false, 0, 3);
    Arm(true, 0, 22, 12);
    Arm(false, 0, 22, 12);
  }
  Builder& Set(const char* name, double value) {
    pose_[Param(name)] = value;
    return *this;
  }
  Builder& Deg(const char* name, double deg) { return Set(name, DegToRad(deg)); }
  Builder& Leg(bool left, double hip, double knee, double abduct = 2) {
    Deg(left ? "OSL.rb" : "OSR.rb", hip);
    Deg(left ? "USL.rn" : "USR.rn", knee);
    Deg(left ? "OSL.rn" : "OSR.rn", left ? abduct : -abduct);
    return *this;
  }
  // The upper arm swung `forward` degrees in the sagittal plane and `abduct` degrees sideways
  // (in the clavicle frame: t out, n forward, b down), elbow flexed `elbow`. The direction
  // d = (cos rb cos rn, sin rb cos rn, -sin rn) of R = Rz(rb) Ry(rn) Rx(rt) (Eq. 3.36) fixes
  // rn and rb.
  Builder& Arm(bool left, double forward, double abduct, double elbow) {
    const double a = DegToRad(forward), b = DegToRad(abduct);
    const Eigen::Vector3d d(std::sin(b) * std::cos(a), std::sin(a), std::cos(b) * std::cos(a));
    const double rn = -std::asin(std::clamp(d.z(), -1.0, 1.0));
    const double rb = std::atan2(d.y(), d.x());
    Set(left ? "OAL.rn" : "OAR.rn", left ? rn : -rn);
    Set(left ? "OAL.rb" : "OAR.rb", rb);
    Deg(left ? "UAL.rn" : "UAR.rn", -elbow);
    return *this;
  }
  Eigen::VectorXd Done() const {
    Eigen::VectorXd p = pose_;
    ParameterSet::Tracking().Clamp(p);
    return p;
  }

 private:
  Eigen::VectorXd pose_;
};

std::vector<KeyPose> Make() {
  std::vector<KeyPose> poses;
  poses.push_back({"standing", Builder().Done()});
  // Mid-stride: the front leg's heel down, the back leg pushing off; arms swing against the legs.
  auto walking = [](bool left_forward) {
    Builder b;
    b.Leg(left_forward, 22, 5).Leg(!left_forward, -12, 18);
    b.Arm(left_forward, -18, 18, 14).Arm(!left_forward, 18, 18, 24);
    b.Deg("BEC.rt", left_forward ? -4 : 4);
    return b.Done();
  };
  poses.push_back({"walking-left", walking(true)});
  poses.push_back({"walking-right", walking(false)});
  // On a chair: thighs horizontal, shanks vertical, hands resting on the thighs.
  {
    Builder b;
    b.Leg(true, 88, 88, 6).Leg(false, 88, 88, 6);
    b.Arm(true, 35, 12, 55).Arm(false, 35, 12, 55);
    poses.push_back({"seated", b.Done()});
  }
  {
    Builder b;
    b.Arm(true, 0, 165, 10).Arm(false, 0, 165, 10);
    poses.push_back({"arms-raised", b.Done()});
  }
  {
    Builder b;
    b.Arm(true, 0, 90, 5).Arm(false, 0, 90, 5);
    poses.push_back({"arms-out", b.Done()});
  }
  // One arm overhead (waving, reaching up, throwing), the other hanging.
  for (const bool left : {true, false}) {
    Builder b;
    b.Arm(left, 0, 165, 10);
    poses.push_back({left ? "left-arm-raised" : "right-arm-raised", b.Done()});
  }
  // Both arms reaching forwards at shoulder height (pushing, carrying, reaching out).
  {
    Builder b;
    b.Arm(true, 85, 10, 10).Arm(false, 85, 10, 10);
    poses.push_back({"arms-forward", b.Done()});
  }
  // Bent over at the hips as in picking something up (the studio's builtin "bend").
  {
    Builder b;
    b.Deg("BEC.rb", 30).Set("LS.qb", 0.68).Set("US.qb", 0.68).Set("HS.qb", 0.55);
    b.Leg(true, 38, 8).Leg(false, 38, 8).Arm(true, 62, 20, 15).Arm(false, 62, 20, 15);
    poses.push_back({"bent-over", b.Done()});
  }
  return poses;
}

}  // namespace

const std::vector<KeyPose>& KeyPoses() {
  static const std::vector<KeyPose> poses = Make();
  return poses;
}

Eigen::VectorXd PlaceKeyPose(const body::BodyModel& model, const Eigen::VectorXd& key,
                             double heading, const Eigen::Vector2d& pelvis_xy, double floor_z) {
  const ParameterSet& set = ParameterSet::Tracking();
  UMBRA_CHECK(key.size() == set.size(), "PlaceKeyPose: not a tracking-set pose");
  Eigen::VectorXd pose = key;
  pose[Param("BEC.rt")] += heading;
  pose[Param("BEC.x")] = pelvis_xy.x();
  pose[Param("BEC.y")] = pelvis_xy.y();
  pose[Param("BEC.z")] = 0;
  set.Clamp(pose);
  body::PoseState state(model);
  state.Update(set.ToAngles(pose));
  float lowest = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& v : state.WorldVertices()) lowest = std::min(lowest, v.z());
  if (!std::isfinite(lowest))  // no surface: the sole under the ball of the foot
    lowest = static_cast<float>(
        std::min(state.JointCentre(body::kFBL).z(), state.JointCentre(body::kFBR).z()) -
        body::kSoleThicknessMm);
  pose[Param("BEC.z")] = floor_z - lowest;
  return pose;
}

}  // namespace umbra::initialize
