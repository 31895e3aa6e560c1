#include "umbra/image/mask.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>
#include <random>
#include <tuple>
#include <vector>

#include "umbra/image/bit_mask.h"
#include "umbra/image/components.h"
#include "umbra/image/foreground_index.h"
#include "umbra/image/morphology.h"
#include "umbra/image/row_spans.h"

namespace umbra::image {

// gtest output of a Mask: size, count and the runs of its first rows.
void PrintTo(const Mask& m, std::ostream* os) {
  *os << m.width() << "x" << m.height() << " mask, " << m.Count() << " set, " << m.num_runs()
      << " runs";
}

namespace {

using Rng = std::mt19937;

// Random test images: blobs (ellipses, rectangles) with a little salt-and-pepper noise.
cv::Mat RandomBlobs(int w, int h, Rng& rng, int blobs = 6, double noise = 0.01) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  if (w == 0 || h == 0) return m;
  std::uniform_int_distribution<int> ux(-w / 4, w + w / 4), uy(-h / 4, h + h / 4);
  std::uniform_int_distribution<int> ur(1, std::max(2, std::max(w, h) / 4));
  std::uniform_int_distribution<int> kind(0, 2);
  for (int i = 0; i < blobs; ++i) {
    const cv::Point c(ux(rng), uy(rng));
    const int value = kind(rng);
    if (value == 0) {
      cv::rectangle(m, cv::Rect(c.x, c.y, ur(rng), ur(rng)), cv::Scalar(255), cv::FILLED);
    } else {
      cv::ellipse(m, c, cv::Size(ur(rng), ur(rng)), 30.0 * i, 0, 360, cv::Scalar(200), cv::FILLED);
    }
  }
  std::bernoulli_distribution flip(noise);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (flip(rng)) m.at<uint8_t>(y, x) = m.at<uint8_t>(y, x) ? 0 : 7;
    }
  }
  return m;
}

cv::Mat RandomNoise(int w, int h, Rng& rng, double density) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  std::bernoulli_distribution set(density);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) m.at<uint8_t>(y, x) = set(rng) ? 1 : 0;
  }
  return m;
}

// 255 where m is nonzero (an empty image stays empty: OpenCV's expressions reject those).
// A few isolated pixels (they land on the borders often on small images).
cv::Mat RandomSparse(int w, int h, Rng& rng, int n = 5) {
  cv::Mat m(h, w, CV_8UC1, cv::Scalar(0));
  if (w == 0 || h == 0) return m;
  for (int i = 0; i < n; ++i)
    m.at<uint8_t>(static_cast<int>(rng() % h), static_cast<int>(rng() % w)) = 1;
  return m;
}

cv::Mat Binary(const cv::Mat& m) { return m.empty() ? cv::Mat(m.size(), CV_8UC1) : m != 0; }

// Number of pixels where the mask and the (nonzero = set) reference differ.
int Differing(const Mask& mask, const cv::Mat& ref) {
  EXPECT_EQ(mask.width(), ref.cols);
  EXPECT_EQ(mask.height(), ref.rows);
  if (ref.empty()) return 0;
  cv::Mat diff;
  cv::bitwise_xor(mask.ToMat(), Binary(ref), diff);
  return cv::countNonZero(diff);
}

// Runs are sorted, non-empty, disjoint, non-adjacent and inside the image.
void ExpectCanonical(const Mask& m) {
  for (int y = 0; y < m.height(); ++y) {
    int prev_end = -1;
    for (const Span& r : m.Row(y)) {
      EXPECT_GE(r.x0, 0);
      EXPECT_LT(r.x0, r.x1);
      EXPECT_LE(r.x1, m.width());
      EXPECT_GT(r.x0, prev_end) << "row " << y;
      prev_end = r.x1;
    }
  }
}

struct Size {
  int w, h;
};
// Widths on both sides of multiples of 64, degenerate and empty images.
const std::vector<Size> kSizes = {{0, 0},   {1, 1},    {5, 0},    {0, 5},   {1, 40},
                                  {40, 1},  {63, 17},  {64, 9},   {65, 23}, {127, 31},
                                  {128, 4}, {130, 47}, {200, 150}};

// Masks of every flavour for one size: empty, full, blobs, dense noise, isolated pixels.
std::vector<cv::Mat> TestImages(Size s, Rng& rng) {
  return {cv::Mat(s.h, s.w, CV_8UC1, cv::Scalar(0)),
          cv::Mat(s.h, s.w, CV_8UC1, cv::Scalar(255)),
          RandomBlobs(s.w, s.h, rng),
          RandomBlobs(s.w, s.h, rng, 12, 0.0),
          RandomNoise(s.w, s.h, rng, 0.5),
          RandomSparse(s.w, s.h, rng)};
}

TEST(MaskTest, RoundTripThroughMat) {
  Rng rng(1);
  for (Size s : kSizes) {
    for (const cv::Mat& img : TestImages(s, rng)) {
      const Mask m = Mask::FromMat(img);
      ExpectCanonical(m);
      EXPECT_EQ(Differing(m, img), 0) << s.w << "x" << s.h;
      EXPECT_EQ(m.Count(), cv::countNonZero(img));
      const cv::Mat back = m.ToMat(1);
      if (!img.empty()) {
        EXPECT_EQ(cv::countNonZero(back != Binary(img) / 255), 0);
      }
      EXPECT_EQ(Mask::FromMat(m.ToMat()), m);
    }
  }
}

TEST(MaskTest, NonContinuousMatIsRead) {
  Rng rng(2);
  const cv::Mat big = RandomBlobs(100, 80, rng);
  const cv::Mat roi = big(cv::Rect(13, 7, 65, 50));
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_EQ(Differing(Mask::FromMat(roi), roi), 0);
}

TEST(MaskTest, EmptyAndFull) {
  const Mask e(70, 5);
  EXPECT_TRUE(e.None());
  EXPECT_EQ(e.Count(), 0);
  EXPECT_EQ(e.BoundingBox(), cv::Rect());
  const Mask f = Mask::Full(70, 5);
  EXPECT_EQ(f.Count(), 350);
  EXPECT_EQ(f.num_runs(), 5u);
  EXPECT_EQ(f.BoundingBox(), cv::Rect(0, 0, 70, 5));
  EXPECT_EQ(Not(e), f);
  EXPECT_EQ(Not(f), e);
  EXPECT_EQ(Mask(), Mask(0, 0));
}

TEST(MaskTest, GetMatchesPixels) {
  Rng rng(3);
  const cv::Mat img = RandomBlobs(130, 47, rng);
  const Mask m = Mask::FromMat(img);
  for (int y = -1; y <= img.rows; ++y) {
    for (int x = -1; x <= img.cols; ++x) {
      const bool inside = x >= 0 && y >= 0 && x < img.cols && y < img.rows;
      const bool ref = inside && img.at<uint8_t>(y, x) != 0;
      ASSERT_EQ(m.Get(x, y), ref) << x << "," << y;
    }
  }
}

TEST(MaskTest, BooleanOpsMatchOpenCV) {
  Rng rng(4);
  for (Size s : kSizes) {
    const std::vector<cv::Mat> imgs = TestImages(s, rng);
    for (const cv::Mat& ia : imgs) {
      for (const cv::Mat& ib : imgs) {
        const Mask a = Mask::FromMat(ia), b = Mask::FromMat(ib);
        const cv::Mat ra = Binary(ia), rb = Binary(ib);
        cv::Mat r_and, r_or, r_xor, r_not_b, r_diff;
        cv::bitwise_and(ra, rb, r_and);
        cv::bitwise_or(ra, rb, r_or);
        cv::bitwise_xor(ra, rb, r_xor);
        cv::bitwise_not(rb, r_not_b);
        cv::bitwise_and(ra, r_not_b, r_diff);
        const Mask m_and = And(a, b), m_or = Or(a, b), m_xor = Xor(a, b), m_diff = Diff(a, b);
        for (const Mask* m : {&m_and, &m_or, &m_xor, &m_diff}) ExpectCanonical(*m);
        EXPECT_EQ(Differing(m_and, r_and), 0);    // Eq. 4.20
        EXPECT_EQ(Differing(m_or, r_or), 0);      // Eq. 4.21
        EXPECT_EQ(Differing(m_diff, r_diff), 0);  // Eq. 4.22
        EXPECT_EQ(Differing(m_xor, r_xor), 0);    // Eq. 4.23
        const int64_t n_xor = s.w * s.h > 0 ? cv::countNonZero(r_xor) : 0;
        const int64_t n_and = s.w * s.h > 0 ? cv::countNonZero(r_and) : 0;
        EXPECT_EQ(m_xor.Count(), n_xor);   // Eq. 4.25
        EXPECT_EQ(CountXor(a, b), n_xor);  // Eq. 4.26
        EXPECT_EQ(CountAnd(a, b), n_and);
      }
      const Mask a = Mask::FromMat(ia);
      cv::Mat r_not;
      cv::bitwise_not(Binary(ia), r_not);
      ExpectCanonical(Not(a));
      EXPECT_EQ(Differing(Not(a), r_not), 0);  // Eq. 4.24
    }
  }
}

TEST(MaskTest, CountOfNotIsAreaMinusCount) {
  Rng rng(5);
  for (Size s : kSizes) {
    for (const cv::Mat& img : TestImages(s, rng)) {
      const Mask a = Mask::FromMat(img);
      EXPECT_EQ(Not(a).Count(), int64_t{s.w} * s.h - a.Count());
    }
  }
}

TEST(MaskTest, DeMorganAndOtherIdentities) {
  Rng rng(6);
  for (Size s : kSizes) {
    const std::vector<cv::Mat> imgs = TestImages(s, rng);
    for (const cv::Mat& ia : imgs) {
      for (const cv::Mat& ib : imgs) {
        const Mask a = Mask::FromMat(ia), b = Mask::FromMat(ib);
        EXPECT_EQ(Not(And(a, b)), Or(Not(a), Not(b)));
        EXPECT_EQ(Not(Or(a, b)), And(Not(a), Not(b)));
        EXPECT_EQ(Diff(a, b), And(a, Not(b)));
        EXPECT_EQ(Xor(a, b), Or(Diff(a, b), Diff(b, a)));
        EXPECT_EQ(Xor(a, b), Xor(b, a));
        EXPECT_EQ(Not(Not(a)), a);
        EXPECT_EQ(Xor(a, a), Mask(s.w, s.h));
        EXPECT_EQ(Or(a, Not(a)), Mask::Full(s.w, s.h));
      }
    }
  }
}

TEST(MaskTest, BoundingBoxMatchesOpenCV) {
  Rng rng(7);
  for (Size s : kSizes) {
    for (const cv::Mat& img : TestImages(s, rng)) {
      const Mask m = Mask::FromMat(img);
      cv::Rect ref;
      if (!img.empty() && cv::countNonZero(img) > 0) ref = cv::boundingRect(img);
      EXPECT_EQ(m.BoundingBox(), ref);
    }
  }
}

TEST(MaskTest, FillSpansMatchesPainting) {
  Rng rng(8);
  const int w = 97, h = 41;
  Mask m(w, h);
  RowSpans spans(w, h);
  cv::Mat ref(h, w, CV_8UC1, cv::Scalar(0));
  std::uniform_int_distribution<int> uy(-3, h + 2), ux(-10, w + 10), len(0, 30);
  for (int i = 0; i < 400; ++i) {
    const int y = uy(rng), x0 = ux(rng), x1 = x0 + len(rng);
    m.Fill(y, x0, x1);  // clipped to the image
    spans.Add(y, x0, x1);
    for (int x = std::max(0, x0); x < std::min(w, x1); ++x) {
      if (y >= 0 && y < h) ref.at<uint8_t>(y, x) = 1;
    }
    ExpectCanonical(m);
  }
  EXPECT_EQ(Differing(m, ref), 0);
  EXPECT_EQ(Mask::FromSpans(spans), m);  // also from unnormalized spans
  spans.Normalize();
  EXPECT_EQ(Mask::FromSpans(spans), m);
  Mask filled(w, h);
  filled.Fill(spans);
  EXPECT_EQ(filled, m);
}

// --- Morphology --------------------------------------------------------------------------------

cv::Mat Kernel(StructuringElement shape, int r) {
  return cv::getStructuringElement(
      shape == StructuringElement::kDisc ? cv::MORPH_ELLIPSE : cv::MORPH_RECT,
      cv::Size(2 * r + 1, 2 * r + 1));
}

TEST(MorphologyTest, HalfWidthsMatchOpenCVKernels) {
  for (StructuringElement shape : {StructuringElement::kSquare, StructuringElement::kDisc}) {
    for (int r = 0; r <= 40; ++r) {
      const std::vector<int> h = StructuringElementHalfWidths(shape, r);
      const cv::Mat k = Kernel(shape, r);
      ASSERT_EQ(static_cast<int>(h.size()), k.rows);
      for (int dy = 0; dy < k.rows; ++dy) {
        for (int dx = 0; dx < k.cols; ++dx) {
          ASSERT_EQ(k.at<uint8_t>(dy, dx) != 0, std::abs(dx - r) <= h[dy])
              << "r=" << r << " dy=" << dy << " dx=" << dx;
        }
      }
    }
  }
}

TEST(MorphologyTest, PathChoice) {
  Rng rng(15);
  EXPECT_FALSE(internal::PreferBits(Mask::FromMat(RandomBlobs(640, 480, rng, 6, 0.0))));
  EXPECT_TRUE(internal::PreferBits(Mask::FromMat(RandomNoise(640, 480, rng, 0.02))));
}

TEST(MorphologyTest, MatchesOpenCVExactly) {
  Rng rng(9);
  const std::vector<Size> sizes = {{1, 1},    {63, 17}, {64, 9},   {65, 23},
                                   {130, 47}, {3, 30},  {200, 150}};
  for (Size s : sizes) {
    for (const cv::Mat& img : TestImages(s, rng)) {
      const cv::Mat ref = Binary(img);
      const Mask a = Mask::FromMat(img);
      for (StructuringElement shape : {StructuringElement::kSquare, StructuringElement::kDisc}) {
        for (int r : {0, 1, 2, 3, 5, 9}) {
          const cv::Mat k = Kernel(shape, r);
          cv::Mat d, e, o, c;
          cv::dilate(ref, d, k);
          cv::erode(ref, e, k);
          cv::morphologyEx(ref, o, cv::MORPH_OPEN, k);
          cv::morphologyEx(ref, c, cv::MORPH_CLOSE, k);
          const Mask md = Dilate(a, r, shape);
          ExpectCanonical(md);
          EXPECT_EQ(Differing(md, d), 0) << s.w << "x" << s.h << " r=" << r;
          // Both internal paths, whichever the public functions chose.
          EXPECT_EQ(Differing(internal::DilateRuns(a, r, shape), d), 0);
          EXPECT_EQ(
              Differing(internal::Dilate(internal::BitMask::FromMask(a), r, shape).ToMask(), d), 0);
          EXPECT_EQ(Differing(Erode(a, r, shape), e), 0) << s.w << "x" << s.h << " r=" << r;
          EXPECT_EQ(Differing(Open(a, r, shape), o), 0) << s.w << "x" << s.h << " r=" << r;
          EXPECT_EQ(Differing(Close(a, r, shape), c), 0) << s.w << "x" << s.h << " r=" << r;
        }
      }
    }
  }
}

// --- Connected components ----------------------------------------------------------------------

TEST(ComponentsTest, MatchOpenCVLabels) {
  Rng rng(10);
  for (Size s : {Size{1, 1}, Size{65, 23}, Size{130, 47}, Size{200, 150}}) {
    for (const cv::Mat& img : TestImages(s, rng)) {
      const Mask a = Mask::FromMat(img);
      for (Connectivity conn : {Connectivity::k4, Connectivity::k8}) {
        cv::Mat labels, stats, centroids;
        const int n = cv::connectedComponentsWithStats(Binary(img), labels, stats, centroids,
                                                       conn == Connectivity::k8 ? 8 : 4, CV_32S);
        // OpenCV numbers components in its own scan order: compare sorted (box, area) lists.
        std::vector<std::tuple<int, int, int, int, int64_t>> ours, ref;
        for (const Component& c : Components(a, conn)) {
          ours.emplace_back(c.box.y, c.box.x, c.box.width, c.box.height, c.area);
        }
        for (int i = 1; i < n; ++i) {
          ref.emplace_back(stats.at<int>(i, cv::CC_STAT_TOP), stats.at<int>(i, cv::CC_STAT_LEFT),
                           stats.at<int>(i, cv::CC_STAT_WIDTH),
                           stats.at<int>(i, cv::CC_STAT_HEIGHT),
                           stats.at<int>(i, cv::CC_STAT_AREA));
        }
        std::sort(ours.begin(), ours.end());
        std::sort(ref.begin(), ref.end());
        EXPECT_EQ(ours, ref);
        for (int64_t min_area : {0, 2, 5, 40, 1000}) {
          cv::Mat keep(img.size(), CV_8UC1, cv::Scalar(0));
          for (int y = 0; y < img.rows; ++y) {
            for (int x = 0; x < img.cols; ++x) {
              const int l = labels.at<int>(y, x);
              if (l > 0 && stats.at<int>(l, cv::CC_STAT_AREA) >= min_area) {
                keep.at<uint8_t>(y, x) = 1;
              }
            }
          }
          const Mask kept = RemoveSmallComponents(a, min_area, conn);
          ExpectCanonical(kept);
          EXPECT_EQ(Differing(kept, keep), 0) << "min_area " << min_area;
        }
      }
    }
  }
}

TEST(ComponentsTest, DiagonalTouchJoinsOnlyWith8Connectivity) {
  cv::Mat img(4, 4, CV_8UC1, cv::Scalar(0));
  img.at<uint8_t>(0, 0) = img.at<uint8_t>(1, 1) = img.at<uint8_t>(2, 2) = 1;
  const Mask a = Mask::FromMat(img);
  EXPECT_EQ(Components(a, Connectivity::k8).size(), 1u);
  EXPECT_EQ(Components(a, Connectivity::k4).size(), 3u);
  EXPECT_EQ(RemoveSmallComponents(a, 2, Connectivity::k4).Count(), 0);
  EXPECT_EQ(RemoveSmallComponents(a, 3, Connectivity::k8), a);
}

// --- RowSpans ----------------------------------------------------------------------------------

std::vector<Span> RowOf(const RowSpans& s, int y) {
  const std::span<const Span> r = s.Row(y);
  return {r.begin(), r.end()};
}

TEST(RowSpansTest, NormalizeMergesAdjacentOverlappingAndContained) {
  RowSpans s(100, 10);
  s.Add(2, 50, 60);
  s.Add(2, 10, 20);
  s.Add(2, 20, 30);  // adjacent to [10, 20)
  s.Add(2, 55, 70);  // overlaps [50, 60)
  s.Add(2, 52, 54);  // contained
  s.Add(2, 80, 81);
  s.Add(2, 80, 81);  // duplicate
  s.Add(2, 0, 5);
  s.Add(5, 7, 9);
  s.Add(5, 1, 100);  // contains [7, 9)
  s.Add(7, 3, 3);    // empty: dropped
  EXPECT_FALSE(s.normalized());
  s.Normalize();
  EXPECT_TRUE(s.normalized());
  EXPECT_THAT(RowOf(s, 2),
              ::testing::ElementsAre(Span{0, 5}, Span{10, 30}, Span{50, 70}, Span{80, 81}));
  EXPECT_THAT(RowOf(s, 5), ::testing::ElementsAre(Span{1, 100}));
  EXPECT_TRUE(RowOf(s, 3).empty());
  EXPECT_TRUE(RowOf(s, 7).empty());
  EXPECT_EQ(s.ymin(), 2);
  EXPECT_EQ(s.ymax(), 5);
  EXPECT_EQ(s.num_spans(), 5u);
  EXPECT_EQ(s.Count(), 5 + 20 + 20 + 1 + 99);
}

TEST(RowSpansTest, ClipsToTheImage) {
  RowSpans s(50, 20);
  s.Add(-1, 0, 10);   // row above
  s.Add(20, 0, 10);   // row below
  s.Add(3, -20, -5);  // left of the image
  s.Add(3, 50, 60);   // right of it
  s.Add(4, -5, 5);
  s.Add(4, 45, 1000);
  s.Normalize();
  EXPECT_EQ(s.ymin(), 4);
  EXPECT_EQ(s.ymax(), 4);
  EXPECT_THAT(RowOf(s, 4), ::testing::ElementsAre(Span{0, 5}, Span{45, 50}));
}

TEST(RowSpansTest, RandomSpansMatchPainting) {
  Rng rng(11);
  RowSpans s;
  for (int trial = 0; trial < 50; ++trial) {
    const int w = 1 + trial / 2 * 14, h = 1 + trial / 2 * 6;
    if (trial % 2 == 0) {
      s.Reset(w, h);
    } else {
      s.Clear();  // keeps the size of the previous trial
    }
    cv::Mat ref(h, w, CV_8UC1, cv::Scalar(0));
    std::uniform_int_distribution<int> uy(-2, h + 1), ux(-5, w + 5), len(0, 12);
    std::uniform_int_distribution<int> per_row(0, 40);
    const int n = per_row(rng) * h / 4 + 1;
    for (int i = 0; i < n; ++i) {
      const int y = uy(rng), x0 = ux(rng), x1 = x0 + len(rng);
      s.Add(y, x0, x1);
      if (y < 0 || y >= h) continue;
      for (int x = std::max(0, x0); x < std::min(w, x1); ++x) ref.at<uint8_t>(y, x) = 1;
    }
    s.Normalize();
    EXPECT_EQ(Differing(Mask::FromSpans(s), ref), 0);
    EXPECT_EQ(s.Count(), cv::countNonZero(ref));
    for (int y = 0; y < h; ++y) {
      int prev = -1;
      for (const Span& sp : s.Row(y)) {
        EXPECT_GT(sp.x0, prev);
        EXPECT_LT(sp.x0, sp.x1);
        prev = sp.x1;
      }
    }
  }
}

TEST(RowSpansTest, AddAfterNormalizeAndClear) {
  RowSpans s(30, 5);
  s.Add(1, 0, 10);
  s.Normalize();
  s.Add(1, 5, 15);
  s.Add(3, 2, 4);
  s.Normalize();
  EXPECT_THAT(RowOf(s, 1), ::testing::ElementsAre(Span{0, 15}));
  EXPECT_THAT(RowOf(s, 3), ::testing::ElementsAre(Span{2, 4}));
  s.Clear();
  EXPECT_TRUE(s.empty());
  EXPECT_EQ(s.Count(), 0);
  EXPECT_TRUE(RowOf(s, 1).empty());
  s.Add(4, 1, 2);
  s.Normalize();
  EXPECT_EQ(s.ymin(), 4);
  EXPECT_EQ(s.Count(), 1);
}

TEST(RowSpansTest, ManyOverlappingSpansInOneRowUseTheSortFallback) {
  RowSpans s(1000, 1);
  for (int i = 99; i >= 0; --i) s.Add(0, 10 * i, 10 * i + 5);
  for (int i = 0; i < 50; ++i) s.Add(0, 20 * i + 5, 20 * i + 10);
  s.Normalize();
  const Mask m = Mask::FromSpans(s);
  EXPECT_EQ(s.Count(), 100 * 5 + 50 * 5);
  EXPECT_EQ(m.Count(), s.Count());
}

// --- ForegroundIndex / XorCount ----------------------------------------------------------------

// Brute force COUNT(XOR(P, F)) restricted to pixels where `valid` is set (or all).
int64_t BruteXor(const cv::Mat& p, const cv::Mat& f, const cv::Mat* blocked) {
  int64_t n = 0;
  for (int y = 0; y < p.rows; ++y) {
    for (int x = 0; x < p.cols; ++x) {
      if (blocked && blocked->at<uint8_t>(y, x)) continue;
      n += (p.at<uint8_t>(y, x) != 0) != (f.at<uint8_t>(y, x) != 0);
    }
  }
  return n;
}

TEST(ForegroundIndexTest, RowCountsMatchBruteForce) {
  Rng rng(12);
  const cv::Mat f = RandomBlobs(130, 47, rng), b = RandomBlobs(130, 47, rng);
  const ForegroundIndex idx(Mask::FromMat(f), Mask::FromMat(b));
  EXPECT_EQ(idx.count(), cv::countNonZero(f));
  std::uniform_int_distribution<int> ux(0, 130), uy(0, 46);
  for (int i = 0; i < 2000; ++i) {
    int x0 = ux(rng), x1 = ux(rng);
    if (x0 > x1) std::swap(x0, x1);
    const int y = uy(rng);
    int nf = 0, nfu = 0, nu = 0;
    for (int x = x0; x < x1; ++x) {
      const bool fx = f.at<uint8_t>(y, x), bx = b.at<uint8_t>(y, x);
      nf += fx;
      nfu += fx && !bx;
      nu += !bx;
    }
    ASSERT_EQ(idx.CountF(y, x0, x1), nf);
    ASSERT_EQ(idx.CountFUnblocked(y, x0, x1), nfu);
    ASSERT_EQ(idx.CountUnblocked(y, x0, x1), nu);
  }
}

TEST(ForegroundIndexTest, XorCountMatchesBruteForce) {
  Rng rng(13);
  RowSpans spans;
  ForegroundIndex idx;  // rebuilt in place for every trial
  UnionScratch bits;    // shared by every trial: left all zero by each count
  for (Size s : kSizes) {
    for (int trial = 0; trial < 6; ++trial) {
      const cv::Mat f = RandomBlobs(s.w, s.h, rng), b = RandomBlobs(s.w, s.h, rng, 2);
      spans.Reset(s.w, s.h);
      cv::Mat p(s.h, s.w, CV_8UC1, cv::Scalar(0));
      std::uniform_int_distribution<int> uy(-3, s.h + 2), ux(-8, s.w + 8), len(0, 25);
      const int n = trial == 0 ? 0 : 5 + 3 * s.h;  // trial 0: an empty silhouette
      for (int i = 0; i < n; ++i) {
        const int y = uy(rng), x0 = ux(rng), x1 = x0 + len(rng);
        spans.Add(y, x0, x1);
        if (y < 0 || y >= s.h) continue;
        for (int x = std::max(0, x0); x < std::min(s.w, x1); ++x) p.at<uint8_t>(y, x) = 1;
      }
      const Mask mf = Mask::FromMat(f), mb = Mask::FromMat(b), mp = Mask::FromMat(p);
      const int64_t ref = BruteXor(p, f, nullptr);
      idx.Build(mf);
      // The union count of the raw, overlapping spans, before and after Normalize.
      EXPECT_EQ(CountShapeOfUnion(spans, idx, bits).Xor(), ref);
      spans.Normalize();
      EXPECT_EQ(CountShapeOfUnion(spans, idx, bits).Xor(), ref);

      EXPECT_EQ(XorCount(spans, idx), ref);  // Eq. 4.26
      EXPECT_EQ(CountXor(mp, mf), ref);
      EXPECT_EQ(XorCountUnblocked(spans, idx), ref);  // no B: same
      const ShapeCounts c = CountShape(spans, idx);
      EXPECT_EQ(c.p, mp.Count());
      EXPECT_EQ(c.pf, CountAnd(mp, mf));
      EXPECT_EQ(c.f, mf.Count());

      idx.Build(mf, mb);
      const int64_t ref_b = BruteXor(p, f, &b);
      EXPECT_EQ(XorCountUnblocked(spans, idx), ref_b);
      EXPECT_EQ(XorCount(spans, idx), ref);  // the unrestricted error ignores B
      // Thesis Eq. 5.5-5.6 with I_B = NOT(B): COUNT(XOR(AND(P, I_B), AND(F, I_B))).
      const Mask ib = Not(mb);
      EXPECT_EQ(CountXor(And(mp, ib), And(mf, ib)), ref_b);
      const ShapeCounts cb = CountShapeUnblocked(spans, idx);
      EXPECT_EQ(cb.p, CountAnd(mp, ib));
      EXPECT_EQ(cb.f, CountAnd(mf, ib));
      const ShapeCounts ub = CountShapeOfUnion(spans, idx, bits);
      EXPECT_EQ(ub.p, cb.p);
      EXPECT_EQ(ub.pf, cb.pf);
      EXPECT_EQ(ub.f, cb.f);
    }
  }
}

TEST(ForegroundIndexTest, CountsSumOverCameras) {
  ShapeCounts a{10, 4, 7}, b{3, 1, 5};
  a += b;
  EXPECT_EQ(a.Xor(), (7 + 10 - 8) + (5 + 3 - 2));
}

// --- Bit-packed rows (the benchmark's alternative) ---------------------------------------------

TEST(BitMaskTest, AgreesWithRunLengthMask) {
  Rng rng(14);
  for (Size s : kSizes) {
    const std::vector<cv::Mat> imgs = TestImages(s, rng);
    for (size_t i = 0; i < imgs.size(); ++i) {
      const Mask a = Mask::FromMat(imgs[i]), b = Mask::FromMat(imgs[(i + 2) % imgs.size()]);
      const internal::BitMask ba = internal::BitMask::FromMask(a);
      const internal::BitMask bb = internal::BitMask::FromMask(b);
      EXPECT_EQ(ba.ToMask(), a);
      EXPECT_EQ(ba.Count(), a.Count());
      EXPECT_EQ(internal::CountXor(ba, bb), CountXor(a, b));
      internal::BitMask x;
      internal::Xor(ba, bb, &x);
      EXPECT_EQ(x.ToMask(), Xor(a, b));
      EXPECT_EQ(internal::Not(ba).ToMask(), Not(a));
      for (StructuringElement shape : {StructuringElement::kSquare, StructuringElement::kDisc}) {
        for (int r : {0, 1, 2, 5, 40, 70}) {  // r >= 64: shifts by whole words
          EXPECT_EQ(internal::Dilate(ba, r, shape).ToMask(), internal::DilateRuns(a, r, shape))
              << s.w << "x" << s.h << " r=" << r;
        }
      }
    }
  }
}

}  // namespace
}  // namespace umbra::image
