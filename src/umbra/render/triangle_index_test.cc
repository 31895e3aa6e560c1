#include "umbra/render/triangle_index.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "umbra/body/body_model.h"
#include "umbra/math/rotation.h"
#include "umbra/render/silhouette.h"

namespace umbra::render {
namespace {

TEST(TriangleIndexImage, NearerTriangleWinsWhateverTheOrder) {
  const float a[2] = {2, 2}, b[2] = {18, 2}, c[2] = {2, 18};
  for (bool near_first : {true, false}) {
    TriangleIndexImage img(20, 20);
    if (near_first) {
      img.Draw(a, b, c, 1000, 1000, 1000, 7);
      img.Draw(a, b, c, 2000, 2000, 2000, 9);
    } else {
      img.Draw(a, b, c, 2000, 2000, 2000, 9);
      img.Draw(a, b, c, 1000, 1000, 1000, 7);
    }
    EXPECT_EQ(img.at(4, 4), 7);
    EXPECT_EQ(img.at(19, 19), kNoTriangle);
    EXPECT_EQ(img.bounds(), cv::Rect(2, 2, 17, 17));
    img.Clear();
    EXPECT_EQ(img.Count(), 0);
    EXPECT_EQ(img.at(4, 4), kNoTriangle);
  }
}

TEST(TriangleIndex, CoversTheBodySilhouetteAndNamesVisibleParts) {
  const body::BodyModel model;
  body::PoseState state(model);
  body::PoseAngles angles;
  angles.root_translation = {0, 0, 1000};
  angles.rotation[body::kOAR][1] = math::DegToRad(-60);
  state.Update(angles);
  const camera::Camera cam =
      camera::Camera::LookAt("front", 384, 288, 400.0, {4000, 300, 1100}, {0, 0, 950}, {0, 0, 1});
  TriangleIndexImage img(cam.width(), cam.height());
  TriangleIndexScratch scratch;
  RenderTriangleIndex(cam, state.WorldVertices(), model.surface(), body::PartMask().set(), img,
                      scratch);
  // The same pixels as the full-detail silhouette, up to the renderers' edge conventions: the
  // difference lies on the outline, a pixel wide at most.
  SilhouetteRenderer silhouette(model.surface(), 0.0f);
  RenderScratch rs;
  image::RowSpans spans;
  silhouette.Render(cam, state.WorldVertices(), body::PartMask().set(), rs, &spans);
  const image::Mask outline = image::Mask::FromSpans(spans);
  std::int64_t both = 0, only_index = 0;
  for (int y = 0; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); ++x) {
      const bool drawn = img.at(x, y) != kNoTriangle;
      both += drawn && outline.Get(x, y);
      only_index += drawn && !outline.Get(x, y);
    }
  const std::int64_t n = img.Count();
  ASSERT_GT(n, 2000);
  EXPECT_GT(both, 0.95 * outline.Count());
  EXPECT_LT(only_index, 0.05 * n);
  // The z-buffer keeps the near side: the triangle seen at the chest joint's pixel lies between
  // the camera and the joint, not behind it.
  const Eigen::Vector3d chest = state.JointCentre(body::kOBW);
  const Eigen::Vector2d px = cam.Project(chest);
  const int t =
      img.at(static_cast<int>(std::lround(px.x())), static_cast<int>(std::lround(px.y())));
  ASSERT_NE(t, kNoTriangle);
  const auto& v = state.WorldVertices();
  const Eigen::Vector3i tri = model.surface().triangles[t];
  const Eigen::Vector3f centroid = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0f;
  EXPECT_LT((cam.Centre().cast<float>() - centroid).norm(), (cam.Centre() - chest).norm() - 50.0);
  // A partial model draws only its parts.
  TriangleIndexImage head(cam.width(), cam.height());
  RenderTriangleIndex(cam, state.WorldVertices(), model.surface(), body::PartMask().set(body::kKO),
                      head, scratch);
  ASSERT_GT(head.Count(), 50);
  for (int y = head.bounds().y; y < head.bounds().br().y; ++y)
    for (int x = head.bounds().x; x < head.bounds().br().x; ++x)
      if (head.at(x, y) != kNoTriangle) {
        EXPECT_EQ(TrianglePart(head.at(x, y)), body::kKO);
      }
}

}  // namespace
}  // namespace umbra::render
