#include "umbra/estimate/retry.h"

#include <algorithm>
#include <cmath>
#include <ostream>

#include "umbra/estimate/config_reader.h"

namespace umbra::estimate {

RetryConfig ReadRetrySection(const config::Reader& r, const config::Section& s) {
  r.CheckKeys(s.table(), s.key(), {"error_ratio", "frames", "sigma_scale"});
  RetryConfig c;
  if (const toml::node* v = s.Get("error_ratio")) {
    const double ratio = r.Number(*v, s.Key("error_ratio"));
    if (!(ratio == 0 || (ratio >= 1 && std::isfinite(ratio))))
      r.Fail(s.Key("error_ratio"), v,
             "must be 0 (no retries) or at least 1 (got " + config::Format(ratio) + ")");
    c.error_ratio = ratio;
  }
  if (const toml::node* v = s.Get("frames")) c.frames = r.IntegerIn(*v, s.Key("frames"), 1, 1000);
  if (const toml::node* v = s.Get("sigma_scale"))
    c.sigma_scale = r.Factors(*v, s.Key("sigma_scale"));
  return c;
}

void WriteRetrySection(std::ostream& o, const RetryConfig& c) {
  if (c == RetryConfig{}) return;
  o << "[retry]\nerror_ratio = " << config::Format(c.error_ratio) << "\nframes = " << c.frames
    << "\n";
  if (!c.sigma_scale.empty()) o << "sigma_scale = " << config::InlineTable(c.sigma_scale) << "\n";
  o << "\n";
}

Retry::Retry(const RetryConfig& config, const PartitionTable& partitions)
    : config_(config), factors_(ValuesByName(partitions, config.sigma_scale, 1.0)) {
  if (!enabled()) factors_.setOnes();
}

bool Retry::Wants(double error) const {
  if (!enabled() || history_.empty()) return false;
  std::vector<double> recent = history_;
  std::nth_element(recent.begin(), recent.begin() + recent.size() / 2, recent.end());
  const double median = recent[recent.size() / 2];
  return error > config_.error_ratio * median;
}

void Retry::Record(double error) {
  if (!enabled()) return;
  history_.push_back(error);
  if (static_cast<int>(history_.size()) > config_.frames) history_.erase(history_.begin());
}

void Retry::SetHistory(std::vector<double> errors) {
  const size_t keep = static_cast<size_t>(config_.frames);
  if (errors.size() > keep) errors.erase(errors.begin(), errors.end() - keep);
  history_ = std::move(errors);
}

}  // namespace umbra::estimate
