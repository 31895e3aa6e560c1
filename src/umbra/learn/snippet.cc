#include "umbra/learn/snippet.h"

#include <algorithm>
#include <limits>

#include "umbra/util/error.h"

namespace umbra::learn {

JointComputer::JointComputer(const body::ParameterSet& set, const body::Shape& reference)
    : set_(&set), model_(std::make_shared<body::BodyModel>(reference)) {}

PoseJoints JointComputer::Compute(const Eigen::VectorXd& pose) const {
  UMBRA_CHECK(pose.size() == set_->size(), "pose of the wrong parameter set");
  const auto frames = body::ComputePartFrames(*model_, set_->ToAngles(pose));
  PoseJoints j;
  for (int p = 0; p < kSnippetJoints; ++p) j.world.col(p) = frames[p].translation();
  j.pelvis = frames[body::kBEC];
  return j;
}

double MeanJointStep(const PoseJoints& a, const PoseJoints& b) {
  return (a.world - b.world).colwise().norm().mean();
}

void MakeSnippet(const std::vector<const PoseJoints*>& poses, float* out) {
  UMBRA_CHECK(!poses.empty(), "a snippet needs at least one pose");
  const int s = static_cast<int>(poses.size());
  const int n = kSnippetJoints * s;
  // Eq. 6.3: H^(i,j) = H_BEC^(i)^-1 * H^(i+j); the joint location is its translation (Eq. 6.4).
  const Eigen::Isometry3d to_local = poses.back()->pelvis.inverse();
  for (int j = 0; j < s; ++j) {
    const Eigen::Matrix<double, 3, kSnippetJoints> local = to_local * poses[j]->world;
    for (int p = 0; p < kSnippetJoints; ++p) {
      const int k = j * kSnippetJoints + p;
      out[k] = static_cast<float>(local(0, p));
      out[n + k] = static_cast<float>(local(1, p));
      out[2 * n + k] = static_cast<float>(local(2, p));
    }
  }
}

std::vector<float> MakeSnippet(const std::vector<const PoseJoints*>& poses) {
  std::vector<float> out(SnippetSize(static_cast<int>(poses.size())));
  MakeSnippet(poses, out.data());
  return out;
}

namespace {
// Sum of joint distances over joints [begin, end) of the three coordinate blocks.
inline float JointDistanceSum(const float* a, const float* b, int n, int begin, int end) {
  using Map = Eigen::Map<const Eigen::ArrayXf>;
  const int len = end - begin;
  const auto dx = Map(a + begin, len) - Map(b + begin, len);
  const auto dy = Map(a + n + begin, len) - Map(b + n + begin, len);
  const auto dz = Map(a + 2 * n + begin, len) - Map(b + 2 * n + begin, len);
  return (dx.square() + dy.square() + dz.square()).sqrt().sum();
}
}  // namespace

double SnippetDistance(const float* a, const float* b, int size) {
  return SnippetDistanceBounded(a, b, size, std::numeric_limits<double>::infinity());
}

double SnippetDistanceBounded(const float* a, const float* b, int size, double bound) {
  const int n = size / 3;
  const double limit = bound * n;
  double sum = 0;
  // Pose by pose, so that the early exit and the full distance add in the same order.
  for (int begin = 0; begin < n; begin += kSnippetJoints) {
    sum += JointDistanceSum(a, b, n, begin, std::min(n, begin + kSnippetJoints));
    if (sum > limit) return sum / n;
  }
  return sum / n;
}

MotionHistory::MotionHistory(int length, double min_step_mm)
    : length_(length), min_step_mm_(min_step_mm) {
  UMBRA_CHECK(length >= 1, "snippet length must be positive");
}

bool MotionHistory::Add(const PoseJoints& pose) {
  if (!kept_.empty() && MeanJointStep(kept_.back(), pose) < min_step_mm_) return false;
  kept_.push_back(pose);
  while (static_cast<int>(kept_.size()) > length_) kept_.pop_front();
  return true;
}

std::vector<float> MotionHistory::Snippet() const {
  UMBRA_CHECK(!kept_.empty(), "no pose in the motion history");
  std::vector<const PoseJoints*> poses;
  // Missing poses are duplicates of the oldest available one (6.1.2).
  for (int k = kept(); k < length_; ++k) poses.push_back(&kept_.front());
  for (const auto& p : kept_) poses.push_back(&p);
  return MakeSnippet(poses);
}

}  // namespace umbra::learn
