#include "umbra/render/silhouette.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "umbra/math/rotation.h"

namespace umbra::render {
namespace {

// Brute force: pixels whose centre is inside a convex polygon (counter-clockwise).
bool Inside(const std::vector<Eigen::Vector2f>& h, float x, float y) {
  for (size_t i = 0; i < h.size(); ++i) {
    const auto& a = h[i];
    const auto& b = h[(i + 1) % h.size()];
    if ((b.x() - a.x()) * (y - a.y()) - (b.y() - a.y()) * (x - a.x()) < 0) return false;
  }
  return true;
}

TEST(FillConvexPolygon, MatchesPixelCentreTest) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-10, 90);
  RenderScratch scratch;
  for (int trial = 0; trial < 200; ++trial) {
    // Mostly a dozen random points; every tenth polygon a 200-gon (more edges than any piece's
    // hull, and rows in several blocks of the row-bound loop).
    std::vector<Eigen::Vector2f> points;
    if (trial % 10 == 0) {
      const float cx = u(rng), cy = u(rng), rx = 5 + std::abs(u(rng)) / 2,
                  ry = 5 + std::abs(u(rng)) / 2;
      for (int i = 0; i < 200; ++i) {
        const float a = 6.2831853f * static_cast<float>(i) / 200;
        points.emplace_back(cx + rx * std::cos(a), cy + ry * std::sin(a));
      }
    } else {
      for (int i = 0; i < 12; ++i) points.emplace_back(u(rng), u(rng));
    }
    std::vector<Eigen::Vector2f> hull;
    ConvexHull(points, &hull);
    image::RowSpans spans(80, 70);
    FillConvexPolygon(hull, scratch, &spans);
    spans.Normalize();
    int mismatches = 0;
    for (int y = 0; y < 70; ++y) {
      std::vector<bool> row(80, false);
      for (const auto& s : spans.Row(y))
        for (int x = s.x0; x < s.x1; ++x) row[x] = true;
      for (int x = 0; x < 80; ++x) mismatches += row[x] != Inside(hull, x, y);
    }
    // Random float vertices essentially never put a pixel centre exactly on an edge.
    EXPECT_EQ(mismatches, 0) << "trial " << trial;
  }
}

TEST(ConvexHull, KeepsExtremePointsOnly) {
  std::vector<Eigen::Vector2f> p = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {1, 0}};
  std::vector<Eigen::Vector2f> hull;
  ConvexHull(p, &hull);
  EXPECT_EQ(hull.size(), 4u);
}

double SignedArea(const std::vector<Point2>& h) {
  double a = 0;
  for (size_t i = 0; i < h.size(); ++i) {
    const Point2 &p = h[i], &q = h[(i + 1) % h.size()];
    a += static_cast<double>(p.x) * q.y - static_cast<double>(q.x) * p.y;
  }
  return a / 2;
}

// A projected ring: a superellipse like the surface's slices, in either orientation, or a
// single point (a cap vertex).
std::vector<Point2> RandomRing(std::mt19937& rng, bool point) {
  std::uniform_real_distribution<float> centre(20, 80), radius(0.2f, 25), angle(0, 6.2831853f);
  const float cx = centre(rng), cy = centre(rng);
  if (point) return {{cx, cy}};
  const float rx = radius(rng), ry = radius(rng), turn = angle(rng);
  const int n = std::uniform_int_distribution<int>(1, 4)(rng) * 4;
  const bool ccw = rng() % 2 == 0;
  std::vector<Point2> ring;
  for (int k = 0; k < n; ++k) {
    const float a = (ccw ? 1.0f : -1.0f) * 6.2831853f * static_cast<float>(k) / n;
    const float u = std::copysign(std::pow(std::abs(std::cos(a)), 0.8f), std::cos(a)) * rx;
    const float v = std::copysign(std::pow(std::abs(std::sin(a)), 0.8f), std::sin(a)) * ry;
    ring.push_back({cx + u * std::cos(turn) - v * std::sin(turn),
                    cy + u * std::sin(turn) + v * std::cos(turn)});
  }
  return ring;
}

ProjectedRunInfo Info(const std::vector<Point2>& ring) {
  float sx = 0, sy = 0;
  for (const auto& p : ring) sx += p.x, sy += p.y;
  const float n = static_cast<float>(ring.size());
  return {ring.data(), static_cast<int>(ring.size()), SignedArea(ring) >= 0, true, sx / n, sy / n};
}

TEST(ConvexPairHull, EqualsTheHullOfAllPoints) {
  // Bridges between two convex rings give the same polygon as Andrew's monotone chain over all
  // their points, for separate, overlapping and nested rings and for a point and a ring.
  std::mt19937 rng(7);
  RenderScratch scratch;
  for (int trial = 0; trial < 2000; ++trial) {
    const auto a = RandomRing(rng, trial % 5 == 0), b = RandomRing(rng, trial % 7 == 0);
    std::vector<Point2> hull;
    ConvexPairHull(Info(a), Info(b), hull, scratch);
    std::vector<Eigen::Vector2f> points, reference;
    for (const auto* r : {&a, &b})
      for (const auto& p : *r) points.emplace_back(p.x, p.y);
    ConvexHull(points, &reference);
    std::vector<Point2> ref;
    for (const auto& p : reference) ref.push_back({p.x(), p.y()});
    // Same area up to float rounding of the vertices (relative 1e-5 of the extent squared).
    EXPECT_NEAR(SignedArea(hull), SignedArea(ref), 1e-5 * 100 * 100) << "trial " << trial;
    // Counter-clockwise and convex: every turn is to the left (collinear allowed).
    for (size_t i = 0; i < hull.size() && hull.size() >= 3; ++i) {
      const Point2 &p = hull[i], &q = hull[(i + 1) % hull.size()], &r = hull[(i + 2) % hull.size()];
      const float turn = (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
      EXPECT_GE(turn, -1e-3f) << "trial " << trial << " vertex " << i;
    }
  }
}

class BodySilhouette : public ::testing::Test {
 protected:
  BodySilhouette()
      : state_(model_),
        camera_(camera::Camera::LookAt("front", 384, 288, 400.0, {4000, 300, 1100}, {0, 0, 950},
                                       {0, 0, 1})) {
    body::PoseAngles a;
    a.root_translation = {0, 0, 1000};
    a.rotation[body::kUSL][1] = math::DegToRad(40);
    a.rotation[body::kUAR][1] = math::DegToRad(-70);
    a.rotation[body::kOAL][1] = math::DegToRad(-60);
    state_.Update(a);
  }

  // The reference: every surface triangle filled (cv::fillConvexPoly) into a mask.
  cv::Mat TriangleMask(const body::PartMask& parts) {
    const auto& layout = body::SurfaceTemplate::Get();
    const auto& v = state_.WorldVertices();
    cv::Mat mask = cv::Mat::zeros(camera_.height(), camera_.width(), CV_8U);
    for (int part = 0; part < body::kNumParts; ++part) {
      if (!parts.test(part)) continue;
      for (int t = layout.part_first_triangle(part);
           t < layout.part_first_triangle(part) + layout.part_num_triangles(part); ++t) {
        std::vector<cv::Point> pts;
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d p = camera_.Project(v[layout.triangles()[t][k]].cast<double>());
          pts.emplace_back(cvRound(p.x() * 16), cvRound(p.y() * 16));
        }
        cv::fillConvexPoly(mask, pts, 255, cv::LINE_8, 4);
      }
    }
    return mask;
  }

  body::BodyModel model_;
  body::PoseState state_;
  camera::Camera camera_;
  SilhouetteRenderer renderer_;
  RenderScratch scratch_;
};

TEST_F(BodySilhouette, AgreesWithTriangleRasterisation) {
  image::RowSpans spans;
  const body::PartMask all = body::PartMask().set();
  renderer_.Render(camera_, state_.WorldVertices(), all, scratch_, &spans);
  const cv::Mat reference = TriangleMask(all);
  // Pixels within one pixel of the reference's boundary, where the two fill rules may differ.
  cv::Mat dilated, eroded, band;
  cv::dilate(reference, dilated, cv::Mat::ones(3, 3, CV_8U));
  cv::erode(reference, eroded, cv::Mat::ones(3, 3, CV_8U));
  cv::subtract(dilated, eroded, band);
  int64_t xor_count = 0, off_band = 0, area = cv::countNonZero(reference);
  for (int y = 0; y < camera_.height(); ++y) {
    std::vector<bool> row(camera_.width(), false);
    for (const auto& s : spans.Row(y))
      for (int x = s.x0; x < s.x1; ++x) row[x] = true;
    for (int x = 0; x < camera_.width(); ++x) {
      const bool differs = row[x] != (reference.at<uchar>(y, x) > 0);
      xor_count += differs;
      off_band += differs && band.at<uchar>(y, x) == 0;
    }
  }
  ASSERT_GT(area, 2000);
  // The fill rules differ only on boundary pixels; the hulls of neighbouring slices also fill
  // the slight concavity between two slices, which at this scale stays within the band too.
  // Allow a few stray pixels where two slices meet at a sharp angle.
  EXPECT_LT(off_band, area / 200) << off_band << " pixels off the boundary band";
  EXPECT_LT(xor_count, cv::countNonZero(band)) << xor_count << " of " << area;
}

TEST_F(BodySilhouette, WholeIsUnionOfParts) {
  image::RowSpans whole, part;
  renderer_.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &whole);
  std::vector<std::vector<bool>> rows(camera_.height(), std::vector<bool>(camera_.width()));
  for (int p = 0; p < body::kNumParts; ++p) {
    body::PartMask one;
    one.set(p);
    renderer_.Render(camera_, state_.WorldVertices(), one, scratch_, &part);
    for (int y = part.ymin(); y <= part.ymax(); ++y)
      for (const auto& s : part.Row(y))
        for (int x = s.x0; x < s.x1; ++x) rows[y][x] = true;
  }
  int64_t count = 0;
  for (const auto& r : rows)
    for (bool b : r) count += b;
  EXPECT_EQ(count, whole.Count());
}

TEST_F(BodySilhouette, JointCentresOfThickPartsAreInside) {
  image::RowSpans spans;
  renderer_.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &spans);
  for (int part : {body::kBEC, body::kUBW, body::kOSL, body::kUSR, body::kKO, body::kOAR}) {
    const Eigen::Vector2d p = camera_.Project(state_.JointCentre(part));
    const int x = static_cast<int>(std::lround(p.x())), y = static_cast<int>(std::lround(p.y()));
    bool inside = false;
    for (const auto& s : spans.Row(y)) inside |= s.x0 <= x && x < s.x1;
    EXPECT_TRUE(inside) << body::Part(part).name;
  }
}

TEST_F(BodySilhouette, CachedRenderingEqualsFullRendering) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.6, 0.6);
  std::uniform_int_distribution<int> pick(0, body::kNumParts - 1);
  PartSpanCache cache;
  image::RowSpans cached, full;
  body::PoseAngles a = state_.angles();
  for (int step = 0; step < 60; ++step) {
    a.rotation[pick(rng)][step % 3] = angle(rng);
    state_.Update(a);
    body::PartMask parts = body::PartMask().set();
    if (step % 4 == 1) parts.reset(body::kUAL).reset(body::kHAL);
    renderer_.RenderCached(camera_, state_, parts, cache, scratch_, &cached);
    renderer_.Render(camera_, state_.WorldVertices(), parts, scratch_, &full);
    ASSERT_EQ(cached.Count(), full.Count()) << "step " << step;
    for (int y = 0; y < camera_.height(); ++y) {
      const auto r1 = cached.Row(y), r2 = full.Row(y);
      ASSERT_EQ(std::vector<image::Span>(r1.begin(), r1.end()),
                std::vector<image::Span>(r2.begin(), r2.end()));
    }
  }
}

// Rows of a RowSpans as an 8-bit mask (255 = set).
cv::Mat ToMat(const image::RowSpans& spans) {
  cv::Mat m = cv::Mat::zeros(spans.height(), spans.width(), CV_8U);
  for (int y = std::max(spans.ymin(), 0); y <= spans.ymax(); ++y)
    for (const auto& s : spans.Row(y)) m.row(y).colRange(s.x0, s.x1).setTo(255);
  return m;
}

TEST_F(BodySilhouette, DetailToleranceZeroDrawsEverySlice) {
  const SilhouetteRenderer exact(model_.surface(), 0.0f);
  EXPECT_EQ(exact.num_pieces(4000, 400), renderer_.num_pieces());
  image::RowSpans a, b;
  renderer_.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &a);
  exact.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &b);
  EXPECT_EQ(cv::countNonZero(ToMat(a) != ToMat(b)), 0);
}

TEST_F(BodySilhouette, CoarserDetailWithFewerPiecesFurtherAway) {
  const SilhouetteRenderer coarse(model_.surface(), 1.0f);
  int previous = coarse.num_pieces(1.0, 1000.0);  // 1 um per pixel: every slice
  EXPECT_EQ(previous, renderer_.num_pieces());
  for (double depth = 1000; depth <= 64000; depth *= 2) {
    const int pieces = coarse.num_pieces(depth, 400.0);
    EXPECT_LE(pieces, previous) << depth;
    previous = pieces;
  }
  EXPECT_LT(previous, renderer_.num_pieces() / 2);
  // Every part keeps at least one piece.
  EXPECT_GE(previous, 24);
}

// A slice left out lies within the tolerance (in mm at the part's nearest vertex) of the band
// drawn instead, so every pixel that one silhouette has and the other lacks lies within the
// tolerance of the other, in pixels: a displacement d at depth z projects to at most d f / z
// times sqrt(1 + tan^2) of the angle off the optical axis (here tan <= 0.6, the corner of
// 384x288 at f = 400), plus one pixel for sampling at pixel centres.
TEST_F(BodySilhouette, CoarseDetailStaysWithinItsTolerance) {
  image::RowSpans full_spans, coarse_spans;
  renderer_.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &full_spans);
  const cv::Mat full = ToMat(full_spans);
  cv::Mat to_full;  // distance of each pixel to the nearest pixel of the full silhouette
  cv::distanceTransform(255 - full, to_full, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  for (const float tolerance_px : {0.5f, 1.0f, 2.0f, 4.0f}) {
    const SilhouetteRenderer coarse(model_.surface(), tolerance_px);
    coarse.Render(camera_, state_.WorldVertices(), body::PartMask().set(), scratch_, &coarse_spans);
    const cv::Mat c = ToMat(coarse_spans);
    cv::Mat to_coarse;
    cv::distanceTransform(255 - c, to_coarse, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const double bound = tolerance_px * std::sqrt(1.0 + 0.6 * 0.6) + 1.0;
    double worst = 0;
    int differing = 0;
    for (int y = 0; y < full.rows; ++y)
      for (int x = 0; x < full.cols; ++x) {
        const bool f = full.at<uchar>(y, x) != 0, k = c.at<uchar>(y, x) != 0;
        if (f == k) continue;
        ++differing;
        worst = std::max<double>(worst, f ? to_coarse.at<float>(y, x) : to_full.at<float>(y, x));
      }
    EXPECT_LE(worst, bound) << tolerance_px << " px, " << differing << " pixels differ";
    if (tolerance_px >= 1.0f) {
      EXPECT_LT(coarse.num_pieces(4000, 400), renderer_.num_pieces()) << tolerance_px;
      EXPECT_GT(differing, 0) << tolerance_px;
    }
  }
}

TEST_F(BodySilhouette, PiecesBehindTheCameraAreSkipped) {
  const camera::Camera inside =
      camera::Camera::LookAt("in", 100, 100, 50, {0, 0, 1000}, {1000, 0, 1000}, {0, 0, 1});
  image::RowSpans spans;
  renderer_.Render(inside, state_.WorldVertices(), body::PartMask().set(), scratch_, &spans);
  EXPECT_LE(spans.Count(), 100 * 100);
}

}  // namespace
}  // namespace umbra::render
