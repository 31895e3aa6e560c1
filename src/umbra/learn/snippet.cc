#include "umbra/learn/snippet.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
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

// Sum of joint distances over joints [begin, end) of the three coordinate blocks, in eight
// float lanes: lane l adds the joints begin + 8 i + l, the lanes are summed pairwise. The AVX2
// and the SSE2 variant perform the same IEEE operations in the same order (sqrt is exactly
// rounded, nothing is contracted), so every machine computes the same distances.
inline float SumLanes(const float lanes[8]) {
  return ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3])) +
         ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]));
}

inline void AddTail(const float* a, const float* b, int n, int k, int end, float lanes[8]) {
  for (int l = 0; k < end; ++k, ++l) {
    const float dx = a[k] - b[k], dy = a[n + k] - b[n + k], dz = a[2 * n + k] - b[2 * n + k];
    lanes[l] += std::sqrt(dx * dx + dy * dy + dz * dz);
  }
}

__attribute__((target("avx2"))) float JointDistanceSumAvx2(const float* a, const float* b, int n,
                                                           int begin, int end) {
  __m256 acc = _mm256_setzero_ps();
  int k = begin;
  for (; k + 8 <= end; k += 8) {
    const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(a + k), _mm256_loadu_ps(b + k));
    const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(a + n + k), _mm256_loadu_ps(b + n + k));
    const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(a + 2 * n + k), _mm256_loadu_ps(b + 2 * n + k));
    const __m256 sq = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                    _mm256_mul_ps(dz, dz));
    acc = _mm256_add_ps(acc, _mm256_sqrt_ps(sq));
  }
  alignas(32) float lanes[8];
  _mm256_store_ps(lanes, acc);
  AddTail(a, b, n, k, end, lanes);
  return SumLanes(lanes);
}

float JointDistanceSumSse2(const float* a, const float* b, int n, int begin, int end) {
  __m128 lo = _mm_setzero_ps(), hi = _mm_setzero_ps();
  int k = begin;
  auto lane4 = [&](int at) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(a + at), _mm_loadu_ps(b + at));
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(a + n + at), _mm_loadu_ps(b + n + at));
    const __m128 dz = _mm_sub_ps(_mm_loadu_ps(a + 2 * n + at), _mm_loadu_ps(b + 2 * n + at));
    return _mm_sqrt_ps(
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz)));
  };
  for (; k + 8 <= end; k += 8) {
    lo = _mm_add_ps(lo, lane4(k));
    hi = _mm_add_ps(hi, lane4(k + 4));
  }
  alignas(16) float lanes[8];
  _mm_store_ps(lanes, lo);
  _mm_store_ps(lanes + 4, hi);
  AddTail(a, b, n, k, end, lanes);
  return SumLanes(lanes);
}

const bool kHaveAvx2 = __builtin_cpu_supports("avx2");

inline float JointDistanceSum(const float* a, const float* b, int n, int begin, int end) {
  return kHaveAvx2 ? JointDistanceSumAvx2(a, b, n, begin, end)
                   : JointDistanceSumSse2(a, b, n, begin, end);
}

}  // namespace

namespace detail {
bool HaveAvx2() { return kHaveAvx2; }
float JointDistanceSum(const float* a, const float* b, int n, int begin, int end, bool avx2) {
  return avx2 ? JointDistanceSumAvx2(a, b, n, begin, end)
              : JointDistanceSumSse2(a, b, n, begin, end);
}
}  // namespace detail

double SnippetDistance(const float* a, const float* b, int size) {
  return SnippetDistanceBounded(a, b, size, std::numeric_limits<double>::infinity());
}

double SnippetDistanceBounded(const float* a, const float* b, int size, double bound) {
  const int n = size / 3;
  const double limit = bound * n;
  // The newest poses first (they differ most between unrelated snippets), then the rest: two
  // passes, so that the early exit and the full distance add in the same order.
  const int split = n > 2 * kSnippetJoints ? n - 2 * kSnippetJoints : 0;
  const double newest = JointDistanceSum(a, b, n, split, n);
  if (newest > limit || split == 0) return newest / n;
  return (newest + JointDistanceSum(a, b, n, 0, split)) / n;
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
