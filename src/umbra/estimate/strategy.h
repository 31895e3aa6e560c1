// Sampling strategies as data: schedules (Alg. 4.4), partitions (4.4.2) and the stages that
// combine them into SIR, APF, PS, IHS or BIHS (thesis 4.1.3, 4.4, 4.5).
//
// A strategy is a list of stages run in order. A stage holds one or more partitioning sequences
// (BIHS branches, Fig. 4.13/4.14) that start from the stage's input set and split its particles;
// their results are merged by union and one re-weighting (Eq. 4.27). A sequence is a list of
// steps; a step is an APF (Alg. 4.4) over the union of some partitions ("*" = the whole state),
// run with a named schedule. SIR is one step of one layer, APF one step of M layers, PS one
// sequence of single-layer steps, IHS a sequence of APF steps, BIHS three stages.
//
// File format (TOML, see data/schedules/*.toml):
//   strategy = "bihs"                # informational name
//   base = "bihs" | "other.toml"     # optional: start from that strategy; this file's top-level
//                                    # tables merge key by key, other keys replace (one level)
//   partitions = "partitions.toml"   # relative to the file (or [[partition]] tables inline)
//   estimate = "mean"                # "mean" (Eq. 4.18) or "best" (the MAP particle)
//   budget = 10000                   # optional: scale particle counts to this many
//                                    # evaluations per frame
//   [motion]  cap_deg = 12.5, translation_cap_mm = 100.0          (4.2, 3.3.2)
//             velocity_damping = 0.0     # a in [0, 1]: predict x_t = x_{t-1} + a (x_{t-1} -
//                                        # x_{t-2}) from the last two estimates before the
//                                        # diffusion of Eq. 4.19 (0: the static model of 4.2);
//                                        # or per parameter / partition: { lower_torso = 0.8 }
//             sigma_scale = { "BEC.rt" = 2.0, head = 0.5 }   # factors on Eq. 4.19's sigma of
//                                        # a parameter or of every parameter of a partition
//             wide_fraction = 0.2        # in [0, 1): this share of the particles (drawn per
//             wide_sigma_scale = { "BEC.rt" = 6.0 }   # particle) diffuses with these further
//                                        # factors in each step's first layer: a mixture
//                                        # proposal for motions faster than Table 3.4 allows
//   [refine]  evaluations = 2000, step = 0.5, carry = true   # compass search of the estimate
//                                    # afterwards (local_search.h): at most this many
//                                    # evaluations (0: none), first steps of step * the motion
//                                    # model's sigma; carry: move every particle by the same
//                                    # amount, so that the next frame starts from it
//             starts = ["mean", "best", "previous"]   # search from each, keep the lowest
//                                    # error (default ["mean"])
//   [restart] samples = 200, keep = 4, evaluations = 200, step = 1.0,
//             groups = [["upper_arm_left", "lower_arm_left"], ["LS.qb + US.qb"], ...]
//                                    # global search of each group after the polish
//                                    # (RestartSearch); a step names partitions or parameters
//   [retry]   error_ratio = 1.3, frames = 10, sigma_scale = { pelvis = 6.0 }
//                                    # sample a frame again with these wider spreads when its
//                                    # error exceeds error_ratio times the median of the last
//                                    # `frames` frames'; the lower error of the two passes wins
//   [weights] function = "power", beta = 8 | function = "ab", a = 16, b = 8   (merge weights)
//   [schedule.NAME]
//     layers = 10                    # M
//     alpha = [1.0, 0.5, ...]        # per layer: ratio of the diffusion variance to the previous
//                                    # layer's (the first layer's to the motion model's), or one
//                                    # number for all layers (Alg. 4.4 line 6)
//     beta = [...] | 8.0             # Eq. 4.29 exponent per layer (annealing scheme)
//     survival = 0.33 | [...]        # instead of beta: choose each layer's beta so that the
//                                    # survival rate D/N (Eq. 4.28) meets this target
//     weight = "power" | "ab", a, b  # Eq. 4.29 or Eq. 4.30
//     diffusion = "plain" | "variance" | "covariance"   (4.4.1.1, Eq. 4.33-4.37)
//     adaptive = true, r = 0.1, particles_per_dof = 20, min_particles = 20   (4.5.3)
//     sigma_scale = { "BEC.rt" = 6.0 }   # factors on the motion sigma in the steps that run
//                                    # this schedule, on top of [motion] sigma_scale
//   [[stage]]
//     name = "legs"
//     particles = 400                # total over the stage's sequences
//     schedule = "limb"              # default schedule of its steps
//     sequences = [["a", "b + c"], [{ partitions = "a + b + c", schedule = "x", particles = 80 }]]
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/estimate/partitions.h"
#include "umbra/estimate/weights.h"

namespace umbra::estimate {

enum class Diffusion {
  kPlain,       // alpha-scaled motion model sigma (Alg. 4.4)
  kVariance,    // per-parameter variance of the previous layer's set (VSD)
  kCovariance,  // full covariance of the previous layer's set (CSD, Eq. 4.33-4.37)
};
std::string_view DiffusionName(Diffusion d);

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

struct StepDef {
  std::vector<std::string> partitions;  // names, or the single entry "*"
  std::string schedule;                 // empty: the stage's
  int particles = 0;                    // per sequence; 0: the stage's share

  bool operator==(const StepDef&) const = default;
};

struct StageDef {
  std::string name;
  int particles = 0;  // total over the sequences (ignored by adaptive schedules)
  std::string schedule;
  std::vector<std::vector<StepDef>> sequences;

  bool operator==(const StageDef&) const = default;
};

struct StrategyConfig {
  enum class Estimate { kMean, kBest };

  std::string source;  // the file, or "builtin:NAME.toml"
  std::string strategy;
  std::string partitions_source;  // where the partitions came from
  std::vector<PartitionDef> partitions;
  double cap_deg = 12.5;
  double translation_cap_mm = 100.0;
  // Damped constant-velocity prediction, a in [0, 1] by "*" (every parameter), partition or
  // parameter name (the more specific entry wins); empty or 0: the static pose of Eq. 4.19.
  std::map<std::string, double> velocity_damping;
  // Factors on the motion model's sigma for named parameters or partitions (a parameter's own
  // entry wins over its partition's).
  std::map<std::string, double> sigma_scale;
  // A mixture motion model: each particle diffuses, with probability wide_fraction, with its
  // sigma further multiplied by wide_sigma_scale (by name, as sigma_scale) in the first layer of
  // every step. 0: the plain Gaussian of Eq. 4.19.
  double wide_fraction = 0;
  std::map<std::string, double> wide_sigma_scale;
  Estimate estimate = Estimate::kMean;
  // Compass search of the estimate after the last stage (local_search.h): evaluations (0: none)
  // and first step as a fraction of the motion model's sigma.
  int refine_evaluations = 0;
  double refine_step = 0.25;
  bool refine_carry = true;  // move the particles with the estimate
  // Where the compass search starts; every start is searched and the lowest error wins: the
  // weighted mean, the lowest-error particle, the previous frame's estimate (the initial pose
  // in the first frame).
  enum class RefineStart { kMean, kBest, kPrevious };
  std::vector<RefineStart> refine_starts{RefineStart::kMean};
  // Principal axes of the final particle set searched too (PrincipalDirections), and their
  // first step in standard deviations of the set along them.
  int refine_directions = 0;
  double refine_direction_step = 2.0;
  // Global search of lost limbs after the polish (local_search.h, RestartSearch): per group,
  // `samples` uniform draws of each of its partitions in turn, the best `keep` polished with at
  // most `evaluations` each, first steps of `step` motion-model sigmas. samples = 0: none.
  struct Restart {
    int samples = 0;
    int keep = 4;
    int evaluations = 200;
    double step = 1.0;
    // Per group its steps, drawn in this order: "partition + partition + PARAM.rn" (partitions
    // or single parameters).
    std::vector<std::vector<std::string>> groups;

    bool operator==(const Restart&) const = default;
  } restart;
  // A second pass over a frame that went badly: when the estimate's error (after the polish and
  // the restarts) exceeds error_ratio times the median of the last `frames` frames' errors, the
  // frame is sampled again from the same particle set with the motion model's sigma multiplied
  // by sigma_scale (by name, as [motion] sigma_scale), polished and restarted in the same way,
  // and the pass with the lower error wins. error_ratio = 0: never.
  struct Retry {
    double error_ratio = 0;
    int frames = 10;
    std::map<std::string, double> sigma_scale;

    bool operator==(const Retry&) const = default;
  } retry;
  WeightFunction merge_weights;  // re-weighting after a branch merge
  int budget = 0;                // evaluations per frame; 0: as configured
  std::map<std::string, Schedule> schedules;
  std::vector<StageDef> stages;
};

// "a + b+c" -> {"a", "b", "c"}: the names of a step or restart step, trimmed; an empty name
// ("a + ") stays in the list as "" (ParseStrategy refuses it).
std::vector<std::string> SplitSum(std::string_view text);

// Parses a strategy. `source` names the text in errors; relative `partitions` paths resolve
// against `base_dir`, or against the built-in files when `base_dir` is empty. Validates
// everything that does not depend on the parameter set and throws InputError(source, "key ...")
// for a syntax error, an unknown key, a missing or mistyped value, a negative particle count,
// a schedule whose per-layer lists do not match `layers`, an unknown schedule or partition, or
// sequences of one stage that do not cover the same partitions.
StrategyConfig ParseStrategy(std::string_view text, const std::string& source,
                             const std::filesystem::path& base_dir);
// Reads and parses a file (InputError when it cannot be read).
StrategyConfig LoadStrategy(const std::filesystem::path& file);
// The built-in copy of data/schedules/NAME.toml ("sir", "apf", "ps", "ihs", "bihs", ...).
// Throws InputError("strategy", ...) for an unknown name.
StrategyConfig BuiltinStrategy(std::string_view name);
std::vector<std::string> BuiltinStrategyNames();
// The built-in text of a file of data/schedules ("bihs.toml", "partitions.toml"), or empty.
std::string_view BuiltinScheduleFile(std::string_view filename);

// Partition definitions from a partitions file (`[[partition]]` tables with `name`,
// `parameters` and optional `parts`). Throws InputError(source, "key partition[i]...").
std::vector<PartitionDef> ParsePartitions(std::string_view text, const std::string& source);

// Serialises a strategy (with its partitions inline) so that ParseStrategy reads it back equal.
std::string ToToml(const StrategyConfig& config);

}  // namespace umbra::estimate
