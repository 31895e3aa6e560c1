#include "umbra/estimate/strategy.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include "umbra/util/error.h"
#include "umbra/util/toml_file.h"

namespace umbra::estimate {

// Defined in the generated builtin_schedules.cc: the files of data/schedules.
struct BuiltinFileEntry {
  const char* name;
  const char* text;
};
extern const BuiltinFileEntry kBuiltinScheduleFiles[];
extern const int kNumBuiltinScheduleFiles;

namespace {

// ---- TOML helpers ---------------------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void Fail(const std::string& key, const toml::node* n,
                         const std::string& what) const {
    std::string where = "key " + key;
    if (n != nullptr && n->source().begin.line > 0)
      where += ", line " + std::to_string(n->source().begin.line);
    throw InputError(source_, where, what);
  }

  void CheckKeys(const toml::table& t, const std::string& prefix,
                 std::initializer_list<std::string_view> allowed) const {
    for (auto&& [k, v] : t) {
      if (std::find(allowed.begin(), allowed.end(), k.str()) != allowed.end()) continue;
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      Fail(Join(prefix, std::string(k.str())), &v, "unknown key (expected one of " + list + ")");
    }
  }

  static std::string Join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : prefix + "." + key;
  }

  double Number(const toml::node& n, const std::string& key) const {
    if (auto v = n.value<double>(); v && (n.is_integer() || n.is_floating_point())) {
      if (!std::isfinite(*v)) Fail(key, &n, "must be finite");
      return *v;
    }
    Fail(key, &n, "expected a number");
  }
  double PositiveNumber(const toml::node& n, const std::string& key) const {
    const double v = Number(n, key);
    if (!(v > 0)) Fail(key, &n, "must be positive (got " + Format(v) + ")");
    return v;
  }
  std::int64_t Integer(const toml::node& n, const std::string& key) const {
    if (!n.is_integer()) Fail(key, &n, "expected an integer");
    return *n.value<std::int64_t>();
  }
  int PositiveInt(const toml::node& n, const std::string& key) const {
    const std::int64_t v = Integer(n, key);
    if (v <= 0) Fail(key, &n, "must be a positive integer (got " + std::to_string(v) + ")");
    if (v > 100000000) Fail(key, &n, "is unreasonably large (" + std::to_string(v) + ")");
    return static_cast<int>(v);
  }
  std::string String(const toml::node& n, const std::string& key) const {
    if (!n.is_string()) Fail(key, &n, "expected a string");
    return *n.value<std::string>();
  }
  bool Bool(const toml::node& n, const std::string& key) const {
    if (!n.is_boolean()) Fail(key, &n, "expected true or false");
    return *n.value<bool>();
  }
  const toml::table& Table(const toml::node& n, const std::string& key) const {
    if (!n.is_table()) Fail(key, &n, "expected a table");
    return *n.as_table();
  }
  const toml::array& Array(const toml::node& n, const std::string& key) const {
    if (!n.is_array()) Fail(key, &n, "expected an array");
    return *n.as_array();
  }
  // A number (returned as one entry) or an array of numbers, all positive.
  std::vector<double> PositiveNumbers(const toml::node& n, const std::string& key,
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
  std::vector<std::string> Strings(const toml::node& n, const std::string& key) const {
    const toml::array& a = Array(n, key);
    std::vector<std::string> out;
    for (size_t i = 0; i < a.size(); ++i)
      out.push_back(String(a[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  static std::string Format(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }

 private:
  std::string source_;
};

toml::table ParseText(std::string_view text, const std::string& source) {
  return ParseTomlText(text, source);
}

std::string ReadFile(const std::filesystem::path& file, const std::string& source,
                     const std::string& where) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(source, where, "cannot read '" + file.string() + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool KnownParameter(std::string_view name) {
  for (std::string_view set : body::ParameterSet::Names())
    if (body::ParameterSet::Get(set).Find(name) >= 0) return true;
  return false;
}

std::vector<PartitionDef> ReadPartitionTables(const Reader& r, const toml::node& node,
                                              const std::string& key) {
  const toml::array& arr = r.Array(node, key);
  std::vector<PartitionDef> defs;
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string k = key + "[" + std::to_string(i) + "]";
    const toml::table& t = r.Table(arr[i], k);
    r.CheckKeys(t, k, {"name", "parameters", "parts"});
    PartitionDef d;
    const toml::node* name = t.get("name");
    if (name == nullptr) r.Fail(k + ".name", &arr[i], "missing");
    d.name = r.String(*name, k + ".name");
    if (d.name.empty() || d.name == "*" || d.name.find('+') != std::string::npos)
      r.Fail(k + ".name", name, "must be non-empty and contain neither '*' nor '+'");
    for (const PartitionDef& other : defs)
      if (other.name == d.name) r.Fail(k + ".name", name, "duplicate partition '" + d.name + "'");
    const toml::node* params = t.get("parameters");
    if (params == nullptr) r.Fail(k + ".parameters", &arr[i], "missing");
    d.parameters = r.Strings(*params, k + ".parameters");
    for (size_t j = 0; j < d.parameters.size(); ++j)
      if (!KnownParameter(d.parameters[j]))
        r.Fail(k + ".parameters[" + std::to_string(j) + "]", &(*params->as_array())[j],
               "unknown parameter '" + d.parameters[j] +
                   "' (expected a ParameterSet name such as BEC.x, LS.qt, OSL.rn)");
    if (const toml::node* parts = t.get("parts")) {
      d.parts = r.Strings(*parts, k + ".parts");
      for (size_t j = 0; j < d.parts.size(); ++j)
        if (body::FindPart(d.parts[j]) < 0)
          r.Fail(k + ".parts[" + std::to_string(j) + "]", &(*parts->as_array())[j],
                 "unknown body part '" + d.parts[j] + "'");
    }
    defs.push_back(std::move(d));
  }
  return defs;
}

// ---- Schedules -------------------------------------------------------------------------------

Schedule ReadSchedule(const Reader& r, const toml::table& t, const std::string& key) {
  r.CheckKeys(t, key,
              {"layers", "alpha", "beta", "survival", "weight", "a", "b", "diffusion", "adaptive",
               "r", "particles_per_dof", "min_particles", "sigma_scale"});
  Schedule s;
  if (const toml::node* n = t.get("adaptive")) s.adaptive = r.Bool(*n, key + ".adaptive");
  const toml::node* layers = t.get("layers");
  if (s.adaptive) {
    if (layers != nullptr)
      r.Fail(key + ".layers", layers,
             "must be absent when adaptive = true (Eq. 4.41 computes the layer count)");
    s.layers = 0;
  } else {
    if (layers == nullptr)
      r.Fail(key + ".layers", nullptr, "missing (the number of annealing layers M)");
    s.layers = r.PositiveInt(*layers, key + ".layers");
    if (s.layers > 1000) r.Fail(key + ".layers", layers, "more than 1000 layers");
  }
  if (const toml::node* n = t.get("weight")) {
    const std::string w = r.String(*n, key + ".weight");
    if (w == "power")
      s.weight = WeightFunction::Kind::kPower;
    else if (w == "ab")
      s.weight = WeightFunction::Kind::kAB;
    else
      r.Fail(key + ".weight", n, "expected \"power\" (Eq. 4.29) or \"ab\" (Eq. 4.30)");
  }
  const toml::node* beta = t.get("beta");
  const toml::node* survival = t.get("survival");
  if (s.weight == WeightFunction::Kind::kAB) {
    if (beta != nullptr) r.Fail(key + ".beta", beta, "not used with weight = \"ab\"");
    if (survival != nullptr) r.Fail(key + ".survival", survival, "needs weight = \"power\"");
  } else {
    if (t.get("a") != nullptr) r.Fail(key + ".a", t.get("a"), "needs weight = \"ab\"");
    if (t.get("b") != nullptr) r.Fail(key + ".b", t.get("b"), "needs weight = \"ab\"");
  }
  if (const toml::node* n = t.get("a")) s.a = r.PositiveNumber(*n, key + ".a");
  if (const toml::node* n = t.get("b")) s.b = r.PositiveNumber(*n, key + ".b");
  if (beta != nullptr && survival != nullptr)
    r.Fail(key + ".survival", survival, "give either beta or survival, not both");
  if (survival != nullptr) {
    bool scalar = true;
    s.survival = r.PositiveNumbers(*survival, key + ".survival", &scalar);
    for (double v : s.survival)
      if (v > 1) r.Fail(key + ".survival", survival, "survival rates must lie in (0, 1]");
    if (!s.adaptive) {
      if (scalar)
        s.survival.assign(s.layers, s.survival[0]);
      else if (static_cast<int>(s.survival.size()) != s.layers)
        r.Fail(key + ".survival", survival,
               "survival schedule has " + std::to_string(s.survival.size()) +
                   " entries but layers = " + std::to_string(s.layers));
    }
  } else if (s.weight == WeightFunction::Kind::kPower) {
    bool scalar = true;
    s.beta = beta != nullptr ? r.PositiveNumbers(*beta, key + ".beta", &scalar)
                             : std::vector<double>{8.0};  // Eq. 4.29 default
    if (!s.adaptive) {
      if (scalar)
        s.beta.assign(s.layers, s.beta[0]);
      else if (static_cast<int>(s.beta.size()) != s.layers)
        r.Fail(key + ".beta", beta,
               "beta schedule has " + std::to_string(s.beta.size()) +
                   " entries but layers = " + std::to_string(s.layers));
    }
  }
  const toml::node* alpha = t.get("alpha");
  if (s.adaptive) {
    if (alpha != nullptr)
      r.Fail(key + ".alpha", alpha,
             "must be absent when adaptive = true (Eq. 4.42 computes alpha = r^(1/M))");
  } else if (alpha != nullptr) {
    bool scalar = true;
    s.alpha = r.PositiveNumbers(*alpha, key + ".alpha", &scalar);
    if (scalar)
      s.alpha.assign(s.layers, s.alpha[0]);
    else if (static_cast<int>(s.alpha.size()) != s.layers)
      r.Fail(key + ".alpha", alpha,
             "alpha schedule has " + std::to_string(s.alpha.size()) +
                 " entries but layers = " + std::to_string(s.layers));
  } else {
    s.alpha.assign(s.layers, 0.5);  // halve the variance each layer (4.4.1) ...
    s.alpha[0] = 1.0;               // ... after a first layer with the motion model's
  }
  if (const toml::node* n = t.get("diffusion")) {
    const std::string d = r.String(*n, key + ".diffusion");
    if (d == "plain")
      s.diffusion = Diffusion::kPlain;
    else if (d == "variance")
      s.diffusion = Diffusion::kVariance;
    else if (d == "covariance")
      s.diffusion = Diffusion::kCovariance;
    else
      r.Fail(key + ".diffusion", n, "expected \"plain\", \"variance\" or \"covariance\"");
  }
  if (const toml::node* n = t.get("r")) {
    s.r = r.Number(*n, key + ".r");
    if (!(s.r > 0 && s.r < 1)) r.Fail(key + ".r", n, "must lie in (0, 1)");
  }
  if (const toml::node* n = t.get("particles_per_dof"))
    s.particles_per_dof = r.PositiveNumber(*n, key + ".particles_per_dof");
  if (const toml::node* n = t.get("min_particles"))
    s.min_particles = r.PositiveInt(*n, key + ".min_particles");
  if (const toml::node* n = t.get("sigma_scale"))
    for (auto&& [k, f] : r.Table(*n, key + ".sigma_scale"))
      s.sigma_scale[std::string(k.str())] =
          r.PositiveNumber(f, key + ".sigma_scale." + std::string(k.str()));
  if (!s.adaptive) {
    for (const char* k : {"r", "particles_per_dof", "min_particles"})
      if (t.get(k) != nullptr) r.Fail(key + "." + k, t.get(k), "needs adaptive = true");
  }
  return s;
}

// ---- Stages ----------------------------------------------------------------------------------

std::vector<std::string> SplitPartitions(const Reader& r, const std::string& text,
                                         const toml::node* n, const std::string& key) {
  std::vector<std::string> out = SplitSum(text);
  for (const std::string& name : out)
    if (name.empty()) r.Fail(key, n, "empty partition name in '" + text + "'");
  return out;
}

StepDef ReadStep(const Reader& r, const toml::node& n, const std::string& key) {
  StepDef step;
  if (n.is_string()) {
    step.partitions = SplitPartitions(r, *n.value<std::string>(), &n, key);
    return step;
  }
  if (!n.is_table())
    r.Fail(key, &n, "expected \"partition + partition\" or { partitions = ..., schedule = ... }");
  const toml::table& t = *n.as_table();
  r.CheckKeys(t, key, {"partitions", "schedule", "particles"});
  const toml::node* parts = t.get("partitions");
  if (parts == nullptr) r.Fail(key + ".partitions", &n, "missing");
  if (parts->is_string()) {
    step.partitions = SplitPartitions(r, *parts->value<std::string>(), parts, key + ".partitions");
  } else {
    step.partitions = r.Strings(*parts, key + ".partitions");
    if (step.partitions.empty()) r.Fail(key + ".partitions", parts, "must not be empty");
  }
  if (const toml::node* s = t.get("schedule")) step.schedule = r.String(*s, key + ".schedule");
  if (const toml::node* p = t.get("particles"))
    step.particles = r.PositiveInt(*p, key + ".particles");
  return step;
}

StageDef ReadStage(const Reader& r, const toml::table& t, const std::string& key) {
  r.CheckKeys(t, key, {"name", "particles", "schedule", "sequences"});
  StageDef stage;
  if (const toml::node* n = t.get("name")) stage.name = r.String(*n, key + ".name");
  if (const toml::node* n = t.get("particles"))
    stage.particles = r.PositiveInt(*n, key + ".particles");
  if (const toml::node* n = t.get("schedule")) stage.schedule = r.String(*n, key + ".schedule");
  const toml::node* seqs = t.get("sequences");
  if (seqs == nullptr) r.Fail(key + ".sequences", nullptr, "missing");
  const toml::array& arr = r.Array(*seqs, key + ".sequences");
  if (arr.empty()) r.Fail(key + ".sequences", seqs, "must hold at least one sequence");
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string k = key + ".sequences[" + std::to_string(i) + "]";
    const toml::array& steps = r.Array(arr[i], k);
    if (steps.empty()) r.Fail(k, &arr[i], "a sequence needs at least one step");
    std::vector<StepDef> seq;
    for (size_t j = 0; j < steps.size(); ++j)
      seq.push_back(ReadStep(r, steps[j], k + "[" + std::to_string(j) + "]"));
    stage.sequences.push_back(std::move(seq));
  }
  return stage;
}

// Checks references and the BIHS prerequisite that all sequences of a stage estimate the same
// partitions (4.5.2).
void ValidateStages(const Reader& r, const toml::table& root, const StrategyConfig& c) {
  const toml::array* stage_nodes = root.get("stage")->as_array();
  for (size_t s = 0; s < c.stages.size(); ++s) {
    const StageDef& stage = c.stages[s];
    const std::string key = "stage[" + std::to_string(s) + "]";
    const toml::node* stage_node = &(*stage_nodes)[s];
    if (!stage.schedule.empty() && !c.schedules.count(stage.schedule))
      r.Fail(key + ".schedule", stage_node, "unknown schedule '" + stage.schedule + "'");
    std::set<std::string> first_cover;
    for (size_t q = 0; q < stage.sequences.size(); ++q) {
      std::set<std::string> cover;
      for (size_t j = 0; j < stage.sequences[q].size(); ++j) {
        const StepDef& step = stage.sequences[q][j];
        const std::string k =
            key + ".sequences[" + std::to_string(q) + "][" + std::to_string(j) + "]";
        const std::string& sched = step.schedule.empty() ? stage.schedule : step.schedule;
        if (sched.empty()) r.Fail(k, stage_node, "no schedule (set the stage's or the step's)");
        if (!c.schedules.count(sched)) r.Fail(k, stage_node, "unknown schedule '" + sched + "'");
        if (!c.schedules.at(sched).adaptive && step.particles == 0 && stage.particles == 0)
          r.Fail(key + ".particles", stage_node, "missing (or give every step its own)");
        for (const std::string& p : step.partitions) {
          if (p == "*") {
            if (step.partitions.size() != 1)
              r.Fail(k, stage_node, "'*' (the whole state) cannot be combined with partitions");
            for (const PartitionDef& d : c.partitions) cover.insert(d.name);
            continue;
          }
          bool known = false;
          for (const PartitionDef& d : c.partitions) known |= d.name == p;
          if (!known) r.Fail(k, stage_node, "unknown partition '" + p + "'");
          if (!cover.insert(p).second)
            r.Fail(k, stage_node, "partition '" + p + "' appears twice in this sequence");
        }
      }
      if (q == 0)
        first_cover = cover;
      else if (cover != first_cover)
        r.Fail(key + ".sequences[" + std::to_string(q) + "]", stage_node,
               "covers other partitions than sequences[0]; the branches of a stage must "
               "estimate the same parameters to be merged (4.5.2)");
    }
  }
}

// ---- Output ----------------------------------------------------------------------------------

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A table of factors by name, written inline: { "BEC.rt" = 6, head = 0.5 }.
std::string InlineTable(const std::map<std::string, double>& table) {
  std::string out = "{";
  bool first = true;
  for (const auto& [name, value] : table) {
    out += (first ? " " : ", ") + Quote(name) + " = " + Reader::Format(value);
    first = false;
  }
  return out + " }";
}

std::string Numbers(const std::vector<double>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Reader::Format(v[i]);
  return out + "]";
}

std::string Names(const std::vector<std::string>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + Quote(v[i]);
  return out + "]";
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

std::vector<PartitionDef> ParsePartitions(std::string_view text, const std::string& source) {
  Reader r(source);
  const toml::table root = ParseText(text, source);
  r.CheckKeys(root, "", {"partition"});
  const toml::node* n = root.get("partition");
  if (n == nullptr) r.Fail("partition", nullptr, "missing ([[partition]] tables)");
  return ReadPartitionTables(r, *n, "partition");
}

// `base = "NAME"` (a built-in strategy) or `base = "FILE.toml"` (relative to `base_dir`): the
// strategy is that one with this file's keys on top. Top-level tables ([motion], [refine],
// [schedule], ...) merge key by key, anything else (the [[stage]] list, a value) replaces the
// base's. The base's relative partitions file resolves where the base lives, unless this file
// names its own. One level: a base may not have a base.
toml::table MergeBase(const Reader& r, toml::table root, std::filesystem::path& base_dir) {
  const toml::node* b = root.get("base");
  if (b == nullptr) return root;
  const std::string name = r.String(*b, "base");
  const bool is_file = name.find('/') != std::string::npos ||
                       (name.size() > 5 && name.substr(name.size() - 5) == ".toml");
  toml::table base;
  std::filesystem::path base_location;  // empty: built in
  if (!is_file) {
    const std::string_view text =
        name.rfind("partitions", 0) == 0 ? std::string_view() : BuiltinScheduleFile(name + ".toml");
    if (text.empty()) {
      std::string list;
      for (const std::string& n : BuiltinStrategyNames()) list += (list.empty() ? "" : ", ") + n;
      r.Fail("base", b, "unknown built-in strategy '" + name + "' (built in: " + list + ")");
    }
    base = ParseText(text, "builtin:" + name + ".toml");
  } else {
    const std::filesystem::path path =
        base_dir.empty() ? std::filesystem::path(name) : base_dir / name;
    const std::string where = "key base, line " + std::to_string(b->source().begin.line);
    base = ParseText(ReadFile(path, r.source(), where), path.string());
    base_location = path.parent_path().empty() ? "." : path.parent_path();
  }
  if (base.get("base") != nullptr) r.Fail("base", b, "'" + name + "' has a base itself");
  const bool own_partitions = root.get("partitions") != nullptr || root.get("partition") != nullptr;
  if (!own_partitions) base_dir = base_location;
  if (own_partitions) {
    base.erase("partitions");
    base.erase("partition");
  }
  for (auto&& [key, value] : root) {
    if (key.str() == "base") continue;
    toml::node* mine = base.get(key.str());
    if (mine != nullptr && mine->is_table() && value.is_table()) {
      for (auto&& [k, v] : *value.as_table()) mine->as_table()->insert_or_assign(k, v);
    } else {
      base.insert_or_assign(key, value);
    }
  }
  return base;
}

StrategyConfig ParseStrategy(std::string_view text, const std::string& source,
                             const std::filesystem::path& base_dir_in) {
  Reader r(source);
  std::filesystem::path base_dir = base_dir_in;
  const toml::table root = MergeBase(r, ParseText(text, source), base_dir);
  r.CheckKeys(root, "",
              {"strategy", "partitions", "partition", "estimate", "budget", "motion", "refine",
               "restart", "retry", "weights", "schedule", "stage"});
  StrategyConfig c;
  c.source = source;
  if (const toml::node* n = root.get("strategy")) c.strategy = r.String(*n, "strategy");

  const toml::node* pfile = root.get("partitions");
  const toml::node* pinline = root.get("partition");
  if (pfile != nullptr && pinline != nullptr)
    r.Fail("partitions", pfile, "give either a partitions file or [[partition]] tables");
  if (pinline != nullptr) {
    c.partitions = ReadPartitionTables(r, *pinline, "partition");
    c.partitions_source = source;
  } else {
    const std::string name = pfile != nullptr ? r.String(*pfile, "partitions") : "builtin";
    if (name == "builtin" || base_dir.empty()) {
      const std::string file = name == "builtin" ? "partitions.toml" : name;
      const std::string_view builtin = BuiltinScheduleFile(file);
      if (builtin.empty())
        r.Fail("partitions", pfile, "no built-in partitions file '" + file + "'");
      c.partitions_source = "builtin:" + file;
      c.partitions = ParsePartitions(builtin, c.partitions_source);
    } else {
      const std::filesystem::path path = base_dir / name;
      c.partitions_source = path.string();
      const std::string where =
          "key partitions" + (pfile->source().begin.line > 0
                                  ? ", line " + std::to_string(pfile->source().begin.line)
                                  : std::string());
      c.partitions = ParsePartitions(ReadFile(path, source, where), c.partitions_source);
    }
  }

  if (const toml::node* n = root.get("estimate")) {
    const std::string e = r.String(*n, "estimate");
    if (e == "mean")
      c.estimate = StrategyConfig::Estimate::kMean;
    else if (e == "best")
      c.estimate = StrategyConfig::Estimate::kBest;
    else
      r.Fail("estimate", n, "expected \"mean\" or \"best\"");
  }
  if (const toml::node* n = root.get("budget")) {
    const std::int64_t b = r.Integer(*n, "budget");
    if (b < 0) r.Fail("budget", n, "must not be negative");
    c.budget = static_cast<int>(std::min<std::int64_t>(b, 100000000));
  }
  if (const toml::node* n = root.get("motion")) {
    const toml::table& t = r.Table(*n, "motion");
    r.CheckKeys(t, "motion",
                {"cap_deg", "translation_cap_mm", "velocity_damping", "sigma_scale",
                 "wide_fraction", "wide_sigma_scale"});
    if (const toml::node* v = t.get("cap_deg")) c.cap_deg = r.PositiveNumber(*v, "motion.cap_deg");
    if (const toml::node* v = t.get("translation_cap_mm"))
      c.translation_cap_mm = r.PositiveNumber(*v, "motion.translation_cap_mm");
    if (const toml::node* v = t.get("velocity_damping")) {
      auto damping = [&](const toml::node& n, const std::string& key) {
        const double a = r.Number(n, key);
        if (!(a >= 0 && a <= 1))
          r.Fail(key, &n, "must lie in [0, 1] (got " + Reader::Format(a) + ")");
        return a;
      };
      if (v->is_table()) {
        for (auto&& [k, a] : *v->as_table())
          c.velocity_damping[std::string(k.str())] =
              damping(a, "motion.velocity_damping." + std::string(k.str()));
      } else {
        c.velocity_damping["*"] = damping(*v, "motion.velocity_damping");
      }
    }
    if (const toml::node* v = t.get("sigma_scale")) {
      for (auto&& [k, f] : r.Table(*v, "motion.sigma_scale")) {
        const std::string key = "motion.sigma_scale." + std::string(k.str());
        c.sigma_scale[std::string(k.str())] = r.PositiveNumber(f, key);
      }
    }
    if (const toml::node* v = t.get("wide_fraction")) {
      const double f = r.Number(*v, "motion.wide_fraction");
      if (!(f >= 0 && f < 1))
        r.Fail("motion.wide_fraction", v, "must lie in [0, 1) (got " + Reader::Format(f) + ")");
      c.wide_fraction = f;
    }
    if (const toml::node* v = t.get("wide_sigma_scale")) {
      for (auto&& [k, f] : r.Table(*v, "motion.wide_sigma_scale")) {
        const std::string key = "motion.wide_sigma_scale." + std::string(k.str());
        c.wide_sigma_scale[std::string(k.str())] = r.PositiveNumber(f, key);
      }
    }
    if (c.wide_fraction > 0 && c.wide_sigma_scale.empty())
      r.Fail("motion.wide_sigma_scale", n,
             "a table of factors is needed when motion.wide_fraction is above 0");
  }
  if (const toml::node* n = root.get("refine")) {
    const toml::table& t = r.Table(*n, "refine");
    r.CheckKeys(t, "refine",
                {"evaluations", "step", "carry", "starts", "directions", "direction_step"});
    if (const toml::node* v = t.get("evaluations")) {
      const std::int64_t e = r.Integer(*v, "refine.evaluations");
      if (e < 0 || e > 1000000) r.Fail("refine.evaluations", v, "must lie in [0, 1000000]");
      c.refine_evaluations = static_cast<int>(e);
    }
    if (const toml::node* v = t.get("step")) c.refine_step = r.PositiveNumber(*v, "refine.step");
    if (const toml::node* v = t.get("carry")) c.refine_carry = r.Bool(*v, "refine.carry");
    if (const toml::node* v = t.get("starts")) {
      const std::vector<std::string> names = r.Strings(*v, "refine.starts");
      if (names.empty()) r.Fail("refine.starts", v, "needs at least one start");
      c.refine_starts.clear();
      for (const std::string& name : names) {
        using Start = StrategyConfig::RefineStart;
        Start start = Start::kMean;
        if (name == "best")
          start = Start::kBest;
        else if (name == "previous")
          start = Start::kPrevious;
        else if (name != "mean")
          r.Fail("refine.starts", v,
                 "expected \"mean\", \"best\" or \"previous\", got '" + name + "'");
        if (std::find(c.refine_starts.begin(), c.refine_starts.end(), start) !=
            c.refine_starts.end())
          r.Fail("refine.starts", v, "'" + name + "' appears twice");
        c.refine_starts.push_back(start);
      }
    }
    if (const toml::node* v = t.get("directions")) {
      const std::int64_t d = r.Integer(*v, "refine.directions");
      if (d < 0 || d > 1000) r.Fail("refine.directions", v, "must lie in [0, 1000]");
      c.refine_directions = static_cast<int>(d);
    }
    if (const toml::node* v = t.get("direction_step"))
      c.refine_direction_step = r.PositiveNumber(*v, "refine.direction_step");
  }
  if (const toml::node* n = root.get("restart")) {
    const toml::table& t = r.Table(*n, "restart");
    r.CheckKeys(t, "restart", {"samples", "keep", "evaluations", "step", "groups"});
    auto integer = [&](const char* name, int lo, int hi, int& out) {
      if (const toml::node* v = t.get(name)) {
        const std::string key = std::string("restart.") + name;
        const std::int64_t e = r.Integer(*v, key);
        if (e < lo || e > hi)
          r.Fail(key, v, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
        out = static_cast<int>(e);
      }
    };
    integer("samples", 0, 1000000, c.restart.samples);
    integer("keep", 1, 1000, c.restart.keep);
    integer("evaluations", 0, 1000000, c.restart.evaluations);
    if (const toml::node* v = t.get("step")) c.restart.step = r.PositiveNumber(*v, "restart.step");
    if (const toml::node* v = t.get("groups")) {
      const toml::array& groups = r.Array(*v, "restart.groups");
      for (size_t i = 0; i < groups.size(); ++i) {
        const std::string key = "restart.groups[" + std::to_string(i) + "]";
        std::vector<std::string> steps = r.Strings(groups[i], key);
        if (steps.empty()) r.Fail(key, &groups[i], "needs at least one partition");
        for (size_t j = 0; j < steps.size(); ++j) {  // normalise "a+b" to "a + b"
          const std::vector<std::string> names =
              SplitPartitions(r, steps[j], &groups[i], key + "[" + std::to_string(j) + "]");
          steps[j].clear();
          for (const std::string& name : names) steps[j] += (steps[j].empty() ? "" : " + ") + name;
        }
        c.restart.groups.push_back(std::move(steps));
      }
    }
    if (c.restart.samples > 0 && c.restart.groups.empty())
      r.Fail("restart.groups", n, "missing (samples > 0 needs groups of partitions)");
  }
  if (const toml::node* n = root.get("retry")) {
    const toml::table& t = r.Table(*n, "retry");
    r.CheckKeys(t, "retry", {"error_ratio", "frames", "sigma_scale"});
    if (const toml::node* v = t.get("error_ratio")) {
      const double ratio = r.Number(*v, "retry.error_ratio");
      if (!(ratio == 0 || (ratio >= 1 && std::isfinite(ratio))))
        r.Fail("retry.error_ratio", v,
               "must be 0 (no retries) or at least 1 (got " + Reader::Format(ratio) + ")");
      c.retry.error_ratio = ratio;
    }
    if (const toml::node* v = t.get("frames")) {
      const std::int64_t f = r.Integer(*v, "retry.frames");
      if (f < 1 || f > 1000) r.Fail("retry.frames", v, "must lie in [1, 1000]");
      c.retry.frames = static_cast<int>(f);
    }
    if (const toml::node* v = t.get("sigma_scale")) {
      for (auto&& [k, f] : r.Table(*v, "retry.sigma_scale")) {
        const std::string key = "retry.sigma_scale." + std::string(k.str());
        c.retry.sigma_scale[std::string(k.str())] = r.PositiveNumber(f, key);
      }
    }
  }
  if (const toml::node* n = root.get("weights")) {
    const toml::table& t = r.Table(*n, "weights");
    r.CheckKeys(t, "weights", {"function", "beta", "a", "b"});
    std::string f = "power";
    if (const toml::node* v = t.get("function")) f = r.String(*v, "weights.function");
    if (f == "power") {
      c.merge_weights.kind = WeightFunction::Kind::kPower;
      if (t.get("a") || t.get("b")) r.Fail("weights", n, "a and b need function = \"ab\"");
    } else if (f == "ab") {
      c.merge_weights.kind = WeightFunction::Kind::kAB;
      if (t.get("beta")) r.Fail("weights.beta", t.get("beta"), "needs function = \"power\"");
    } else {
      r.Fail("weights.function", t.get("function"), "expected \"power\" or \"ab\"");
    }
    if (const toml::node* v = t.get("beta"))
      c.merge_weights.beta = r.PositiveNumber(*v, "weights.beta");
    if (const toml::node* v = t.get("a")) c.merge_weights.a = r.PositiveNumber(*v, "weights.a");
    if (const toml::node* v = t.get("b")) c.merge_weights.b = r.PositiveNumber(*v, "weights.b");
  }

  const toml::node* sched = root.get("schedule");
  if (sched == nullptr) r.Fail("schedule", nullptr, "missing ([schedule.NAME] tables)");
  for (auto&& [k, v] : r.Table(*sched, "schedule")) {
    const std::string key = "schedule." + std::string(k.str());
    c.schedules[std::string(k.str())] = ReadSchedule(r, r.Table(v, key), key);
  }
  const toml::node* stages = root.get("stage");
  if (stages == nullptr) r.Fail("stage", nullptr, "missing ([[stage]] tables)");
  const toml::array& arr = r.Array(*stages, "stage");
  if (arr.empty()) r.Fail("stage", stages, "needs at least one stage");
  for (size_t i = 0; i < arr.size(); ++i) {
    const std::string key = "stage[" + std::to_string(i) + "]";
    c.stages.push_back(ReadStage(r, r.Table(arr[i], key), key));
  }
  ValidateStages(r, root, c);
  // Names in [motion] and schedule sigma_scale tables: a partition or a parameter ("*": every
  // parameter, damping only).
  auto check_names = [&](const std::map<std::string, double>& table, const std::string& key,
                         bool star, const toml::node* where) {
    for (const auto& [name, value] : table) {
      bool known = KnownParameter(name) || (star && name == "*");
      for (const PartitionDef& d : c.partitions) known |= d.name == name;
      if (!known) r.Fail(key + "." + name, where, "unknown partition or parameter '" + name + "'");
    }
  };
  check_names(c.velocity_damping, "motion.velocity_damping", true, root.get("motion"));
  check_names(c.sigma_scale, "motion.sigma_scale", false, root.get("motion"));
  check_names(c.wide_sigma_scale, "motion.wide_sigma_scale", false, root.get("motion"));
  check_names(c.retry.sigma_scale, "retry.sigma_scale", false, root.get("retry"));
  for (const auto& [name, schedule] : c.schedules)
    check_names(schedule.sigma_scale, "schedule." + name + ".sigma_scale", false,
                root["schedule"][name].node());
  // Restart steps: partitions or single parameters, joined by '+'.
  for (size_t i = 0; i < c.restart.groups.size(); ++i)
    for (size_t j = 0; j < c.restart.groups[i].size(); ++j) {
      const std::string key =
          "restart.groups[" + std::to_string(i) + "][" + std::to_string(j) + "]";
      for (const std::string& name :
           SplitPartitions(r, c.restart.groups[i][j], root.get("restart"), key)) {
        bool known = KnownParameter(name);
        for (const PartitionDef& d : c.partitions) known |= d.name == name;
        if (!known)
          r.Fail(key, root.get("restart"), "unknown partition or parameter '" + name + "'");
      }
    }
  return c;
}

StrategyConfig LoadStrategy(const std::filesystem::path& file) {
  const std::string text = ReadFile(file, file.string(), "");
  return ParseStrategy(text, file.string(), file.parent_path().empty() ? "." : file.parent_path());
}

std::vector<std::string> SplitSum(std::string_view text) {
  std::vector<std::string> out;
  size_t begin = 0;
  while (true) {
    const size_t end = std::min(text.find('+', begin), text.size());
    const std::string_view part = text.substr(begin, end - begin);
    const size_t b = part.find_first_not_of(" \t");
    out.emplace_back(b == std::string_view::npos
                         ? std::string_view()
                         : part.substr(b, part.find_last_not_of(" \t") - b + 1));
    if (end == text.size()) return out;
    begin = end + 1;
  }
}

std::string_view BuiltinScheduleFile(std::string_view filename) {
  for (int i = 0; i < kNumBuiltinScheduleFiles; ++i)
    if (filename == kBuiltinScheduleFiles[i].name) return kBuiltinScheduleFiles[i].text;
  return {};
}

std::vector<std::string> BuiltinStrategyNames() {
  std::vector<std::string> names;
  for (int i = 0; i < kNumBuiltinScheduleFiles; ++i) {
    std::string n = kBuiltinScheduleFiles[i].name;
    if (n.rfind("partitions", 0) == 0 || n.size() < 6) continue;  // partition files
    names.push_back(n.substr(0, n.size() - 5));
  }
  std::sort(names.begin(), names.end());
  return names;
}

StrategyConfig BuiltinStrategy(std::string_view name) {
  const std::string file = std::string(name) + ".toml";
  const std::string_view text =
      name.rfind("partitions", 0) == 0 ? std::string_view() : BuiltinScheduleFile(file);
  if (text.empty()) {
    std::string list;
    for (const std::string& n : BuiltinStrategyNames()) list += (list.empty() ? "" : ", ") + n;
    throw InputError("strategy", "",
                     "unknown strategy '" + std::string(name) + "' (built in: " + list +
                         "; or give a .toml file)");
  }
  return ParseStrategy(text, "builtin:" + file, {});
}

std::string StartNames(const StrategyConfig& c) {
  std::vector<std::string> names;
  for (const StrategyConfig::RefineStart s : c.refine_starts)
    names.push_back(s == StrategyConfig::RefineStart::kMean   ? "mean"
                    : s == StrategyConfig::RefineStart::kBest ? "best"
                                                              : "previous");
  return Names(names);
}

std::string ToToml(const StrategyConfig& c) {
  std::ostringstream o;
  o << "# " << (c.strategy.empty() ? "strategy" : c.strategy) << ", written by umbra from "
    << c.source << "\n";
  o << "strategy = " << Quote(c.strategy) << "\n";
  o << "estimate = " << Quote(c.estimate == StrategyConfig::Estimate::kMean ? "mean" : "best")
    << "\n";
  o << "budget = " << c.budget << "\n\n";
  o << "[motion]\ncap_deg = " << Reader::Format(c.cap_deg)
    << "\ntranslation_cap_mm = " << Reader::Format(c.translation_cap_mm) << "\n";
  if (c.wide_fraction > 0) o << "wide_fraction = " << Reader::Format(c.wide_fraction) << "\n";
  for (const auto& [key, table] : {std::pair{"velocity_damping", &c.velocity_damping},
                                   {"sigma_scale", &c.sigma_scale},
                                   {"wide_sigma_scale", &c.wide_sigma_scale}}) {
    if (!table->empty()) o << key << " = " << InlineTable(*table) << "\n";
  }
  o << "\n";
  if (c.refine_evaluations > 0)
    o << "[refine]\nevaluations = " << c.refine_evaluations
      << "\nstep = " << Reader::Format(c.refine_step)
      << "\ncarry = " << (c.refine_carry ? "true" : "false") << "\nstarts = " << StartNames(c)
      << "\ndirections = " << c.refine_directions
      << "\ndirection_step = " << Reader::Format(c.refine_direction_step) << "\n\n";
  if (c.restart.samples > 0) {
    o << "[restart]\nsamples = " << c.restart.samples << "\nkeep = " << c.restart.keep
      << "\nevaluations = " << c.restart.evaluations
      << "\nstep = " << Reader::Format(c.restart.step) << "\ngroups = [";
    for (size_t i = 0; i < c.restart.groups.size(); ++i)
      o << (i ? ", " : "") << Names(c.restart.groups[i]);
    o << "]\n\n";
  }
  if (c.retry != StrategyConfig::Retry{}) {
    o << "[retry]\nerror_ratio = " << Reader::Format(c.retry.error_ratio)
      << "\nframes = " << c.retry.frames << "\n";
    if (!c.retry.sigma_scale.empty())
      o << "sigma_scale = " << InlineTable(c.retry.sigma_scale) << "\n";
    o << "\n";
  }
  o << "[weights]\n";
  if (c.merge_weights.kind == WeightFunction::Kind::kPower)
    o << "function = \"power\"\nbeta = " << Reader::Format(c.merge_weights.beta) << "\n\n";
  else
    o << "function = \"ab\"\na = " << Reader::Format(c.merge_weights.a)
      << "\nb = " << Reader::Format(c.merge_weights.b) << "\n\n";
  for (const PartitionDef& p : c.partitions) {
    o << "[[partition]]\nname = " << Quote(p.name) << "\nparameters = " << Names(p.parameters)
      << "\n";
    if (!p.parts.empty()) o << "parts = " << Names(p.parts) << "\n";
    o << "\n";
  }
  for (const auto& [name, s] : c.schedules) {
    o << "[schedule." << Quote(name) << "]\n";
    if (s.adaptive)
      o << "adaptive = true\nr = " << Reader::Format(s.r)
        << "\nparticles_per_dof = " << Reader::Format(s.particles_per_dof)
        << "\nmin_particles = " << s.min_particles << "\n";
    else
      o << "layers = " << s.layers << "\nalpha = " << Numbers(s.alpha) << "\n";
    if (s.weight == WeightFunction::Kind::kAB)
      o << "weight = \"ab\"\na = " << Reader::Format(s.a) << "\nb = " << Reader::Format(s.b)
        << "\n";
    else if (!s.survival.empty())
      o << "survival = " << Numbers(s.survival) << "\n";
    else
      o << "beta = " << Numbers(s.beta) << "\n";
    o << "diffusion = " << Quote(std::string(DiffusionName(s.diffusion))) << "\n";
    if (!s.sigma_scale.empty()) o << "sigma_scale = " << InlineTable(s.sigma_scale) << "\n";
    o << "\n";
  }
  for (const StageDef& st : c.stages) {
    o << "[[stage]]\nname = " << Quote(st.name) << "\n";
    if (st.particles > 0) o << "particles = " << st.particles << "\n";
    if (!st.schedule.empty()) o << "schedule = " << Quote(st.schedule) << "\n";
    o << "sequences = [\n";
    for (const auto& seq : st.sequences) {
      o << "  [";
      for (size_t j = 0; j < seq.size(); ++j) {
        const StepDef& step = seq[j];
        std::string parts;
        for (size_t k = 0; k < step.partitions.size(); ++k)
          parts += (k ? " + " : "") + step.partitions[k];
        o << (j ? ", " : "") << "{ partitions = " << Quote(parts);
        if (!step.schedule.empty()) o << ", schedule = " << Quote(step.schedule);
        if (step.particles > 0) o << ", particles = " << step.particles;
        o << " }";
      }
      o << "],\n";
    }
    o << "]\n\n";
  }
  return o.str();
}

}  // namespace umbra::estimate
