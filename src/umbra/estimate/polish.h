// The polish, an addition to the thesis's sampler ([polish] of a strategy file): a compass
// search (local_search.h) walks the sampler's estimate down the remaining slope of the
// full-model error, from several starts in parallel; the lowest error wins.
//
// Why: a particle set of about 10^4 evaluations in 41 dimensions ends hundreds of pixels of
// silhouette error above the minimum it surrounds (clean silhouettes: the true pose scores 0-6
// pixels, BIHS's mean 300-1000), and single-parameter moves re-render one limb, so walking down
// costs little. Measurements: docs/experiments.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <vector>

#include "umbra/body/pose.h"
#include "umbra/estimate/motion_model.h"
#include "umbra/estimate/particle_set.h"
#include "umbra/evaluator/evaluator.h"

namespace umbra::estimate {
namespace config {
class Reader;
class Section;
}  // namespace config

struct PolishConfig {
  // Where the search starts: the sampler's weighted mean, its lowest-error particle, the
  // previous frame's estimate (the initial pose in the first frame).
  enum class Start { kMean, kBest, kPrevious };

  int evaluations = 0;  // at most this many per start (0: no polish)
  double step = 0.25;   // first steps, in motion-model sigmas
  // Move every particle by the estimate's shift (after the polish and after a limb restart,
  // restarts.h), so that the next frame starts from the moved estimate.
  bool carry = true;
  std::vector<Start> starts{Start::kMean};  // each is searched; the lowest error wins
  // Principal axes of the final particle set searched too (PrincipalDirections), and their
  // first steps in standard deviations of the set along them.
  int directions = 0;
  double direction_step = 2.0;

  bool operator==(const PolishConfig&) const = default;
};

// [polish] evaluations = 2000, step = 0.5, carry = true, starts = ["mean", "best", "previous"],
// directions = 8, direction_step = 2.0. Throws InputError(source, "key polish.KEY, line N") for
// an unknown key or a bad value (evaluations outside [0, 10^6], a start other than "mean",
// "best" and "previous" or given twice, no start, directions outside [0, 1000], a step that is
// not positive).
PolishConfig ReadPolishSection(const config::Reader& reader, const config::Section& section);
// Writes the [polish] section that ReadPolishSection reads back equal (nothing when `config`
// is the default, which polishes nothing).
void WritePolishSection(std::ostream& out, const PolishConfig& config);

struct PolishResult {
  Eigen::VectorXd pose;          // the lowest-error search result
  double error = 0;              // its full-model error
  std::int64_t evaluations = 0;  // of all starts
};

class Polish {
 public:
  // First steps of config.step times `motion`'s sigma per parameter.
  Polish(const PolishConfig& config, const MotionModel& motion);

  const PolishConfig& config() const { return config_; }
  bool enabled() const { return evaluations_ > 0; }
  // Evaluations per start: config.evaluations times `factor`, rounded (the budget). Not
  // cumulative.
  void ScaleBudget(double factor);
  // The most one Run() makes: the evaluations per start times the starts.
  std::int64_t NominalEvaluations() const;

  // Searches from every configured start (in parallel, each serially: deterministic) and
  // returns the lowest error (the first start on a tie). `estimate` and `best` are the
  // sampler's; `previous` the previous frame's estimate, empty when there is none (the start
  // is then left out; with no start left the mean is searched). `particles` give the principal
  // directions (around `estimate`, with `motion`'s wrapped angles). UMBRA_CHECKs enabled().
  PolishResult Run(const Evaluator& evaluator, const MotionModel& motion,
                   const ParticleSet& particles, const Eigen::VectorXd& estimate,
                   const Eigen::VectorXd& best, const Eigen::VectorXd& previous) const;

 private:
  PolishConfig config_;
  int evaluations_ = 0;           // per start, after the budget
  Eigen::VectorXd initial_step_;  // per parameter
};

}  // namespace umbra::estimate
