#include "umbra/estimate/local_search.h"

#include <Eigen/Eigenvalues>
#include <vector>

#include "umbra/util/error.h"

namespace umbra::estimate {

CompassSearchResult CompassSearch(const Evaluator& evaluator, const body::ParameterSet& set,
                                  const Eigen::VectorXd& start, const Eigen::VectorXd& initial_step,
                                  const CompassSearchOptions& options,
                                  const Eigen::MatrixXd& directions) {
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
  UMBRA_CHECK(directions.cols() == 0 || directions.rows() == set.size(),
              "CompassSearch: directions must match the parameter set");
  Eigen::VectorXd direction_scale = Eigen::VectorXd::Ones(directions.cols());
  const double min_direction_scale = options.min_step_fraction;
  Eigen::VectorXd trial = r.pose;
  // Tries pose + sign * move for both signs; keeps the first that lowers the error.
  auto try_move = [&](const Eigen::VectorXd& move) {
    for (const double sign : {1.0, -1.0}) {
      if (r.evaluations >= options.max_evaluations) return false;
      trial = r.pose + sign * move;
      set.Clamp(trial);
      if (trial == r.pose) continue;  // at a limit
      const double e = evaluator.Error(trial, all, *scratch);
      ++r.evaluations;
      if (e < r.error) {
        r.error = e;
        r.pose = trial;
        return true;
      }
    }
    return false;
  };
  Eigen::VectorXd move = Eigen::VectorXd::Zero(set.size());
  while (r.evaluations < options.max_evaluations) {
    bool moved = false, searching = false;
    for (int k = 0; k < r.pose.size() && r.evaluations < options.max_evaluations; ++k) {
      if (!(step[k] > min_step[k])) continue;
      searching = true;
      move[k] = step[k];
      moved |= try_move(move);
      move[k] = 0;
    }
    for (int j = 0; j < directions.cols() && r.evaluations < options.max_evaluations; ++j) {
      if (!(direction_scale[j] > min_direction_scale)) continue;
      searching = true;
      moved |= try_move(direction_scale[j] * directions.col(j));
    }
    if (!searching) break;
    if (!moved) {
      step *= 0.5;
      direction_scale *= 0.5;
    }
  }
  return r;
}

Eigen::MatrixXd PrincipalDirections(const Eigen::MatrixXd& covariance, int count, double scale) {
  UMBRA_CHECK(covariance.rows() == covariance.cols(), "PrincipalDirections: square covariance");
  UMBRA_CHECK(count >= 0 && scale > 0, "PrincipalDirections: count >= 0 and scale > 0");
  if (count == 0 || covariance.rows() == 0) return Eigen::MatrixXd(covariance.rows(), 0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::VectorXd& values = eigen.eigenvalues();  // ascending
  const double largest = values[values.size() - 1];
  std::vector<int> keep;
  for (int i = static_cast<int>(values.size()) - 1; i >= 0 && static_cast<int>(keep.size()) < count;
       --i)
    if (values[i] > 1e-12 * largest && values[i] > 0) keep.push_back(i);
  Eigen::MatrixXd d(covariance.rows(), static_cast<Eigen::Index>(keep.size()));
  for (size_t j = 0; j < keep.size(); ++j)
    d.col(static_cast<Eigen::Index>(j)) =
        scale * std::sqrt(values[keep[j]]) * eigen.eigenvectors().col(keep[j]);
  return d;
}

}  // namespace umbra::estimate
