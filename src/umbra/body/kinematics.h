// Forward kinematics (Eq. 3.1/3.2) with caching of part-dependent calculations (3.3.3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <bitset>
#include <cstdint>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"

namespace umbra::body {

using PartMask = std::bitset<kNumParts>;

// The fixed orientation of the pelvis frame in the world for r'_BEC = 0: t = up (+z),
// n = forward (+x), b = left (+y). World axes: x forward, y left, z up (mm).
const Eigen::Matrix3d& PelvisBaseOrientation();

// All part frames of a pose, computed from scratch (Eq. 3.1/3.2).
std::array<Eigen::Isometry3d, kNumParts> ComputePartFrames(const BodyModel& model,
                                                           const PoseAngles& angles);

// A pose evaluated on a body: part frames, joint points and world vertices. Update() recomputes
// only the parts whose angles changed and their descendants (3.3.3); vertices are refreshed
// lazily, per part, when asked for.
class PoseState {
 public:
  explicit PoseState(const BodyModel& model);

  // Sets the pose. Returns the parts whose frames were recomputed.
  PartMask Update(const PoseAngles& angles);
  // Recomputes everything regardless of the cache (for tests and after a shape change).
  void UpdateAll(const PoseAngles& angles);

  const BodyModel& model() const { return *model_; }
  const PoseAngles& angles() const { return angles_; }
  const Eigen::Isometry3d& frame(int part) const { return frames_[part]; }
  const std::array<Eigen::Isometry3d, kNumParts>& frames() const { return frames_; }
  // Frame of a part with its tangential rotation scaled by tau (Eq. 3.16).
  Eigen::Isometry3d TwistedFrame(int part, double tau) const;

  Eigen::Vector3d JointCentre(int part) const { return frames_[part].translation(); }
  Eigen::Vector3d EndPoint(int point) const;
  // The 28 joint centres followed by the 9 end points (mm, world).
  std::array<Eigen::Vector3d, kNumJointPoints> JointPoints() const;

  // World vertices of the outer surface (Eq. 3.7 with torsion), refreshed for changed parts.
  const std::vector<Eigen::Vector3f>& WorldVertices();
  // Counts recomputed part frames since construction (for tests and benchmarks).
  std::uint64_t frames_computed() const { return frames_computed_; }
  // A per-part counter that increases whenever the part's frame changes; lets consumers such
  // as projection caches see which parts to refresh.
  std::uint64_t part_version(int part) const { return part_version_[part]; }

 private:
  void ComputePart(int part);
  void RefreshVertices(int part);

  const BodyModel* model_;
  PoseAngles angles_;
  std::array<Eigen::Isometry3d, kNumParts> frames_;
  // H_parent * T_bp * P'_bp, the part of Eq. 3.2 before the rotation (reused by torsion).
  std::array<Eigen::Isometry3d, kNumParts> pre_rotation_;
  std::array<std::uint64_t, kNumParts> part_version_{};
  std::array<std::uint64_t, kNumParts> vertex_version_{};
  std::vector<Eigen::Vector3f> world_vertices_;
  std::uint64_t frames_computed_ = 0;
  bool valid_ = false;
};

}  // namespace umbra::body
