// Renders the surface (null pose and a bent pose; front, right side and top orthographic views)
// into /tmp/umbra_surface.png for visual inspection (a small z-buffer rasteriser, so that
// interpenetrating parts show where they really intersect), and checks that each view's silhouette
// is one connected blob (no gaps between body parts). Takes well under 0.5 s.
#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"

namespace umbra::body::surface_render_test {
namespace {

using math::DegToRad;

// An orthographic view: image right = u, image down = v, towards the viewer = depth (world
// unit vectors).
struct View {
  const char* name;
  Eigen::Vector3d u, v, depth;
  Eigen::Vector3d centre;  // world point at the panel centre
};

constexpr int kPanel = 520;
constexpr double kMmPerPixel = 3.6;

cv::Scalar PartColour(int part) {
  if (part == kKO || part == kOHW || part == kUHW) return {120, 200, 235};  // BGR: skin
  if (part <= kBRK) return {200, 170, 140};                                 // torso: blue-grey
  const bool left = (part >= kOSL && part <= kFBL) || (part >= kSBL && part <= kFIL);
  const bool alt = part == kUSL || part == kFBL || part == kUSR || part == kFBR || part == kUAL ||
                   part == kFIL || part == kUAR || part == kFIR;
  cv::Scalar c = left ? cv::Scalar(110, 110, 230) : cv::Scalar(110, 200, 110);
  if (alt) c *= 0.75;
  return c;
}

// Draws one view into `panel` (flat-shaded, z-buffered) and `mask` (silhouette).
void RenderView(const SurfaceMesh& mesh, const std::vector<Eigen::Vector3f>& world,
                const View& view, double mm_per_pixel, cv::Mat& panel, cv::Mat& mask) {
  cv::Mat zbuf(panel.size(), CV_32F, cv::Scalar(-1e30));
  const Eigen::Vector2d half(panel.cols / 2.0, panel.rows / 2.0);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d d = world[t[k]].cast<double>() - view.centre;
      p[k] = half + Eigen::Vector2d(d.dot(view.u), d.dot(view.v)) / mm_per_pixel;
      z[k] = d.dot(view.depth);
    }
    const double area =
        (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const Eigen::Vector3f n =
        (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]).normalized();
    const double facing = n.cast<double>().dot(view.depth);
    // A light from the viewer's upper left.
    const Eigen::Vector3d light = (view.depth - 0.5 * view.v - 0.4 * view.u).normalized();
    const double lit = std::max(0.0, n.cast<double>().dot(light));
    const cv::Scalar colour =
        PartColour(mesh.slice_part[mesh.vertex_slice[t[0]]]) * (0.3 + 0.7 * lit);
    const int x0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].x(), p[1].x(), p[2].x()}))));
    const int x1 = std::min(panel.cols - 1,
                            static_cast<int>(std::ceil(std::max({p[0].x(), p[1].x(), p[2].x()}))));
    const int y0 =
        std::max(0, static_cast<int>(std::floor(std::min({p[0].y(), p[1].y(), p[2].y()}))));
    const int y1 = std::min(panel.rows - 1,
                            static_cast<int>(std::ceil(std::max({p[0].y(), p[1].y(), p[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d q(x + 0.5, y + 0.5);
        double w[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d a = p[(k + 1) % 3] - q, b = p[(k + 2) % 3] - q;
          w[k] = (a.x() * b.y() - a.y() * b.x()) / area;
        }
        if (w[0] < 0 || w[1] < 0 || w[2] < 0) continue;
        mask.at<uint8_t>(y, x) = 255;
        const double depth = w[0] * z[0] + w[1] * z[1] + w[2] * z[2];
        if (facing <= 0.0 || depth <= zbuf.at<float>(y, x)) continue;
        zbuf.at<float>(y, x) = static_cast<float>(depth);
        panel.at<cv::Vec3b>(y, x) = cv::Vec3b(colour[0], colour[1], colour[2]);
      }
  }
}

PoseAngles NullPose() {
  PoseAngles a;
  a.root_translation = {0, 0, 1000};
  return a;
}

// Knees 60 deg, elbows -90 deg, left thigh forward 45 deg, head turned.
PoseAngles BentPose() {
  PoseAngles a = NullPose();
  a.rotation[kUSL][1] = a.rotation[kUSR][1] = DegToRad(60);
  a.rotation[kUAL][1] = a.rotation[kUAR][1] = DegToRad(-90);
  a.rotation[kOSL][2] = DegToRad(45);
  a.rotation[kKO][0] = DegToRad(35);
  return a;
}

TEST(SurfaceRender, ViewsAreConnectedSilhouettes) {
  const BodyModel model;
  const std::vector<View> views = {
      {"front",
       Eigen::Vector3d::UnitY(),
       -Eigen::Vector3d::UnitZ(),
       Eigen::Vector3d::UnitX(),
       {0, 0, 930}},
      {"side",
       Eigen::Vector3d::UnitX(),
       -Eigen::Vector3d::UnitZ(),
       -Eigen::Vector3d::UnitY(),
       {0, 0, 930}},
      {"top",
       -Eigen::Vector3d::UnitY(),
       -Eigen::Vector3d::UnitX(),
       Eigen::Vector3d::UnitZ(),
       {0, 0, 930}},
  };
  const std::vector<std::pair<const char*, PoseAngles>> poses = {{"null", NullPose()},
                                                                 {"bent", BentPose()}};
  cv::Mat canvas(kPanel * 2, kPanel * 3, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int r = 0; r < 2; ++r) {
    PoseState state(model);
    state.UpdateAll(poses[r].second);
    const std::vector<Eigen::Vector3f>& world = state.WorldVertices();
    for (int c = 0; c < 3; ++c) {
      cv::Mat panel = canvas(cv::Rect(c * kPanel, r * kPanel, kPanel, kPanel));
      cv::Mat mask(kPanel, kPanel, CV_8U, cv::Scalar(0));
      RenderView(model.surface(), world, views[c], kMmPerPixel, panel, mask);
      cv::rectangle(panel, cv::Rect(0, 0, kPanel, kPanel), cv::Scalar(180, 180, 180));
      cv::putText(panel, std::string(poses[r].first) + " " + views[c].name, {8, 20},
                  cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      cv::Mat labels;
      EXPECT_EQ(cv::connectedComponents(mask, labels, 8), 2)
          << poses[r].first << " " << views[c].name << ": silhouette falls apart";
    }
  }
  EXPECT_TRUE(cv::imwrite("/tmp/umbra_surface.png", canvas));
}

}  // namespace
}  // namespace umbra::body::surface_render_test
