#include "umbra/testing/synthetic_evaluator.h"

#include <algorithm>

#include "umbra/body/kinematics.h"
#include "umbra/body/skeleton.h"
#include "umbra/math/random.h"
#include "umbra/util/error.h"

namespace umbra::testing {
namespace {

struct PoseScratch : umbra::Evaluator::Scratch {
  explicit PoseScratch(const body::BodyModel& model) : state(model) {}
  body::PoseState state;  // caches part frames between consecutive poses (3.3.3)
};

constexpr auto& kEvalJoints = body::kEvaluationJointPoints;

std::array<double, kEvalJoints.size()> EvalJointDistances(const body::BodyModel& model,
                                                          const body::ParameterSet& set,
                                                          const Eigen::VectorXd& a,
                                                          const Eigen::VectorXd& b) {
  body::PoseState sa(model), sb(model);
  sa.UpdateAll(set.ToAngles(a));
  sb.UpdateAll(set.ToAngles(b));
  const auto pa = sa.JointPoints(), pb = sb.JointPoints();
  std::array<double, kEvalJoints.size()> d;
  for (size_t i = 0; i < d.size(); ++i) d[i] = (pa[kEvalJoints[i]] - pb[kEvalJoints[i]]).norm();
  return d;
}

}  // namespace

JointDistanceEvaluator::JointDistanceEvaluator(const body::BodyModel& model,
                                               const body::ParameterSet& set,
                                               const Eigen::VectorXd& truth)
    : model_(&model), set_(&set) {
  UMBRA_CHECK(truth.size() == set.size(), "true pose does not match the parameter set");
  for (int p = 0; p < body::kNumParts; ++p) points_[p].push_back(p);
  for (int p = 1; p < body::kNumParts; ++p) points_[body::Part(p).parent].push_back(p);
  for (int e = 0; e < body::kNumEndPoints; ++e)
    points_[body::EndPoints()[e].parent].push_back(body::kNumParts + e);
  body::PoseState state(model);
  state.UpdateAll(set.ToAngles(truth));
  truth_points_ = state.JointPoints();
}

std::unique_ptr<umbra::Evaluator::Scratch> JointDistanceEvaluator::NewScratch() const {
  return std::make_unique<PoseScratch>(*model_);
}

double JointDistanceEvaluator::Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
                                     Scratch& scratch) const {
  calls_.fetch_add(1, std::memory_order_relaxed);
  body::PoseState& state = static_cast<PoseScratch&>(scratch).state;
  state.Update(set_->ToAngles(pose));
  double error = 0;
  for (int p = 0; p < body::kNumParts; ++p) {
    if (!parts.test(p)) continue;
    for (int i : points_[p]) {
      const Eigen::Vector3d x =
          i < body::kNumParts ? state.JointCentre(i) : state.EndPoint(i - body::kNumParts);
      error += (x - truth_points_[i]).norm();
    }
  }
  return error;
}

QuadraticEvaluator::QuadraticEvaluator(const body::ParameterSet& set, const Eigen::VectorXd& truth,
                                       const Eigen::VectorXd& scale)
    : set_(&set), truth_(truth), scale_(scale) {
  UMBRA_CHECK(truth.size() == set.size() && scale.size() == set.size(),
              "truth and scale must match the parameter set");
}

std::unique_ptr<umbra::Evaluator::Scratch> QuadraticEvaluator::NewScratch() const {
  return std::make_unique<Scratch>();
}

double QuadraticEvaluator::Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
                                 Scratch&) const {
  double e = 0;
  for (int j = 0; j < set_->size(); ++j) {
    bool drawn = false;
    for (int p : set_->MovedParts(j)) drawn |= parts.test(p);
    if (!drawn) continue;
    const double d = (pose[j] - truth_[j]) / scale_[j];
    e += d * d;
  }
  return e;
}

double MeanJointError(const body::BodyModel& model, const body::ParameterSet& set,
                      const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const auto d = EvalJointDistances(model, set, a, b);
  double s = 0;
  for (double x : d) s += x;
  return s / d.size();
}

double MaxJointError(const body::BodyModel& model, const body::ParameterSet& set,
                     const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const auto d = EvalJointDistances(model, set, a, b);
  return *std::max_element(d.begin(), d.end());
}

Eigen::VectorXd PerturbedPose(const body::ParameterSet& set, const Eigen::VectorXd& pose, double k,
                              std::uint64_t seed) {
  const Eigen::VectorXd sigma = set.InterFrameSigma(25.0);
  math::KeyedRng rng(seed);
  Eigen::VectorXd x = pose;
  for (int i = 0; i < set.size(); ++i) x[i] += k * sigma[i] * rng.Normal();
  set.Clamp(x);
  return x;
}

}  // namespace umbra::testing
