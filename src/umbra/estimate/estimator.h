// Particle-filter pose estimators (thesis chapter 4): SIR (Alg. 4.3), APF (Alg. 4.4) with plain,
// variance- or covariance-scaled diffusion (4.4.1.1), partitioned sampling (4.4.2), IHS (4.5.1),
// BIHS (4.5.2, Fig. 4.14) and adaptive sample sets (4.5.3).
//
// All strategies are one engine run from a StrategyConfig (strategy.h): every layer resamples
// the previous set (systematic), diffuses the parameters of the current step, evaluates the
// particles in parallel (oneTBB, one Evaluator::Scratch per thread) and weights them by
// Eq. 4.27 + 4.29/4.30. Random numbers are keyed by (seed, frame, stage, branch, step, layer,
// particle) and every reduction runs serially in particle order, so results are bit-identical
// for any number of threads.
// The estimator umbra tracks with: the thesis's sampler (sampler.h: SIR, APF, PS, IHS, BIHS,
// adaptive sample sets; thesis chapter 4) and the additions umbra runs around it, composed per
// frame in this order:
//
//   1. velocity prediction (prediction.h, [prediction]): the particles move by a damped
//      constant velocity from the last two estimates;
//   2. the sampler's pass over the stages (with the mixture's first-layer proposal, mixture.h,
//      [mixture]), giving the particle set and its estimate (Eq. 4.18 or the best particle);
//   3. the polish (polish.h, [polish]): a compass search of the estimate from several starts;
//   4. the limb restarts (restarts.h, [restart]): a global search per limb;
//   5. a retry (retry.h, [retry]): when the error stands out from the last frames', steps 2-4
//      again from the same particles with wider spreads; the lower error wins.
//
// Every addition is off unless its section turns it on, and EstimatorOptions::thesis_only
// switches all of them off: what is left is the thesis's sampler alone. A budget scales the
// particle counts and the additions' evaluations by one factor.
//
// Random numbers are keyed by (seed, frame, pass, ...) and every reduction runs serially, so
// results are bit-identical for any number of threads.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/body/pose.h"
#include "umbra/estimate/mixture.h"
#include "umbra/estimate/motion_model.h"
#include "umbra/estimate/particle_set.h"
#include "umbra/estimate/polish.h"
#include "umbra/estimate/prediction.h"
#include "umbra/estimate/restarts.h"
#include "umbra/estimate/retry.h"
#include "umbra/estimate/sampler.h"
#include "umbra/estimate/strategy.h"
#include "umbra/evaluator/evaluator.h"

namespace umbra::estimate {

struct FrameResult {
  // The sampler's weighted mean (Eq. 4.18) or best particle, per the config, after the polish
  // and the restarts.
  Eigen::VectorXd estimate;
  Eigen::VectorXd best;   // lowest-error particle of the sampler's final set
  double best_error = 0;  // its error (with the final, full model)
  // The shift of the velocity prediction (damping * (x_{t-1} - x_{t-2})) every particle got
  // before the first layer; zero without velocity prediction.
  Eigen::VectorXd predicted;
  std::int64_t evaluations = 0;
  double survival_mean = 0;  // mean of D/N over all layers (Eq. 4.28)
  double survival_last = 0;  // D/N of the final set
  int layers = 0;            // layers run (all stages, sequences, steps and [retry] passes)
  // The estimate's error with the full model after the polish and the restarts; -1 when the
  // strategy has neither (nor [retry]), which would be the only reasons to compute it.
  double estimate_error = -1;
  int restarts = 0;        // limbs whose global search ([restart]) replaced the estimate's
  bool retried = false;    // the frame was sampled a second time ([retry])
  bool retry_won = false;  // ... and the second pass gave the lower error
  double seconds = 0;      // wall time of Step()
  std::vector<LayerStats> layer_stats;  // in the order they ran (a retry's second pass last)
};

// Overrides applied to a StrategyConfig before it is compiled (for comparisons at equal
// evaluation budgets and for ablations).
struct EstimatorOptions {
  int budget = 0;  // > 0: scale every particle count to about this many evaluations per frame
  std::optional<Diffusion> diffusion;  // set on every schedule
  bool adaptive = false;  // true: every schedule becomes adaptive (4.5.3); beta / survival
                          // lists are then read as functions of the progress through the layers
  std::optional<SamplerConfig::Estimate> estimate;
  // true: the strategy as the thesis has it, the sampler alone: no velocity prediction
  // ([prediction]), no mixture motion model ([mixture]), no polish ([polish]), no limb
  // restarts ([restart]) and no retries ([retry]).
  bool thesis_only = false;
  // The reduced steps of the self-trained motion model (thesis 6.1.2): every particle count
  // (and the polish and restart budgets) times particle_scale, every diffusion sigma times
  // sigma_scale (a quarter of the variance: sigma_scale 0.5). 1 leaves the strategy as it is.
  double particle_scale = 1.0;
  double sigma_scale = 1.0;
  // Replaces the strategy's coarse_layers (SamplerConfig::coarse_layers; umbra track
  // --coarse-layers): the first N layers of every step at a coarse level of detail.
  std::optional<int> coarse_layers;
  // false: no retries ([retry] off), e.g. when a second pass over the recording takes their
  // place (the offline mode, track/offline.h).
  bool retries = true;
};

class Estimator {
 public:
  virtual ~Estimator() = default;

  virtual std::string_view name() const = 0;
  virtual const body::ParameterSet& set() const = 0;
  // Starts tracking at `pose` (a vector of set()): the particle set becomes that single pose.
  virtual void Initialize(const Eigen::VectorXd& pose) = 0;
  // Replaces the particle set (weights must sum to 1; dim must equal set().size()).
  virtual void SetParticles(ParticleSet particles) = 0;
  // Replaces the estimates of the frames before the next Step() (oldest first; each of dim
  // set().size()), which the velocity prediction ([prediction]) uses (the last two) and the
  // polish's "previous" start (the last). A resumed run passes the estimates it wrote.
  // Initialize() clears them.
  virtual void SetHistory(std::vector<Eigen::VectorXd> estimates) = 0;
  virtual const ParticleSet& particles() const = 0;
  // One timestep: evolves the particle set of the previous frame through all stages against the
  // observation scored by `evaluator`. `frame` and `seed` key the random numbers. UMBRA_CHECKs
  // that Initialize or SetParticles was called.
  virtual FrameResult Step(const Evaluator& evaluator, int frame, std::uint64_t seed) = 0;
  // The estimates' errors (FrameResult::estimate_error) of the frames before the next Step(),
  // oldest first, which [retry] compares the next frame's error with. A resumed run passes the
  // errors it wrote. Initialize() clears them.
  virtual void SetErrorHistory(std::vector<double> errors) = 0;
  // Evaluations one Step() makes (adaptive sets: the most it can make; a [retry] pass, when a
  // frame needs one, adds about as many again).
  virtual std::int64_t NominalEvaluations() const = 0;
  // The coarsest level of detail Step() asks of the evaluator (Evaluator::Scratch::level), so
  // that the caller can build an evaluator with that many levels; 0: full detail only.
  virtual int CoarseLevel() const { return 0; }
};

// The composition of the sampler and the additions (see the top of this file).
class HierarchicalEstimator : public Estimator {
 public:
  // Compiles `config` (with `options` applied) for `set` at `fps`: the sampler's plan
  // (Sampler), the additions, and the budget. Throws InputError(config.source or its
  // partitions file, ...) as the Sampler does: a partition naming an unknown parameter, a
  // partitioned strategy leaving parameters of the set unestimated, a sequence estimating a
  // part before its kinematic predecessor.
  HierarchicalEstimator(const StrategyConfig& config, const body::ParameterSet& set, double fps,
                        const EstimatorOptions& options = {});

  std::string_view name() const override { return name_; }
  const body::ParameterSet& set() const override { return sampler_.set(); }
  void Initialize(const Eigen::VectorXd& pose) override;
  void SetParticles(ParticleSet particles) override;
  void SetHistory(std::vector<Eigen::VectorXd> estimates) override;
  void SetErrorHistory(std::vector<double> errors) override;
  const ParticleSet& particles() const override { return particles_; }
  FrameResult Step(const Evaluator& evaluator, int frame, std::uint64_t seed) override;
  std::int64_t NominalEvaluations() const override;
  int CoarseLevel() const override {
    return config_.sampler.coarse_layers > 0 ? config_.sampler.coarse_level : 0;
  }

  const Sampler& sampler() const { return sampler_; }
  const MotionModel& motion() const { return sampler_.motion(); }
  const PartitionTable& partitions() const { return sampler_.partitions(); }
  const std::vector<PlanStage>& plan() const { return sampler_.plan(); }
  const StrategyConfig& config() const { return config_; }  // with the options applied

 private:
  // One pass over a frame: the sampler from `start`, then the polish and the restarts.
  struct Pass {
    ParticleSet particles;
    Eigen::VectorXd estimate, best;
    double best_error = 0, estimate_error = -1;
    int restarts = 0;
    std::int64_t evaluations = 0;  // of the polish, the restarts and the estimate's score
  };
  Pass RunPass(const Evaluator& evaluator, int frame, std::uint64_t seed, std::uint64_t pass,
               const ParticleSet& start, const Eigen::VectorXd* sigma_factors,
               SamplerStats& stats) const;

  std::string name_;
  StrategyConfig config_;
  Sampler sampler_;
  VelocityPrediction prediction_;
  FirstLayerProposal mixture_;
  Polish polish_;
  LimbRestarts restarts_;
  Retry retry_;
  ParticleSet particles_;
  std::vector<Eigen::VectorXd> history_;  // the last (at most two) estimates, oldest first
  Eigen::VectorXd initial_;               // the pose of Initialize (a "previous" polish start)
};

// Builds an estimator. `strategy` is a built-in name (BuiltinStrategyNames(): "sir", "apf",
// "ps", "ihs", "bihs", ...) or the path of a strategy file (ends in ".toml" or contains '/').
// Throws InputError for unknown names and bad files (see ParseStrategy and the constructor).
std::unique_ptr<Estimator> MakeEstimator(std::string_view strategy, const body::ParameterSet& set,
                                         double fps, const EstimatorOptions& options = {});
std::unique_ptr<Estimator> MakeEstimator(const StrategyConfig& config,
                                         const body::ParameterSet& set, double fps,
                                         const EstimatorOptions& options = {});

}  // namespace umbra::estimate
