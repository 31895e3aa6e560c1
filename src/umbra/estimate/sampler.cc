#include "umbra/estimate/sampler.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "umbra/body/skeleton.h"
#include "umbra/math/random.h"
#include "umbra/util/error.h"

namespace umbra::estimate {
using math::HashKey;
using math::KeyedRng;
namespace {

// Layers of an adaptive step (Eq. 4.41), at least 1.
int AdaptiveLayers(int d) { return std::max(1, static_cast<int>(std::floor(2.0 * std::sqrt(d)))); }

// Initial particle count of an adaptive step (Eq. 4.40, at least min_particles).
int AdaptiveParticles(const Schedule& s, int d, int branches) {
  return std::max(s.min_particles, static_cast<int>(std::ceil(s.particles_per_dof * d / branches)));
}

// Evaluations of one step; for adaptive sets the most it can make: no early stop, and Eq. 4.46
// with N'_m at its cap N.
std::int64_t StepEvaluations(const PlanStep& step) {
  const Schedule& s = step.schedule;
  if (!s.adaptive) return static_cast<std::int64_t>(step.particles) * s.layers;
  const int m = AdaptiveLayers(static_cast<int>(step.active.size()));
  const double alpha = std::pow(s.r, 1.0 / m);  // Eq. 4.42
  std::int64_t total = step.particles;
  for (int k = 1; k < m; ++k)
    total +=
        std::max(s.min_particles,
                 static_cast<int>(std::lround(0.5 * (std::pow(alpha, k) + 1.0) * step.particles)));
  return total;
}

// Entry k of a per-layer list of a step with m layers: the list's own entry, or (adaptive, where
// m is computed) the list read as a piecewise linear function of the progress k / (m - 1).
double LayerValue(const std::vector<double>& list, bool adaptive, int k, int m) {
  UMBRA_CHECK(!list.empty(), "empty per-layer list");
  if (!adaptive) return list[k];
  if (list.size() == 1 || m == 1) return list.back();
  const double pos = static_cast<double>(k) / (m - 1) * (list.size() - 1);
  const int i = std::min(static_cast<int>(pos), static_cast<int>(list.size()) - 2);
  return list[i] + (pos - i) * (list[i + 1] - list[i]);
}

// True when parameter p must be estimated before q: p moves a strict kinematic ancestor of a
// part that q moves, and the two share no part (4.5.2: predecessors first).
bool MustPrecede(const body::ParameterSet& set, int p, int q) {
  const std::vector<int>& pp = set.MovedParts(p);
  const std::vector<int>& qp = set.MovedParts(q);
  for (int a : pp)
    for (int b : qp)
      if (a == b) return false;
  for (int a : pp)
    for (int b : qp)
      if (body::IsDescendantOrSelf(b, a)) return true;
  return false;
}

std::string ParamList(const body::ParameterSet& set, const std::vector<int>& params) {
  std::string out;
  for (int i : params) out += (out.empty() ? "" : ", ") + set.parameter(i).name;
  return out;
}

}  // namespace

std::string_view DiffusionName(Diffusion d) {
  switch (d) {
    case Diffusion::kPlain:
      return "plain";
    case Diffusion::kVariance:
      return "variance";
    case Diffusion::kCovariance:
      return "covariance";
  }
  return "?";
}

// What one Run() shares between its steps.
struct Sampler::Context {
  const Evaluator& evaluator;
  int frame;
  std::uint64_t seed;
  const SamplerRunOptions& options;
  SamplerStats& stats;
  tbb::enumerable_thread_specific<std::unique_ptr<Evaluator::Scratch>> scratch;
};

Sampler::Sampler(const SamplerConfig& config, const body::ParameterSet& set, double fps,
                 std::string_view source, std::string_view name)
    : config_(config),
      motion_(set, fps, config_.cap_deg, config_.translation_cap_mm),
      table_(config_.partitions, set, config_.partitions_source) {
  const int n_params = set.size();
  if (!config_.sigma_scale.empty())
    motion_.ScaleSigma(ValuesByName(table_, config_.sigma_scale, 1.0));
  std::vector<int> all(n_params);
  for (int i = 0; i < n_params; ++i) all[i] = i;

  // Partition names covered by each stage ("*" covers all).
  const int n_stages = static_cast<int>(config_.stages.size());
  std::vector<std::set<std::string>> covers(n_stages);
  for (int s = 0; s < n_stages; ++s)
    for (const StepDef& step : config_.stages[s].sequences[0])
      for (const std::string& p : step.partitions) {
        if (p == "*")
          for (const Partition& part : table_.partitions()) covers[s].insert(part.name);
        else
          covers[s].insert(p);
      }

  std::vector<bool> estimated(n_params, false);
  for (int s = 0; s < n_stages; ++s) {
    const StageDef& sd = config_.stages[s];
    // Parts finished before this stage: partitions estimated earlier and never again (4.4.2:
    // the partial model holds the parts estimated so far).
    body::PartMask finished;
    for (const Partition& part : table_.partitions()) {
      bool before = false, later = false;
      for (int t = 0; t < n_stages; ++t)
        if (covers[t].count(part.name)) (t < s ? before : later) = true;
      if (before && !later) finished |= part.parts;
    }
    const int branches = static_cast<int>(sd.sequences.size());
    PlanStage stage;
    stage.name = sd.name;
    for (int q = 0; q < branches; ++q) {
      std::vector<PlanStep> seq;
      std::vector<int> seq_step_index;  // config index of each kept step
      body::PartMask drawn = finished;
      for (int j = 0; j < static_cast<int>(sd.sequences[q].size()); ++j) {
        const StepDef& def = sd.sequences[q][j];
        PlanStep step;
        for (size_t k = 0; k < def.partitions.size(); ++k)
          step.label += (k ? " + " : "") + def.partitions[k];
        if (def.partitions.size() == 1 && def.partitions[0] == "*") {
          step.params = all;
          drawn.set();
        } else {
          for (const std::string& pname : def.partitions) {
            const Partition* part = table_.Find(pname);
            UMBRA_CHECK(part != nullptr, "partition validated by ParseStrategy");
            step.params.insert(step.params.end(), part->params.begin(), part->params.end());
            drawn |= part->parts;
          }
          std::sort(step.params.begin(), step.params.end());
        }
        step.draw = drawn;
        for (int i : step.params)
          if (motion_.sigma()[i] > 0) step.active.push_back(i);
        if (step.active.empty()) continue;  // nothing to estimate in this set
        const auto schedule =
            config_.schedules.find(def.schedule.empty() ? sd.schedule : def.schedule);
        UMBRA_CHECK(schedule != config_.schedules.end(), "schedule validated by ParseStrategy");
        step.schedule = schedule->second;
        step.sigma =
            motion_.sigma().cwiseProduct(ValuesByName(table_, step.schedule.sigma_scale, 1.0));
        if (step.schedule.adaptive)
          step.particles =
              AdaptiveParticles(step.schedule, static_cast<int>(step.active.size()), branches);
        else
          step.particles = def.particles > 0
                               ? def.particles
                               : std::max(1, static_cast<int>(std::lround(
                                                 static_cast<double>(sd.particles) / branches)));
        for (int i : step.params) estimated[i] = true;
        seq.push_back(std::move(step));
        seq_step_index.push_back(j);
      }
      // Kinematic precedence within the sequence (4.5.2).
      for (size_t a = 0; a < seq.size(); ++a)
        for (size_t b = a + 1; b < seq.size(); ++b)
          for (int q_param : seq[a].params)
            for (int p_param : seq[b].params) {
              if (!MustPrecede(set, p_param, q_param)) continue;
              const std::string key = "key stage[" + std::to_string(s) + "].sequences[" +
                                      std::to_string(q) + "][" + std::to_string(seq_step_index[a]) +
                                      "]";
              throw InputError(std::string(source), key,
                               "'" + seq[a].label + "' estimates " + set.parameter(q_param).name +
                                   " before its kinematic predecessor " +
                                   set.parameter(p_param).name + " ('" + seq[b].label + "')");
            }
      if (!seq.empty()) stage.sequences.push_back(std::move(seq));
    }
    if (!stage.sequences.empty()) plan_.push_back(std::move(stage));
  }

  std::vector<int> missing;
  for (int i = 0; i < n_params; ++i)
    if (!estimated[i] && motion_.sigma()[i] > 0) missing.push_back(i);
  if (!missing.empty())
    throw InputError(config_.partitions_source, "key partition",
                     "parameters " + ParamList(set, missing) + " of set '" +
                         std::string(set.name()) + "' are estimated by no step of strategy '" +
                         std::string(name) + "'; add them to a partition the strategy uses");
  UMBRA_CHECK(!plan_.empty(), "a strategy with no steps");
  for (const PlanStage& stage : plan_)
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) compiled_particles_.push_back(step.particles);
}

void Sampler::ScaleParticles(double factor) {
  size_t i = 0;
  for (PlanStage& stage : plan_)
    for (auto& seq : stage.sequences)
      for (PlanStep& step : seq) {
        const int floor = step.schedule.adaptive ? step.schedule.min_particles : 1;
        step.particles =
            std::max(floor, static_cast<int>(std::lround(compiled_particles_[i++] * factor)));
      }
}

void Sampler::ScaleSigma(double factor) {
  UMBRA_CHECK(factor > 0, "sigma scale must be positive");
  for (PlanStage& stage : plan_)
    for (auto& seq : stage.sequences)
      for (PlanStep& step : seq) step.sigma *= factor;
}

std::int64_t Sampler::NominalEvaluations() const {
  std::int64_t total = 0;
  for (const PlanStage& stage : plan_)
    for (const auto& seq : stage.sequences)
      for (const PlanStep& step : seq) total += StepEvaluations(step);
  return total;
}

ParticleSet Sampler::RunStep(Context& run, const ParticleSet& input, const PlanStep& step,
                             int stage, int sequence, int step_index) const {
  const Schedule& s = step.schedule;
  const int dim = set().size();
  const int d = static_cast<int>(step.active.size());
  const std::vector<int>& params = step.active;
  const int m = s.adaptive ? AdaptiveLayers(d) : s.layers;
  const double alpha_std = s.adaptive ? std::pow(s.r, 1.0 / m) : 1.0;  // Eq. 4.42
  const Eigen::VectorXd sigma =
      run.options.sigma_factors != nullptr
          ? Eigen::VectorXd(step.sigma.cwiseProduct(*run.options.sigma_factors))
          : step.sigma;
  const FirstLayerProposal* proposal = run.options.proposal;

  ParticleSet prev = input;
  int n = step.particles;
  double plain_variance = 1.0;  // cumulative variance factor of plain diffusion
  Eigen::VectorXd inv_sigma(d);
  for (int a = 0; a < d; ++a) inv_sigma[a] = 1.0 / sigma[params[a]];
  // The previous layer's covariance in units of the motion sigma (the z-scores of 4.5.3), and
  // its eigendecomposition (Eq. 4.35; symmetric, so the eigenvectors are the SVD's).
  Eigen::MatrixXd z_cov;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> z_eig;
  double spread = 0;  // mean square root eigenvalue (Eq. 4.45)
  auto analyse = [&] {
    z_cov = inv_sigma.asDiagonal() *
            prev.Covariance(prev.Mean(motion_.wraps()), params, motion_.wraps()) *
            inv_sigma.asDiagonal();
    z_eig.compute(z_cov);
    spread = z_eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().mean();
  };
  // Coarse to fine: the first layers at a coarse level of detail, never the last (Eq. 4.27
  // compares the particles of one layer only, so a layer's errors need not be on the scale of
  // the next's).
  const int coarse_layers = std::min(config_.coarse_layers, m - 1);
  for (int k = 0; k < m; ++k) {
    const int level = k < coarse_layers ? config_.coarse_level : 0;
    // Diffusion of this layer (Alg. 4.4 line 6): delta ~ N(0, alpha_k * Sigma). Non-adaptive:
    // alpha_k is the schedule's variance ratio to the previous layer. Adaptive (Eq. 4.42): the
    // diffusion std is alpha^k times the motion model's, VSD / CSD only give it its shape.
    const double ratio = s.adaptive ? (k == 0 ? 1.0 : alpha_std * alpha_std) : s.alpha[k];
    plain_variance *= ratio;
    Diffusion mode = k == 0 ? Diffusion::kPlain : s.diffusion;
    Eigen::VectorXd sd(d);   // per-parameter std (plain, variance)
    Eigen::MatrixXd factor;  // delta = factor * z (covariance, Eq. 4.36-4.37)
    if (mode != Diffusion::kPlain) {
      if (!s.adaptive) analyse();  // adaptive sets analysed after the previous layer
      if (!(spread > 1e-12)) mode = Diffusion::kPlain;  // a collapsed set: fall back
    }
    // The first-layer proposal of an addition (FirstLayerProposal), in the layer that applies
    // the motion model.
    Eigen::VectorXd wide_sd;
    const bool widen = k == 0 && mode == Diffusion::kPlain && proposal != nullptr &&
                       proposal->fraction > 0 && (proposal->factors(params).array() != 1.0).any();
    if (mode == Diffusion::kPlain) {
      for (int a = 0; a < d; ++a) sd[a] = std::sqrt(plain_variance) * sigma[params[a]];
      if (widen) wide_sd = sd.cwiseProduct(proposal->factors(params));
    } else if (mode == Diffusion::kVariance) {
      Eigen::VectorXd z_sd = z_cov.diagonal().cwiseMax(0.0).cwiseSqrt();  // VSD
      const double scale = s.adaptive ? std::sqrt(plain_variance) / z_sd.mean() : std::sqrt(ratio);
      for (int a = 0; a < d; ++a) sd[a] = scale * z_sd[a] * sigma[params[a]];
    } else {
      const double scale = s.adaptive ? std::sqrt(plain_variance) / spread : std::sqrt(ratio);
      factor = (scale * sigma(params).array()).matrix().asDiagonal() * z_eig.eigenvectors() *
               z_eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();  // Eq. 4.35-4.36
    }

    const std::uint64_t key =
        HashKey({run.seed, static_cast<std::uint64_t>(run.frame),
                 static_cast<std::uint64_t>(stage) + (run.options.pass << 32),
                 static_cast<std::uint64_t>(sequence), static_cast<std::uint64_t>(step_index),
                 static_cast<std::uint64_t>(k)});
    KeyedRng resample_rng(HashKey({key, ~0ULL}));
    const std::vector<int> parent = SystematicResample(prev.weights(), n, resample_rng.Uniform());

    ParticleSet next;
    next.Resize(dim, n);
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 8), [&](const tbb::blocked_range<int>& r) {
      std::unique_ptr<Evaluator::Scratch>& scratch = run.scratch.local();
      if (!scratch) scratch = run.evaluator.NewScratch();
      scratch->level = level;
      Eigen::VectorXd x(dim), z(d);
      for (int i = r.begin(); i != r.end(); ++i) {
        x = prev.states().col(parent[i]);
        KeyedRng rng(HashKey({key, static_cast<std::uint64_t>(i)}));
        for (int a = 0; a < d; ++a) z[a] = rng.Normal();
        if (mode == Diffusion::kCovariance) {
          const Eigen::VectorXd delta = factor * z;  // Eq. 4.36-4.37
          for (int a = 0; a < d; ++a) x[params[a]] += delta[a];
        } else {
          // Drawn after the normals, so a run without the proposal draws the same poses.
          const bool wide = widen && rng.Uniform() < proposal->fraction;
          const Eigen::VectorXd& spread = wide ? wide_sd : sd;
          for (int a = 0; a < d; ++a) x[params[a]] += spread[a] * z[a];
        }
        set().Clamp(x);
        next.states().col(i) = x;
        next.errors()[i] = run.evaluator.Error(x, step.draw, *scratch);
      }
    });

    // Update with the annealed weight function (Alg. 4.4 line 7; Eq. 4.27, 4.29/4.30).
    Eigen::VectorXd w = ErrorWeights(next.errors());
    WeightFunction f = WeightFunction::AB(s.a, s.b);
    if (s.weight == WeightFunction::Kind::kPower)
      f = WeightFunction::Power(!s.survival.empty()
                                    ? BetaForSurvival(w, LayerValue(s.survival, s.adaptive, k, m))
                                    : LayerValue(s.beta, s.adaptive, k, m));
    f.Apply(w);
    NormalizeSum(w);
    next.weights() = w;

    LayerStats st;
    st.stage = stage;
    st.sequence = sequence;
    st.step = step_index;
    st.layer = k;
    st.particles = n;
    st.beta = f.kind == WeightFunction::Kind::kPower ? f.beta : 0.0;
    st.survival = SurvivalDiagnostic(w) / n;
    st.min_error = next.errors().minCoeff();
    st.max_error = next.errors().maxCoeff();
    st.level = level;
    prev = std::move(next);
    run.stats.evaluations += n;
    run.stats.survival_sum += st.survival;
    ++run.stats.layers;

    if (s.adaptive) {
      // Eq. 4.45: the z-scored covariance's mean sqrt eigenvalue measures the remaining spread
      // in units of the motion model's sigma; stop when it falls below r.
      analyse();
      st.spread = spread;
      run.stats.layer_stats.push_back(st);
      if (spread < s.r) {
        if (level != 0) RescoreFull(run, prev, step.draw);  // the step ends at full detail
        break;
      }
      const double n_m = std::pow(alpha_std, k + 1) * step.particles;  // Eq. 4.43
      const double n_eig = std::min(spread, 1.0) * step.particles;     // Eq. 4.45
      n = std::max(s.min_particles, static_cast<int>(std::lround(0.5 * (n_m + n_eig))));
    } else {
      run.stats.layer_stats.push_back(st);
    }
  }
  return prev;
}

void Sampler::RescoreFull(Context& run, ParticleSet& particles, const body::PartMask& draw) const {
  const int n = particles.size();
  tbb::parallel_for(tbb::blocked_range<int>(0, n, 8), [&](const tbb::blocked_range<int>& r) {
    std::unique_ptr<Evaluator::Scratch>& scratch = run.scratch.local();
    if (!scratch) scratch = run.evaluator.NewScratch();
    scratch->level = 0;
    Eigen::VectorXd x;
    for (int i = r.begin(); i != r.end(); ++i) {
      x = particles.states().col(i);
      particles.errors()[i] = run.evaluator.Error(x, draw, *scratch);
    }
  });
  run.stats.evaluations += n;
}

SamplerResult Sampler::Run(const Evaluator& evaluator, const ParticleSet& start, int frame,
                           std::uint64_t seed, SamplerStats& stats,
                           const SamplerRunOptions& options) const {
  UMBRA_CHECK(!start.empty() && start.dim() == set().size(),
              "particle set does not match the parameter set");
  UMBRA_CHECK(options.sigma_factors == nullptr || options.sigma_factors->size() == set().size(),
              "one spread factor per parameter");
  UMBRA_CHECK(options.proposal == nullptr || options.proposal->fraction == 0 ||
                  options.proposal->factors.size() == set().size(),
              "one proposal factor per parameter");
  Context run{evaluator, frame, seed, options, stats, {}};
  ParticleSet current = start;
  for (int s = 0; s < static_cast<int>(plan_.size()); ++s) {
    const PlanStage& stage = plan_[s];
    const int branches = static_cast<int>(stage.sequences.size());
    ParticleSet merged;
    for (int q = 0; q < branches; ++q) {
      ParticleSet branch = current;
      for (int j = 0; j < static_cast<int>(stage.sequences[q].size()); ++j)
        branch = RunStep(run, branch, stage.sequences[q][j], s, q, j);
      merged.Append(branch);
    }
    if (branches > 1) {
      // Union of the branches and one re-weighting of the whole set (Fig. 4.13): every branch
      // ends with the same partial model, so their errors compare directly (Eq. 4.27).
      Eigen::VectorXd w = ErrorWeights(merged.errors());
      config_.merge_weights.Apply(w);
      NormalizeSum(w);
      merged.weights() = w;
    }
    current = std::move(merged);
  }

  SamplerResult r;
  r.particles = std::move(current);
  const int best = r.particles.BestIndex();
  r.best = r.particles.states().col(best);
  r.best_error = r.particles.errors()[best];
  r.estimate = config_.estimate == SamplerConfig::Estimate::kBest
                   ? r.best
                   : r.particles.Mean(motion_.wraps());
  set().Clamp(r.estimate);
  return r;
}

}  // namespace umbra::estimate
