#include "umbra/estimate/config_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "umbra/body/pose.h"
#include "umbra/estimate/strategy.h"
#include "umbra/util/error.h"

namespace umbra::estimate::config {

void Reader::Fail(const std::string& key, const toml::node* n, const std::string& what) const {
  std::string where = "key " + key;
  if (n != nullptr && n->source().begin.line > 0)
    where += ", line " + std::to_string(n->source().begin.line);
  throw InputError(source_, where, what);
}

void Reader::CheckKeys(const toml::table& t, const std::string& prefix,
                       std::initializer_list<std::string_view> allowed) const {
  for (auto&& [k, v] : t) {
    if (std::find(allowed.begin(), allowed.end(), k.str()) != allowed.end()) continue;
    std::string list;
    for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    Fail(Join(prefix, std::string(k.str())), &v, "unknown key (expected one of " + list + ")");
  }
}

std::string Reader::Join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

double Reader::Number(const toml::node& n, const std::string& key) const {
  if (auto v = n.value<double>(); v && (n.is_integer() || n.is_floating_point())) {
    if (!std::isfinite(*v)) Fail(key, &n, "must be finite");
    return *v;
  }
  Fail(key, &n, "expected a number");
}

double Reader::PositiveNumber(const toml::node& n, const std::string& key) const {
  const double v = Number(n, key);
  if (!(v > 0)) Fail(key, &n, "must be positive (got " + Format(v) + ")");
  return v;
}

std::int64_t Reader::Integer(const toml::node& n, const std::string& key) const {
  if (!n.is_integer()) Fail(key, &n, "expected an integer");
  return *n.value<std::int64_t>();
}

int Reader::PositiveInt(const toml::node& n, const std::string& key) const {
  const std::int64_t v = Integer(n, key);
  if (v <= 0) Fail(key, &n, "must be a positive integer (got " + std::to_string(v) + ")");
  if (v > 100000000) Fail(key, &n, "is unreasonably large (" + std::to_string(v) + ")");
  return static_cast<int>(v);
}

int Reader::IntegerIn(const toml::node& n, const std::string& key, int lo, int hi) const {
  const std::int64_t v = Integer(n, key);
  if (v < lo || v > hi)
    Fail(key, &n, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(v);
}

std::string Reader::String(const toml::node& n, const std::string& key) const {
  if (!n.is_string()) Fail(key, &n, "expected a string");
  return *n.value<std::string>();
}

bool Reader::Bool(const toml::node& n, const std::string& key) const {
  if (!n.is_boolean()) Fail(key, &n, "expected true or false");
  return *n.value<bool>();
}

const toml::table& Reader::Table(const toml::node& n, const std::string& key) const {
  if (!n.is_table()) Fail(key, &n, "expected a table");
  return *n.as_table();
}

const toml::array& Reader::Array(const toml::node& n, const std::string& key) const {
  if (!n.is_array()) Fail(key, &n, "expected an array");
  return *n.as_array();
}

std::vector<double> Reader::PositiveNumbers(const toml::node& n, const std::string& key,
                                            bool* scalar) const {
  std::vector<double> out;
  *scalar = !n.is_array();
  if (*scalar) {
    out.push_back(PositiveNumber(n, key));
    return out;
  }
  const toml::array& a = *n.as_array();
  if (a.empty()) Fail(key, &n, "must not be empty");
  for (size_t i = 0; i < a.size(); ++i)
    out.push_back(PositiveNumber(a[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

std::vector<std::string> Reader::Strings(const toml::node& n, const std::string& key) const {
  const toml::array& a = Array(n, key);
  std::vector<std::string> out;
  for (size_t i = 0; i < a.size(); ++i)
    out.push_back(String(a[i], key + "[" + std::to_string(i) + "]"));
  return out;
}

std::map<std::string, double> Reader::Factors(const toml::node& n, const std::string& key) const {
  std::map<std::string, double> out;
  for (auto&& [k, f] : Table(n, key)) {
    const std::string name(k.str());
    out[name] = PositiveNumber(f, key + "." + name);
  }
  CheckNames(out, key, &n, false);
  return out;
}

bool Reader::KnownName(std::string_view name) const {
  return KnownParameter(name) ||
         std::find(partitions_.begin(), partitions_.end(), name) != partitions_.end();
}

void Reader::CheckNames(const std::map<std::string, double>& table, const std::string& key,
                        const toml::node* where, bool star) const {
  for (const auto& [name, value] : table)
    if (!KnownName(name) && !(star && name == "*"))
      Fail(key + "." + name, where, "unknown partition or parameter '" + name + "'");
}

std::string Format(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string InlineTable(const std::map<std::string, double>& table) {
  std::string out = "{";
  bool first = true;
  for (const auto& [name, value] : table) {
    out += (first ? " " : ", ") + Quote(name) + " = " + Format(value);
    first = false;
  }
  return out + " }";
}

std::string Numbers(const std::vector<double>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Format(v[i]);
  return out + "]";
}

std::string Names(const std::vector<std::string>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Quote(v[i]);
  return out + "]";
}

bool KnownParameter(std::string_view name) {
  for (std::string_view set : body::ParameterSet::Names())
    if (body::ParameterSet::Get(set).Find(name) >= 0) return true;
  return false;
}

std::vector<std::string> SplitPartitions(const Reader& r, const std::string& text,
                                         const toml::node* n, const std::string& key) {
  std::vector<std::string> out = SplitSum(text);
  for (const std::string& name : out)
    if (name.empty()) r.Fail(key, n, "empty partition name in '" + text + "'");
  return out;
}

}  // namespace umbra::estimate::config
