#include "umbra/learn/motion_graph.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::learn {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

constexpr char kMagic[8] = {'U', 'M', 'B', 'R', 'A', 'M', 'G', '\n'};
constexpr int kVersion = 1;
constexpr char kFormat[] = "umbra-motion-graph";
constexpr char kEndMagic[8] = {'U', 'M', 'G', 'E', 'N', 'D', '\n', '\0'};

void AddUnique(std::vector<int>& list, int v) {
  if (std::find(list.begin(), list.end(), v) == list.end()) list.push_back(v);
}

}  // namespace

int LabelTrack::Find(const std::string& label) const {
  for (size_t i = 0; i < classes.size(); ++i)
    if (classes[i] == label) return static_cast<int>(i);
  return -1;
}

MotionGraph::MotionGraph(const GraphSettings& settings)
    : settings_(settings),
      set_(&body::ParameterSet::Get(settings.set, "graph parameter set")),
      snippet_size_(SnippetSize(settings.snippet_length)),
      index_(SnippetSize(settings.snippet_length)) {
  UMBRA_CHECK(settings.snippet_length >= 1, "snippet length must be positive");
}

int MotionGraph::FindTrack(const std::string& name) const {
  for (size_t i = 0; i < tracks_.size(); ++i)
    if (tracks_[i].name == name) return static_cast<int>(i);
  return -1;
}

int MotionGraph::AddSequence(const GraphSequence& sequence) {
  sequences_.push_back(sequence);
  return static_cast<int>(sequences_.size()) - 1;
}

int MotionGraph::AddTrack(const std::string& name) {
  const int found = FindTrack(name);
  if (found >= 0) return found;
  tracks_.push_back({name, {}});
  labels_.emplace_back(vertices_.size(), std::int16_t{-1});
  return static_cast<int>(tracks_.size()) - 1;
}

int MotionGraph::AddClass(int track, const std::string& label) {
  const int found = tracks_[track].Find(label);
  if (found >= 0) return found;
  UMBRA_CHECK(tracks_[track].classes.size() < 32767, "too many classes in a label track");
  tracks_[track].classes.push_back(label);
  return static_cast<int>(tracks_[track].classes.size()) - 1;
}

int MotionGraph::AddVertex(const GraphVertex& vertex, const Eigen::VectorXd& pose,
                           const float* snippet, int predecessor, const std::vector<int>& labels) {
  UMBRA_CHECK(pose.size() == set_->size(), "vertex pose of the wrong parameter set");
  UMBRA_CHECK(vertex.sequence >= 0 && vertex.sequence < static_cast<int>(sequences_.size()),
              "vertex of an unknown sequence");
  UMBRA_CHECK(labels.empty() || labels.size() == tracks_.size(), "one label per track");
  const int v = size();
  vertices_.push_back(vertex);
  poses_.push_back(pose);
  snippets_.insert(snippets_.end(), snippet, snippet + snippet_size_);
  successors_.emplace_back();
  neighbours_.emplace_back();
  for (size_t t = 0; t < tracks_.size(); ++t)
    labels_[t].push_back(static_cast<std::int16_t>(labels.empty() ? -1 : labels[t]));
  index_.Append(snippets_.data(), size());
  if (predecessor >= 0) AddSuccessorEdge(predecessor, v);
  return v;
}

void MotionGraph::AddSuccessorEdge(int from, int to) {
  UMBRA_CHECK(from >= 0 && from < size() && to >= 0 && to < size(), "edge to a missing vertex");
  auto& list = successors_[from];
  if (std::find(list.begin(), list.end(), to) != list.end()) return;
  list.push_back(to);
  ++successor_edges_;
}

std::vector<Neighbour> MotionGraph::Near(const float* snippet, double radius) const {
  return index_.Radius(snippets_.data(), snippet, radius);
}

int MotionGraph::LinkTemporalNeighbours(int v) {
  const GraphVertex& me = vertices_[v];
  const std::vector<Neighbour> near = Near(snippet(v), settings_.eps_sn_mm);  // Eq. 6.6
  auto temporal = [&](const GraphVertex& a, const GraphVertex& b) {           // Eq. 6.7
    return a.sequence == b.sequence && std::abs(a.step - b.step) <= settings_.eps_tn;
  };
  int added = 0;
  for (const Neighbour& k : near) {
    const GraphVertex& other = vertices_[k.index];
    if (temporal(me, other)) continue;  // Eq. 6.9
    // Eq. 6.10: k is the closest to v within its own temporal neighbourhood. Vertices outside
    // the spatial neighbourhood are farther than eps_sn >= dist(v, k), so only `near` matters.
    bool closest = true;
    for (const Neighbour& l : near)
      if (l.index != k.index && temporal(vertices_[l.index], other) && l.distance < k.distance) {
        closest = false;
        break;
      }
    if (!closest) continue;
    auto& mine = neighbours_[v];
    if (std::find(mine.begin(), mine.end(), k.index) != mine.end()) continue;
    mine.push_back(k.index);
    AddUnique(neighbours_[k.index], v);
    ++neighbour_edges_;
    ++added;
  }
  return added;
}

int MotionGraph::Merge(const MotionGraph& other) {
  UMBRA_CHECK(other.settings_.set == settings_.set &&
                  other.settings_.snippet_length == settings_.snippet_length,
              "merging graphs of different settings");
  const int offset = size();
  const int sequence_offset = static_cast<int>(sequences_.size());
  for (const auto& s : other.sequences_) AddSequence(s);
  // Tracks and classes by name.
  std::vector<int> track_map(other.tracks_.size());
  std::vector<std::vector<int>> class_map(other.tracks_.size());
  for (size_t t = 0; t < other.tracks_.size(); ++t) {
    track_map[t] = AddTrack(other.tracks_[t].name);
    for (const auto& c : other.tracks_[t].classes)
      class_map[t].push_back(AddClass(track_map[t], c));
  }
  for (int v = 0; v < other.size(); ++v) {
    GraphVertex vertex = other.vertices_[v];
    vertex.sequence += sequence_offset;
    std::vector<int> labels(tracks_.size(), -1);
    for (size_t t = 0; t < other.tracks_.size(); ++t) {
      const int l = other.labels_[t][v];
      if (l >= 0) labels[track_map[t]] = class_map[t][l];
    }
    AddVertex(vertex, other.poses_[v], other.snippet(v), -1, labels);
  }
  for (int v = 0; v < other.size(); ++v)
    for (int s : other.successors_[v]) AddSuccessorEdge(offset + v, offset + s);
  for (int v = 0; v < other.size(); ++v)
    for (int n : other.neighbours_[v])
      if (n > v) {
        AddUnique(neighbours_[offset + v], offset + n);
        AddUnique(neighbours_[offset + n], offset + v);
        ++neighbour_edges_;
      }
  for (int v = offset; v < size(); ++v) LinkTemporalNeighbours(v);
  return other.size();
}

// --- Files.

void MotionGraph::Save(const fs::path& path) const {
  Json h;
  h["format"] = kFormat;
  h["version"] = kVersion;
  h["parameter_set"] = settings_.set;
  h["parameters"] = Json::array();
  for (const auto& p : set_->parameters()) h["parameters"].push_back(p.name);
  h["snippet_length"] = settings_.snippet_length;
  h["min_step_mm"] = settings_.min_step_mm;
  h["eps_sn_mm"] = settings_.eps_sn_mm;
  h["eps_tn"] = settings_.eps_tn;
  h["reference_body"] = "mean-male";
  h["vertices"] = size();
  h["successor_edges"] = successor_edges_;
  h["neighbour_edges"] = neighbour_edges_;
  h["sequences"] = Json::array();
  for (const auto& s : sequences_)
    h["sequences"].push_back(
        {{"name", s.name}, {"fps", s.fps}, {"first_frame", s.first_frame}, {"frames", s.frames}});
  h["label_tracks"] = Json::array();
  for (const auto& t : tracks_)
    h["label_tracks"].push_back({{"name", t.name}, {"classes", t.classes}});
  const std::string header = h.dump(1);

  std::string out(kMagic, 8);
  auto put = [&](const void* data, size_t n) { out.append(static_cast<const char*>(data), n); };
  const std::uint32_t version = kVersion;
  const std::uint64_t header_size = header.size();
  put(&version, 4);
  put(&header_size, 8);
  out += header;
  for (const auto& v : vertices_) {
    const std::int32_t row[3] = {v.sequence, v.frame, v.step};
    put(row, sizeof row);
  }
  for (const auto& p : poses_) put(p.data(), sizeof(double) * p.size());
  put(snippets_.data(), sizeof(float) * snippets_.size());
  for (const auto& track : labels_) put(track.data(), sizeof(std::int16_t) * track.size());
  for (int v = 0; v < size(); ++v)
    for (int s : successors_[v]) {
      const std::int32_t e[2] = {v, s};
      put(e, sizeof e);
    }
  for (int v = 0; v < size(); ++v)
    for (int n : neighbours_[v])
      if (n > v) {
        const std::int32_t e[2] = {v, n};
        put(e, sizeof e);
      }
  put(kEndMagic, 8);

  WriteFileAtomically(path, out);
}

MotionGraph MotionGraph::Load(const fs::path& path) {
  const std::string file = path.string();
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(file, "", "cannot open the motion graph");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string bytes = ss.str();
  size_t pos = 0;
  auto need = [&](size_t n, const std::string& what) {
    if (bytes.size() - pos < n)
      throw InputError(file, "byte " + std::to_string(pos),
                       "truncated motion graph: expected " + what);
  };
  auto get = [&](void* data, size_t n, const std::string& what) {
    need(n, what);
    if (n == 0) return;  // data may be an empty vector's null pointer, which memcpy must not get
    std::memcpy(data, bytes.data() + pos, n);
    pos += n;
  };
  if (bytes.size() < 8 || bytes.compare(0, 8, kMagic, 8) != 0)
    throw InputError(file, "byte 0", "not an umbra motion graph (expected the magic UMBRAMG)");
  pos = 8;
  std::uint32_t version = 0;
  std::uint64_t header_size = 0;
  get(&version, 4, "the version");
  if (version != kVersion)
    throw InputError(file, "byte 8",
                     "motion graph version " + std::to_string(version) + "; this umbra reads " +
                         std::to_string(kVersion));
  get(&header_size, 8, "the header size");
  need(header_size, "the JSON header of " + std::to_string(header_size) + " bytes");
  Json h;
  try {
    h = Json::parse(bytes.substr(pos, header_size));
  } catch (const Json::exception& e) {
    throw InputError(file, "header", std::string("invalid JSON: ") + e.what());
  }
  pos += header_size;
  auto key = [&](const char* name) -> const Json& {
    if (!h.contains(name)) throw InputError(file, std::string("header key ") + name, "missing");
    return h[name];
  };
  GraphSettings settings;
  int vertices = 0, successor_edges = 0, neighbour_edges = 0;
  try {
    if (key("format").get<std::string>() != kFormat)
      throw InputError(file, "header key format", std::string("expected \"") + kFormat + "\"");
    settings.set = key("parameter_set").get<std::string>();
    settings.snippet_length = key("snippet_length").get<int>();
    settings.min_step_mm = key("min_step_mm").get<double>();
    settings.eps_sn_mm = key("eps_sn_mm").get<double>();
    settings.eps_tn = key("eps_tn").get<int>();
    vertices = key("vertices").get<int>();
    successor_edges = key("successor_edges").get<int>();
    neighbour_edges = key("neighbour_edges").get<int>();
  } catch (const Json::exception& e) {
    throw InputError(file, "header", std::string("wrong type: ") + e.what());
  }
  {
    const auto names = body::ParameterSet::Names();
    if (std::find(names.begin(), names.end(), settings.set) == names.end())
      throw InputError(file, "header key parameter_set", "unknown parameter set " + settings.set);
  }
  if (settings.snippet_length < 1 || settings.snippet_length > 1000)
    throw InputError(file, "header key snippet_length", "expected 1..1000");
  if (vertices < 0 || successor_edges < 0 || neighbour_edges < 0)
    throw InputError(file, "header key vertices", "expected counts >= 0");
  MotionGraph g(settings);
  const auto& params = key("parameters");
  if (!params.is_array() || static_cast<int>(params.size()) != g.set_->size())
    throw InputError(
        file, "header key parameters",
        "expected the " + std::to_string(g.set_->size()) + " parameters of set " + settings.set);
  for (int i = 0; i < g.set_->size(); ++i)
    if (params[i] != g.set_->parameter(i).name)
      throw InputError(file, "header key parameters[" + std::to_string(i) + "]",
                       "expected " + g.set_->parameter(i).name);
  try {
    for (const auto& s : key("sequences"))
      g.AddSequence({s.at("name").get<std::string>(), s.at("fps").get<double>(),
                     s.at("first_frame").get<int>(), s.at("frames").get<int>()});
    for (const auto& t : key("label_tracks")) {
      const int track = g.AddTrack(t.at("name").get<std::string>());
      for (const auto& c : t.at("classes")) g.AddClass(track, c.get<std::string>());
    }
  } catch (const Json::exception& e) {
    throw InputError(file, "header key sequences / label_tracks", e.what());
  }

  // Blocks.
  const int dim = g.set_->size();
  std::vector<std::int32_t> rows(3 * size_t(vertices));
  get(rows.data(), sizeof(std::int32_t) * rows.size(), "the vertex table");
  std::vector<double> poses(size_t(dim) * vertices);
  get(poses.data(), sizeof(double) * poses.size(), "the vertex poses");
  std::vector<float> snippets(size_t(g.snippet_size_) * vertices);
  get(snippets.data(), sizeof(float) * snippets.size(), "the snippets");
  std::vector<std::vector<std::int16_t>> labels(g.tracks_.size(),
                                                std::vector<std::int16_t>(vertices));
  for (auto& track : labels)
    get(track.data(), sizeof(std::int16_t) * track.size(), "the vertex labels");
  const int sequences = static_cast<int>(g.sequences_.size());
  for (int v = 0; v < vertices; ++v) {
    const int s = rows[3 * v];
    if (s < 0 || s >= sequences)
      throw InputError(file, "vertex " + std::to_string(v),
                       "sequence " + std::to_string(s) + " does not exist");
    for (size_t t = 0; t < labels.size(); ++t)
      if (labels[t][v] < -1 || labels[t][v] >= static_cast<int>(g.tracks_[t].classes.size()))
        throw InputError(
            file, "vertex " + std::to_string(v),
            "label " + std::to_string(labels[t][v]) + " outside track " + g.tracks_[t].name);
  }
  // Vertices are added in bulk, the index built once.
  g.vertices_.resize(vertices);
  g.poses_.resize(vertices);
  g.successors_.assign(vertices, {});
  g.neighbours_.assign(vertices, {});
  for (int v = 0; v < vertices; ++v) {
    g.vertices_[v] = {rows[3 * v], rows[3 * v + 1], rows[3 * v + 2]};
    g.poses_[v] = Eigen::Map<const Eigen::VectorXd>(poses.data() + size_t(dim) * v, dim);
  }
  g.snippets_ = std::move(snippets);
  g.labels_ = std::move(labels);
  auto read_edges = [&](int count, const std::string& what, auto&& add) {
    for (int e = 0; e < count; ++e) {
      std::int32_t pair[2];
      get(pair, sizeof pair, what);
      if (pair[0] < 0 || pair[0] >= vertices || pair[1] < 0 || pair[1] >= vertices)
        throw InputError(file, what + " " + std::to_string(e),
                         "edge " + std::to_string(pair[0]) + " -> " + std::to_string(pair[1]) +
                             " to a missing vertex");
      add(pair[0], pair[1]);
    }
  };
  read_edges(successor_edges, "successor edge", [&](int a, int b) { g.AddSuccessorEdge(a, b); });
  read_edges(neighbour_edges, "neighbour edge", [&](int a, int b) {
    AddUnique(g.neighbours_[a], b);
    AddUnique(g.neighbours_[b], a);
    ++g.neighbour_edges_;
  });
  need(8, "the end marker");
  if (bytes.compare(pos, 8, kEndMagic, 8) != 0 || pos + 8 != bytes.size())
    throw InputError(file, "byte " + std::to_string(pos),
                     "expected the end marker UMGEND after the edges");
  g.index_.Rebuild(g.snippets_.data(), vertices);
  return g;
}

// --- Growing from motion.

GrowResult AddMotion(MotionGraph& graph, const io::Motion& motion, const std::string& name,
                     const SequenceLabels* labels) {
  const GraphSettings& s = graph.settings();
  GrowResult r;
  r.sequence = graph.AddSequence({name, motion.fps, motion.first_frame, motion.num_frames()});
  std::vector<int> track_of;  // graph track per labels track
  if (labels) {
    for (size_t t = 0; t < labels->tracks.size(); ++t) {
      UMBRA_CHECK(static_cast<int>(labels->labels[t].size()) == motion.num_frames(),
                  "one label per frame");
      track_of.push_back(graph.AddTrack(labels->tracks[t]));
    }
  }
  const JointComputer joints(graph.set());
  MotionHistory history(s.snippet_length, s.min_step_mm);
  int previous = -1, step = -1;
  const int first = graph.size();
  for (int f = 0; f < motion.num_frames(); ++f) {
    const Eigen::VectorXd pose = motion.set->ConvertTo(motion.poses[f], graph.set());
    if (!history.Add(joints.Compute(pose))) {
      ++r.dropped_poses;
      continue;
    }
    ++step;
    if (!history.full()) continue;
    std::vector<int> vertex_labels;
    if (labels) {
      vertex_labels.assign(graph.tracks().size(), -1);
      for (size_t t = 0; t < labels->tracks.size(); ++t) {
        const std::string& l = labels->labels[t][f];
        if (!l.empty()) vertex_labels[track_of[t]] = graph.AddClass(track_of[t], l);
      }
    }
    const std::vector<float> snippet = history.Snippet();
    previous = graph.AddVertex({r.sequence, motion.first_frame + f, step}, pose, snippet.data(),
                               previous, vertex_labels);
    ++r.vertices;
  }
  for (int v = first; v < graph.size(); ++v) r.neighbour_edges += graph.LinkTemporalNeighbours(v);
  return r;
}

}  // namespace umbra::learn
