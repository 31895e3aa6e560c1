// Retargeting: fits umbra's body to a BVH recording. First the subject's inner lengths, once,
// from the recording's bone lengths; then every frame's pose in a chosen parameter set, by
// least squares on corresponding joint positions (Ceres, limits as bounds, warm start from the
// previous frame). Parameters the motion model never moves (no velocity in Table 3.4, as the
// shoulder blades' twist) keep their starting value: the null pose (the pelvis: from the hips).
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "umbra/io/bvh.h"
#include "umbra/io/joint_track.h"
#include "umbra/io/motion_file.h"

namespace umbra::io {

struct RetargetOptions {
  const body::ParameterSet* set = &body::ParameterSet::Tracking();
  // Output frame rate; 0 keeps the file's own.
  double fps = 25.0;
  // Millimetres per file unit; 0 fits it so the subject has the mean male's overall size (BVH
  // files carry no unit: the CMU conversions differ by a factor of 4.6).
  double unit_mm = 0.0;
  // Frames [start, start + count) of the resampled motion; count < 0 means all.
  int start = 0;
  int count = -1;
  int max_iterations = 100;
  // Drops a first frame that is a rest pose (the T-pose many CMU conversions start with; see
  // HasLeadingRestPose) before resampling.
  bool drop_rest_pose = true;
  // Weight of the pull towards the previous frame's pose, in mm per radian (or per unit of q):
  // it keeps parameters the joint positions cannot observe (e.g. upper-arm torsion with a
  // straight elbow) from drifting, and costs ~1 mm for a 0.1 rad change.
  double temporal_prior_mm_per_rad = 10.0;
  // Called after each frame with (done, total).
  std::function<void(int, int)> progress;
};

// One pair of corresponding points: an umbra joint point and the BVH joint at the same place.
struct JointCorrespondence {
  int umbra_point;  // index into PoseState::JointPoints()
  int bvh_joint;    // index into BvhMotion::joints
  double weight;
};

struct RetargetResult {
  Motion motion;
  double unit_mm = 0;
  std::vector<JointCorrespondence> correspondences;
  std::vector<double> mean_residual_mm;  // per frame, over the corresponding joints
  std::vector<double> max_residual_mm;   // per frame
  JointTrack targets;                    // the BVH joints, in umbra's world frame and mm
  // Time in the BVH file of the motion's first frame: the dropped rest pose plus `start`
  // (for aligning annotations made on the file's frames).
  double source_start_s = 0;
  double MeanResidual() const;
};

// Finds umbra's joints in a BVH skeleton by name (the CMU MotionBuilder, ASF and DAZ-style
// conventions, and the CC_Base rig of Character Creator). Throws InputError naming `source` when
// fewer than the legs, arms and head can be matched.
std::vector<JointCorrespondence> MatchJoints(const BvhMotion& bvh, const std::string& source);

// The number of leading frames that are a rest pose and its blend into the motion (the T-pose
// many CMU conversions start with): frames whose step to the next exceeds ten times the usual
// frame-to-frame motion and a percent of the body's size. 0 when the motion starts at once.
int LeadingRestPoseFrames(const BvhMotion& bvh);
bool HasLeadingRestPose(const BvhMotion& bvh);
// The motion without its first `count` frames.
BvhMotion DropFirstFrames(const BvhMotion& bvh, int count);

// BVH world (y up, subject facing +z) to umbra world (x forward, y left, z up).
Eigen::Matrix3d BvhToUmbraWorld();

RetargetResult Retarget(const BvhMotion& bvh, const std::string& source,
                        const RetargetOptions& options = {});

// umbra's skeleton as BVH: one joint per body part (part frames as joint frames, ZYX channels,
// which is Eq. 3.36's order), end sites at the toe and finger tips and the line of sight, y up,
// millimetres. Read back, it reproduces PoseState's joint positions.
BvhMotion MotionToBvh(const Motion& motion);

// frames, fps, parameter_set, mean_residual_mm, max_residual_mm (the worst frame's), unit_mm,
// matched_joints.
nlohmann::json ToJson(const RetargetResult& result);

}  // namespace umbra::io
