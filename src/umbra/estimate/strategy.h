// Sampling strategies as data: the thesis's sampler (schedules of Alg. 4.4, partitions of
// 4.4.2 and the stages that combine them into SIR, APF, PS, IHS or BIHS; thesis 4.1.3, 4.4,
// 4.5; sampler.h) and the additions umbra runs around it (polish.h, restarts.h, retry.h,
// mixture.h, prediction.h), each in its own section.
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
//   budget = 10000                   # optional: scale particle counts (and the additions'
//                                    # budgets) to about this many evaluations per frame
//   coarse_layers = 4                # optional, default 0: the first 4 layers of every step
//                                    # (never its last) score at a coarse level of detail
//   coarse_level = 1                 # that level: 1 = half resolution, 2 = quarter
//
//   The thesis's sampler (sampler.h):
//   partitions = "partitions.toml"   # beside the file, else the shipped file of that name;
//                                    # "builtin:NAME" the shipped one (or [[partition]] tables)
//   estimate = "mean"                # "mean" (Eq. 4.18) or "best" (the MAP particle)
//   [motion]  cap_deg = 12.5, translation_cap_mm = 100.0          (4.2, 3.3.2)
//             sigma_scale = { "BEC.rt" = 2.0, head = 0.5 }   # factors on Eq. 4.19's sigma of
//                                        # a parameter or of every parameter of a partition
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
//
//   Additions to the thesis (all off by default; EstimatorOptions::thesis_only, umbra track
//   --thesis-only, switches every one off):
//   [prediction] velocity_damping = 0.8 | { lower_torso = 0.8 }   # damped constant velocity
//                                    # from the last two estimates (prediction.h)
//   [mixture] fraction = 0.2, sigma_scale = { "BEC.rt" = 6.0 }   # this share of the particles
//                                    # diffuses wider in each step's first layer (mixture.h)
//   [polish]  evaluations = 2000, step = 0.5, carry = true, starts = ["mean", "best",
//             "previous"], directions = 8, direction_step = 2.0   # compass search of the
//                                    # estimate from each start, lowest error wins (polish.h)
//   [restart] samples = 200, keep = 4, evaluations = 200, step = 1.0,
//             groups = [["upper_arm_left", "lower_arm_left"], ["LS.qb + US.qb"], ...]
//                                    # global search of each group after the polish
//                                    # (restarts.h); a step names partitions or parameters
//   [retry]   error_ratio = 1.3, frames = 10, sigma_scale = { pelvis = 6.0 }
//                                    # sample a frame again with these wider spreads when its
//                                    # error exceeds error_ratio times the median of the last
//                                    # `frames` frames'; the lower error of the two passes wins
//                                    # (retry.h)
//   Files of the older format are refused with the new name: [refine] is now [polish],
//   [motion] velocity_damping is [prediction] velocity_damping, [motion] wide_fraction and
//   wide_sigma_scale are [mixture] fraction and sigma_scale.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/estimate/mixture.h"
#include "umbra/estimate/partitions.h"
#include "umbra/estimate/polish.h"
#include "umbra/estimate/prediction.h"
#include "umbra/estimate/restarts.h"
#include "umbra/estimate/retry.h"
#include "umbra/estimate/sampler.h"

namespace umbra::estimate {

struct StrategyConfig {
  std::string source;  // the file, or "builtin:NAME.toml"
  std::string strategy;
  int budget = 0;         // evaluations per frame; 0: as configured
  SamplerConfig sampler;  // the thesis's sampler
  // The additions to the thesis, in the order they run around the sampler.
  PredictionConfig prediction;
  MixtureConfig mixture;
  PolishConfig polish;
  RestartConfig restart;
  RetryConfig retry;
};

// "a + b+c" -> {"a", "b", "c"}: the names of a step or restart step, trimmed; an empty name
// ("a + ") stays in the list as "" (ParseStrategy refuses it).
std::vector<std::string> SplitSum(std::string_view text);

// Parses a strategy. `source` names the text in errors; relative `partitions` paths resolve
// against `base_dir`, or against the built-in files when `base_dir` is empty. Validates
// everything that does not depend on the parameter set and throws InputError(source, "key ...")
// for a syntax error, an unknown key, a missing or mistyped value, a negative particle count,
// a schedule whose per-layer lists do not match `layers`, an unknown schedule or partition,
// sequences of one stage that do not cover the same partitions, a bad value in a section of
// an addition (see its Read...Section), or a key of the older format (naming its new name).
StrategyConfig ParseStrategy(std::string_view text, const std::string& source,
                             const std::filesystem::path& base_dir);
// Reads and parses a file (InputError when it cannot be read).
StrategyConfig LoadStrategy(const std::filesystem::path& file);
// The built-in copy of data/schedules/NAME.toml ("sir", "apf", "ps", "ihs", "bihs", ...).
// Throws InputError("strategy", ...) for an unknown name.
StrategyConfig BuiltinStrategy(std::string_view name);
// The names BuiltinStrategy accepts, sorted ("apf", "apf_csd", ..., "sir").
std::vector<std::string> BuiltinStrategyNames();
// The built-in text of a file of data/schedules ("bihs.toml", "partitions.toml"), or empty.
std::string_view BuiltinScheduleFile(std::string_view filename);

// Partition definitions from a partitions file (`[[partition]]` tables with `name`,
// `parameters` and optional `parts`). Throws InputError(source, "key partition[i]...").
std::vector<PartitionDef> ParsePartitions(std::string_view text, const std::string& source);

// Serialises a strategy (with its partitions inline) so that ParseStrategy reads it back equal.
std::string ToToml(const StrategyConfig& config);

}  // namespace umbra::estimate
