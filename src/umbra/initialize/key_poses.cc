#include "umbra/initialize/key_poses.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"
#include "umbra/body/pose_builder.h"
#include "umbra/body/shape_space.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::initialize {
namespace {

using body::ParameterSet;
using math::DegToRad;

// The initialiser's neutral stance: knees 3 degrees, arms 22 degrees out.
body::PoseBuilder Builder() { return body::PoseBuilder(3, 22); }

std::vector<KeyPose> Make() {
  std::vector<KeyPose> poses;
  poses.push_back({"standing", Builder().Clamped()});
  // Mid-stride: the front leg's heel down, the back leg pushing off; arms swing against the legs.
  auto walking = [](bool left_forward) {
    body::PoseBuilder b = Builder();
    b.Leg(left_forward, 22, 5).Leg(!left_forward, -12, 18);
    b.Arm(left_forward, -18, 18, 14).Arm(!left_forward, 18, 18, 24);
    b.SetDeg("BEC.rt", left_forward ? -4 : 4);
    return b.Clamped();
  };
  poses.push_back({"walking-left", walking(true)});
  poses.push_back({"walking-right", walking(false)});
  // On a chair: thighs horizontal, shanks vertical, hands resting on the thighs.
  {
    body::PoseBuilder b = Builder();
    b.Leg(true, 88, 88, 6).Leg(false, 88, 88, 6);
    b.Arm(true, 35, 12, 55).Arm(false, 35, 12, 55);
    poses.push_back({"seated", b.Clamped()});
  }
  {
    body::PoseBuilder b = Builder();
    b.Arm(true, 0, 165, 10).Arm(false, 0, 165, 10);
    poses.push_back({"arms-raised", b.Clamped()});
  }
  {
    body::PoseBuilder b = Builder();
    b.Arm(true, 0, 90, 5).Arm(false, 0, 90, 5);
    poses.push_back({"arms-out", b.Clamped()});
  }
  // One arm overhead (waving, reaching up, throwing), the other hanging.
  for (const bool left : {true, false}) {
    body::PoseBuilder b = Builder();
    b.Arm(left, 0, 165, 10);
    poses.push_back({left ? "left-arm-raised" : "right-arm-raised", b.Clamped()});
  }
  // Both arms reaching forwards at shoulder height (pushing, carrying, reaching out).
  {
    body::PoseBuilder b = Builder();
    b.Arm(true, 85, 10, 10).Arm(false, 85, 10, 10);
    poses.push_back({"arms-forward", b.Clamped()});
  }
  // Bent over at the hips as in picking something up (the studio's builtin "bend").
  {
    body::PoseBuilder b = Builder();
    b.SetDeg("BEC.rb", 30).Set("LS.qb", 0.68).Set("US.qb", 0.68).Set("HS.qb", 0.55);
    b.Leg(true, 38, 8).Leg(false, 38, 8).Arm(true, 62, 20, 15).Arm(false, 62, 20, 15);
    poses.push_back({"bent-over", b.Clamped()});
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
  pose[body::TrackingParam("BEC.rt")] += heading;
  pose[body::TrackingParam("BEC.x")] = pelvis_xy.x();
  pose[body::TrackingParam("BEC.y")] = pelvis_xy.y();
  pose[body::TrackingParam("BEC.z")] = 0;
  set.Clamp(pose);
  body::PoseState state(model);
  state.Update(set.ToAngles(pose));
  float lowest = std::numeric_limits<float>::infinity();
  for (const Eigen::Vector3f& v : state.WorldVertices()) lowest = std::min(lowest, v.z());
  if (!std::isfinite(lowest))  // no surface: the sole under the ball of the foot
    lowest = static_cast<float>(
        std::min(state.JointCentre(body::kFBL).z(), state.JointCentre(body::kFBR).z()) -
        body::kSoleThicknessMm);
  pose[body::TrackingParam("BEC.z")] = floor_z - lowest;
  return pose;
}

}  // namespace umbra::initialize
