#include "umbra/estimate/restarts.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "umbra/estimate/config_reader.h"
#include "umbra/estimate/strategy.h"
#include "umbra/math/random.h"

namespace umbra::estimate {

RestartConfig ReadRestartSection(const config::Reader& r, const config::Section& s) {
  r.CheckKeys(s.table(), s.key(), {"samples", "keep", "evaluations", "step", "groups"});
  RestartConfig c;
  if (const toml::node* v = s.Get("samples"))
    c.samples = r.IntegerIn(*v, s.Key("samples"), 0, 1000000);
  if (const toml::node* v = s.Get("keep")) c.keep = r.IntegerIn(*v, s.Key("keep"), 1, 1000);
  if (const toml::node* v = s.Get("evaluations"))
    c.evaluations = r.IntegerIn(*v, s.Key("evaluations"), 0, 1000000);
  if (const toml::node* v = s.Get("step")) c.step = r.PositiveNumber(*v, s.Key("step"));
  if (const toml::node* v = s.Get("groups")) {
    const toml::array& groups = r.Array(*v, s.Key("groups"));
    for (size_t i = 0; i < groups.size(); ++i) {
      const std::string key = s.Key("groups") + "[" + std::to_string(i) + "]";
      std::vector<std::string> steps = r.Strings(groups[i], key);
      if (steps.empty()) r.Fail(key, &groups[i], "needs at least one partition");
      for (size_t j = 0; j < steps.size(); ++j) {  // normalise "a+b" to "a + b"
        const std::string step_key = key + "[" + std::to_string(j) + "]";
        const std::vector<std::string> names =
            config::SplitPartitions(r, steps[j], &groups[i], step_key);
        steps[j].clear();
        for (const std::string& name : names) {
          if (!r.KnownName(name))
            r.Fail(step_key, &groups[i], "unknown partition or parameter '" + name + "'");
          steps[j] += (steps[j].empty() ? "" : " + ") + name;
        }
      }
      c.groups.push_back(std::move(steps));
    }
  }
  if (c.samples > 0 && c.groups.empty())
    r.Fail(s.Key("groups"), &s.node(), "missing (samples > 0 needs groups of partitions)");
  return c;
}

void WriteRestartSection(std::ostream& o, const RestartConfig& c) {
  if (c == RestartConfig{}) return;
  o << "[restart]\nsamples = " << c.samples << "\nkeep = " << c.keep
    << "\nevaluations = " << c.evaluations << "\nstep = " << config::Format(c.step)
    << "\ngroups = [";
  for (size_t i = 0; i < c.groups.size(); ++i) o << (i ? ", " : "") << config::Names(c.groups[i]);
  o << "]\n\n";
}

LimbRestarts::LimbRestarts(const RestartConfig& config, const PartitionTable& partitions,
                           const MotionModel& motion) {
  if (config.samples <= 0) {
    options_ = base_;
    return;
  }
  const body::ParameterSet& set = partitions.set();
  const Eigen::VectorXd& sigma = motion.sigma();
  // Each group's step j draws its own partition with the parts of the group's later
  // partitions left out (a partial model as in 4.4.2); the polish moves all of them.
  for (const std::vector<std::string>& texts : config.groups) {
    // Each step's parameters and parts: its partitions' (a single parameter: the parts it
    // moves); parameters outside `set` are left out.
    std::vector<std::vector<int>> params(texts.size());
    std::vector<body::PartMask> parts(texts.size());
    for (size_t j = 0; j < texts.size(); ++j)
      for (const std::string& name : SplitSum(texts[j])) {
        if (const Partition* part = partitions.Find(name)) {
          params[j].insert(params[j].end(), part->params.begin(), part->params.end());
          parts[j] |= part->parts;
        } else if (const int i = set.Find(name); i >= 0) {
          params[j].push_back(i);
          for (int p : set.MovedParts(i)) parts[j].set(p);
        }
      }
    Group group;
    group.polish_step = Eigen::VectorXd::Zero(set.size());
    for (size_t j = 0; j < texts.size(); ++j) {
      RestartStep step;
      body::PartMask later, sofar;
      for (size_t k = 0; k < texts.size(); ++k) (k <= j ? sofar : later) |= parts[k];
      step.draw = body::PartMask().set() & ~(later & ~sofar);
      for (int i : params[j])
        if (sigma[i] > 0) {
          step.params.push_back(i);
          group.polish_step[i] = config.step * sigma[i];
        }
      if (!step.params.empty()) group.steps.push_back(std::move(step));
    }
    if (!group.steps.empty()) groups_.push_back(std::move(group));
  }
  base_.samples = config.samples;
  base_.keep = config.keep;
  base_.polish_evaluations = config.evaluations;
  options_ = base_;
}

void LimbRestarts::ScaleBudget(double factor) {
  options_.samples = std::max(1, static_cast<int>(std::lround(base_.samples * factor)));
  options_.polish_evaluations = static_cast<int>(std::lround(base_.polish_evaluations * factor));
}

std::int64_t LimbRestarts::NominalEvaluations(bool estimate_scored) const {
  std::int64_t total = !groups_.empty() && !estimate_scored ? 1 : 0;
  for (const Group& g : groups_)
    total += static_cast<std::int64_t>(g.steps.size()) * options_.samples +
             static_cast<std::int64_t>(options_.keep) * options_.polish_evaluations;
  return total;
}

RestartResult LimbRestarts::RunGroup(int g, const Evaluator& evaluator,
                                     const body::ParameterSet& set, const Eigen::VectorXd& start,
                                     double start_error, std::uint64_t seed, int frame,
                                     std::uint64_t pass) const {
  const Group& group = groups_.at(g);
  return RestartSearch(evaluator, set, start, start_error, group.steps, group.polish_step, options_,
                       math::HashKey({seed, static_cast<std::uint64_t>(frame),
                                      0x7265737461ULL + pass, static_cast<std::uint64_t>(g)}));
}

}  // namespace umbra::estimate
