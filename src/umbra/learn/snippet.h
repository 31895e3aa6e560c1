// Spatio-temporal motion snippets (thesis 6.1.1, Eq. 6.1-6.5): the 28 joint positions of the
// s most recent poses, all in the pelvis frame of the newest one, so that a motion pattern is
// recognised wherever and in whichever direction it was performed.
//
// Joint positions are computed on a reference body (the mean male unless told otherwise), not
// on the subject's own shape: the thesis normalises cross-subject motion this way (6.2.3), and
// it makes snippets of tracked, retargeted and simulated motion comparable.
//
// Storage: a snippet is 3 * 28 * s floats laid out as all x, then all y, then all z, each block
// ordered by pose (oldest first) and then by body part (Table 3.1 order), so the distance of
// Eq. 6.5 runs over three contiguous arrays.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/kinematics.h"
#include "umbra/body/pose.h"

namespace umbra::learn {

inline constexpr int kDefaultSnippetLength = 7;  // s (6.2)
inline constexpr double kMinPoseStepMm = 20.0;   // poses that moved less are dropped (6.1.1)
inline constexpr int kSnippetJoints = body::kNumParts;

// The 28 joint centres of one pose in the world (mm) and its pelvis frame H_BEC.
struct PoseJoints {
  Eigen::Matrix<double, 3, kSnippetJoints> world;
  Eigen::Isometry3d pelvis = Eigen::Isometry3d::Identity();
};

// Forward kinematics of pose vectors on a fixed reference body.
class JointComputer {
 public:
  explicit JointComputer(const body::ParameterSet& set,
                         const body::Shape& reference = body::Shape::MeanMale());
  const body::ParameterSet& set() const { return *set_; }
  PoseJoints Compute(const Eigen::VectorXd& pose) const;

 private:
  const body::ParameterSet* set_;
  std::shared_ptr<const body::BodyModel> model_;
};

// Mean Euclidean distance between corresponding world joints of two poses (the 2 cm test).
double MeanJointStep(const PoseJoints& a, const PoseJoints& b);

// Number of floats of a snippet of `length` poses.
inline int SnippetSize(int length) { return 3 * kSnippetJoints * length; }

// Eq. 6.1-6.4: `poses` oldest first; every joint is expressed in the pelvis frame of the last.
// Writes SnippetSize(poses.size()) floats to `out`.
void MakeSnippet(const std::vector<const PoseJoints*>& poses, float* out);
std::vector<float> MakeSnippet(const std::vector<const PoseJoints*>& poses);

// Eq. 6.5: the mean Euclidean distance over all joints of all poses, mm. `size` is
// SnippetSize(length).
double SnippetDistance(const float* a, const float* b, int size);
// As SnippetDistance, but stops once the distance is certain to exceed `bound` and then returns
// any value above it.
double SnippetDistanceBounded(const float* a, const float* b, int size, double bound);

namespace detail {
// The two implementations behind SnippetDistance (AVX2 where the processor has it, else SSE2),
// exposed for the test that they agree bit for bit.
bool HaveAvx2();
float JointDistanceSum(const float* a, const float* b, int n, int begin, int end, bool avx2);
}  // namespace detail

// The recent motion history of a tracked or replayed sequence (6.1.1, 6.1.2): a pose is kept
// when it moved at least `min_step_mm` from the last kept one; the snippet is built from the
// last `length` kept poses, padded with duplicates of the oldest when fewer exist.
class MotionHistory {
 public:
  explicit MotionHistory(int length = kDefaultSnippetLength, double min_step_mm = kMinPoseStepMm);

  // Offers a pose; returns true when it was kept (the first one always is).
  bool Add(const PoseJoints& pose);
  void Clear() { kept_.clear(); }
  int length() const { return length_; }
  int kept() const { return static_cast<int>(kept_.size()); }
  bool empty() const { return kept_.empty(); }
  // True once `length` poses have been kept.
  bool full() const { return static_cast<int>(kept_.size()) >= length_; }
  const PoseJoints& newest() const { return kept_.back(); }
  std::vector<float> Snippet() const;

 private:
  int length_;
  double min_step_mm_;
  std::deque<PoseJoints> kept_;  // at most length_
};

}  // namespace umbra::learn
