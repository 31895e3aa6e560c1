#include "umbra/estimate/estimator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>

#include "umbra/util/error.h"

namespace umbra::estimate {
namespace {

StrategyConfig ApplyOptions(StrategyConfig c, const EstimatorOptions& o) {
  if (o.budget > 0) c.budget = o.budget;
  if (o.estimate) c.sampler.estimate = *o.estimate;
  if (o.coarse_layers) c.sampler.coarse_layers = *o.coarse_layers;
  if (o.thesis_only) {  // the thesis's sampler alone
    c.prediction = {};
    c.mixture.fraction = 0;
    c.polish.evaluations = 0;
    c.restart.samples = 0;
    c.retry.error_ratio = 0;
  }
  if (!o.retries) c.retry.error_ratio = 0;
  for (auto& [name, s] : c.sampler.schedules) {
    if (o.diffusion) s.diffusion = *o.diffusion;
    if (o.adaptive && !s.adaptive) {
      s.adaptive = true;
      s.alpha.clear();
      s.layers = 0;
    }
  }
  return c;
}

}  // namespace

HierarchicalEstimator::HierarchicalEstimator(const StrategyConfig& config,
                                             const body::ParameterSet& set, double fps,
                                             const EstimatorOptions& options)
    : name_(config.strategy.empty() ? config.source : config.strategy),
      config_(ApplyOptions(config, options)),
      sampler_(config_.sampler, set, fps, config_.source, name_),
      prediction_(config_.prediction, sampler_.partitions()),
      mixture_(MixtureProposal(config_.mixture, sampler_.partitions())),
      polish_(config_.polish, sampler_.motion()),
      restarts_(config_.restart, sampler_.partitions(), sampler_.motion()),
      retry_(config_.retry, sampler_.partitions()) {
  if (config_.budget > 0) {
    // Scale every particle count, and the polish's and the restarts' budgets, by one factor so
    // that a frame costs about `budget` evaluations; a few fixed-point rounds absorb rounding
    // and the minimum counts. Rounding makes the count a step function of the factor, so the
    // rounds may oscillate around the budget; the factor that came closest is kept.
    auto apply = [&](double factor) {
      polish_.ScaleBudget(factor);
      restarts_.ScaleBudget(factor);
      sampler_.ScaleParticles(factor);
      return std::abs(NominalEvaluations() - config_.budget);
    };
    double factor = static_cast<double>(config_.budget) / NominalEvaluations();
    double best_factor = factor;
    std::int64_t best_miss = -1;
    for (int round = 0; round < 16; ++round) {
      const std::int64_t miss = apply(factor);
      if (best_miss < 0 || miss < best_miss) {
        best_miss = miss;
        best_factor = factor;
      }
      factor *= static_cast<double>(config_.budget) / NominalEvaluations();
    }
    apply(best_factor * options.particle_scale);
  } else if (options.particle_scale != 1.0) {
    polish_.ScaleBudget(options.particle_scale);
    restarts_.ScaleBudget(options.particle_scale);
    sampler_.ScaleParticles(options.particle_scale);
  }
  if (options.sigma_scale != 1.0) sampler_.ScaleSigma(options.sigma_scale);
}

std::int64_t HierarchicalEstimator::NominalEvaluations() const {
  // Without a polish the restarts first score the estimate itself.
  return sampler_.NominalEvaluations() + polish_.NominalEvaluations() +
         restarts_.NominalEvaluations(/*estimate_scored=*/polish_.enabled());
}

void HierarchicalEstimator::Initialize(const Eigen::VectorXd& pose) {
  UMBRA_CHECK(pose.size() == set().size(), "initial pose does not match the parameter set");
  Eigen::VectorXd p = pose;
  set().Clamp(p);
  particles_ = ParticleSet::Uniform(p, 1);
  history_.clear();
  retry_.Clear();
  initial_ = p;
}

void HierarchicalEstimator::SetHistory(std::vector<Eigen::VectorXd> estimates) {
  for (const Eigen::VectorXd& e : estimates)
    UMBRA_CHECK(e.size() == set().size(), "estimate does not match the parameter set");
  if (estimates.size() > 2) estimates.erase(estimates.begin(), estimates.end() - 2);
  history_ = std::move(estimates);
}

void HierarchicalEstimator::SetErrorHistory(std::vector<double> errors) {
  retry_.SetHistory(std::move(errors));
}

void HierarchicalEstimator::SetParticles(ParticleSet particles) {
  UMBRA_CHECK(!particles.empty() && particles.dim() == set().size(),
              "particle set does not match the parameter set");
  UMBRA_CHECK(std::abs(particles.weights().sum() - 1.0) < 1e-6, "weights must sum to 1");
  particles_ = std::move(particles);
}

HierarchicalEstimator::Pass HierarchicalEstimator::RunPass(const Evaluator& evaluator, int frame,
                                                           std::uint64_t seed, std::uint64_t pass,
                                                           const ParticleSet& start,
                                                           const Eigen::VectorXd* sigma_factors,
                                                           SamplerStats& stats) const {
  SamplerRunOptions run;
  run.pass = pass;
  run.sigma_factors = sigma_factors;
  run.proposal = &mixture_;
  SamplerResult sampled = sampler_.Run(evaluator, start, frame, seed, stats, run);
  Pass p;
  p.particles = std::move(sampled.particles);
  p.estimate = std::move(sampled.estimate);
  p.best = std::move(sampled.best);
  p.best_error = sampled.best_error;

  // The particles follow a polished or restarted estimate ([polish] carry), so the next frame
  // starts from it.
  auto move_to = [&](const Eigen::VectorXd& pose) {
    if (config_.polish.carry) {
      const Eigen::VectorXd delta = pose - p.estimate;
      for (int i = 0; i < p.particles.size(); ++i) {
        Eigen::VectorXd x = p.particles.states().col(i) + delta;
        set().Clamp(x);
        p.particles.states().col(i) = x;
      }
    }
    p.estimate = pose;
  };
  if (polish_.enabled()) {
    const Eigen::VectorXd& previous = history_.empty() ? initial_ : history_.back();
    PolishResult polished =
        polish_.Run(evaluator, sampler_.motion(), p.particles, p.estimate, p.best, previous);
    p.evaluations += polished.evaluations;
    move_to(polished.pose);
    p.estimate_error = polished.error;
  }
  if ((restarts_.enabled() || retry_.enabled()) && p.estimate_error < 0) {
    p.estimate_error = evaluator.Error(p.estimate, body::PartMask().set(), *evaluator.NewScratch());
    ++p.evaluations;
  }
  for (int g = 0; g < restarts_.groups(); ++g) {
    const RestartResult found =
        restarts_.RunGroup(g, evaluator, set(), p.estimate, p.estimate_error, seed, frame, pass);
    p.evaluations += found.evaluations;
    if (!found.improved) continue;
    // A lower error than the particle set's polished estimate: the limb was lost.
    ++p.restarts;
    move_to(found.pose);
    p.estimate_error = found.error;
  }
  return p;
}

FrameResult HierarchicalEstimator::Step(const Evaluator& evaluator, int frame, std::uint64_t seed) {
  UMBRA_CHECK(!particles_.empty(), "Step() before Initialize() or SetParticles()");
  const auto t0 = std::chrono::steady_clock::now();
  FrameResult r;
  SamplerStats stats;
  ParticleSet current = particles_;
  r.predicted = prediction_.Apply(sampler_.motion(), history_, current);
  Pass pass = RunPass(evaluator, frame, seed, 0, current, nullptr, stats);
  std::int64_t evaluations = pass.evaluations;
  // [retry]: a frame whose error stands out from the recent ones is sampled again with wider
  // spreads from the same set; the lower error wins (the first pass on a tie).
  if (retry_.Wants(pass.estimate_error)) {
    Pass second = RunPass(evaluator, frame, seed, 1, current, &retry_.sigma_factors(), stats);
    evaluations += second.evaluations;
    r.retried = true;
    if (second.estimate_error < pass.estimate_error) {
      pass = std::move(second);
      r.retry_won = true;
    }
  }
  particles_ = std::move(pass.particles);
  r.estimate = std::move(pass.estimate);
  r.best = std::move(pass.best);
  r.best_error = pass.best_error;
  r.estimate_error = pass.estimate_error;
  r.restarts = pass.restarts;
  retry_.Record(pass.estimate_error);
  history_.push_back(r.estimate);
  if (history_.size() > 2) history_.erase(history_.begin());
  r.evaluations = stats.evaluations + evaluations;
  r.layers = stats.layers;
  r.layer_stats = std::move(stats.layer_stats);
  r.survival_mean = r.layers > 0 ? stats.survival_sum / r.layers : 0.0;
  r.survival_last = particles_.Survival() / particles_.size();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::unique_ptr<Estimator> MakeEstimator(const StrategyConfig& config,
                                         const body::ParameterSet& set, double fps,
                                         const EstimatorOptions& options) {
  return std::make_unique<HierarchicalEstimator>(config, set, fps, options);
}

std::unique_ptr<Estimator> MakeEstimator(std::string_view strategy, const body::ParameterSet& set,
                                         double fps, const EstimatorOptions& options) {
  const bool is_file = strategy.find('/') != std::string_view::npos ||
                       (strategy.size() > 5 && strategy.substr(strategy.size() - 5) == ".toml");
  const StrategyConfig config =
      is_file ? LoadStrategy(std::filesystem::path(strategy)) : BuiltinStrategy(strategy);
  return MakeEstimator(config, set, fps, options);
}

}  // namespace umbra::estimate
