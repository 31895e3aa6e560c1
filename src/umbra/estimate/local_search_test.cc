#include "umbra/estimate/local_search.h"

#include <gtest/gtest.h>

#include <random>

#include "umbra/body/body_model.h"
#include "umbra/estimate/synthetic_evaluator.h"

namespace umbra::estimate {
namespace {

// Error = sum of squared, per-parameter weighted distances to a hidden optimum: separable, so a
// compass search must reach it to within its final step.
class QuadraticEvaluator : public Evaluator {
 public:
  QuadraticEvaluator(Eigen::VectorXd optimum, Eigen::VectorXd weights)
      : optimum_(std::move(optimum)), weights_(std::move(weights)) {}
  std::unique_ptr<Scratch> NewScratch() const override { return std::make_unique<Scratch>(); }
  double Error(const Eigen::VectorXd& pose, const body::PartMask&, Scratch&) const override {
    ++calls;
    return (weights_.array() * (pose - optimum_).array().square()).sum();
  }
  mutable int calls = 0;

 private:
  Eigen::VectorXd optimum_, weights_;
};

class CompassSearchTest : public ::testing::Test {
 protected:
  const body::ParameterSet& set_ = body::ParameterSet::Tracking();
  Eigen::VectorXd Truth() const {
    Eigen::VectorXd t = set_.NullPose({100, -200, 1000});
    t[set_.Find("USL.rn")] = 0.6;
    t[set_.Find("OAR.rn")] = 0.8;
    t[set_.Find("BEC.rt")] = 0.3;
    return t;
  }
  // The truth moved by about `sigmas` motion-model spreads per parameter.
  Eigen::VectorXd Perturbed(double sigmas, unsigned seed) const {
    std::mt19937 rng(seed);
    std::normal_distribution<double> normal;
    const Eigen::VectorXd sigma = set_.InterFrameSigma(25.0);
    Eigen::VectorXd p = Truth();
    for (int k = 0; k < p.size(); ++k) p[k] += sigmas * sigma[k] * normal(rng);
    set_.Clamp(p);
    return p;
  }
};

TEST_F(CompassSearchTest, ReachesTheOptimumOfASeparableError) {
  const Eigen::VectorXd truth = Truth();
  const QuadraticEvaluator evaluator(truth, Eigen::VectorXd::LinSpaced(set_.size(), 1, 3));
  const Eigen::VectorXd sigma = set_.InterFrameSigma(25.0);
  const Eigen::VectorXd start = Perturbed(1.0, 1);
  CompassSearchOptions options;
  options.max_evaluations = 100000;
  const CompassSearchResult r = CompassSearch(evaluator, set_, start, sigma, options);
  // Moves of the first step size or halvings of it reach every coordinate to within the final
  // step, sigma / 64, wherever the limits allow (the truth is inside them).
  for (int k = 0; k < truth.size(); ++k)
    EXPECT_NEAR(r.pose[k], truth[k], sigma[k] / 64.0 + 1e-12) << set_.parameter(k).name;
  EXPECT_EQ(r.evaluations, evaluator.calls);
  EXPECT_LT(r.evaluations, options.max_evaluations);  // it stopped by the step size
}

TEST_F(CompassSearchTest, NeverWorsensAndKeepsToTheBudgetAndTheLimits) {
  const body::BodyModel model;
  const Eigen::VectorXd truth = Truth();
  const JointDistanceEvaluator evaluator(model, set_, truth);
  const Eigen::VectorXd sigma = set_.InterFrameSigma(25.0);
  auto scratch = evaluator.NewScratch();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::VectorXd start = Perturbed(1.0, seed);
    const double start_error = evaluator.Error(start, body::PartMask().set(), *scratch);
    CompassSearchOptions options;
    options.max_evaluations = 300;
    const CompassSearchResult r = CompassSearch(evaluator, set_, start, 0.5 * sigma, options);
    EXPECT_LE(r.evaluations, 300);
    EXPECT_LT(r.error, start_error) << "seed " << seed;
    // The reported error is the pose's, and the pose respects the limits.
    EXPECT_EQ(r.error, evaluator.Error(r.pose, body::PartMask().set(), *scratch));
    Eigen::VectorXd clamped = r.pose;
    set_.Clamp(clamped);
    EXPECT_EQ(clamped, r.pose);
    // Deterministic: the same inputs give the same pose.
    EXPECT_EQ(CompassSearch(evaluator, set_, start, 0.5 * sigma, options).pose, r.pose);
  }
}

TEST_F(CompassSearchTest, ZeroStepsSearchNothing) {
  const QuadraticEvaluator evaluator(Truth(), Eigen::VectorXd::Ones(set_.size()));
  const Eigen::VectorXd start = Perturbed(1.0, 2);
  const CompassSearchResult r =
      CompassSearch(evaluator, set_, start, Eigen::VectorXd::Zero(set_.size()));
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_EQ(r.pose, start);
}

TEST_F(CompassSearchTest, StepsMustMatchTheSet) {
  const QuadraticEvaluator evaluator(Truth(), Eigen::VectorXd::Ones(set_.size()));
  EXPECT_DEATH(CompassSearch(evaluator, set_, Truth(), Eigen::VectorXd::Ones(3)),
               "must match the parameter set");
}

}  // namespace
}  // namespace umbra::estimate
