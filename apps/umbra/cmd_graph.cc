// umbra graph build --out G.umg INPUT... [--labels L.csv...]
// umbra graph grow G.umg INPUT... [--labels L.csv...] [--graph H.umg] [--out G2.umg]
// umbra graph info G.umg
// Motion graphs of thesis 6.1.1 (docs/motion-graph.md).
#include <chrono>
#include <filesystem>
#include <iostream>

#include "cli.h"
#include "umbra/learn/motion_graph.h"
#include "umbra/learn/training.h"
#include "umbra/util/error.h"
#include "umbra/util/output_path.h"

namespace umbra::cli {
namespace {

namespace fs = std::filesystem;

struct GraphArgs {
  std::vector<std::string> inputs;
  std::vector<std::string> labels;
  std::string graph, other, out, cache;
  double fps = 25;
  std::string set = "tracking";
  int snippet_length = learn::kDefaultSnippetLength;
  double min_step_mm = learn::kMinPoseStepMm;
  double eps_sn_mm = 50;
  int eps_tn = 25;
  int threads = 0;
};

void AddInputOptions(CLI::App* cmd, GraphArgs& a, bool settings) {
  cmd->add_option("INPUT", a.inputs,
                  "Training motion: umbra motion files (.json, e.g. a tracking run's "
                  "motion.json), BVH files (retargeted), builtin:NAME, or folders of labelled "
                  "BVH clips with a labels.csv clip table (docs/activities.md)");
  cmd->add_option("--labels", a.labels,
                  "Labels file per INPUT file, in order (range or frame labels; for BVH files in "
                  "the file's own frame numbers); folders bring their own")
      ->delimiter(',');
  cmd->add_option("--fps", a.fps, "Frame rate BVH files are retargeted at")
      ->capture_default_str()
      ->check(InRange(0, 1000));
  cmd->add_option("--cache", a.cache,
                  "Folder keeping retargeted BVH files for later runs (retargeting takes ~0.1 s "
                  "a frame)");
  cmd->add_option("--threads", a.threads, "Clips retargeted in parallel (default: all cores)")
      ->check(IntInRange(0, 1024));
  if (!settings) return;
  cmd->add_option("--set", a.set, "Parameter set of the vertex poses")->capture_default_str();
  cmd->add_option("--snippet-length", a.snippet_length, "Poses per motion snippet (s)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--min-step", a.min_step_mm,
                  "Poses that moved less (mean joint distance, mm) are dropped")
      ->capture_default_str()
      ->check(NonNegative());
  cmd->add_option("--eps-sn", a.eps_sn_mm, "Spatial neighbourhood eps_sn, mm (Eq. 6.6)")
      ->capture_default_str()
      ->check(NonNegative());
  cmd->add_option("--eps-tn", a.eps_tn, "Temporal neighbourhood eps_tn, vertices (Eq. 6.7)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
}

// Loads every input with its labels.
std::vector<learn::LabelledMotion> LoadInputs(const GraphArgs& a, bool quiet) {
  if (!a.labels.empty() && a.labels.size() > a.inputs.size())
    throw InputError("--labels", "",
                     std::to_string(a.labels.size()) + " labels files for " +
                         std::to_string(a.inputs.size()) + " inputs");
  learn::TrainingOptions o;
  o.fps = a.fps > 0 ? a.fps : 25;
  o.set = a.set;
  o.cache = a.cache;
  o.threads = a.threads;
  o.progress = [quiet](const std::string& clip) {
    if (!quiet) std::fprintf(stderr, "retargeting %s\n", clip.c_str());
  };
  std::vector<learn::LabelledMotion> out;
  for (size_t i = 0; i < a.inputs.size(); ++i) {
    const std::string& in = a.inputs[i];
    const std::string labels = i < a.labels.size() ? a.labels[i] : "";
    if (fs::is_directory(in)) {
      if (!labels.empty())
        throw InputError("--labels", "", "folder " + in + " brings its own labels.csv");
      auto clips = learn::LoadLabelledFolder(in, o);
      for (auto& c : clips) out.push_back(std::move(c));
    } else {
      if (!in.starts_with("builtin:") && !fs::exists(in))
        throw InputError(in, "", "no such file or folder");
      out.push_back(learn::LoadClip(in, labels, o));
    }
  }
  return out;
}

nlohmann::json Describe(const learn::MotionGraph& g, const std::string& path) {
  nlohmann::json j;
  j["graph"] = path;
  j["vertices"] = g.size();
  j["successor_edges"] = g.num_successor_edges();
  j["neighbour_edges"] = g.num_neighbour_edges();
  j["parameter_set"] = g.settings().set;
  j["snippet_length"] = g.settings().snippet_length;
  j["eps_sn_mm"] = g.settings().eps_sn_mm;
  j["eps_tn"] = g.settings().eps_tn;
  j["min_step_mm"] = g.settings().min_step_mm;
  j["sequences"] = nlohmann::json::array();
  std::vector<int> per_sequence(g.sequences().size(), 0);
  for (int v = 0; v < g.size(); ++v) ++per_sequence[g.vertex(v).sequence];
  for (size_t s = 0; s < g.sequences().size(); ++s)
    j["sequences"].push_back({{"name", g.sequences()[s].name},
                              {"fps", g.sequences()[s].fps},
                              {"frames", g.sequences()[s].frames},
                              {"vertices", per_sequence[s]}});
  j["label_tracks"] = nlohmann::json::array();
  for (size_t t = 0; t < g.tracks().size(); ++t) {
    nlohmann::json classes = nlohmann::json::object();
    std::vector<int> count(g.tracks()[t].classes.size(), 0);
    int unlabelled = 0;
    for (int v = 0; v < g.size(); ++v) {
      const int c = g.label(v, static_cast<int>(t));
      c < 0 ? ++unlabelled : ++count[c];
    }
    for (size_t c = 0; c < count.size(); ++c) classes[g.tracks()[t].classes[c]] = count[c];
    j["label_tracks"].push_back(
        {{"name", g.tracks()[t].name}, {"vertices", classes}, {"unlabelled", unlabelled}});
  }
  return j;
}

void PrintDescription(const nlohmann::json& j) {
  std::cout << j["graph"].get<std::string>() << ": " << j["vertices"] << " vertices, "
            << j["successor_edges"] << " successor edges, " << j["neighbour_edges"]
            << " common temporal neighbour links\n"
            << "set " << j["parameter_set"].get<std::string>() << ", snippets of "
            << j["snippet_length"] << " poses, eps_sn " << j["eps_sn_mm"] << " mm, eps_tn "
            << j["eps_tn"] << ", poses moving less than " << j["min_step_mm"] << " mm dropped\n";
  std::cout << j["sequences"].size() << " sequences:\n";
  for (const auto& s : j["sequences"])
    std::cout << "  " << s["name"].get<std::string>() << ": " << s["frames"] << " frames at "
              << s["fps"] << " fps, " << s["vertices"] << " vertices\n";
  for (const auto& t : j["label_tracks"]) {
    std::cout << "label track " << t["name"].get<std::string>() << ":";
    for (const auto& [name, count] : t["vertices"].items())
      std::cout << " " << name << " " << count;
    std::cout << " (unlabelled " << t["unlabelled"] << ")\n";
  }
}

int Grow(learn::MotionGraph& g, const GraphArgs& a, const std::string& out, GlobalOptions& global) {
  const auto start = std::chrono::steady_clock::now();
  const auto clips = LoadInputs(a, global.quiet || global.json);
  int added = 0, links = 0;
  for (const auto& c : clips) {
    const learn::GrowResult r = learn::AddClip(g, c);
    added += r.vertices;
    links += r.neighbour_edges;
  }
  if (!a.other.empty()) {
    const learn::MotionGraph other = learn::MotionGraph::Load(a.other);
    if (other.settings().set != g.settings().set ||
        other.settings().snippet_length != g.settings().snippet_length)
      throw InputError(a.other, "", "its parameter set or snippet length differs from the graph's");
    added += g.Merge(other);
  }
  g.Save(out);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j = Describe(g, out);
  j["added_vertices"] = added;
  j["added_neighbour_links"] = links;
  j["seconds"] = seconds;
  if (global.json) {
    PrintJson(j);
  } else if (!global.quiet) {
    std::cout << "added " << added << " vertices from " << clips.size() << " motions\n";
    PrintDescription(j);
  }
  return 0;
}

}  // namespace

Runner AddGraphCommands(CLI::App& app, GlobalOptions& global) {
  CLI::App* graph = app.add_subcommand(
      "graph",
      "Motion graphs (spatio-temporal neighbourhood graphs, thesis 6.1.1): build, grow, "
      "info");
  graph->require_subcommand(1);

  auto build_args = std::make_shared<GraphArgs>();
  CLI::App* build = graph->add_subcommand("build", "Build a motion graph from training motion");
  AddInputOptions(build, *build_args, true);
  build->add_option("--out", build_args->out, "Graph file to write (.umg)")->required();
  build->add_flag("--json", global.json, "Print a JSON summary");
  build->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  auto grow_args = std::make_shared<GraphArgs>();
  CLI::App* grow =
      graph->add_subcommand("grow", "Add training motion (or another graph) to a motion graph");
  grow->add_option("GRAPH", grow_args->graph, "Graph file")->required();
  AddInputOptions(grow, *grow_args, false);
  grow->add_option("--graph", grow_args->other, "Another graph to merge in (same settings)");
  grow->add_option("--out", grow_args->out, "Graph file to write (default: GRAPH itself)");
  grow->add_flag("--json", global.json, "Print a JSON summary");
  grow->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  auto info_args = std::make_shared<GraphArgs>();
  CLI::App* info = graph->add_subcommand("info", "Describe a motion graph");
  info->add_option("GRAPH", info_args->graph, "Graph file")->required();
  info->add_flag("--json", global.json, "Print a JSON document");
  info->add_flag("--quiet,-q", global.quiet, "Print nothing but errors");

  return [=, &global]() -> int {
    if (build->parsed()) {
      if (build_args->inputs.empty()) throw InputError("INPUT", "", "expected training motion");
      for (const std::string& input : build_args->inputs)
        CheckOutputNotInput("--out", build_args->out, "INPUT", input);
      for (const std::string& labels : build_args->labels)
        CheckOutputNotInput("--out", build_args->out, "--labels", labels);
      learn::GraphSettings s;
      s.set = build_args->set;
      s.snippet_length = build_args->snippet_length;
      s.min_step_mm = build_args->min_step_mm;
      s.eps_sn_mm = build_args->eps_sn_mm;
      s.eps_tn = build_args->eps_tn;
      body::ParameterSet::Get(s.set, "--set");  // refuses unknown names
      learn::MotionGraph g(s);
      return Grow(g, *build_args, build_args->out, global);
    }
    if (grow->parsed()) {
      if (grow_args->inputs.empty() && grow_args->other.empty())
        throw InputError("INPUT", "", "expected training motion or --graph");
      const std::string out = grow_args->out.empty() ? grow_args->graph : grow_args->out;
      for (const std::string& input : grow_args->inputs)
        CheckOutputNotInput(grow_args->out.empty() ? "GRAPH" : "--out", out, "INPUT", input);
      for (const std::string& labels : grow_args->labels)
        CheckOutputNotInput(grow_args->out.empty() ? "GRAPH" : "--out", out, "--labels", labels);
      CheckOutputNotInput(grow_args->out.empty() ? "GRAPH" : "--out", out, "--graph",
                          grow_args->other);
      learn::MotionGraph g = learn::MotionGraph::Load(grow_args->graph);
      grow_args->set = g.settings().set;
      return Grow(g, *grow_args, grow_args->out.empty() ? grow_args->graph : grow_args->out,
                  global);
    }
    if (info->parsed()) {
      const learn::MotionGraph g = learn::MotionGraph::Load(info_args->graph);
      const auto j = Describe(g, info_args->graph);
      if (global.json)
        PrintJson(j);
      else if (!global.quiet)
        PrintDescription(j);
      return 0;
    }
    return -1;
  };
}

}  // namespace umbra::cli
