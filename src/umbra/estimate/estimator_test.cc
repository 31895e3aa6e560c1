// The estimators on a synthetic 41-d.o.f. problem with a known optimum: the error is the sum of
// joint distances to a hidden true pose (JointDistanceEvaluator), the start is the truth moved
// by one frame of the motion model, and the score is the mean error over the 15 evaluation
// joints.
#include "umbra/estimate/estimator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>

#include "umbra/body/body_model.h"
#include "umbra/body/skeleton.h"
#include "umbra/math/random.h"
#include "umbra/math/rotation.h"
#include "umbra/testing/synthetic_evaluator.h"

namespace umbra::estimate::estimator_test {
using math::KeyedRng;
using umbra::testing::JointDistanceEvaluator;
using umbra::testing::MaxJointError;
using umbra::testing::MeanJointError;
using umbra::testing::QuadraticEvaluator;
namespace {

using ::testing::Each;
using ::testing::Lt;

const body::BodyModel& Model() {
  static const body::BodyModel m;
  return m;
}

// A plausible pose: every angle drawn within 30 % of its half range around 0 (clamped into the
// limits; spine q around 0.5), root rotations within +-0.3 rad, the pelvis at (0, 0, 950) mm.
Eigen::VectorXd TruePose(const body::ParameterSet& set, std::uint64_t seed) {
  KeyedRng rng(seed);
  Eigen::VectorXd x = set.NullPose({0, 0, 950});
  for (int i = 0; i < set.size(); ++i) {
    const body::Parameter& p = set.parameter(i);
    if (p.kind == body::Parameter::Kind::kTranslation) continue;
    if (p.part == body::kBEC) {
      x[i] = (rng.Uniform() - 0.5) * 0.6;
      continue;
    }
    const double centre =
        p.kind == body::Parameter::Kind::kSpine ? 0.5 : std::clamp(0.0, p.min, p.max);
    x[i] = std::clamp(centre + (rng.Uniform() - 0.5) * 0.3 * (p.max - p.min), p.min, p.max);
  }
  return x;
}

// The truth moved by one frame of the motion model (k sigma per parameter).
Eigen::VectorXd Perturbed(const body::ParameterSet& set, const Eigen::VectorXd& truth, double k,
                          std::uint64_t seed) {
  const Eigen::VectorXd sigma = set.InterFrameSigma(25.0);
  KeyedRng rng(seed);
  Eigen::VectorXd x = truth;
  for (int i = 0; i < set.size(); ++i) x[i] += k * sigma[i] * rng.Normal();
  set.Clamp(x);
  return x;
}

struct Outcome {
  double start_error = 0;  // mean joint error of the start pose (mm)
  double mean_error = 0;   // of the last frame's estimate
  double max_error = 0;
  std::int64_t evaluations = 0;  // over all frames
  double seconds = 0;
  FrameResult last;
};

// Tracks a static truth for `frames` frames from a perturbed start.
Outcome Track(std::string_view strategy, const EstimatorOptions& options, int frames,
              std::uint64_t seed, const body::ParameterSet& set = body::ParameterSet::Tracking()) {
  const Eigen::VectorXd truth = TruePose(set, 1000 + seed);
  const Eigen::VectorXd start = Perturbed(set, truth, 1.0, 2000 + seed);
  auto est = MakeEstimator(strategy, set, 25.0, options);
  est->Initialize(start);
  JointDistanceEvaluator eval(Model(), set, truth);
  Outcome o;
  o.start_error = MeanJointError(Model(), set, start, truth);
  for (int f = 0; f < frames; ++f) {
    o.last = est->Step(eval, f, seed);
    o.evaluations += o.last.evaluations;
    o.seconds += o.last.seconds;
  }
  EXPECT_EQ(eval.calls(), o.evaluations);
  o.mean_error = MeanJointError(Model(), set, o.last.estimate, truth);
  o.max_error = MaxJointError(Model(), set, o.last.estimate, truth);
  return o;
}

// Mean over seeds of the one-frame error at 10^4 evaluations.
double OneFrameError(std::string_view strategy, int seeds = 3, int budget = 10000) {
  EstimatorOptions o;
  o.budget = budget;
  double sum = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    const Outcome r = Track(strategy, o, 1, seed);
    EXPECT_LT(r.mean_error, r.start_error) << strategy << " seed " << seed;
    EXPECT_NEAR(r.evaluations, budget, 0.01 * budget) << strategy;
    sum += r.mean_error;
  }
  return sum / seeds;
}

TEST(Estimators, SyntheticProblemStartsFarFromTheTruth) {
  // One frame of motion (1 sigma on all 41 parameters) moves the joints by about 10 cm.
  for (int seed = 0; seed < 3; ++seed) {
    const body::ParameterSet& set = body::ParameterSet::Tracking();
    const Eigen::VectorXd truth = TruePose(set, 1000 + seed);
    EXPECT_GT(MeanJointError(Model(), set, Perturbed(set, truth, 1.0, 2000 + seed), truth), 70);
  }
}

TEST(Estimators, ConvergeWithinOneFrameAtTenThousandEvaluations) {
  const double bihs = OneFrameError("bihs");
  const double ihs = OneFrameError("ihs");
  const double apf = OneFrameError("apf_csd");
  const double ps = OneFrameError("ps");
  const double sir = OneFrameError("sir");
  std::printf(
      "mean joint error after one frame at 1e4 evaluations: BIHS %.1f, IHS %.1f, "
      "APF-CSD %.1f, PS %.1f, SIR %.1f mm\n",
      bihs, ihs, apf, ps, sir);
  EXPECT_LT(bihs, 30);
  EXPECT_LT(ihs, 30);
  EXPECT_LT(apf, 30);
  EXPECT_LT(ps, 45);
  EXPECT_GT(sir, 50);  // SIR cannot sample 41 dimensions with 10^4 particles
  EXPECT_LT(bihs, 0.5 * sir);
}

TEST(Estimators, BihsBeatsSirAtEqualEvaluations) {
  EstimatorOptions o;
  o.budget = 5000;
  o.thesis_only = true;  // the thesis's comparison: sampling alone
  for (int seed = 10; seed < 13; ++seed) {
    const Outcome bihs = Track("bihs", o, 2, seed);
    const Outcome sir = Track("sir", o, 2, seed);
    EXPECT_NEAR(bihs.evaluations, sir.evaluations, 0.01 * sir.evaluations);
    EXPECT_LT(bihs.mean_error, sir.mean_error) << seed;
    EXPECT_LT(bihs.max_error, sir.max_error) << seed;
  }
}

TEST(Estimators, AllDiffusionModesImproveThePose) {
  for (Diffusion d : {Diffusion::kPlain, Diffusion::kVariance, Diffusion::kCovariance}) {
    EstimatorOptions o;
    o.budget = 4000;
    o.diffusion = d;
    const Outcome r = Track("apf", o, 1, 3);
    EXPECT_LT(r.mean_error, 0.7 * r.start_error) << DiffusionName(d);
    EXPECT_EQ(r.last.layers, 10);
  }
}

TEST(Estimators, AdaptiveSampleSetsSaveEvaluations) {
  // 4.5.3: about as accurate with fewer evaluations (Fig. 4.26: ~2x).
  double adaptive_error = 0, fixed_error = 0;
  std::int64_t adaptive_evals = 0;
  for (int seed = 0; seed < 3; ++seed) {
    const Outcome a = Track("bihs_adaptive", {}, 1, seed);
    adaptive_error += a.mean_error / 3;
    adaptive_evals += a.evaluations;
    EXPECT_LE(a.evaluations, HierarchicalEstimator(BuiltinStrategy("bihs_adaptive"),
                                                   body::ParameterSet::Tracking(), 25.0)
                                 .NominalEvaluations());
    // The first stage is an APF over d = 39 active parameters: N = 20 d = 780 (Eq. 4.40).
    EXPECT_EQ(a.last.layer_stats[0].particles, 780);
    EXPECT_THAT(a.last.layer_stats[0].spread, ::testing::Gt(0.0));
    for (const LayerStats& l : a.last.layer_stats) EXPECT_GE(l.particles, 20);
    EstimatorOptions fixed;
    fixed.budget = 10000;
    fixed_error += Track("bihs", fixed, 1, seed).mean_error / 3;
  }
  // The option turns any strategy adaptive.
  EstimatorOptions o;
  o.adaptive = true;
  const Outcome ihs = Track("ihs", o, 1, 0);
  EXPECT_LT(ihs.mean_error, 0.5 * ihs.start_error);
  EXPECT_LT(ihs.evaluations, 8000);
  std::printf("BIHS adaptive: %.0f evaluations/frame, %.1f mm; BIHS at 1e4: %.1f mm\n",
              adaptive_evals / 3.0, adaptive_error, fixed_error);
  EXPECT_LT(adaptive_evals / 3.0, 8000);
  EXPECT_LT(adaptive_error, 30);
  EXPECT_LT(adaptive_error, fixed_error + 5);
}

TEST(Estimators, AdaptiveLayersAndParticlesFollowEq440To446) {
  // One adaptive APF over the whole state with a quadratic error.
  StrategyConfig c = ParseStrategy(R"(
[schedule.a]
adaptive = true
beta = 8
diffusion = "covariance"
[[stage]]
schedule = "a"
sequences = [["*"]]
)",
                                   "adaptive.toml", {});
  const body::ParameterSet& set = body::ParameterSet::Upright();  // 38 d.o.f., 36 active
  HierarchicalEstimator est(c, set, 25.0);
  const int d = static_cast<int>(est.plan()[0].sequences[0][0].active.size());
  EXPECT_EQ(d, 36);                                              // SBL.rt and SBR.rt do not move
  EXPECT_EQ(est.plan()[0].sequences[0][0].particles, 720);       // 20 d / bf
  const int m = static_cast<int>(std::floor(2 * std::sqrt(d)));  // 12
  const double alpha = std::pow(0.1, 1.0 / m);
  std::int64_t nominal = 720;  // the most: Eq. 4.46 with N'_m = N, no early stop
  for (int k = 1; k < m; ++k) nominal += std::lround(0.5 * (std::pow(alpha, k) + 1) * 720);
  EXPECT_EQ(est.NominalEvaluations(), nominal);
  const Eigen::VectorXd truth = TruePose(set, 5);
  est.Initialize(Perturbed(set, truth, 1.0, 6));
  QuadraticEvaluator eval(set, truth, set.InterFrameSigma(25.0).cwiseMax(1e-3));
  const FrameResult r = est.Step(eval, 0, 1);
  ASSERT_FALSE(r.layer_stats.empty());
  EXPECT_LE(r.layers, m);
  for (size_t k = 1; k < r.layer_stats.size(); ++k) {
    // Eq. 4.46: the mean of Eq. 4.43 and Eq. 4.45 (capped at N), at least 20.
    const double prev_spread = r.layer_stats[k - 1].spread;
    const double n_m = std::pow(alpha, k) * 720, n_eig = std::min(prev_spread, 1.0) * 720;
    EXPECT_EQ(r.layer_stats[k].particles,
              std::max(20, static_cast<int>(std::lround(0.5 * (n_m + n_eig)))));
    EXPECT_GE(prev_spread, 0.1);  // it would have stopped otherwise
  }
  if (r.layers < m) {
    EXPECT_LT(r.layer_stats.back().spread, 0.1);
  }
}

// Records how often each part mask is evaluated.
class RecordingEvaluator : public Evaluator {
 public:
  explicit RecordingEvaluator(const Evaluator& inner) : inner_(inner) {}
  std::unique_ptr<Scratch> NewScratch() const override { return inner_.NewScratch(); }
  double Error(const Eigen::VectorXd& pose, const body::PartMask& parts,
               Scratch& s) const override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++counts_[parts.to_ulong()];
    }
    return inner_.Error(pose, parts, s);
  }
  std::map<unsigned long, int> counts() const { return counts_; }

 private:
  const Evaluator& inner_;
  mutable std::mutex mutex_;
  mutable std::map<unsigned long, int> counts_;
};

body::PartMask Mask(std::initializer_list<int> parts) {
  body::PartMask m;
  for (int p : parts) m.set(p);
  return m;
}

TEST(Estimators, PartitionedSamplingDrawsThePartsEstimatedSoFar) {
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 1);
  JointDistanceEvaluator inner(Model(), set, truth);
  RecordingEvaluator eval(inner);
  EstimatorOptions o;
  o.budget = 1100;  // 100 particles per partition
  auto est = MakeEstimator("ps", set, 25.0, o);
  est->Initialize(truth);
  est->Step(eval, 0, 1);
  // The cumulative partial models of the 11 partitions in the order of ps.toml.
  const std::vector<PartMask> parts = {
      Mask({kBEC, kULW, kOLW}),
      Mask({kUBW, kOBW, kUHW, kBRK, kSBL, kSBR}),
      Mask({kOSL}),
      Mask({kOSL, kUSL, kFUL, kFBL}),
      Mask({kOSR}),
      Mask({kOSR, kUSR, kFUR, kFBR}),
      Mask({kOAL}),
      Mask({kOAL, kUAL, kHAL, kFIL}),
      Mask({kOAR}),
      Mask({kOAR, kUAR, kHAR, kFIR}),
      Mask({kOHW, kKO, kSEH}),
  };
  std::map<unsigned long, int> expected;
  PartMask drawn;
  for (const PartMask& p : parts) {
    drawn |= p;
    expected[drawn.to_ulong()] = 100;
  }
  EXPECT_TRUE(drawn.all());
  EXPECT_EQ(eval.counts(), expected);
}

TEST(Estimators, BihsBranchesDrawTheTorsoAndTheirOwnParts) {
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 2);
  JointDistanceEvaluator inner(Model(), set, truth);
  RecordingEvaluator eval(inner);
  EstimatorOptions o;
  o.budget = 3000;
  o.thesis_only = true;  // only the stages (the polish evaluates the whole model)
  auto est = MakeEstimator("bihs", set, 25.0, o);
  est->Initialize(truth);
  const FrameResult r = est->Step(eval, 0, 1);
  // bihs.toml estimates the shoulder blades with the upper arms
  // (partitions_shoulders_with_arms.toml).
  const PartMask torso = Mask({kBEC, kULW, kOLW, kUBW, kOBW, kUHW, kBRK});
  const PartMask legs = Mask({kOSL, kUSL, kFUL, kFBL, kOSR, kUSR, kFUR, kFBR});
  const PartMask arms_head =
      Mask({kSBL, kOAL, kUAL, kHAL, kFIL, kSBR, kOAR, kUAR, kHAR, kFIR, kOHW, kKO, kSEH});
  ASSERT_EQ((torso | legs | arms_head).count(), 28u);
  std::int64_t full = 0, leg_stage = 0, arm_stage = 0;
  for (const auto& [bits, n] : eval.counts()) {
    const PartMask m(bits);
    if (m.all()) {
      full += n;  // step 1, and the last steps of step 3
    } else if ((m & arms_head).none()) {
      EXPECT_EQ(m & torso, torso);  // the legs are weighed on the estimated torso
      EXPECT_TRUE((m & legs).any());
      leg_stage += n;
    } else {
      EXPECT_EQ(m & (torso | legs), torso | legs);  // arms and head on torso and legs
      arm_stage += n;
    }
  }
  std::int64_t stage_evals[3] = {0, 0, 0};
  for (const LayerStats& l : r.layer_stats) stage_evals[l.stage] += l.particles;
  EXPECT_EQ(leg_stage, stage_evals[1]);
  EXPECT_EQ(full + arm_stage, stage_evals[0] + stage_evals[2]);
  EXPECT_GT(arm_stage, 0);
  // The merged set keeps every branch's particles.
  const auto& plan = static_cast<const HierarchicalEstimator&>(*est).plan();
  int last = 0;
  for (const auto& seq : plan[2].sequences) last += seq.back().particles;
  EXPECT_EQ(est->particles().size(), last);
}

TEST(Estimators, ResultsDoNotDependOnTheThreadCount) {
  for (std::string_view strategy : {"bihs", "bihs_adaptive", "apf_vsd"}) {
    SCOPED_TRACE(strategy);
    std::vector<FrameResult> results;
    std::vector<Eigen::MatrixXd> particles;
    for (int threads : {1, 2, 4}) {
      tbb::global_control control(tbb::global_control::max_allowed_parallelism, threads);
      tbb::task_arena arena(threads);
      arena.execute([&] {
        const body::ParameterSet& set = body::ParameterSet::Tracking();
        const Eigen::VectorXd truth = TruePose(set, 7);
        EstimatorOptions o;
        o.budget = 3000;
        auto est = MakeEstimator(strategy, set, 25.0, o);
        est->Initialize(Perturbed(set, truth, 1.0, 8));
        JointDistanceEvaluator eval(Model(), set, truth);
        est->Step(eval, 0, 99);
        results.push_back(est->Step(eval, 1, 99));
        particles.push_back(est->particles().states());
      });
    }
    for (size_t i = 1; i < results.size(); ++i) {
      EXPECT_EQ(results[i].estimate, results[0].estimate);  // bit-identical
      EXPECT_EQ(results[i].best_error, results[0].best_error);
      EXPECT_EQ(results[i].evaluations, results[0].evaluations);
      EXPECT_EQ(particles[i], particles[0]);
    }
  }
}

TEST(Estimators, SeedAndFrameKeyTheRandomNumbers) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 3);
  JointDistanceEvaluator eval(Model(), set, truth);
  EstimatorOptions o;
  o.budget = 2000;
  auto run = [&](int frame, std::uint64_t seed) {
    auto est = MakeEstimator("apf", set, 25.0, o);
    est->Initialize(Perturbed(set, truth, 1.0, 4));
    return est->Step(eval, frame, seed).estimate;
  };
  EXPECT_EQ(run(0, 1), run(0, 1));
  EXPECT_NE(run(0, 1), run(0, 2));
  EXPECT_NE(run(0, 1), run(1, 1));
}

TEST(Estimators, BudgetSizesEveryStrategy) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  for (const std::string& name : BuiltinStrategyNames()) {
    SCOPED_TRACE(name);
    for (int budget : {2000, 10000}) {
      if (name == "bihs_adaptive" && budget < 5000) continue;  // 20-particle floors add up
      EstimatorOptions o;
      o.budget = budget;
      auto est = MakeEstimator(name, set, 25.0, o);
      EXPECT_NEAR(est->NominalEvaluations(), budget, 0.03 * budget);
    }
  }
  // Without a budget the files' own counts hold: BIHS about 10^4 evaluations per frame, plus at
  // most 2000 of the compass search from each of its 3 starts and, per limb, 2 steps of 200
  // restart samples and 4 polishes of at most 200.
  EstimatorOptions bare;
  bare.thesis_only = true;
  const std::int64_t sampling = MakeEstimator("bihs", set, 25.0, bare)->NominalEvaluations();
  EXPECT_NEAR(sampling, 10000, 500);
  EXPECT_EQ(MakeEstimator("bihs", set, 25.0)->NominalEvaluations(),
            sampling + 3 * 2000 + 4 * (2 * 200 + 4 * 200));
  EXPECT_EQ(MakeEstimator("sir", set, 25.0)->NominalEvaluations(), 10000);
}

TEST(Estimators, LayerCountsFollowTheStrategy) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 4);
  JointDistanceEvaluator eval(Model(), set, truth);
  EstimatorOptions o;
  o.budget = 1100;
  auto layers = [&](std::string_view name) {
    auto est = MakeEstimator(name, set, 25.0, o);
    est->Initialize(truth);
    const FrameResult r = est->Step(eval, 0, 1);
    EXPECT_EQ(r.layers, static_cast<int>(r.layer_stats.size()));
    EXPECT_GT(r.survival_mean, 0);
    EXPECT_LE(r.survival_mean, 1);
    EXPECT_GT(r.survival_last, 0);
    EXPECT_GE(r.seconds, 0);
    return r.layers;
  };
  EXPECT_EQ(layers("sir"), 1);
  EXPECT_EQ(layers("apf"), 10);
  EXPECT_EQ(layers("ps"), 11);
  EXPECT_EQ(layers("ihs"), 10 + 6 * 2);
  // 10 + legs (8 + 8 + 8 + 8 + 8) + arms (10 + 10 + 10 + 10 + 10).
  EXPECT_EQ(layers("bihs"), 10 + 40 + 50);
}

TEST(Estimators, KeepTheParticleSetAcrossFrames) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 5);
  JointDistanceEvaluator eval(Model(), set, truth);
  EstimatorOptions o;
  o.budget = 3000;
  auto est = MakeEstimator("apf_csd", set, 25.0, o);
  est->Initialize(Perturbed(set, truth, 1.0, 6));
  const FrameResult first = est->Step(eval, 0, 1);
  const ParticleSet after_first = est->particles();
  EXPECT_EQ(after_first.size(), first.layer_stats.back().particles);
  EXPECT_NEAR(after_first.weights().sum(), 1.0, 1e-12);
  EXPECT_EQ(after_first.BestIndex(), after_first.BestIndex());
  const FrameResult second = est->Step(eval, 1, 1);
  EXPECT_LT(MeanJointError(Model(), set, second.estimate, truth),
            MeanJointError(Model(), set, first.estimate, truth) + 5);
  // SetParticles restores a set: the next step is then the same as before.
  est->SetParticles(after_first);
  EXPECT_EQ(est->Step(eval, 1, 1).estimate, second.estimate);
  EXPECT_EQ(first.best, after_first.states().col(after_first.BestIndex()));
}

// A truth that moves at a constant velocity: the pelvis walks 150 mm and turns 15 deg per frame
// (2.5 and 3 motion sigmas: a pirouette), three joint angles of one arm swing 4 deg per frame.
Eigen::VectorXd MovingTruth(const body::ParameterSet& set, const Eigen::VectorXd& start, int f) {
  Eigen::VectorXd x = start;
  x[set.Find("BEC.x")] += 150.0 * f;
  x[set.Find("BEC.rt")] += math::DegToRad(15.0) * f;
  for (const char* name : {"OAL.rn", "OAL.rb", "UAL.rn"})
    x[set.Find(name)] += math::DegToRad(4.0) * f;
  set.Clamp(x);
  return x;
}

// Mean joint error over frames 3.. of `frames` frames of BIHS (budget 3000) on MovingTruth.
double MovingTruthError(const StrategyConfig& config, int frames, std::uint64_t seed) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd start = TruePose(set, 300 + seed);
  EstimatorOptions o;
  o.budget = 3000;
  auto est = MakeEstimator(config, set, 25.0, o);
  est->Initialize(start);
  double sum = 0;
  for (int f = 0; f < frames; ++f) {
    const Eigen::VectorXd truth = MovingTruth(set, start, f);
    JointDistanceEvaluator eval(Model(), set, truth);
    const FrameResult r = est->Step(eval, f, seed);
    if (f >= 3) sum += MeanJointError(Model(), set, r.estimate, truth);
  }
  return sum / (frames - 3);
}

TEST(Estimators, VelocityPredictionFollowsConstantVelocityMotion) {
  StrategyConfig still = BuiltinStrategy("bihs");
  still.prediction.velocity_damping.clear();
  StrategyConfig moving = still;
  // The prediction on the partitions that move (elsewhere it would only add the scatter of two
  // estimates to the prior).
  for (const char* moved : {"lower_torso", "upper_arm_left", "lower_arm_left"})
    moving.prediction.velocity_damping[moved] = 1.0;
  double error_still = 0, error_moving = 0;
  for (std::uint64_t seed : {1, 2}) {
    error_still += MovingTruthError(still, 10, seed) / 2;
    error_moving += MovingTruthError(moving, 10, seed) / 2;
  }
  // The static model (Eq. 4.19) lags a truth that moves more than a sigma per frame; the
  // prediction x_{t-1} + (x_{t-1} - x_{t-2}) moves the particles along.
  EXPECT_LT(error_moving, 0.8 * error_still) << error_moving << " vs " << error_still;
  std::printf("moving truth: %.1f mm with velocity prediction, %.1f mm without\n", error_moving,
              error_still);
}

TEST(Estimators, VelocityPredictionUsesTheLastTwoEstimatesAndResumes) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 12);
  JointDistanceEvaluator eval(Model(), set, truth);
  StrategyConfig c = BuiltinStrategy("apf_csd");
  c.prediction.velocity_damping["lower_torso"] = 0.5;
  c.prediction.velocity_damping["BEC.rt"] =
      1.0;  // a parameter's own entry wins over its partition's
  EstimatorOptions o;
  o.budget = 1000;
  auto est = MakeEstimator(c, set, 25.0, o);
  est->Initialize(Perturbed(set, truth, 1.0, 13));
  const FrameResult r0 = est->Step(eval, 0, 1);
  EXPECT_EQ(r0.predicted, Eigen::VectorXd::Zero(set.size()));  // no velocity yet
  const FrameResult r1 = est->Step(eval, 1, 1);
  EXPECT_EQ(r1.predicted, Eigen::VectorXd::Zero(set.size()));  // one estimate before frame 1
  const ParticleSet after_1 = est->particles();
  const FrameResult r2 = est->Step(eval, 2, 1);
  const Eigen::VectorXd v = r1.estimate - r0.estimate;
  for (int i = 0; i < set.size(); ++i) {
    const std::string& name = set.parameter(i).name;
    const double a = name == "BEC.rt"                                          ? 1.0
                     : name.rfind("BEC.", 0) == 0 || name.rfind("LS.", 0) == 0 ? 0.5
                                                                               : 0.0;
    const double vi = name == "BEC.rt" ? std::remainder(v[i], 2 * M_PI) : v[i];
    EXPECT_NEAR(r2.predicted[i], a * vi, 1e-12) << name;
  }
  // A resumed estimator (the particles and the estimates written so far) repeats frame 2.
  auto resumed = MakeEstimator(c, set, 25.0, o);
  resumed->SetParticles(after_1);
  resumed->SetHistory({truth, r0.estimate, r1.estimate});  // only the last two count
  EXPECT_EQ(resumed->Step(eval, 2, 1).estimate, r2.estimate);
  // Initialize() forgets the estimates: no prediction on the next frame.
  resumed->Initialize(truth);
  EXPECT_EQ(resumed->Step(eval, 3, 1).predicted, Eigen::VectorXd::Zero(set.size()));
}

TEST(Estimators, SigmaScaleMultipliesTheMotionSigma) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  StrategyConfig c = BuiltinStrategy("bihs");
  c.sampler.sigma_scale["lower_torso"] = 2.0;
  c.sampler.sigma_scale["BEC.rt"] = 3.0;
  const HierarchicalEstimator est(c, set, 25.0);
  const Eigen::VectorXd base =
      set.InterFrameSigma(25.0, c.sampler.cap_deg, c.sampler.translation_cap_mm);
  EXPECT_DOUBLE_EQ(est.motion().sigma()[set.Find("BEC.x")], 2.0 * base[set.Find("BEC.x")]);
  EXPECT_DOUBLE_EQ(est.motion().sigma()[set.Find("LS.qt")], 2.0 * base[set.Find("LS.qt")]);
  EXPECT_DOUBLE_EQ(est.motion().sigma()[set.Find("BEC.rt")], 3.0 * base[set.Find("BEC.rt")]);
  EXPECT_DOUBLE_EQ(est.motion().sigma()[set.Find("OSL.rn")], base[set.Find("OSL.rn")]);
}

TEST(Estimators, AWideMixtureComponentScalesTheFirstLayerOfSomeParticles) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 21);
  JointDistanceEvaluator eval(Model(), set, truth);
  const StrategyConfig plain = BuiltinStrategy("sir");
  StrategyConfig mixed = plain;
  mixed.mixture.fraction = 0.25;
  mixed.mixture.sigma_scale["BEC.rt"] = 6.0;
  EstimatorOptions o;
  o.budget = 4000;
  auto run = [&](const StrategyConfig& c) {
    auto est = MakeEstimator(c, set, 25.0, o);
    est->Initialize(truth);
    est->Step(eval, 0, 7);
    return est->particles();
  };
  const ParticleSet a = run(plain), b = run(mixed);
  ASSERT_EQ(a.size(), b.size());
  const int rt = set.Find("BEC.rt");
  // The component is drawn after the normals, so every particle diffuses with the same z: the
  // other parameters are the plain model's, and BEC.rt moves either as far or 6 times as far.
  int wide = 0;
  for (int i = 0; i < a.size(); ++i) {
    for (int k = 0; k < set.size(); ++k) {
      if (k != rt) {
        ASSERT_EQ(a.states()(k, i), b.states()(k, i)) << set.parameter(k).name;
      }
    }
    const double da = a.states()(rt, i) - truth[rt], db = b.states()(rt, i) - truth[rt];
    if (std::abs(db - da) < 1e-12) continue;
    EXPECT_NEAR(db, 6.0 * da, 1e-9) << "particle " << i;
    ++wide;
  }
  // Binomial count of wide particles: 4 standard deviations of n f (1 - f).
  const double n = a.size(), mean = 0.25 * n, sd = std::sqrt(n * 0.25 * 0.75);
  EXPECT_NEAR(wide, mean, 4 * sd);
  // Without the strategy's additions to the thesis (umbra track --thesis-only) the model is
  // plain.
  o.thesis_only = true;
  EXPECT_EQ(run(mixed).states(), run(plain).states());
}

TEST(Estimators, AScheduleSigmaScaleWidensOnlyTheStepsThatUseIt) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  // BIHS with a second full-state sequence whose schedule searches the pelvis rotations wider.
  StrategyConfig c = BuiltinStrategy("bihs");
  Schedule wide = c.sampler.schedules.at("full");
  wide.sigma_scale = {{"BEC.rt", 6.0}, {"lower_torso", 2.0}};
  c.sampler.schedules["full_wide"] = wide;
  c.sampler.stages[0].sequences.push_back({StepDef{{"*"}, "full_wide", 100}});
  c.sampler.sigma_scale["BEC.rt"] = 1.5;  // [motion] factors apply to every step, and multiply
  const HierarchicalEstimator est(c, set, 25.0);
  const Eigen::VectorXd& sigma = est.motion().sigma();
  const PlanStage& full = est.plan()[0];
  ASSERT_EQ(full.sequences.size(), 2u);
  EXPECT_EQ(full.sequences[0][0].sigma, sigma);
  const Eigen::VectorXd& w = full.sequences[1][0].sigma;
  for (int i = 0; i < set.size(); ++i) {
    const std::string& name = set.parameter(i).name;
    const double factor = name == "BEC.rt"                                          ? 6.0
                          : name.rfind("BEC.", 0) == 0 || name.rfind("LS.", 0) == 0 ? 2.0
                                                                                    : 1.0;
    EXPECT_DOUBLE_EQ(w[i], factor * sigma[i]) << name;
  }
  for (const PlanStage& stage : est.plan())
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) {
        if (step.schedule.sigma_scale.empty()) {
          EXPECT_EQ(step.sigma, sigma) << step.label;
        }
      }

  // For a strategy of one step, a schedule's factors move the particles exactly as the same
  // factors in [motion] do.
  const Eigen::VectorXd truth = TruePose(set, 31);
  JointDistanceEvaluator eval(Model(), set, truth);
  EstimatorOptions o;
  o.budget = 1000;
  auto run = [&](const StrategyConfig& config) {
    auto e = MakeEstimator(config, set, 25.0, o);
    e->Initialize(Perturbed(set, truth, 1.0, 32));
    e->Step(eval, 0, 3);
    return e->particles();
  };
  StrategyConfig by_motion = BuiltinStrategy("apf_csd"), by_schedule = by_motion;
  by_motion.sampler.sigma_scale = {{"BEC.rt", 3.0}};
  for (auto& [name, schedule] : by_schedule.sampler.schedules)
    schedule.sigma_scale = {{"BEC.rt", 3.0}};
  EXPECT_EQ(run(by_motion).states(), run(by_schedule).states());
  EXPECT_NE(run(by_motion).states(), run(BuiltinStrategy("apf_csd")).states());
}

TEST(Estimators, WorkForEveryTrackingParameterSet) {
  EstimatorOptions o;
  o.budget = 4000;
  for (const body::ParameterSet* set :
       {&body::ParameterSet::Full(), &body::ParameterSet::Upright()}) {
    SCOPED_TRACE(set->name());
    const Outcome r = Track("bihs", o, 1, 21, *set);
    EXPECT_LT(r.mean_error, 0.5 * r.start_error);
    EXPECT_EQ(r.last.estimate.size(), set->size());
    EXPECT_TRUE(set->WithinLimits(r.last.estimate));
  }
}

TEST(Estimators, QuadraticProblemConvergesInParameterSpace) {
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  const Eigen::VectorXd sigma = set.InterFrameSigma(25.0).cwiseMax(1e-3);
  const Eigen::VectorXd truth = TruePose(set, 9);
  QuadraticEvaluator eval(set, truth, sigma);
  EstimatorOptions o;
  o.budget = 5000;
  for (std::string_view name : {"ihs", "bihs", "apf_csd"}) {
    auto est = MakeEstimator(name, set, 25.0, o);
    const Eigen::VectorXd start = Perturbed(set, truth, 1.0, 10);
    est->Initialize(start);
    const FrameResult r = est->Step(eval, 0, 3);
    const double before = ((start - truth).array() / sigma.array()).matrix().norm();
    const double after = ((r.estimate - truth).array() / sigma.array()).matrix().norm();
    EXPECT_LT(after, (name == "apf_csd" ? 0.7 : 0.5) * before) << name;
  }
}

// Not a test: prints the equal-budget comparison of README / the report. Run with
//   umbra_estimate_test --gtest_also_run_disabled_tests --gtest_filter='*EqualBudget*'
TEST(EstimatorExperiment, DISABLED_EqualBudget) {
  const int budget = std::getenv("UMBRA_BUDGET") ? std::atoi(std::getenv("UMBRA_BUDGET")) : 10000;
  for (std::string s : {"sir", "apf", "apf_vsd", "apf_csd", "ps", "ihs", "bihs", "bihs_adaptive"}) {
    EstimatorOptions o;
    if (s != "bihs_adaptive") o.budget = budget;
    const int seeds = 8;
    double start = 0, m1 = 0, m4 = 0, x1 = 0, x4 = 0, secs = 0;
    std::int64_t ev = 0;
    for (int seed = 0; seed < seeds; ++seed) {
      const Outcome a = Track(s, o, 1, seed);
      const Outcome b = Track(s, o, 4, seed);
      start += a.start_error / seeds;
      m1 += a.mean_error / seeds;
      x1 += a.max_error / seeds;
      m4 += b.mean_error / seeds;
      x4 += b.max_error / seeds;
      ev += b.evaluations;
      secs += b.seconds;
    }
    std::printf(
        "%-14s evals/frame %6.0f  start %5.1f | 1 frame: mean %5.1f max %5.1f | "
        "4 frames: mean %5.1f max %5.1f  (%.1f ms/frame)\n",
        s.c_str(), ev / (4.0 * seeds), start, m1, x1, m4, x4, 1000 * secs / (4 * seeds));
  }
}

// Not a test: tracks a truth that random-walks with 0.5 sigma per frame for 12 frames and
// prints the mean over frames 3..12 of the mean joint error (same filter as above).
TEST(EstimatorExperiment, DISABLED_MovingTruth) {
  const int budget = std::getenv("UMBRA_BUDGET") ? std::atoi(std::getenv("UMBRA_BUDGET")) : 10000;
  const body::ParameterSet& set = body::ParameterSet::Tracking();
  for (std::string s : {"sir", "apf", "apf_vsd", "apf_csd", "ps", "ihs", "bihs", "bihs_adaptive"}) {
    EstimatorOptions o;
    if (s != "bihs_adaptive") o.budget = budget;
    double err = 0, worst = 0;
    std::int64_t evals = 0;
    const int seeds = 4, frames = 12;
    for (int seed = 0; seed < seeds; ++seed) {
      Eigen::VectorXd truth = TruePose(set, 1000 + seed);
      auto est = MakeEstimator(s, set, 25.0, o);
      est->Initialize(Perturbed(set, truth, 1.0, 2000 + seed));
      for (int f = 0; f < frames; ++f) {
        if (f > 0) truth = Perturbed(set, truth, 0.5, 3000 + 100 * seed + f);
        JointDistanceEvaluator eval(Model(), set, truth);
        const FrameResult r = est->Step(eval, f, seed);
        evals += r.evaluations;
        if (f >= 2) {
          err += MeanJointError(Model(), set, r.estimate, truth) / (seeds * (frames - 2));
          worst = std::max(worst, MaxJointError(Model(), set, r.estimate, truth));
        }
      }
    }
    std::printf("%-14s evals/frame %6.0f  moving truth: mean %5.1f, worst joint %5.1f mm\n",
                s.c_str(), evals / double(seeds * frames), err, worst);
  }
}

}  // namespace
}  // namespace umbra::estimate::estimator_test

namespace umbra::estimate::estimator_test {
using umbra::testing::JointDistanceEvaluator;
using umbra::testing::MaxJointError;
using umbra::testing::MeanJointError;
using umbra::testing::QuadraticEvaluator;
namespace {

TEST(Estimators, ThePolishLowersTheError) {
  // The compass search after the stages ([polish]) starts from the estimate, so its result can
  // only be better.
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 3);
  const JointDistanceEvaluator eval(Model(), set, truth);
  auto scratch = eval.NewScratch();
  EstimatorOptions bare;  // no budget: both run the same stages, the polish comes on top
  bare.thesis_only = true;
  EstimatorOptions polished = bare;
  polished.thesis_only = false;
  const Eigen::VectorXd start = set.NullPose({0, 0, 1000});
  auto a = MakeEstimator("bihs", set, 25.0, bare);
  auto b = MakeEstimator("bihs", set, 25.0, polished);
  a->Initialize(start);
  b->Initialize(start);
  const FrameResult ra = a->Step(eval, 0, 5), rb = b->Step(eval, 0, 5);
  const PartMask all = PartMask().set();
  EXPECT_LT(eval.Error(rb.estimate, all, *scratch), eval.Error(ra.estimate, all, *scratch));
  EXPECT_GT(rb.evaluations, ra.evaluations);
  EXPECT_LE(rb.evaluations, b->NominalEvaluations());
}

TEST(Estimators, RestartsFindALimbTheParticlesLost) {
  // The left arm starts raised far above the true, hanging one: one frame of diffusion (a few
  // motion-model sigmas, 12.5 degrees at most per layer) cannot bring it down, a global search
  // of the arm ([restart]) can. (Without the compass polish: on this smooth synthetic error it
  // would walk the arm down by itself; silhouettes have the trap that it cannot leave.)
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  Eigen::VectorXd truth = TruePose(set, 8);
  truth[set.Find("OAL.rn")] = -1.2;
  truth[set.Find("UAL.rn")] = -0.8;
  Eigen::VectorXd start = truth;
  start[set.Find("OAL.rn")] = 0.9;
  start[set.Find("OAL.rb")] += 0.8;
  start[set.Find("UAL.rn")] = 0.0;
  set.Clamp(start);
  const JointDistanceEvaluator eval(Model(), set, truth);
  StrategyConfig with = BuiltinStrategy("bihs");
  with.restart.samples = 300;
  with.restart.groups = {{"upper_arm_left", "lower_arm_left"}};
  with.polish.evaluations = 0;
  StrategyConfig without = with;
  without.restart.samples = 0;
  HierarchicalEstimator a(with, set, 25.0), b(without, set, 25.0);
  a.Initialize(start);
  b.Initialize(start);
  const FrameResult ra = a.Step(eval, 0, 3), rb = b.Step(eval, 0, 3);
  EXPECT_EQ(ra.restarts, 1);
  EXPECT_EQ(rb.restarts, 0);
  // The left hand's distance to the truth: the start's is about the arm's length.
  PoseState state(Model());
  auto hand = [&](const Eigen::VectorXd& pose) {
    state.Update(set.ToAngles(pose));
    return state.JointPoints()[kHAL];
  };
  const double start_mm = (hand(start) - hand(truth)).norm();
  const double found_mm = (hand(ra.estimate) - hand(truth)).norm();
  const double lost_mm = (hand(rb.estimate) - hand(truth)).norm();
  EXPECT_GT(start_mm, 600.0);
  EXPECT_GT(lost_mm, 0.1 * start_mm);
  EXPECT_LT(found_mm, 0.05 * start_mm);
  EXPECT_LE(ra.evaluations, a.NominalEvaluations());
  // The particles moved with the estimate, so the next frame starts from the found arm.
  const FrameResult next = a.Step(eval, 1, 3);
  EXPECT_LT((hand(next.estimate) - hand(truth)).norm(), 0.05 * start_mm);
}

TEST(Estimators, PolishStartsKeepTheLowestError) {
  // A static truth and the tracker started on it: the previous estimate (the initial pose in
  // the first frame) scores 0 (up to the rounding of the spine coupling, ~1e-11 mm), which
  // neither the polished mean nor a restart can beat, so with it among the starts the estimate
  // is the truth.
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 9);
  const JointDistanceEvaluator eval(Model(), set, truth);
  StrategyConfig mean_only = BuiltinStrategy("bihs");
  using Start = PolishConfig::Start;
  mean_only.polish.starts = {Start::kMean};
  StrategyConfig all = mean_only;
  all.polish.starts = {Start::kMean, Start::kBest, Start::kPrevious};
  HierarchicalEstimator a(mean_only, set, 25.0), b(all, set, 25.0);
  a.Initialize(truth);
  b.Initialize(truth);
  const FrameResult ra = a.Step(eval, 0, 4), rb = b.Step(eval, 0, 4);
  EXPECT_GT(MeanJointError(Model(), set, ra.estimate, truth), 1.0);
  EXPECT_LT(MeanJointError(Model(), set, rb.estimate, truth), 1e-6);
  EXPECT_EQ(rb.restarts, 0);
  // Each start is searched: the polish's budget counts three times.
  EXPECT_EQ(b.NominalEvaluations() - a.NominalEvaluations(), 2 * 2000);
  EXPECT_LE(rb.evaluations, b.NominalEvaluations());
  EXPECT_GT(rb.evaluations, ra.evaluations);
}

// `pose` with the pelvis turned about the up axis by this many motion-model sigmas.
Eigen::VectorXd TurnedAboutTheUpAxis(const body::ParameterSet& set, const Eigen::VectorXd& pose,
                                     double sigmas) {
  const int rt = set.Find("BEC.rt");
  Eigen::VectorXd turned = pose;
  turned[rt] += sigmas * set.InterFrameSigma(25.0)[rt];
  return turned;
}

TEST(Estimators, ARetryKeepsTheLowerErrorOfItsTwoPasses) {
  // The truth turns 10 motion-model sigmas about the up axis between two frames (the dance's
  // pirouettes turn up to 16 times Table 3.4's limit): the first pass, with the table's spreads,
  // lags behind; the retry, with six times the pelvis's rotational spreads, catches up.
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd still = TruePose(set, 31);
  const Eigen::VectorXd turned = TurnedAboutTheUpAxis(set, still, 10.0);
  StrategyConfig plain = BuiltinStrategy("apf_csd");
  StrategyConfig retry = plain;
  retry.retry = {1.5, 10, {{"BEC.rt", 6.0}, {"BEC.rn", 6.0}, {"BEC.rb", 3.0}}};
  EstimatorOptions o;
  o.budget = 1000;
  HierarchicalEstimator with(retry, set, 25.0, o);
  with.Initialize(still);
  std::vector<double> errors;
  for (int frame = 0; frame < 4; ++frame) {
    const JointDistanceEvaluator eval(Model(), set, frame == 0 ? still : turned);
    // The same frame without [retry], from the same particles: the first pass.
    HierarchicalEstimator without(plain, set, 25.0, o);
    without.SetParticles(with.particles());
    const FrameResult a = without.Step(eval, frame, 5);
    const FrameResult b = with.Step(eval, frame, 5);
    SCOPED_TRACE(frame);
    EXPECT_EQ(a.estimate_error, -1);  // apf_csd alone has no reason to compute it
    EXPECT_DOUBLE_EQ(b.estimate_error,
                     eval.Error(b.estimate, PartMask().set(), *eval.NewScratch()));
    // No reference before the first frame; then a retry exactly when the error stands out.
    const bool stands_out =
        !errors.empty() && eval.Error(a.estimate, PartMask().set(), *eval.NewScratch()) >
                               1.5 * errors[errors.size() / 2];
    EXPECT_EQ(b.retried, stands_out);
    EXPECT_LE(b.estimate_error, eval.Error(a.estimate, PartMask().set(), *eval.NewScratch()));
    if (!b.retry_won) {
      EXPECT_EQ(b.estimate, a.estimate);  // the first pass is the plain strategy's frame
      EXPECT_EQ(b.evaluations, a.evaluations + 1 + (b.retried ? a.evaluations + 1 : 0));
    }
    errors.push_back(b.estimate_error);
    std::sort(errors.begin(), errors.end());
    if (frame == 1) {
      // The turn: retried, and the wider pass wins by far.
      EXPECT_TRUE(b.retried);
      EXPECT_TRUE(b.retry_won);
      EXPECT_LT(MeanJointError(Model(), set, b.estimate, turned),
                0.5 * MeanJointError(Model(), set, a.estimate, turned));
    }
  }
}

TEST(Estimators, RetriesNeedTheErrorsOfTheLastFramesOnResume) {
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd still = TruePose(set, 32);
  const Eigen::VectorXd turned = TurnedAboutTheUpAxis(set, still, -10.0);
  StrategyConfig c = BuiltinStrategy("apf_csd");
  c.retry = {1.5, 2, {{"BEC.rt", 6.0}}};
  EstimatorOptions o;
  o.budget = 1000;
  const JointDistanceEvaluator at_still(Model(), set, still), at_turned(Model(), set, turned);
  HierarchicalEstimator est(c, set, 25.0, o);
  est.Initialize(still);
  const FrameResult r0 = est.Step(at_still, 0, 2);
  const FrameResult r1 = est.Step(at_still, 1, 2);
  const ParticleSet after_1 = est.particles();
  const FrameResult r2 = est.Step(at_turned, 2, 2);
  ASSERT_TRUE(r2.retried);
  // Resumed with the particles, the estimates and their errors: frame 2 again, bit for bit.
  HierarchicalEstimator resumed(c, set, 25.0, o);
  resumed.SetParticles(after_1);
  resumed.SetHistory({r0.estimate, r1.estimate});
  resumed.SetErrorHistory({123.0, r0.estimate_error, r1.estimate_error});  // the last 2 count
  const FrameResult again = resumed.Step(at_turned, 2, 2);
  EXPECT_TRUE(again.retried);
  EXPECT_EQ(again.estimate, r2.estimate);
  EXPECT_EQ(again.evaluations, r2.evaluations);
  // Without them there is nothing to compare with, so no retry; as after Initialize().
  HierarchicalEstimator forgetful(c, set, 25.0, o);
  forgetful.SetParticles(after_1);
  EXPECT_FALSE(forgetful.Step(at_turned, 2, 2).retried);
  // --thesis-only (the thesis's strategy) switches retries off.
  EstimatorOptions bare = o;
  bare.thesis_only = true;
  HierarchicalEstimator thesis(c, set, 25.0, bare);
  thesis.SetParticles(after_1);
  thesis.SetErrorHistory({r0.estimate_error, r1.estimate_error});
  const FrameResult t = thesis.Step(at_turned, 2, 2);
  EXPECT_FALSE(t.retried);
  EXPECT_EQ(t.estimate_error, -1);
}

TEST(Estimators, APreviousStartWithoutAPreviousPoseFallsBackToTheMean) {
  // Particles set directly (as a resumed run does before its history): no previous estimate and
  // no initial pose, so the only start left is the weighted mean.
  using namespace body;
  const ParameterSet& set = ParameterSet::Tracking();
  const Eigen::VectorXd truth = TruePose(set, 10);
  const Eigen::VectorXd start = Perturbed(set, truth, 1.0, 10);
  const JointDistanceEvaluator eval(Model(), set, truth);
  StrategyConfig c = BuiltinStrategy("bihs");
  c.polish.starts = {PolishConfig::Start::kPrevious};
  HierarchicalEstimator est(c, set, 25.0);
  est.SetParticles(ParticleSet::Uniform(start, 1));
  const FrameResult r = est.Step(eval, 0, 1);
  EXPECT_TRUE(set.WithinLimits(r.estimate));
  EXPECT_LT(MeanJointError(Model(), set, r.estimate, truth),
            MeanJointError(Model(), set, start, truth));
}

}  // namespace
}  // namespace umbra::estimate::estimator_test
