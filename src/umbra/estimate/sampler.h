// The thesis's sampler (J. Bandouch, "Observing and Interpreting Complex Human Activities in
// Everyday Environments", TU München 2010, chapter 4): SIR (Alg. 4.3), the annealed particle
// filter (APF, Alg. 4.4) with plain, variance- or covariance-scaled diffusion (4.4.1.1),
// partitioned sampling (4.4.2), iterative hierarchical sampling (IHS, 4.5.1), branched IHS
// (BIHS, 4.5.2, Fig. 4.13/4.14) and adaptive sample sets (4.5.3). Nothing here is an addition
// to the thesis; the additions (estimator.h) run around it.
//
// One timestep evolves the particle set S_{t-1} of the previous frame into S_t:
//
//   for each stage (in order):            BIHS has three: full state, legs, arms + head
//     for each sequence of the stage:     the branches, each from the stage's input set
//       for each step of the sequence:    an APF over the parameters of some partitions
//         for m = 1 .. M layers:          Alg. 4.4, lines 2-10
//           resample N particles from the previous layer's weights (systematic, line 5)
//           diffuse the step's parameters (line 6): delta ~ N(0, alpha_m Sigma)
//             plain:      Sigma = diag(sigma_j^2) of the motion model (Eq. 4.19, 4.2), the
//                         variances multiplied by alpha_1 ... alpha_m
//             variance:   the previous layer's per-parameter variances (VSD)
//             covariance: the previous layer's covariance (CSD, Eq. 4.33-4.37)
//             the first layer of a step always diffuses with the motion model
//           evaluate every particle with the partial model of the parts estimated so far
//             (4.4.2: Eq. 4.26 with the projection mask of Eq. 4.38/4.39), in parallel
//           weight: Eq. 4.27 (errors to [0, 1]), then Eq. 4.29 (exponent beta_m; or beta
//             chosen so that the survival rate D/N of Eq. 4.28 meets a target) or Eq. 4.30
//           adaptive sets (4.5.3): N, M and alpha from Eq. 4.40-4.42; after each layer the
//             mean square-root eigenvalue of the z-scored covariance (Eq. 4.45) ends the step
//             below r and sets the next N by Eq. 4.46
//     merge the sequences: the union of their sets and one re-weighting with Eq. 4.27 + the
//       merge weight function (Fig. 4.13; the sequences of a stage estimate the same
//       parameters, so their errors compare directly)
//   estimate: the weighted mean (Eq. 4.18) or the lowest-error particle (the MAP estimate)
//
// A partition is a set of parameters and the body parts it draws (partitions.h). The motion
// model is the static one of 4.2: x_t = x_{t-1} + delta, sigma_j from the biomechanical limits
// of Table 3.4 (motion_model.h), optionally scaled per parameter ([motion] sigma_scale) or per
// schedule ([schedule.NAME] sigma_scale).
//
// Random numbers are keyed by (seed, frame, stage + pass, sequence, step, layer, particle)
// (math/random.h) and every reduction runs serially in particle order, so the particles are
// bit-identical for any number of threads.
//
// Hooks for the additions (none changes what the thesis's sampler does when unused): a second
// run of a frame keyed apart (`pass`) with its spreads multiplied per parameter, the particle
// counts scaled by one factor (budget), and a proposal for the first layer of every step that
// widens the diffusion of some particles (FirstLayerProposal); and coarse to fine
// (SamplerConfig::coarse_layers): the early layers of each step scored at a coarser level of
// detail of the evaluator, whose errors only weight the particles of their own layer.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/body/pose.h"
#include "umbra/estimate/motion_model.h"
#include "umbra/estimate/particle_set.h"
#include "umbra/estimate/partitions.h"
#include "umbra/estimate/weights.h"
#include "umbra/evaluator/evaluator.h"

namespace umbra::estimate {

// ---- Configuration (the strategy file's sampler keys; strategy.h has the format) -----------

enum class Diffusion {
  kPlain,       // alpha-scaled motion model sigma (Alg. 4.4)
  kVariance,    // per-parameter variance of the previous layer's set (VSD)
  kCovariance,  // full covariance of the previous layer's set (CSD, Eq. 4.33-4.37)
};
std::string_view DiffusionName(Diffusion d);

// The annealing schedule of an APF step ([schedule.NAME]).
struct Schedule {
  int layers = 1;                // M; computed per step when adaptive (Eq. 4.41)
  std::vector<double> alpha;     // per layer, variance ratio to the previous layer
  std::vector<double> beta;      // per layer, Eq. 4.29 (kPower without survival)
  std::vector<double> survival;  // per layer D/N targets: survival-rate-driven annealing
  WeightFunction::Kind weight = WeightFunction::Kind::kPower;
  double a = 16.0, b = 8.0;  // Eq. 4.30
  Diffusion diffusion = Diffusion::kPlain;
  bool adaptive = false;            // adaptive sample sets (4.5.3)
  double r = 0.1;                   // Eq. 4.42: aspired ratio of last to first diffusion std
  double particles_per_dof = 20.0;  // Eq. 4.40: N = particles_per_dof * d / bf
  int min_particles = 20;
  // Factors on the motion model's sigma in the steps run with this schedule, by parameter or
  // partition name as [motion] sigma_scale (on top of it): one BIHS branch may search wider.
  std::map<std::string, double> sigma_scale;

  bool operator==(const Schedule&) const = default;
};

// A step of a sequence: an APF over the union of some partitions.
struct StepDef {
  std::vector<std::string> partitions;  // names, or the single entry "*"
  std::string schedule;                 // empty: the stage's
  int particles = 0;                    // per sequence; 0: the stage's share

  bool operator==(const StepDef&) const = default;
};

// A stage ([[stage]]): one or more sequences (BIHS branches) that split its particles.
struct StageDef {
  std::string name;
  int particles = 0;  // total over the sequences (ignored by adaptive schedules)
  std::string schedule;
  std::vector<std::vector<StepDef>> sequences;

  bool operator==(const StageDef&) const = default;
};

struct SamplerConfig {
  enum class Estimate { kMean, kBest };

  std::string partitions_source;  // where the partitions came from (file or builtin:NAME)
  std::vector<PartitionDef> partitions;
  // [motion]: the inter-frame limits of Eq. 4.19 (3.3.2) and factors on their sigma for named
  // parameters or partitions (a parameter's own entry wins over its partition's).
  double cap_deg = 12.5;
  double translation_cap_mm = 100.0;
  std::map<std::string, double> sigma_scale;
  Estimate estimate = Estimate::kMean;  // weighted mean (Eq. 4.18) or the best particle
  WeightFunction merge_weights;         // [weights]: re-weighting after a branch merge
  std::map<std::string, Schedule> schedules;
  std::vector<StageDef> stages;
  // Coarse to fine (an addition to the thesis; evaluator.h, levels of detail): the first
  // coarse_layers layers of every step score at the evaluator's level coarse_level, never the
  // step's last layer (so every step, and with it each merge, the final set and its best
  // particle, ends with full-detail errors). 0: every layer at full detail.
  int coarse_layers = 0;
  int coarse_level = 1;

  bool operator==(const SamplerConfig&) const = default;
};

// ---- The compiled plan ----------------------------------------------------------------------

// One step of the plan: an APF over a set of parameters.
struct PlanStep {
  std::string label;        // "upper_leg_left + lower_leg_left", or "*"
  std::vector<int> params;  // parameters diffused in this step
  std::vector<int> active;  // those with a non-zero motion sigma (d of Eq. 4.40)
  body::PartMask draw;      // parts of the partial model (4.4.2)
  Schedule schedule;
  int particles = 0;      // per sequence (adaptive: N of Eq. 4.40, already divided by bf)
  Eigen::VectorXd sigma;  // the motion model's sigma, times the schedule's sigma_scale
};
struct PlanStage {
  std::string name;
  std::vector<std::vector<PlanStep>> sequences;
};

// One annealing layer as it ran.
struct LayerStats {
  int stage = 0, sequence = 0, step = 0, layer = 0;
  int particles = 0;
  double beta = 0;      // Eq. 4.29 exponent used (0 for Eq. 4.30)
  double survival = 0;  // D / N after weighting (Eq. 4.28)
  double min_error = 0, max_error = 0;
  double spread = -1;  // adaptive sets: mean sqrt eigenvalue of the z-scored covariance
  int level = 0;       // the evaluator's level of detail (SamplerConfig::coarse_layers)
};

// What runs of the sampler did, added up over the runs it was passed to.
struct SamplerStats {
  std::int64_t evaluations = 0;
  int layers = 0;
  double survival_sum = 0;              // of LayerStats::survival, in the order they ran
  std::vector<LayerStats> layer_stats;  // in the order they ran
};

struct SamplerResult {
  ParticleSet particles;     // S_t
  Eigen::VectorXd estimate;  // weighted mean (Eq. 4.18) or best particle, per the config
  Eigen::VectorXd best;      // the lowest-error particle
  double best_error = 0;     // its error (with the final, full model)
};

// A hook for an addition to the thesis (the mixture motion model, mixture.h): in the first
// layer of every step each particle diffuses, with probability `fraction`, with its spread
// further multiplied by `factors` (one per parameter of the set). The choice is drawn per
// particle after its normals, so every other particle moves exactly as without the hook.
struct FirstLayerProposal {
  double fraction = 0;  // 0: none
  Eigen::VectorXd factors;
};

// Variations of one run for the additions; the default is the thesis's sampler.
struct SamplerRunOptions {
  // Keys this run's random numbers apart from other runs of the same frame (a second pass).
  std::uint64_t pass = 0;
  // Multiplies every step's spreads, per parameter (size of the set); nullptr: the plan's.
  const Eigen::VectorXd* sigma_factors = nullptr;
  const FirstLayerProposal* proposal = nullptr;  // nullptr or fraction 0: none
};

class Sampler {
 public:
  // Compiles `config` for `set` at `fps`: partitions resolved (empty steps dropped), the
  // partial models, the particle counts (a stage's split among its sequences; adaptive:
  // Eq. 4.40). `source` and `name` (the strategy's file and name) appear in errors. Throws
  // InputError(source or the partitions file, ...) when a partition names an unknown
  // parameter, when a partitioned strategy leaves parameters of the set unestimated, or when a
  // sequence estimates a part before its kinematic predecessor (4.5.2). UMBRA_CHECKs that every
  // named schedule and partition exists (ParseStrategy validates them).
  Sampler(const SamplerConfig& config, const body::ParameterSet& set, double fps,
          std::string_view source, std::string_view name);

  const body::ParameterSet& set() const { return motion_.set(); }
  const SamplerConfig& config() const { return config_; }
  const MotionModel& motion() const { return motion_; }  // with [motion] sigma_scale
  const PartitionTable& partitions() const { return table_; }
  const std::vector<PlanStage>& plan() const { return plan_; }

  // Sets every step's particle count to `factor` times its compiled count, rounded (at least
  // 1; adaptive: min_particles). Not cumulative: each call starts from the compiled counts.
  void ScaleParticles(double factor);
  // Multiplies every step's diffusion sigma by `factor` (the reduced steps of thesis 6.1.2).
  void ScaleSigma(double factor);
  // Evaluations of one run (adaptive sets: the most it can make: no early stop, Eq. 4.46 with
  // N'_m at its cap N).
  std::int64_t NominalEvaluations() const;

  // One timestep from `start` (weights summing to 1): the stages, their sequences merged. The
  // evaluator scores poses (one Scratch per thread); `frame` and `seed` key the random numbers.
  // Adds its evaluations and layers to `stats`.
  SamplerResult Run(const Evaluator& evaluator, const ParticleSet& start, int frame,
                    std::uint64_t seed, SamplerStats& stats,
                    const SamplerRunOptions& options = {}) const;

 private:
  struct Context;
  // One APF (Alg. 4.4) over the step's parameters, starting from `input`.
  ParticleSet RunStep(Context& run, const ParticleSet& input, const PlanStep& step, int stage,
                      int sequence, int step_index) const;
  // Scores `particles` again at full detail (an adaptive step that stopped at a coarse layer).
  void RescoreFull(Context& run, ParticleSet& particles, const body::PartMask& draw) const;

  SamplerConfig config_;
  MotionModel motion_;
  PartitionTable table_;
  std::vector<PlanStage> plan_;
  std::vector<int> compiled_particles_;  // per step of the plan, in order, before scaling
};

}  // namespace umbra::estimate
