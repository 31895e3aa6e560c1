// The limb restarts, an addition to the thesis's sampler ([restart] of a strategy file): after
// the polish each group of partitions (BIHS: each limb, upper then lower part) gets a global
// search (RestartSearch, local_search.h), and its best pose replaces the estimate when its
// full-model error is lower.
//
// Why: a limb the particles lost sits in a basin of the silhouette error that no diffusion of a
// few motion-model sigmas leaves (the straight path from the lost pose to the true one rises
// first). Measurements: docs/experiments.md.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "umbra/estimate/local_search.h"
#include "umbra/estimate/motion_model.h"
#include "umbra/estimate/partitions.h"
#include "umbra/evaluator/evaluator.h"

namespace umbra::estimate {
namespace config {
class Reader;
class Section;
}  // namespace config

struct RestartConfig {
  // Per group, `samples` uniform draws of each of its steps in turn, the best `keep` carried
  // and at the end polished with at most `evaluations` each, first steps of `step` motion-model
  // sigmas. samples = 0: no restarts.
  int samples = 0;
  int keep = 4;
  int evaluations = 200;
  double step = 1.0;
  // Per group its steps, drawn in this order: "partition + partition + PARAM.rn" (partitions
  // or single parameters, written with " + ").
  std::vector<std::vector<std::string>> groups;

  bool operator==(const RestartConfig&) const = default;
};

// [restart] samples = 200, keep = 4, evaluations = 200, step = 1.0,
// groups = [["upper_arm_left", "lower_arm_left"], ["LS.qb + US.qb"]]. Throws
// InputError(source, "key restart.KEY, line N") for an unknown key, a bad value (samples or
// evaluations outside [0, 10^6], keep outside [1, 1000], a step that is not positive), an empty
// group, a name that is neither a partition (config::Reader::SetPartitionNames) nor a
// parameter, or samples > 0 without groups.
RestartConfig ReadRestartSection(const config::Reader& reader, const config::Section& section);
// Writes the [restart] section that ReadRestartSection reads back equal (nothing for the
// default).
void WriteRestartSection(std::ostream& out, const RestartConfig& config);

class LimbRestarts {
 public:
  // Compiles the groups for `partitions.set()`: each step's parameters (those with a non-zero
  // sigma of `motion`; names outside the set are left out) and its partial model, which leaves
  // out the parts of the group's later steps (as in 4.4.2); empty steps and groups are dropped.
  // Nothing when config.samples is 0.
  LimbRestarts(const RestartConfig& config, const PartitionTable& partitions,
               const MotionModel& motion);

  bool enabled() const { return !groups_.empty(); }
  int groups() const { return static_cast<int>(groups_.size()); }
  // Samples (at least 1) and polish evaluations: the config's times `factor`, rounded (the
  // budget). Not cumulative.
  void ScaleBudget(double factor);
  // The most the groups' searches make in one frame, plus the evaluation of the estimate they
  // start from unless `estimate_scored` (the polish scored it).
  std::int64_t NominalEvaluations(bool estimate_scored) const;

  // The global search of group `g` from `start` (a pose of the set, full-model error
  // `start_error`); its samples are keyed by (seed, frame, pass, g).
  RestartResult RunGroup(int g, const Evaluator& evaluator, const body::ParameterSet& set,
                         const Eigen::VectorXd& start, double start_error, std::uint64_t seed,
                         int frame, std::uint64_t pass) const;

 private:
  struct Group {
    std::vector<RestartStep> steps;
    Eigen::VectorXd polish_step;  // first compass-search steps, per parameter (0 outside)
  };
  std::vector<Group> groups_;
  RestartOptions base_;     // as configured
  RestartOptions options_;  // after the budget
};

}  // namespace umbra::estimate
