// The spatial index returns exactly the brute-force neighbours, for any radius, before and after
// the tree is rebuilt and with snippets in its unindexed tail.
#include "umbra/learn/snippet_index.h"

#include <gtest/gtest.h>

#include <random>

#include "umbra/learn/snippet.h"
#include "umbra/sim/builtin_motion.h"

namespace umbra::learn {
namespace {

// Snippets of the builtin motions, each repeated with small random offsets on every joint (a
// stand-in for repeated, imperfectly tracked motion).
std::vector<float> TestSnippets(int copies, std::uint32_t seed) {
  std::vector<float> data;
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.0f, 15.0f);
  for (const char* name : {"walk-circle", "wave", "bend", "turn", "walk-line"}) {
    const io::Motion m = sim::MakeBuiltinMotion(name, body::Shape::MeanMale());
    const JointComputer joints(*m.set);
    MotionHistory history;
    for (const auto& p : m.poses) {
      if (!history.Add(joints.Compute(p)) || !history.full()) continue;
      const auto s = history.Snippet();
      for (int c = 0; c < copies; ++c)
        for (float v : s) data.push_back(v + noise(rng));
    }
  }
  return data;
}

TEST(SnippetIndex, RadiusQueriesEqualBruteForce) {
  const int size = SnippetSize(7);
  const std::vector<float> data = TestSnippets(4, 1);
  const int count = static_cast<int>(data.size()) / size;
  ASSERT_GT(count, 1000);
  SnippetIndex index(size);
  // Grown one by one (tree rebuilt several times, a tail in between), then queried.
  for (int i = 1; i <= count; ++i) index.Append(data.data(), i);
  EXPECT_GT(index.indexed(), 0);
  const std::vector<float> queries = TestSnippets(1, 2);
  const int nq = static_cast<int>(queries.size()) / size;
  int nonempty = 0;
  for (int q = 0; q < nq; q += 3)
    for (double radius : {20.0, 50.0, 150.0}) {
      const auto fast = index.Radius(data.data(), queries.data() + size_t(q) * size, radius);
      const auto slow =
          index.RadiusBruteForce(data.data(), queries.data() + size_t(q) * size, radius);
      ASSERT_EQ(fast.size(), slow.size()) << "query " << q << " radius " << radius;
      for (size_t k = 0; k < fast.size(); ++k) {
        EXPECT_EQ(fast[k].index, slow[k].index);
        EXPECT_EQ(fast[k].distance, slow[k].distance);
      }
      nonempty += !fast.empty();
    }
  EXPECT_GT(nonempty, nq / 3);  // the queries do find neighbours
}

TEST(SnippetIndex, PrunesMostSnippets) {
  const int size = SnippetSize(7);
  const std::vector<float> data = TestSnippets(8, 3);
  const int count = static_cast<int>(data.size()) / size;
  SnippetIndex index(size);
  index.Rebuild(data.data(), count);
  // A query near the data checks far fewer snippets exactly than there are.
  const auto r = index.Radius(data.data(), data.data() + size_t(count / 2) * size, 50.0);
  EXPECT_FALSE(r.empty());
  EXPECT_LT(index.last_candidates(), count / 4);
}

TEST(SnippetIndex, CopiesAnswerAlike) {
  const int size = SnippetSize(7);
  const std::vector<float> data = TestSnippets(2, 4);
  const int count = static_cast<int>(data.size()) / size;
  SnippetIndex index(size);
  index.Rebuild(data.data(), count - 10);
  index.Append(data.data(), count);
  SnippetIndex copy = index;
  SnippetIndex moved = std::move(copy);
  const float* q = data.data() + size_t(count - 5) * size;
  const auto a = index.Radius(data.data(), q, 60), b = moved.Radius(data.data(), q, 60);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].index, b[k].index);
}

}  // namespace
}  // namespace umbra::learn
