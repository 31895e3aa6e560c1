#include "umbra/estimate/weights.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "umbra/util/error.h"

namespace umbra::estimate {

Eigen::VectorXd ErrorWeights(const Eigen::VectorXd& errors) {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (double e : errors) {
    UMBRA_CHECK(!std::isnan(e), "evaluator returned NaN");
    if (!std::isfinite(e)) continue;
    lo = std::min(lo, e);
    hi = std::max(hi, e);
  }
  Eigen::VectorXd w(errors.size());
  const bool any_finite = lo <= hi;
  const double range = hi - lo;
  for (Eigen::Index i = 0; i < errors.size(); ++i) {
    const double e = errors[i];
    if (!any_finite) {
      w[i] = 1.0;  // nothing to tell apart
    } else if (!std::isfinite(e)) {
      w[i] = 0.0;
    } else {
      w[i] = range > 0 ? 1.0 - (e - lo) / range : 1.0;  // Eq. 4.27
    }
  }
  return w;
}

double WeightFunction::operator()(double w) const {
  switch (kind) {
    case Kind::kPower:
      return std::pow(w, beta);  // Eq. 4.29
    case Kind::kAB:
      return 1.0 - std::pow(1.0 - std::pow(w, a), b);  // Eq. 4.30
  }
  return w;
}

void WeightFunction::Apply(Eigen::VectorXd& w) const {
  for (double& x : w) x = (*this)(x);
}

void NormalizeSum(Eigen::VectorXd& w) {
  const double sum = w.sum();
  UMBRA_CHECK(sum > 0 && std::isfinite(sum), "weights must have a positive finite sum");
  w /= sum;
}

double SurvivalDiagnostic(const Eigen::VectorXd& normalized_weights) {
  const double s = normalized_weights.squaredNorm();
  return s > 0 ? 1.0 / s : 0.0;  // Eq. 4.28
}

namespace {
double SurvivalRate(const Eigen::VectorXd& w, double beta) {
  double s1 = 0, s2 = 0;
  for (double x : w) {
    const double y = x > 0 ? std::pow(x, beta) : 0.0;
    s1 += y;
    s2 += y * y;
  }
  return s2 > 0 ? s1 * s1 / s2 / static_cast<double>(w.size()) : 0.0;
}
}  // namespace

double BetaForSurvival(const Eigen::VectorXd& w, double target_rate) {
  UMBRA_CHECK(target_rate > 0 && target_rate <= 1, "survival rate must lie in (0, 1]");
  UMBRA_CHECK(w.size() > 0, "no weights");
  double lo = std::log(1e-3), hi = std::log(1e3);
  // The rate falls monotonically with beta (from N's share of non-zero weights towards the share
  // of weights equal to 1).
  if (SurvivalRate(w, std::exp(lo)) <= target_rate) return std::exp(lo);
  if (SurvivalRate(w, std::exp(hi)) >= target_rate) return std::exp(hi);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (SurvivalRate(w, std::exp(mid)) > target_rate)
      lo = mid;
    else
      hi = mid;
  }
  return std::exp(0.5 * (lo + hi));
}

std::vector<int> SystematicResample(const Eigen::VectorXd& normalized_weights, int n, double u01) {
  UMBRA_CHECK(n >= 0, "negative resample count");
  UMBRA_CHECK(normalized_weights.size() > 0, "resampling an empty particle set");
  UMBRA_CHECK(u01 >= 0 && u01 < 1, "offset must lie in [0, 1)");
  std::vector<int> idx(n);
  const int m = static_cast<int>(normalized_weights.size());
  double cumulative = normalized_weights[0];
  int i = 0;
  for (int k = 0; k < n; ++k) {
    const double u = (k + u01) / n;
    while (u >= cumulative && i < m - 1) cumulative += normalized_weights[++i];
    idx[k] = i;
  }
  // Rounding in the cumulative sum may leave the tail on a zero-weight particle; move such
  // picks back to the last particle with weight.
  int last = m - 1;
  while (last > 0 && normalized_weights[last] <= 0) --last;
  for (int& k : idx) k = std::min(k, last);
  return idx;
}

}  // namespace umbra::estimate
