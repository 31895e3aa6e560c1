#include "umbra/estimate/strategy.h"

#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "umbra/estimate/config_reader.h"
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

using config::Reader;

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
      if (!config::KnownParameter(d.parameters[j]))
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
    s.sigma_scale = r.Factors(*n, key + ".sigma_scale");
  if (!s.adaptive) {
    for (const char* k : {"r", "particles_per_dof", "min_particles"})
      if (t.get(k) != nullptr) r.Fail(key + "." + k, t.get(k), "needs adaptive = true");
  }
  return s;
}

// ---- Stages ----------------------------------------------------------------------------------

StepDef ReadStep(const Reader& r, const toml::node& n, const std::string& key) {
  StepDef step;
  if (n.is_string()) {
    step.partitions = config::SplitPartitions(r, *n.value<std::string>(), &n, key);
    return step;
  }
  if (!n.is_table())
    r.Fail(key, &n, "expected \"partition + partition\" or { partitions = ..., schedule = ... }");
  const toml::table& t = *n.as_table();
  r.CheckKeys(t, key, {"partitions", "schedule", "particles"});
  const toml::node* parts = t.get("partitions");
  if (parts == nullptr) r.Fail(key + ".partitions", &n, "missing");
  if (parts->is_string()) {
    step.partitions =
        config::SplitPartitions(r, *parts->value<std::string>(), parts, key + ".partitions");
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
void ValidateStages(const Reader& r, const toml::table& root, const SamplerConfig& c) {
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

}  // namespace

std::vector<PartitionDef> ParsePartitions(std::string_view text, const std::string& source) {
  Reader r(source);
  const toml::table root = ParseText(text, source);
  r.CheckKeys(root, "", {"partition"});
  const toml::node* n = root.get("partition");
  if (n == nullptr) r.Fail("partition", nullptr, "missing ([[partition]] tables)");
  return ReadPartitionTables(r, *n, "partition");
}

// `base = "NAME"` (a built-in strategy) or `base = "FILE.toml"` (relative to `base_dir`): the
// strategy is that one with this file's keys on top. Top-level tables ([motion], [polish],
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

namespace {

// Keys of the older format, before the additions to the thesis got their own sections: refused
// with their new names rather than read or ignored.
void RefuseOldKeys(const Reader& r, const toml::table& root) {
  if (const toml::node* n = root.get("refine"))
    r.Fail("refine", n, "[refine] is now [polish] (same keys); rename the section");
  const toml::node* motion = root.get("motion");
  if (motion == nullptr || !motion->is_table()) return;
  const toml::table& t = *motion->as_table();
  for (const auto& [key, moved] : {std::pair{"velocity_damping", "[prediction] velocity_damping"},
                                   {"wide_fraction", "[mixture] fraction"},
                                   {"wide_sigma_scale", "[mixture] sigma_scale"}})
    if (const toml::node* v = t.get(key))
      r.Fail(std::string("motion.") + key, v,
             std::string("moved: [motion] ") + key + " is now " + moved);
}

// The sampler's keys: partitions, estimate, [motion], [weights], [schedule.*], [[stage]]. Tells
// `r` the partition names, which the sections' tables by name may use.
SamplerConfig ReadSampler(Reader& r, const toml::table& root,
                          const std::filesystem::path& base_dir) {
  const std::string& source = r.source();
  SamplerConfig c;
  const toml::node* pfile = root.get("partitions");
  const toml::node* pinline = root.get("partition");
  if (pfile != nullptr && pinline != nullptr)
    r.Fail("partitions", pfile, "give either a partitions file or [[partition]] tables");
  if (pinline != nullptr) {
    c.partitions = ReadPartitionTables(r, *pinline, "partition");
    c.partitions_source = source;
  } else {
    // "builtin" is the default partitions file, "builtin:NAME" a shipped one, anything else a
    // file beside the strategy or, when there is none of that name, a shipped one: a strategy
    // copied out of data/schedules still finds the partitions it names.
    const std::string given = pfile != nullptr ? r.String(*pfile, "partitions") : "builtin";
    const bool named_builtin = given == "builtin" || given.starts_with("builtin:");
    const std::string name = given == "builtin" ? std::string("partitions.toml")
                             : named_builtin    ? given.substr(8)
                                                : given;
    std::error_code ec;
    const bool beside =
        !named_builtin && !base_dir.empty() &&
        (std::filesystem::exists(base_dir / name, ec) || BuiltinScheduleFile(name).empty());
    if (!beside) {
      const std::string_view builtin = BuiltinScheduleFile(name);
      if (builtin.empty()) {
        std::string shipped;
        for (int i = 0; i < kNumBuiltinScheduleFiles; ++i) {
          const std::string_view f = kBuiltinScheduleFiles[i].name;
          if (f.rfind("partitions", 0) == 0)
            shipped += (shipped.empty() ? "" : ", ") + std::string(f);
        }
        r.Fail("partitions", pfile,
               "no built-in partitions file '" + name + "' (shipped: " + shipped + ")");
      }
      c.partitions_source = "builtin:" + name;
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

  std::vector<std::string> partition_names;
  for (const PartitionDef& d : c.partitions) partition_names.push_back(d.name);
  r.SetPartitionNames(std::move(partition_names));

  if (const toml::node* n = root.get("estimate")) {
    const std::string e = r.String(*n, "estimate");
    if (e == "mean")
      c.estimate = SamplerConfig::Estimate::kMean;
    else if (e == "best")
      c.estimate = SamplerConfig::Estimate::kBest;
    else
      r.Fail("estimate", n, "expected \"mean\" or \"best\"");
  }
  if (const toml::node* n = root.get("motion")) {
    const toml::table& t = r.Table(*n, "motion");
    r.CheckKeys(t, "motion", {"cap_deg", "translation_cap_mm", "sigma_scale"});
    if (const toml::node* v = t.get("cap_deg")) c.cap_deg = r.PositiveNumber(*v, "motion.cap_deg");
    if (const toml::node* v = t.get("translation_cap_mm"))
      c.translation_cap_mm = r.PositiveNumber(*v, "motion.translation_cap_mm");
    if (const toml::node* v = t.get("sigma_scale"))
      c.sigma_scale = r.Factors(*v, "motion.sigma_scale");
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
  return c;
}

}  // namespace

StrategyConfig ParseStrategy(std::string_view text, const std::string& source,
                             const std::filesystem::path& base_dir_in) {
  Reader r(source);
  std::filesystem::path base_dir = base_dir_in;
  toml::table own = ParseText(text, source);
  RefuseOldKeys(r, own);  // before the merge, which loses the lines
  const toml::table root = MergeBase(r, std::move(own), base_dir);
  RefuseOldKeys(r, root);  // a base file of the older format
  r.CheckKeys(root, "",
              {"strategy", "partitions", "partition", "estimate", "budget", "motion", "weights",
               "schedule", "stage", "prediction", "mixture", "polish", "restart", "retry",
               "coarse_layers", "coarse_level"});
  StrategyConfig c;
  c.source = source;
  if (const toml::node* n = root.get("strategy")) c.strategy = r.String(*n, "strategy");
  if (const toml::node* n = root.get("budget")) {
    const std::int64_t b = r.Integer(*n, "budget");
    // The range of `umbra track --budget`: more is an allocation, not a setting.
    if (b < 0 || b > 1000000) r.Fail("budget", n, "expected 0 to 1000000 evaluations per frame");
    c.budget = static_cast<int>(b);
  }

  // The thesis's sampler.
  c.sampler = ReadSampler(r, root, base_dir);
  if (const toml::node* n = root.get("coarse_layers")) {
    const std::int64_t v = r.Integer(*n, "coarse_layers");
    if (v < 0 || v > 1000) r.Fail("coarse_layers", n, "expected 0 to 1000 layers");
    c.sampler.coarse_layers = static_cast<int>(v);
  }
  if (const toml::node* n = root.get("coarse_level")) {
    const std::int64_t v = r.Integer(*n, "coarse_level");
    if (v < 1 || v > 2) r.Fail("coarse_level", n, "expected 1 (half resolution) or 2 (quarter)");
    c.sampler.coarse_level = static_cast<int>(v);
  }

  // The additions, each in its own section.
  if (const toml::node* n = root.get("prediction"))
    c.prediction = ReadPredictionSection(r, config::Section(r, *n, "prediction"));
  if (const toml::node* n = root.get("mixture"))
    c.mixture = ReadMixtureSection(r, config::Section(r, *n, "mixture"));
  if (const toml::node* n = root.get("polish"))
    c.polish = ReadPolishSection(r, config::Section(r, *n, "polish"));
  if (const toml::node* n = root.get("restart"))
    c.restart = ReadRestartSection(r, config::Section(r, *n, "restart"));
  if (const toml::node* n = root.get("retry"))
    c.retry = ReadRetrySection(r, config::Section(r, *n, "retry"));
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

std::string ToToml(const StrategyConfig& c) {
  using config::Format;
  using config::Names;
  using config::Quote;
  const SamplerConfig& sc = c.sampler;
  std::ostringstream o;
  o << "# " << (c.strategy.empty() ? "strategy" : c.strategy) << ", written by umbra from "
    << c.source << "\n";
  o << "strategy = " << Quote(c.strategy) << "\n";
  o << "estimate = " << Quote(sc.estimate == SamplerConfig::Estimate::kMean ? "mean" : "best")
    << "\n";
  o << "budget = " << c.budget << "\n";
  if (sc.coarse_layers != 0) o << "coarse_layers = " << sc.coarse_layers << "\n";
  if (sc.coarse_level != 1) o << "coarse_level = " << sc.coarse_level << "\n";
  o << "\n";
  o << "[motion]\ncap_deg = " << Format(sc.cap_deg)
    << "\ntranslation_cap_mm = " << Format(sc.translation_cap_mm) << "\n";
  if (!sc.sigma_scale.empty()) o << "sigma_scale = " << config::InlineTable(sc.sigma_scale) << "\n";
  o << "\n";
  WritePredictionSection(o, c.prediction);
  WriteMixtureSection(o, c.mixture);
  WritePolishSection(o, c.polish);
  WriteRestartSection(o, c.restart);
  WriteRetrySection(o, c.retry);
  o << "[weights]\n";
  if (sc.merge_weights.kind == WeightFunction::Kind::kPower)
    o << "function = \"power\"\nbeta = " << Format(sc.merge_weights.beta) << "\n\n";
  else
    o << "function = \"ab\"\na = " << Format(sc.merge_weights.a)
      << "\nb = " << Format(sc.merge_weights.b) << "\n\n";
  for (const PartitionDef& p : sc.partitions) {
    o << "[[partition]]\nname = " << Quote(p.name) << "\nparameters = " << Names(p.parameters)
      << "\n";
    if (!p.parts.empty()) o << "parts = " << Names(p.parts) << "\n";
    o << "\n";
  }
  for (const auto& [name, s] : sc.schedules) {
    o << "[schedule." << Quote(name) << "]\n";
    if (s.adaptive)
      o << "adaptive = true\nr = " << Format(s.r)
        << "\nparticles_per_dof = " << Format(s.particles_per_dof)
        << "\nmin_particles = " << s.min_particles << "\n";
    else
      o << "layers = " << s.layers << "\nalpha = " << config::Numbers(s.alpha) << "\n";
    if (s.weight == WeightFunction::Kind::kAB)
      o << "weight = \"ab\"\na = " << Format(s.a) << "\nb = " << Format(s.b) << "\n";
    else if (!s.survival.empty())
      o << "survival = " << config::Numbers(s.survival) << "\n";
    else
      o << "beta = " << config::Numbers(s.beta) << "\n";
    o << "diffusion = " << Quote(std::string(DiffusionName(s.diffusion))) << "\n";
    if (!s.sigma_scale.empty()) o << "sigma_scale = " << config::InlineTable(s.sigma_scale) << "\n";
    o << "\n";
  }
  for (const StageDef& st : sc.stages) {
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
