// Exact radius queries over motion snippets under the distance of Eq. 6.5.
//
// The thesis searched its graph by brute force (13,440 vertices in 70 ms, 6.2.2) and pointed to
// approximate nearest-neighbour methods for larger graphs. A k-d tree over the snippet
// coordinates themselves cannot prune for this distance: it is a mean over 196 joints, so one
// coordinate may differ by up to 196 * eps between snippets that are eps apart. The distance is
// a metric, though, so the triangle inequality gives for any pivot snippet p
//     |dist(q, p) - dist(x, p)| <= dist(q, x).
// Every snippet is therefore embedded as its distances to k pivots (chosen farthest-first from
// the data); all snippets within `radius` of a query lie in the box of half-width `radius`
// around the query's embedding. A nanoflann k-d tree over the embeddings finds that box, and
// the exact distance (stopped early once above the radius) decides. The result equals the
// brute-force one.
//
// Snippets are appended as the graph grows. The tree covers a prefix of them; the rest (the
// tail) is scanned with the same box test, and the tree (with new pivots) is rebuilt once the
// tail exceeds a quarter of the indexed part, which keeps appends amortised O(log n).
//
// Queries are serialised by a mutex (the box half-width lives in the tree's distance functor).
#pragma once

#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace umbra::learn {

struct Neighbour {
  int index;
  double distance;  // Eq. 6.5, mm
};

class SnippetIndex {
 public:
  static constexpr int kDefaultPivots = 16;

  explicit SnippetIndex(int snippet_size, int pivots = kDefaultPivots);
  ~SnippetIndex();
  SnippetIndex(const SnippetIndex& other);
  SnippetIndex& operator=(const SnippetIndex& other);
  SnippetIndex(SnippetIndex&&) noexcept;
  SnippetIndex& operator=(SnippetIndex&&) noexcept;

  int snippet_size() const { return snippet_size_; }
  // Snippets known to the index (tree and tail).
  int size() const { return count_; }
  int indexed() const { return indexed_; }

  // Registers snippets [size(), count) of `data` (count * snippet_size floats, owned by the
  // caller and passed again to every call, as it may move when it grows).
  void Append(const float* data, int count);
  // Forgets everything and indexes `count` snippets of `data` at once.
  void Rebuild(const float* data, int count);

  // All snippets within `radius` (mm, inclusive) of `query`, sorted by index.
  std::vector<Neighbour> Radius(const float* data, const float* query, double radius) const;
  // The same by brute force (for tests and benchmarks).
  std::vector<Neighbour> RadiusBruteForce(const float* data, const float* query,
                                          double radius) const;
  // Exact distance computations the last Radius() made (for benchmarks).
  int last_candidates() const { return last_candidates_; }

 private:
  struct Tree;
  void BuildTree(const float* data);
  void Embed(const float* data, const float* snippet, float* out) const;

  int snippet_size_;
  int pivot_count_;
  int count_ = 0;
  int indexed_ = 0;
  std::vector<float> pivots_;     // pivot_count_ snippets
  std::vector<float> embedding_;  // count_ * pivot_count_ distances to the pivots
  std::unique_ptr<Tree> tree_;
  mutable std::mutex mutex_;
  mutable int last_candidates_ = 0;
};

}  // namespace umbra::learn
