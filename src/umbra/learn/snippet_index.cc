#include "umbra/learn/snippet_index.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <nanoflann.hpp>

#include "umbra/learn/snippet.h"
#include "umbra/util/error.h"

namespace umbra::learn {
namespace {
// Below this many snippets a scan is as fast as a tree.
constexpr int kMinTreeSize = 256;
// Pivots are chosen from at most this many snippets (evenly spaced).
constexpr int kPivotCandidates = 4096;
}  // namespace

// The pivot embeddings as a nanoflann data set, and a "distance" that turns nanoflann's radius
// search into a box search: a coordinate contributes 1 when it lies outside the box, so the
// accumulated value is the number of coordinates outside, and with a search radius of 0.5 a
// subtree is visited only when it may hold points inside the box in every coordinate.
struct SnippetIndex::Tree {
  struct Cloud {
    const float* points = nullptr;
    size_t count = 0;
    int dim = 0;
    size_t kdtree_get_point_count() const { return count; }
    float kdtree_get_pt(size_t i, size_t d) const { return points[i * dim + d]; }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  struct BoxMetric {
    using ElementType = float;
    using DistanceType = float;
    const Cloud& cloud;
    float half_width = 0;
    explicit BoxMetric(const Cloud& c) : cloud(c) {}
    float evalMetric(const float* a, size_t b, size_t size, float = -1) const {
      for (size_t d = 0; d < size; ++d)
        if (std::abs(a[d] - cloud.kdtree_get_pt(b, d)) > half_width) return 1.0f;
      return 0.0f;
    }
    template <typename U, typename V>
    float accum_dist(U a, V b, size_t) const {
      return std::abs(a - b) > half_width ? 1.0f : 0.0f;
    }
  };
  struct InsideBox {
    std::vector<uint32_t>* hits;
    void init() {}
    size_t size() const { return hits->size(); }
    bool full() const { return true; }
    bool addPoint(float, uint32_t index) {
      hits->push_back(index);
      return true;
    }
    float worstDist() const { return 0.5f; }
  };
  using KdTree = nanoflann::KDTreeSingleIndexAdaptor<BoxMetric, Cloud, -1, uint32_t>;

  Cloud cloud;
  std::unique_ptr<KdTree> kd;

  Tree(const float* points, int count, int dim) {
    cloud.points = points;
    cloud.count = count;
    cloud.dim = dim;
    kd = std::make_unique<KdTree>(dim, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  }
};

SnippetIndex::SnippetIndex(int snippet_size, int pivots)
    : snippet_size_(snippet_size), pivot_count_(pivots) {
  UMBRA_CHECK(snippet_size > 0 && snippet_size % 3 == 0, "bad snippet size");
  UMBRA_CHECK(pivots >= 1, "at least one pivot");
}

SnippetIndex::~SnippetIndex() = default;

SnippetIndex::SnippetIndex(const SnippetIndex& o)
    : snippet_size_(o.snippet_size_),
      pivot_count_(o.pivot_count_),
      count_(o.count_),
      indexed_(o.indexed_),
      pivots_(o.pivots_),
      embedding_(o.embedding_) {
  if (indexed_ > 0) tree_ = std::make_unique<Tree>(embedding_.data(), indexed_, pivot_count_);
}

SnippetIndex& SnippetIndex::operator=(const SnippetIndex& o) {
  if (this == &o) return *this;
  SnippetIndex copy(o);
  *this = std::move(copy);
  return *this;
}

SnippetIndex::SnippetIndex(SnippetIndex&& o) noexcept
    : snippet_size_(o.snippet_size_),
      pivot_count_(o.pivot_count_),
      count_(o.count_),
      indexed_(o.indexed_),
      pivots_(std::move(o.pivots_)),
      embedding_(std::move(o.embedding_)),
      tree_(std::move(o.tree_)) {
  o.count_ = o.indexed_ = 0;
}

SnippetIndex& SnippetIndex::operator=(SnippetIndex&& o) noexcept {
  snippet_size_ = o.snippet_size_;
  pivot_count_ = o.pivot_count_;
  count_ = o.count_;
  indexed_ = o.indexed_;
  pivots_ = std::move(o.pivots_);
  embedding_ = std::move(o.embedding_);
  tree_ = std::move(o.tree_);
  o.count_ = o.indexed_ = 0;
  return *this;
}

void SnippetIndex::Embed(const float* data, const float* snippet, float* out) const {
  for (int p = 0; p < pivot_count_; ++p)
    out[p] = static_cast<float>(
        SnippetDistance(snippet, pivots_.data() + p * snippet_size_, snippet_size_));
}

void SnippetIndex::BuildTree(const float* data) {
  tree_.reset();
  indexed_ = count_;
  pivots_.clear();
  embedding_.clear();
  if (count_ < kMinTreeSize) {
    indexed_ = 0;
    return;
  }
  // Farthest-first pivots among evenly spaced candidates: each next pivot is the candidate
  // farthest from all chosen ones (the first: farthest from the first snippet).
  const int step = std::max(1, count_ / kPivotCandidates);
  std::vector<int> candidates;
  for (int i = 0; i < count_; i += step) candidates.push_back(i);
  std::vector<double> nearest(candidates.size(), std::numeric_limits<double>::infinity());
  const float* first = data;
  int next = 0;
  double far = -1;
  for (size_t c = 0; c < candidates.size(); ++c) {
    const double d =
        SnippetDistance(first, data + candidates[c] * size_t(snippet_size_), snippet_size_);
    if (d > far) far = d, next = static_cast<int>(c);
  }
  for (int p = 0; p < pivot_count_; ++p) {
    const float* pivot = data + candidates[next] * size_t(snippet_size_);
    pivots_.insert(pivots_.end(), pivot, pivot + snippet_size_);
    far = -1;
    int best = next;
    for (size_t c = 0; c < candidates.size(); ++c) {
      nearest[c] = std::min(
          nearest[c],
          SnippetDistance(pivot, data + candidates[c] * size_t(snippet_size_), snippet_size_));
      if (nearest[c] > far) far = nearest[c], best = static_cast<int>(c);
    }
    next = best;
  }
  embedding_.resize(static_cast<size_t>(count_) * pivot_count_);
  for (int i = 0; i < count_; ++i)
    Embed(data, data + i * size_t(snippet_size_), embedding_.data() + i * size_t(pivot_count_));
  tree_ = std::make_unique<Tree>(embedding_.data(), indexed_, pivot_count_);
}

void SnippetIndex::Rebuild(const float* data, int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  count_ = count;
  BuildTree(data);
}

void SnippetIndex::Append(const float* data, int count) {
  std::lock_guard<std::mutex> lock(mutex_);
  UMBRA_CHECK(count >= count_, "snippets are only appended");
  const int tail = count - indexed_;
  if (tail >= std::max(kMinTreeSize, indexed_ / 4)) {
    count_ = count;
    BuildTree(data);
    return;
  }
  if (!pivots_.empty()) {
    embedding_.resize(static_cast<size_t>(count) * pivot_count_);
    for (int i = count_; i < count; ++i)
      Embed(data, data + i * size_t(snippet_size_), embedding_.data() + i * size_t(pivot_count_));
    // The tree's cloud points into embedding_, which may have moved.
    if (tree_) tree_->cloud.points = embedding_.data();
  }
  count_ = count;
}

std::vector<Neighbour> SnippetIndex::Radius(const float* data, const float* query,
                                            double radius) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Neighbour> out;
  int candidates = 0;
  auto check = [&](int i) {
    ++candidates;
    const double d =
        SnippetDistanceBounded(query, data + i * size_t(snippet_size_), snippet_size_, radius);
    if (d <= radius) out.push_back({i, d});
  };
  if (pivots_.empty()) {
    for (int i = 0; i < count_; ++i) check(i);
    last_candidates_ = candidates;
    return out;
  }
  std::vector<float> q(pivot_count_);
  Embed(data, query, q.data());
  // The embedding is rounded to float: widen the box a little so that no true neighbour is
  // lost; the exact distance decides.
  const float half_width = static_cast<float>(radius * (1 + 1e-5) + 1e-3);
  std::vector<uint32_t> hits;
  if (tree_) {
    tree_->kd->distance.half_width = half_width;
    Tree::InsideBox box{&hits};
    tree_->kd->radiusSearchCustomCallback(q.data(), box, nanoflann::SearchParams(32, 0, false));
  }
  for (int i = indexed_; i < count_; ++i) {
    const float* e = embedding_.data() + i * size_t(pivot_count_);
    bool inside = true;
    for (int p = 0; p < pivot_count_ && inside; ++p) inside = std::abs(e[p] - q[p]) <= half_width;
    if (inside) hits.push_back(static_cast<uint32_t>(i));
  }
  std::sort(hits.begin(), hits.end());
  for (uint32_t i : hits) check(static_cast<int>(i));
  last_candidates_ = candidates;
  return out;
}

std::vector<Neighbour> SnippetIndex::RadiusBruteForce(const float* data, const float* query,
                                                      double radius) const {
  std::vector<Neighbour> out;
  for (int i = 0; i < count_; ++i) {
    const double d =
        SnippetDistanceBounded(query, data + i * size_t(snippet_size_), snippet_size_, radius);
    if (d <= radius) out.push_back({i, d});
  }
  return out;
}

}  // namespace umbra::learn
