#include "umbra/estimate/polish.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <ostream>

#include "umbra/estimate/config_reader.h"
#include "umbra/estimate/local_search.h"
#include "umbra/util/error.h"

namespace umbra::estimate {
namespace {

const char* StartName(PolishConfig::Start s) {
  switch (s) {
    case PolishConfig::Start::kMean:
      return "mean";
    case PolishConfig::Start::kBest:
      return "best";
    case PolishConfig::Start::kPrevious:
      return "previous";
  }
  return "?";
}

}  // namespace

PolishConfig ReadPolishSection(const config::Reader& r, const config::Section& s) {
  r.CheckKeys(s.table(), s.key(),
              {"evaluations", "step", "carry", "starts", "directions", "direction_step"});
  PolishConfig c;
  if (const toml::node* v = s.Get("evaluations"))
    c.evaluations = r.IntegerIn(*v, s.Key("evaluations"), 0, 1000000);
  if (const toml::node* v = s.Get("step")) c.step = r.PositiveNumber(*v, s.Key("step"));
  if (const toml::node* v = s.Get("carry")) c.carry = r.Bool(*v, s.Key("carry"));
  if (const toml::node* v = s.Get("starts")) {
    const std::string key = s.Key("starts");
    const std::vector<std::string> names = r.Strings(*v, key);
    if (names.empty()) r.Fail(key, v, "needs at least one start");
    c.starts.clear();
    for (const std::string& name : names) {
      using Start = PolishConfig::Start;
      Start start = Start::kMean;
      if (name == "best")
        start = Start::kBest;
      else if (name == "previous")
        start = Start::kPrevious;
      else if (name != "mean")
        r.Fail(key, v, "expected \"mean\", \"best\" or \"previous\", got '" + name + "'");
      if (std::find(c.starts.begin(), c.starts.end(), start) != c.starts.end())
        r.Fail(key, v, "'" + name + "' appears twice");
      c.starts.push_back(start);
    }
  }
  if (const toml::node* v = s.Get("directions"))
    c.directions = r.IntegerIn(*v, s.Key("directions"), 0, 1000);
  if (const toml::node* v = s.Get("direction_step"))
    c.direction_step = r.PositiveNumber(*v, s.Key("direction_step"));
  return c;
}

void WritePolishSection(std::ostream& o, const PolishConfig& c) {
  if (c == PolishConfig{}) return;
  std::vector<std::string> starts;
  for (const PolishConfig::Start s : c.starts) starts.push_back(StartName(s));
  o << "[polish]\nevaluations = " << c.evaluations << "\nstep = " << config::Format(c.step)
    << "\ncarry = " << (c.carry ? "true" : "false") << "\nstarts = " << config::Names(starts)
    << "\ndirections = " << c.directions
    << "\ndirection_step = " << config::Format(c.direction_step) << "\n\n";
}

Polish::Polish(const PolishConfig& config, const MotionModel& motion)
    : config_(config),
      evaluations_(config.evaluations),
      initial_step_(config.step * motion.sigma()) {}

void Polish::ScaleBudget(double factor) {
  evaluations_ = static_cast<int>(std::lround(config_.evaluations * factor));
}

std::int64_t Polish::NominalEvaluations() const {
  return evaluations_ * static_cast<std::int64_t>(config_.starts.size());
}

PolishResult Polish::Run(const Evaluator& evaluator, const MotionModel& motion,
                         const ParticleSet& particles, const Eigen::VectorXd& estimate,
                         const Eigen::VectorXd& best, const Eigen::VectorXd& previous) const {
  UMBRA_CHECK(enabled(), "Polish::Run without evaluations");
  const body::ParameterSet& set = motion.set();
  CompassSearchOptions search;
  search.max_evaluations = evaluations_;
  Eigen::MatrixXd directions;
  if (config_.directions > 0) {
    std::vector<int> all(set.size());
    for (int k = 0; k < set.size(); ++k) all[k] = k;
    directions = PrincipalDirections(particles.Covariance(estimate, all, motion.wraps()),
                                     config_.directions, config_.direction_step);
  }
  // The weighted mean of a set that holds two hypotheses of a limb lies between them, and the
  // previous estimate beats both when the set drifted off.
  std::vector<Eigen::VectorXd> starts;
  for (const PolishConfig::Start start : config_.starts) {
    if (start == PolishConfig::Start::kMean) starts.push_back(estimate);
    if (start == PolishConfig::Start::kBest) starts.push_back(best);
    if (start == PolishConfig::Start::kPrevious && previous.size() == set.size())
      starts.push_back(previous);
  }
  if (starts.empty()) starts.push_back(estimate);  // only "previous", and none known
  std::vector<CompassSearchResult> results(starts.size());
  tbb::parallel_for(size_t{0}, starts.size(), [&](size_t i) {
    results[i] = CompassSearch(evaluator, set, starts[i], initial_step_, search, directions);
  });
  size_t pick = 0;
  PolishResult out;
  for (size_t i = 0; i < results.size(); ++i) {
    out.evaluations += results[i].evaluations;
    if (results[i].error < results[pick].error) pick = i;
  }
  out.pose = std::move(results[pick].pose);
  out.error = results[pick].error;
  return out;
}

}  // namespace umbra::estimate
