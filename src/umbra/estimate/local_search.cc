#include "umbra/estimate/local_search.h"

#include "umbra/util/error.h"

namespace umbra::estimate {

CompassSearchResult CompassSearch(const Evaluator& evaluator, const body::ParameterSet& set,
                                  const Eigen::VectorXd& start, const Eigen::VectorXd& initial_step,
                                  const CompassSearchOptions& options) {
  UMBRA_CHECK(start.size() == set.size() && initial_step.size() == set.size(),
              "CompassSearch: pose and steps must match the parameter set");
  UMBRA_CHECK((initial_step.array() >= 0).all(), "CompassSearch: steps must not be negative");
  const body::PartMask all = body::PartMask().set();
  auto scratch = evaluator.NewScratch();
  CompassSearchResult r;
  r.pose = start;
  set.Clamp(r.pose);
  r.error = evaluator.Error(r.pose, all, *scratch);
  r.evaluations = 1;
  Eigen::VectorXd step = initial_step;
  const Eigen::VectorXd min_step = options.min_step_fraction * initial_step;
  Eigen::VectorXd trial = r.pose;
  while (r.evaluations < options.max_evaluations) {
    bool moved = false, searching = false;
    for (int k = 0; k < r.pose.size() && r.evaluations < options.max_evaluations; ++k) {
      if (!(step[k] > min_step[k])) continue;
      searching = true;
      for (const double sign : {1.0, -1.0}) {
        trial = r.pose;
        trial[k] += sign * step[k];
        set.Clamp(trial);
        if (trial[k] == r.pose[k]) continue;  // at a limit
        const double e = evaluator.Error(trial, all, *scratch);
        ++r.evaluations;
        if (e < r.error) {
          r.error = e;
          r.pose = trial;
          moved = true;
          break;
        }
        if (r.evaluations >= options.max_evaluations) break;
      }
    }
    if (!searching) break;
    if (!moved) step *= 0.5;
  }
  return r;
}

}  // namespace umbra::estimate
