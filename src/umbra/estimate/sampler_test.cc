// The thesis's sampler on its own, and the estimator with its additions switched off: the same
// particles, the same evaluations.
#include "umbra/estimate/sampler.h"

#include <gtest/gtest.h>

#include "umbra/body/body_model.h"
#include "umbra/estimate/estimator.h"
#include "umbra/estimate/strategy.h"
#include "umbra/math/random.h"
#include "umbra/testing/synthetic_evaluator.h"

namespace umbra::estimate {
namespace {

using umbra::testing::JointDistanceEvaluator;

const body::BodyModel& Model() {
  static const body::BodyModel m;
  return m;
}

const body::ParameterSet& Set() { return body::ParameterSet::Tracking(); }

// A standing pose with every parameter moved by `k` motion-model sigmas at random.
Eigen::VectorXd Moved(const Eigen::VectorXd& pose, double k, std::uint64_t seed) {
  return umbra::testing::PerturbedPose(Set(), pose, k, seed);
}

// `c` with every addition to the thesis switched off in the file itself.
StrategyConfig WithoutAdditions(StrategyConfig c) {
  c.prediction = {};
  c.mixture = {};
  c.polish.evaluations = 0;
  c.restart.samples = 0;
  c.retry.error_ratio = 0;
  return c;
}

void ExpectSameSets(const ParticleSet& a, const ParticleSet& b) {
  EXPECT_EQ(a.states(), b.states());  // bit-identical
  EXPECT_EQ(a.errors(), b.errors());
  EXPECT_EQ(a.weights(), b.weights());
}

class SamplerTest : public ::testing::Test {
 protected:
  SamplerTest()
      : truth_(Moved(Set().NullPose({0, 0, 950}), 2.0, 1)),
        start_(Moved(truth_, 1.0, 2)),
        eval_(Model(), Set(), truth_) {}

  // Three frames of the sampler alone, from start_ (static truth).
  std::vector<SamplerResult> RunSampler(const SamplerConfig& config, std::uint64_t seed,
                                        SamplerStats* total = nullptr) const {
    const Sampler sampler(config, Set(), 25.0, "test", "test");
    ParticleSet particles = ParticleSet::Uniform(start_, 1);
    std::vector<SamplerResult> out;
    for (int frame = 0; frame < 3; ++frame) {
      SamplerStats stats;
      out.push_back(sampler.Run(eval_, particles, frame, seed, stats));
      particles = out.back().particles;
      EXPECT_EQ(stats.evaluations, sampler.NominalEvaluations());  // not adaptive
      EXPECT_EQ(stats.layers, static_cast<int>(stats.layer_stats.size()));
      if (total != nullptr) total->evaluations += stats.evaluations;
    }
    return out;
  }

  Eigen::VectorXd truth_, start_;
  JointDistanceEvaluator eval_;
};

TEST_F(SamplerTest, TheSamplerAloneIsTheEstimatorWithEveryAdditionOff) {
  const StrategyConfig bihs = BuiltinStrategy("bihs");  // polish, restarts and retries on
  const StrategyConfig off = WithoutAdditions(bihs);
  const std::vector<SamplerResult> alone = RunSampler(off.sampler, 7);
  HierarchicalEstimator est(off, Set(), 25.0);
  EXPECT_EQ(est.NominalEvaluations(),
            Sampler(off.sampler, Set(), 25.0, "", "").NominalEvaluations());
  est.Initialize(start_);
  for (int frame = 0; frame < 3; ++frame) {
    SCOPED_TRACE(frame);
    const FrameResult r = est.Step(eval_, frame, 7);
    ExpectSameSets(est.particles(), alone[frame].particles);
    EXPECT_EQ(r.estimate, alone[frame].estimate);
    EXPECT_EQ(r.best, alone[frame].best);
    EXPECT_EQ(r.best_error, alone[frame].best_error);
    EXPECT_EQ(r.evaluations, est.NominalEvaluations());
    EXPECT_EQ(r.estimate_error, -1);  // nothing needed it
    EXPECT_EQ(r.restarts, 0);
    EXPECT_FALSE(r.retried);
  }
}

TEST_F(SamplerTest, ThesisOnlySwitchesEveryAdditionOff) {
  // BIHS with every addition on: its own polish, restarts and retries, plus a velocity
  // prediction and a mixture motion model.
  StrategyConfig all = BuiltinStrategy("bihs");
  all.prediction.velocity_damping["*"] = 0.5;
  all.mixture = {0.3, {{"BEC.rt", 6.0}}};
  EstimatorOptions thesis;
  thesis.thesis_only = true;
  HierarchicalEstimator est(all, Set(), 25.0, thesis);
  const StrategyConfig& applied = est.config();
  EXPECT_EQ(applied.prediction, PredictionConfig{});
  EXPECT_EQ(applied.mixture.fraction, 0);
  EXPECT_EQ(applied.polish.evaluations, 0);
  EXPECT_EQ(applied.restart.samples, 0);
  EXPECT_EQ(applied.retry.error_ratio, 0);
  EXPECT_EQ(applied.sampler, all.sampler);  // the sampler stays as it is
  const Sampler sampler(all.sampler, Set(), 25.0, "", "");
  EXPECT_EQ(est.NominalEvaluations(), sampler.NominalEvaluations());
  // Without it, the additions cost evaluations (BIHS: 3 polish starts of 2000, 4 limbs).
  EXPECT_EQ(HierarchicalEstimator(all, Set(), 25.0).NominalEvaluations(),
            sampler.NominalEvaluations() + 3 * 2000 + 4 * (2 * 200 + 4 * 200));

  // Three frames (the prediction would act in the third): the sampler's particles exactly.
  const std::vector<SamplerResult> alone = RunSampler(all.sampler, 5);
  est.Initialize(start_);
  for (int frame = 0; frame < 3; ++frame) {
    SCOPED_TRACE(frame);
    const FrameResult r = est.Step(eval_, frame, 5);
    ExpectSameSets(est.particles(), alone[frame].particles);
    EXPECT_EQ(r.estimate, alone[frame].estimate);
    EXPECT_EQ(r.predicted, Eigen::VectorXd::Zero(Set().size()));
    EXPECT_EQ(r.evaluations, sampler.NominalEvaluations());
    EXPECT_EQ(r.restarts, 0);
    EXPECT_FALSE(r.retried);
    EXPECT_EQ(r.estimate_error, -1);
  }
}

TEST_F(SamplerTest, HooksLeaveTheThesisSamplerAloneWhenUnused) {
  const SamplerConfig c = BuiltinStrategy("ihs").sampler;
  const Sampler sampler(c, Set(), 25.0, "", "");
  const ParticleSet start = ParticleSet::Uniform(start_, 1);
  SamplerStats stats;
  const SamplerResult plain = sampler.Run(eval_, start, 0, 3, stats);
  // Factors of 1 and a proposal that widens nothing draw the same particles.
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(Set().size());
  const FirstLayerProposal none{0.5, ones};
  SamplerRunOptions unused;
  unused.sigma_factors = &ones;
  unused.proposal = &none;
  ExpectSameSets(sampler.Run(eval_, start, 0, 3, stats, unused).particles, plain.particles);
  // Another pass draws other random numbers.
  SamplerRunOptions second;
  second.pass = 1;
  EXPECT_NE(sampler.Run(eval_, start, 0, 3, stats, second).particles.states(),
            plain.particles.states());
  // Wider spreads of one parameter move the particles elsewhere.
  Eigen::VectorXd wide = ones;
  wide[Set().Find("BEC.rt")] = 4.0;
  SamplerRunOptions wider;
  wider.sigma_factors = &wide;
  EXPECT_NE(sampler.Run(eval_, start, 0, 3, stats, wider).particles.states(),
            plain.particles.states());
}

TEST_F(SamplerTest, ScalingTheParticlesStartsFromTheCompiledCounts) {
  Sampler sampler(BuiltinStrategy("bihs").sampler, Set(), 25.0, "", "");
  const std::int64_t compiled = sampler.NominalEvaluations();
  std::vector<int> counts;
  for (const PlanStage& stage : sampler.plan())
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) counts.push_back(step.particles);
  sampler.ScaleParticles(0.5);
  EXPECT_NEAR(sampler.NominalEvaluations(), compiled / 2, 0.01 * compiled);
  sampler.ScaleParticles(0.5);  // not cumulative
  EXPECT_NEAR(sampler.NominalEvaluations(), compiled / 2, 0.01 * compiled);
  sampler.ScaleParticles(1.0);
  EXPECT_EQ(sampler.NominalEvaluations(), compiled);
  size_t i = 0;
  for (const PlanStage& stage : sampler.plan())
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) EXPECT_EQ(step.particles, counts[i++]);
  sampler.ScaleParticles(1e-6);  // at least one particle per step
  for (const PlanStage& stage : sampler.plan())
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) EXPECT_GE(step.particles, 1);
}

}  // namespace
}  // namespace umbra::estimate
