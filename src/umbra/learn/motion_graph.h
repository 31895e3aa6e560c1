// Spatio-temporal neighbourhood graphs (thesis 6.1.1): one vertex per motion snippet, directed
// successor edges along the recorded (or tracked) sequences, and undirected links between
// common temporal neighbours (Eq. 6.6-6.10). Vertices may carry activity labels, one per label
// track (6.1.3), and are found by snippet through an exact spatial index (snippet_index.h).
//
// File format: docs/motion-graph.md (a versioned binary file with a JSON header).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "umbra/body/pose.h"
#include "umbra/io/motion_file.h"
#include "umbra/learn/snippet.h"
#include "umbra/learn/snippet_index.h"

namespace umbra::learn {

struct GraphSettings {
  std::string set = "tracking";  // parameter set of the vertex poses
  int snippet_length = kDefaultSnippetLength;
  double min_step_mm = kMinPoseStepMm;
  double eps_sn_mm = 50.0;  // spatial neighbourhood, Eq. 6.6
  int eps_tn = 25;          // temporal neighbourhood, Eq. 6.7, in vertices of a sequence
};

// A sequence the graph was grown from: a training motion or a tracking run.
struct GraphSequence {
  std::string name;
  double fps = 25.0;
  int first_frame = 0;
  int frames = 0;
};

// One label track (e.g. "left_hand", "right_hand", "trunk") and its class names.
struct LabelTrack {
  std::string name;
  std::vector<std::string> classes;
  int Find(const std::string& label) const;  // -1 when absent
};

struct GraphVertex {
  int sequence = 0;
  int frame = 0;  // frame number of the snippet's newest pose in its sequence
  int step = 0;   // index among the kept poses of the sequence (the time of Eq. 6.7)
};

class MotionGraph {
 public:
  explicit MotionGraph(const GraphSettings& settings = {});

  const GraphSettings& settings() const { return settings_; }
  const body::ParameterSet& set() const { return *set_; }
  int size() const { return static_cast<int>(vertices_.size()); }
  bool empty() const { return vertices_.empty(); }
  int snippet_size() const { return snippet_size_; }

  const GraphVertex& vertex(int v) const { return vertices_[v]; }
  const float* snippet(int v) const { return snippets_.data() + size_t(v) * snippet_size_; }
  const Eigen::VectorXd& pose(int v) const { return poses_[v]; }
  const std::vector<int>& successors(int v) const { return successors_[v]; }
  // Common temporal neighbours (Eq. 6.8-6.10), both directions.
  const std::vector<int>& neighbours(int v) const { return neighbours_[v]; }
  int num_successor_edges() const { return successor_edges_; }
  int num_neighbour_edges() const { return neighbour_edges_; }

  const std::vector<GraphSequence>& sequences() const { return sequences_; }
  GraphSequence& sequence(int s) { return sequences_[s]; }
  const std::vector<LabelTrack>& tracks() const { return tracks_; }
  int FindTrack(const std::string& name) const;
  // The class index of vertex v in `track`, -1 when unlabelled.
  int label(int v, int track) const { return labels_[track][v]; }
  bool has_labels() const { return !tracks_.empty(); }

  // --- Building.
  int AddSequence(const GraphSequence& sequence);
  // Adds a track (or finds it) and a class in it; returns the index.
  int AddTrack(const std::string& name);
  int AddClass(int track, const std::string& label);
  // Appends a vertex (pose in set(), snippet of snippet_size() floats, labels per track or
  // empty). `predecessor` >= 0 gets a successor edge to it. Common temporal neighbours are not
  // linked: see LinkTemporalNeighbours.
  int AddVertex(const GraphVertex& vertex, const Eigen::VectorXd& pose, const float* snippet,
                int predecessor, const std::vector<int>& labels = {});
  void AddSuccessorEdge(int from, int to);
  // Links v with every common temporal neighbour among the present vertices: vertices within
  // eps_sn (Eq. 6.8), not within eps_tn steps of v in the same sequence (Eq. 6.9), and closest to
  // v among their own temporal neighbourhood (Eq. 6.10). Returns the edges added.
  int LinkTemporalNeighbours(int v);
  // Appends the vertices, sequences and labels of `other` (same settings) and links their
  // common temporal neighbours. Returns the number of vertices added.
  int Merge(const MotionGraph& other);

  // --- Queries.
  // Vertices whose snippet lies within `radius` mm of `snippet` (Eq. 6.5), sorted by index.
  std::vector<Neighbour> Near(const float* snippet, double radius) const;
  const SnippetIndex& index() const { return index_; }

  // --- Files (docs/motion-graph.md). Load throws InputError naming the file and the part that
  // is wrong (magic, version, header key, a truncated block, an edge to a missing vertex).
  void Save(const std::filesystem::path& path) const;
  static MotionGraph Load(const std::filesystem::path& path);

 private:
  GraphSettings settings_;
  const body::ParameterSet* set_;
  int snippet_size_;
  std::vector<GraphVertex> vertices_;
  std::vector<Eigen::VectorXd> poses_;
  std::vector<float> snippets_;
  std::vector<std::vector<int>> successors_;
  std::vector<std::vector<int>> neighbours_;
  int successor_edges_ = 0;
  int neighbour_edges_ = 0;
  std::vector<GraphSequence> sequences_;
  std::vector<LabelTrack> tracks_;
  std::vector<std::vector<std::int16_t>> labels_;  // [track][vertex]
  SnippetIndex index_;
};

// Per-frame labels of a training sequence (labels.h) as the graph sees them: for each track
// name, the label of every frame of the motion ("" = not labelled).
struct SequenceLabels {
  std::vector<std::string> tracks;
  std::vector<std::vector<std::string>> labels;  // [track][frame - first_frame]
};

struct GrowResult {
  int sequence = -1;
  int vertices = 0;         // added
  int dropped_poses = 0;    // frames that moved less than min_step_mm
  int neighbour_edges = 0;  // common temporal neighbour links added
};

// Adds a motion as a new sequence (6.1.1): poses that moved less than min_step_mm are dropped,
// a vertex is created for every kept pose once `snippet_length` poses are available, each linked
// to its predecessor, and finally the new vertices' common temporal neighbours are linked.
// `labels` (optional) gives each frame's labels by track.
GrowResult AddMotion(MotionGraph& graph, const io::Motion& motion, const std::string& name,
                     const SequenceLabels* labels = nullptr);

}  // namespace umbra::learn
