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
    std::vector<Eigen::Vector2f> points;
    for (int i = 0; i < 12; ++i) points.emplace_back(u(rng), u(rng));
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

TEST_F(BodySilhouette, PiecesBehindTheCameraAreSkipped) {
  const camera::Camera inside =
      camera::Camera::LookAt("in", 100, 100, 50, {0, 0, 1000}, {1000, 0, 1000}, {0, 0, 1});
  image::RowSpans spans;
  renderer_.Render(inside, state_.WorldVertices(), body::PartMask().set(), scratch_, &spans);
  EXPECT_LE(spans.Count(), 100 * 100);
}

}  // namespace
}  // namespace umbra::render
