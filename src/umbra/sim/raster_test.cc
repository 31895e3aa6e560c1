// The studio's z-buffer rasteriser: coverage, depth order, perspective-correct depth, clipping.
#include "umbra/sim/raster.h"

#include <gtest/gtest.h>

#include "umbra/sim/scene.h"

namespace umbra::sim {
namespace {

camera::Camera TestCamera() {
  // At (0, 0, 1000) looking along +x, 200x150, f = 150 px.
  return camera::Camera::LookAt("test", 200, 150, 150.0, {0, 0, 1000}, {1000, 0, 1000}, {0, 0, 1});
}

TEST(Raster, CoversPixelCentresInside) {
  int count = 0;
  RasterizeTriangle({10, 10, 5}, {50, 10, 5}, {10, 50, 5}, 200, 150,
                    [&](int x, int y, float z, float, float, float) {
                      EXPECT_GE(x, 10);
                      EXPECT_GE(y, 10);
                      EXPECT_LE(x + y, 60);
                      EXPECT_FLOAT_EQ(z, 5.0f);
                      ++count;
                    });
  // Area 800 px^2; with inclusive edges the 41 * 42 / 2 lattice points are drawn.
  EXPECT_EQ(count, 41 * 42 / 2);
  // Either winding draws the same pixels.
  int reverse = 0;
  RasterizeTriangle({10, 10, 5}, {10, 50, 5}, {50, 10, 5}, 200, 150,
                    [&](int, int, float, float, float, float) { ++reverse; });
  EXPECT_EQ(reverse, count);
}

TEST(Raster, NearerTriangleWinsInAnyOrder) {
  const camera::Camera cam = TestCamera();
  auto quad = [](float x, std::uint8_t label) {
    Mesh m;
    m.vertices = {{x, -500, 500}, {x, 500, 500}, {x, 500, 1500}, {x, -500, 1500}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    m.colours.assign(4, cv::Vec3f(label, label, label));
    m.default_label = label;
    return m;
  };
  for (bool near_first : {true, false}) {
    Canvas canvas(cam.width(), cam.height());
    if (near_first) {
      DrawMesh(cam, quad(2000, 1), canvas);
      DrawMesh(cam, quad(3000, 2), canvas);
    } else {
      DrawMesh(cam, quad(3000, 2), canvas);
      DrawMesh(cam, quad(2000, 1), canvas);
    }
    const std::size_t centre = 75 * 200 + 100;
    EXPECT_EQ(canvas.label[centre], 1);
    EXPECT_NEAR(canvas.depth[centre], 2000.0f, 1e-2f);
  }
}

TEST(Raster, PerspectiveCorrectDepthOnASlantedFloor) {
  const camera::Camera cam = TestCamera();
  Mesh floor;
  floor.vertices = {{500, -3000, 0}, {8000, -3000, 0}, {8000, 3000, 0}, {500, 3000, 0}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  floor.default_label = kLabelFloor;
  Canvas canvas(cam.width(), cam.height());
  DrawMesh(cam, floor, canvas);
  // Pixel (100, 120): the ray hits z = 0 at depth 1000 * f / (v - cy).
  const double depth = 1000.0 * cam.fy() / (120 - cam.cy());
  EXPECT_EQ(canvas.label[120 * 200 + 100], kLabelFloor);
  EXPECT_NEAR(canvas.depth[120 * 200 + 100], depth, 1e-3 * depth);
  // Above the horizon nothing is drawn.
  EXPECT_EQ(canvas.label[10 * 200 + 100], kLabelNone);
}

TEST(Raster, ClipsTrianglesCrossingTheNearPlane) {
  const camera::Camera cam = TestCamera();
  Mesh floor;  // reaches behind the camera
  floor.vertices = {{-5000, -20000, 0}, {8000, -20000, 0}, {8000, 20000, 0}, {-5000, 20000, 0}};
  floor.triangles = {{0, 1, 2}, {0, 2, 3}};
  floor.default_label = kLabelFloor;
  Canvas canvas(cam.width(), cam.height());
  DrawMesh(cam, floor, canvas);
  // The floor reaches 8 m ahead: rows from v = cy + 150 * 1000 / 8000 down to the image bottom
  // show it, including those whose floor points are nearest to the camera.
  for (int y = 95; y < cam.height(); ++y)
    for (int x = 0; x < cam.width(); x += 20)
      EXPECT_EQ(canvas.label[y * 200 + x], kLabelFloor) << x << "," << y;
  EXPECT_EQ(canvas.label[80 * 200 + 100], kLabelNone);
}

TEST(Raster, SilhouetteMatchesMeshCoverage) {
  const camera::Camera cam = TestCamera();
  const Mesh box = BoxMesh(Eigen::Isometry3d(Eigen::Translation3d(3000, 0, 1000)), {400, 400, 400},
                           cv::Vec3f(100, 100, 100), {0, 0, 1}, kLabelDynamic);
  Canvas canvas(cam.width(), cam.height());
  DrawMesh(cam, box, canvas);
  cv::Mat mask(cam.height(), cam.width(), CV_8U, cv::Scalar(0));
  DrawSilhouette(cam, box.vertices, box.triangles, mask);
  EXPECT_EQ(cv::countNonZero(mask), cv::countNonZero(canvas.Mask({kLabelDynamic})));
  EXPECT_GT(cv::countNonZero(mask), 300);
}

}  // namespace
}  // namespace umbra::sim
