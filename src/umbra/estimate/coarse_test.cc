// Coarse to fine (SamplerConfig::coarse_layers): the early layers of every step at a coarse
// level of detail, the last at full detail; off, the sampler is the one without it.
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "umbra/body/body_model.h"
#include "umbra/estimate/estimator.h"
#include "umbra/estimate/sampler.h"
#include "umbra/estimate/strategy.h"
#include "umbra/math/random.h"
#include "umbra/testing/synthetic_evaluator.h"
#include "umbra/util/error.h"

namespace umbra::estimate::coarse_test {
namespace {

using umbra::testing::JointDistanceEvaluator;

const body::BodyModel& Model() {
  static const body::BodyModel m;
  return m;
}
const body::ParameterSet& Set() { return body::ParameterSet::Tracking(); }

Eigen::VectorXd Moved(const Eigen::VectorXd& pose, double k, std::uint64_t seed) {
  return umbra::testing::PerturbedPose(Set(), pose, k, seed);
}

// The joint distance at level 0; at level l >= 1 a quarter per level plus kCoarseOffset (another
// scale, as the pixel counts of a halved image), so a coarse error that leaks into anything that
// compares absolute errors shows.
constexpr double kCoarseOffset = 1e9;

class TwoLevelEvaluator : public umbra::Evaluator {
 public:
  explicit TwoLevelEvaluator(const Eigen::VectorXd& truth) : full_(Model(), Set(), truth) {}
  std::unique_ptr<Scratch> NewScratch() const override { return full_.NewScratch(); }
  int Levels() const override { return 3; }
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& scratch) const override {
    const double e = full_.Error(pose, parts, scratch);
    if (scratch.level == 0) return e;
    std::lock_guard lock(mutex_);
    levels_seen_.push_back(scratch.level);
    return kCoarseOffset + e / (4.0 * scratch.level);
  }
  std::vector<int> levels_seen() const {
    std::lock_guard lock(mutex_);
    return levels_seen_;
  }

 private:
  JointDistanceEvaluator full_;
  mutable std::mutex mutex_;
  mutable std::vector<int> levels_seen_;
};

class CoarseTest : public ::testing::Test {
 protected:
  CoarseTest() : truth_(Moved(Set().NullPose({0, 0, 950}), 2.0, 1)), start_(Moved(truth_, 1, 2)) {}
  Eigen::VectorXd truth_, start_;
};

TEST_F(CoarseTest, EarlyLayersOfEveryStepAreCoarseAndTheLastIsFull) {
  SamplerConfig config = BuiltinStrategy("bihs").sampler;
  config.coarse_layers = 3;
  const Sampler sampler(config, Set(), 25.0, "test", "test");
  const TwoLevelEvaluator eval(truth_);
  SamplerStats stats;
  const SamplerResult r = sampler.Run(eval, ParticleSet::Uniform(start_, 1), 0, 1, stats);
  // Layer k of a step with m layers is coarse exactly when k < min(3, m - 1).
  int coarse = 0;
  for (size_t i = 0; i < stats.layer_stats.size(); ++i) {
    const LayerStats& s = stats.layer_stats[i];
    const bool last = i + 1 == stats.layer_stats.size() ||
                      stats.layer_stats[i + 1].layer == 0;  // the next layer starts a step
    const int expected = !last && s.layer < 3 ? 1 : 0;
    EXPECT_EQ(s.level, expected) << "layer " << i;
    if (s.level != 0) {
      EXPECT_GE(s.min_error, kCoarseOffset);  // scored coarse
      coarse += s.particles;
    } else {
      EXPECT_LT(s.max_error, kCoarseOffset);
    }
  }
  EXPECT_GT(coarse, 0);
  EXPECT_EQ(static_cast<int>(eval.levels_seen().size()), coarse);
  // The final set's errors are full-detail errors of its particles.
  auto scratch = eval.NewScratch();
  for (int i = 0; i < r.particles.size(); i += 7)
    EXPECT_EQ(r.particles.errors()[i],
              eval.Error(r.particles.states().col(i), body::PartMask().set(), *scratch));
  EXPECT_LT(r.best_error, kCoarseOffset);
}

TEST_F(CoarseTest, ZeroCoarseLayersIsTheSamplerWithout) {
  SamplerConfig off = BuiltinStrategy("apf").sampler;
  SamplerConfig zero = off;
  zero.coarse_layers = 0;
  zero.coarse_level = 2;
  const TwoLevelEvaluator eval(truth_);
  SamplerStats a, b;
  const SamplerResult ra =
      Sampler(off, Set(), 25.0, "t", "t").Run(eval, ParticleSet::Uniform(start_, 1), 0, 1, a);
  const SamplerResult rb =
      Sampler(zero, Set(), 25.0, "t", "t").Run(eval, ParticleSet::Uniform(start_, 1), 0, 1, b);
  EXPECT_EQ(ra.particles.states(), rb.particles.states());
  EXPECT_EQ(ra.particles.errors(), rb.particles.errors());
  EXPECT_TRUE(eval.levels_seen().empty());
}

TEST_F(CoarseTest, EstimatorWithCoarseLayersZeroIsTheEstimatorWithout) {
  const TwoLevelEvaluator eval(truth_);
  EstimatorOptions zero;
  zero.coarse_layers = 0;
  auto a = MakeEstimator("bihs", Set(), 25.0);
  auto b = MakeEstimator("bihs", Set(), 25.0, zero);
  EXPECT_EQ(a->CoarseLevel(), 0);
  EXPECT_EQ(b->CoarseLevel(), 0);
  a->Initialize(start_);
  b->Initialize(start_);
  for (int frame = 0; frame < 2; ++frame) {
    const FrameResult ra = a->Step(eval, frame, 3), rb = b->Step(eval, frame, 3);
    EXPECT_EQ(ra.estimate, rb.estimate);
    EXPECT_EQ(ra.estimate_error, rb.estimate_error);
    EXPECT_EQ(ra.evaluations, rb.evaluations);
  }
}

TEST_F(CoarseTest, EstimateErrorIsAlwaysFullDetail) {
  // With every layer it may take coarse, the polish, the restarts and the retry still compare
  // full-detail errors: the estimate's error is the full error of the estimate.
  const TwoLevelEvaluator eval(truth_);
  EstimatorOptions o;
  o.coarse_layers = 1000;
  auto est = MakeEstimator("bihs", Set(), 25.0, o);
  EXPECT_EQ(est->CoarseLevel(), 1);
  est->Initialize(start_);
  auto scratch = eval.NewScratch();
  for (int frame = 0; frame < 2; ++frame) {
    const FrameResult r = est->Step(eval, frame, 3);
    EXPECT_FALSE(eval.levels_seen().empty());
    EXPECT_EQ(r.estimate_error, eval.Error(r.estimate, body::PartMask().set(), *scratch));
    EXPECT_LT(r.best_error, kCoarseOffset);
  }
}

TEST(CoarseStrategyTest, KeysAreReadWrittenAndChecked) {
  const std::string base = "base = \"apf\"\n";
  StrategyConfig c = ParseStrategy(base + "coarse_layers = 4\ncoarse_level = 2\n", "t.toml", {});
  EXPECT_EQ(c.sampler.coarse_layers, 4);
  EXPECT_EQ(c.sampler.coarse_level, 2);
  const StrategyConfig back = ParseStrategy(ToToml(c), "back.toml", {});
  EXPECT_EQ(back.sampler.coarse_layers, 4);
  EXPECT_EQ(back.sampler.coarse_level, 2);
  const StrategyConfig plain = ParseStrategy(base, "t.toml", {});
  EXPECT_EQ(plain.sampler.coarse_layers, 0);
  EXPECT_EQ(plain.sampler.coarse_level, 1);
  EXPECT_EQ(ToToml(plain).find("coarse"), std::string::npos);  // old files stay as they were
  EXPECT_THROW(ParseStrategy(base + "coarse_layers = -1\n", "t.toml", {}), InputError);
  EXPECT_THROW(ParseStrategy(base + "coarse_level = 3\n", "t.toml", {}), InputError);
  EXPECT_THROW(ParseStrategy(base + "coarse_level = 0\n", "t.toml", {}), InputError);
}

}  // namespace
}  // namespace umbra::estimate::coarse_test
