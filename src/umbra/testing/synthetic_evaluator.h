// Synthetic observation models with a known optimum, for tests and benchmarks of the sampling
// strategies: test doubles of an observation model (the thesis's simulated sequences, 4.6.1, put
// the weight function's global maximum exactly at the true pose; these do the same without
// rendering).
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/body/pose.h"
#include "umbra/evaluator/evaluator.h"

namespace umbra::testing {

// Error = sum over the drawn parts of the distances (mm) between the part's points and the same
// points of a hidden true pose. A part's points are its joint centre, the joint centres of its
// children and its end points: what a silhouette of the part would show (the part's own
// torsion becomes visible only through bent children, as with silhouettes).
class JointDistanceEvaluator : public umbra::Evaluator {
 public:
  // `model` must outlive the evaluator. UMBRA_CHECKs that `truth` matches `set`.
  JointDistanceEvaluator(const body::BodyModel& model, const body::ParameterSet& set,
                         const Eigen::VectorXd& truth);

  std::unique_ptr<Scratch> NewScratch() const override;
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override;

  // Number of Error() calls so far (all threads).
  std::int64_t calls() const { return calls_.load(); }

 private:
  const body::BodyModel* model_;
  const body::ParameterSet* set_;
  std::array<std::vector<int>, body::kNumParts> points_;  // joint point indices per part
  std::array<Eigen::Vector3d, body::kNumJointPoints> truth_points_;
  mutable std::atomic<std::int64_t> calls_{0};
};

// Error = sum of ((x_j - truth_j) / scale_j)^2 over the parameters j that move a drawn part: a
// cheap separable problem in parameter space for unit tests.
class QuadraticEvaluator : public umbra::Evaluator {
 public:
  QuadraticEvaluator(const body::ParameterSet& set, const Eigen::VectorXd& truth,
                     const Eigen::VectorXd& scale);
  std::unique_ptr<Scratch> NewScratch() const override;
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override;

 private:
  const body::ParameterSet* set_;
  Eigen::VectorXd truth_, scale_;
};

// Mean 3D distance (mm) over the evaluation joints (body::kEvaluationJointPoints) between two
// poses of `set`.
double MeanJointError(const body::BodyModel& model, const body::ParameterSet& set,
                      const Eigen::VectorXd& a, const Eigen::VectorXd& b);
// The largest of those distances (mm).
double MaxJointError(const body::BodyModel& model, const body::ParameterSet& set,
                     const Eigen::VectorXd& a, const Eigen::VectorXd& b);

// `pose` with every parameter of `set` moved by `k` motion-model sigmas (InterFrameSigma at 25
// fps) at random (keyed by `seed`), clamped into the limits.
Eigen::VectorXd PerturbedPose(const body::ParameterSet& set, const Eigen::VectorXd& pose, double k,
                              std::uint64_t seed);

}  // namespace umbra::testing
