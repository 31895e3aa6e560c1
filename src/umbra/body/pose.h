// Pose representations of the human model.
//
// PoseAngles holds every axis of every part (the input of forward kinematics, Eq. 3.8);
// a ParameterSet maps a compact pose vector (65, 51, 41 or 38 entries) to and from it.
// Units: millimetres for the root translation, radians for angles, [0, 1] for coupled spine
// parameters.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/body/skeleton.h"

namespace umbra::body {

struct PoseAngles {
  Eigen::Vector3d root_translation = Eigen::Vector3d::Zero();  // t_BEC in world, mm
  std::array<Eigen::Vector3d, kNumParts> rotation;             // r'_bp (t, n, b), radians

  PoseAngles() { rotation.fill(Eigen::Vector3d::Zero()); }
  bool operator==(const PoseAngles& o) const {
    return root_translation == o.root_translation && rotation == o.rotation;
  }
};

// The coupled spine regions of 3.3.1.
enum SpineGroup : int { kLowerSpine, kUpperSpine, kHeadSpine };
inline constexpr int kNumSpineGroups = 3;
// Parts linked by each region (Eq. 3.22-3.28).
const std::vector<int>& SpineGroupParts(int group);
// The group a part belongs to, or -1.
int SpineGroupOf(int part);

struct Parameter {
  enum class Kind { kTranslation, kRotation, kSpine };
  std::string name;  // e.g. "BEC.tx", "OSL.rn", "US.qb"
  Kind kind;
  int part;   // the part moved (BEC for translations; first linked part for spine groups)
  int group;  // spine group for kSpine, else -1
  int axis;   // 0, 1, 2 = x, y, z for translations; t, n, b otherwise
  double min;
  double max;
  double vmax;  // per second, same unit as the parameter
};

// A pose parameterisation: which axes are free and how the coupled spine maps (3.3.1).
class ParameterSet {
 public:
  // The sets of this project: "raw" (65), "full" (51), "tracking" (41), "upright" (38), and
  // "upper" (26 entries, 21 of them free: the upper-body experiments of 4.6.1.2 with the pelvis
  // turning on the spot, the spine, shoulder blades, shoulders and elbows; the pelvis position
  // and tilt are entries with zero velocity, the legs stay straight).
  // Throws InputError naming `option` when the name is unknown.
  static const ParameterSet& Get(std::string_view name, std::string_view option = "--set");
  static const ParameterSet& Raw();
  static const ParameterSet& Full();
  static const ParameterSet& Tracking();
  static const ParameterSet& Upright();
  static const ParameterSet& Upper();
  static std::vector<std::string_view> Names();

  std::string_view name() const { return name_; }
  int size() const { return static_cast<int>(params_.size()); }
  const std::vector<Parameter>& parameters() const { return params_; }
  const Parameter& parameter(int i) const { return params_[i]; }
  // Index of a parameter by name, or -1.
  int Find(std::string_view name) const;
  // Parameters the motion model moves (vmax > 0): the set's degrees of freedom.
  int FreeCount() const;

  // Pose vector -> all part angles. Axes outside the set are 0, spine groups outside the set
  // sit at q = 0.5 (the null pose of 3.3.1).
  PoseAngles ToAngles(const Eigen::VectorXd& pose) const;
  // All part angles -> pose vector. Spine groups are fitted by least squares over the linked
  // joints (exact when the angles came from this coupling); other axes are copied.
  Eigen::VectorXd FromAngles(const PoseAngles& angles) const;
  // Converts a pose vector of this set into another set (through PoseAngles).
  Eigen::VectorXd ConvertTo(const Eigen::VectorXd& pose, const ParameterSet& target) const;

  // The null pose (all r' = 0, spine q = 0.5) with the pelvis at `root_translation`.
  Eigen::VectorXd NullPose(const Eigen::Vector3d& root_translation = {0, 0, 1000}) const;
  // Clamps every parameter into its limits; root rotations are wrapped into (-pi, pi].
  void Clamp(Eigen::VectorXd& pose) const;
  bool WithinLimits(const Eigen::VectorXd& pose, double tolerance = 1e-9) const;

  // Per-parameter inter-frame standard deviations (3.3.2): sigma = vmax / fps, angular ones
  // capped at `cap_deg` (4.2); spine q are capped so that no linked joint exceeds `cap_deg`;
  // the root translation's vmax is kRootTranslationVmax, capped at `translation_cap_mm`.
  Eigen::VectorXd InterFrameSigma(double fps, double cap_deg = 12.5,
                                  double translation_cap_mm = 100.0) const;

  // Parts whose frame this parameter changes directly (not counting descendants).
  const std::vector<int>& MovedParts(int param) const { return moved_parts_[param]; }

  // Maximum pelvis speed assumed by the motion model (no table value exists: 3.3.2 leaves it
  // open). 1.5 m/s covers brisk walking and turning; faster motions should raise the fps.
  static constexpr double kRootTranslationVmax = 1500.0;  // mm/s

 private:
  enum class Which { kRaw, kFull, kTracking, kUpright, kUpper };
  explicit ParameterSet(Which which);

  std::string name_;
  std::vector<Parameter> params_;
  std::vector<std::vector<int>> moved_parts_;
  std::array<bool, kNumSpineGroups> coupled_groups_{};
};

}  // namespace umbra::body
