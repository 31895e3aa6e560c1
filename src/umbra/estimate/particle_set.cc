#include "umbra/estimate/particle_set.h"

#include <cmath>
#include <limits>

#include "umbra/estimate/weights.h"
#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::estimate {

ParticleSet ParticleSet::Uniform(const Eigen::VectorXd& pose, int n) {
  UMBRA_CHECK(n > 0, "particle count must be positive");
  ParticleSet s;
  s.states_ = pose.replicate(1, n);
  s.errors_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  s.weights_ = Eigen::VectorXd::Constant(n, 1.0 / n);
  return s;
}

void ParticleSet::Resize(int dim, int n) {
  states_.resize(dim, n);
  errors_.resize(n);
  weights_.resize(n);
}

void ParticleSet::Append(const ParticleSet& other) {
  if (empty()) {
    *this = other;
    return;
  }
  UMBRA_CHECK(other.dim() == dim(), "appending particles of another dimension");
  const int n = size(), m = other.size();
  states_.conservativeResize(Eigen::NoChange, n + m);
  states_.rightCols(m) = other.states_;
  errors_.conservativeResize(n + m);
  errors_.tail(m) = other.errors_;
  weights_.conservativeResize(n + m);
  weights_.tail(m) = other.weights_;
}

int ParticleSet::BestIndex() const {
  UMBRA_CHECK(!empty(), "empty particle set");
  int best = 0;
  bool any_error = std::isfinite(errors_[0]);
  for (int i = 1; i < size(); ++i) {
    if (std::isfinite(errors_[i])) {
      if (!any_error || errors_[i] < errors_[best]) best = i;
      any_error = true;
    } else if (!any_error && weights_[i] > weights_[best]) {
      best = i;
    }
  }
  return best;
}

double ParticleSet::Survival() const { return SurvivalDiagnostic(weights_); }

Eigen::VectorXd ParticleSet::Mean(const std::vector<bool>& wraps) const {
  UMBRA_CHECK(!empty(), "empty particle set");
  const Eigen::VectorXd ref = states_.col(BestIndex());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dim());
  for (int i = 0; i < size(); ++i) {  // fixed order: deterministic
    Eigen::VectorXd d = states_.col(i) - ref;
    for (int j = 0; j < static_cast<int>(wraps.size()); ++j)
      if (wraps[j]) d[j] = math::WrapAngle(d[j]);
    mean += weights_[i] * d;
  }
  mean += ref;
  for (int j = 0; j < static_cast<int>(wraps.size()); ++j)
    if (wraps[j]) mean[j] = math::WrapAngle(mean[j]);
  return mean;
}

Eigen::MatrixXd ParticleSet::Covariance(const Eigen::VectorXd& mean, const std::vector<int>& params,
                                        const std::vector<bool>& wraps) const {
  const int k = static_cast<int>(params.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(k, k);
  Eigen::VectorXd d(k);
  for (int i = 0; i < size(); ++i) {
    if (weights_[i] <= 0) continue;
    for (int a = 0; a < k; ++a) {
      const int j = params[a];
      d[a] = states_(j, i) - mean[j];
      if (j < static_cast<int>(wraps.size()) && wraps[j]) d[a] = math::WrapAngle(d[a]);
    }
    cov.selfadjointView<Eigen::Lower>().rankUpdate(d, weights_[i]);
  }
  const double denom = 1.0 - weights_.squaredNorm();
  if (denom <= 1e-12) return Eigen::MatrixXd::Zero(k, k);
  Eigen::MatrixXd full = cov.selfadjointView<Eigen::Lower>();
  return full / denom;
}

}  // namespace umbra::estimate
