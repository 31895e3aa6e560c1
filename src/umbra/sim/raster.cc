#include "umbra/sim/raster.h"

#include <array>

namespace umbra::sim {

void Canvas::Reset(int w, int h) {
  width = w;
  height = h;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  depth.assign(n, std::numeric_limits<float>::infinity());
  label.assign(n, kLabelNone);
  colour.assign(n, cv::Vec3f(0, 0, 0));
}

cv::Mat Canvas::LabelImage() const {
  cv::Mat m(height, width, CV_8U);
  std::copy(label.begin(), label.end(), m.ptr<std::uint8_t>());
  return m;
}

cv::Mat Canvas::Mask(std::initializer_list<Label> labels) const {
  std::array<std::uint8_t, 256> lut{};
  for (Label l : labels) lut[l] = 255;
  cv::Mat m(height, width, CV_8U);
  std::uint8_t* out = m.ptr<std::uint8_t>();
  for (std::size_t i = 0; i < label.size(); ++i) out[i] = lut[label[i]];
  return m;
}

void Mesh::Append(const Mesh& other) {
  const int base = static_cast<int>(vertices.size());
  colours.resize(vertices.size(), cv::Vec3f(0, 0, 0));
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  if (other.colours.empty())
    colours.resize(vertices.size(), cv::Vec3f(0, 0, 0));
  else
    colours.insert(colours.end(), other.colours.begin(), other.colours.end());
  labels.resize(triangles.size(), default_label);
  for (const Eigen::Vector3i& t : other.triangles)
    triangles.push_back(t + Eigen::Vector3i::Constant(base));
  if (other.labels.empty())
    labels.resize(triangles.size(), other.default_label);
  else
    labels.insert(labels.end(), other.labels.begin(), other.labels.end());
}

void ProjectPoints(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& points,
                   std::vector<float>& uv, std::vector<float>& depth) {
  const int n = static_cast<int>(points.size());
  uv.resize(2 * n);
  depth.resize(n);
  if (n == 0) return;
  camera.ProjectMany(points[0].data(), n, uv.data(), depth.data());
}

namespace {

// A vertex of a triangle being clipped: camera-frame position and colour.
struct ClipVertex {
  Eigen::Vector3d cam;
  cv::Vec3f colour;
};

ScreenPoint ToScreen(const camera::Camera& camera, const Eigen::Vector3d& cam) {
  const Eigen::Vector2d px = camera.Distort(Eigen::Vector2d(cam.x() / cam.z(), cam.y() / cam.z()));
  return {static_cast<float>(px.x()), static_cast<float>(px.y()), static_cast<float>(cam.z())};
}

// Writes one fragment with the depth test.
struct ColourFragment {
  Canvas& canvas;
  std::uint8_t label;
  cv::Vec3f c0, c1, c2;
  void operator()(int x, int y, float z, float b0, float b1, float b2) const {
    const std::size_t i = static_cast<std::size_t>(y) * canvas.width + x;
    if (!(z < canvas.depth[i])) return;
    canvas.depth[i] = z;
    canvas.label[i] = label;
    canvas.colour[i] = c0 * b0 + c1 * b1 + c2 * b2;
  }
};

}  // namespace

void DrawMesh(const camera::Camera& camera, const Mesh& mesh, Canvas& canvas) {
  std::vector<float> uv, depth;
  ProjectPoints(camera, mesh.vertices, uv, depth);
  const cv::Vec3f black(0, 0, 0);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const std::uint8_t label = mesh.labels.empty() ? mesh.default_label : mesh.labels[t];
    int behind = 0;
    for (int k = 0; k < 3; ++k) behind += depth[tri[k]] < kNearPlaneMm;
    if (behind == 3) continue;
    if (behind == 0) {
      ScreenPoint p[3];
      cv::Vec3f c[3];
      for (int k = 0; k < 3; ++k) {
        p[k] = {uv[2 * tri[k]], uv[2 * tri[k] + 1], depth[tri[k]]};
        c[k] = mesh.colours.empty() ? black : mesh.colours[tri[k]];
      }
      RasterizeTriangle(p[0], p[1], p[2], canvas.width, canvas.height,
                        ColourFragment{canvas, label, c[0], c[1], c[2]});
      continue;
    }
    // Clip against z = near in the camera frame (Sutherland-Hodgman, one plane), then fan.
    std::array<ClipVertex, 3> in;
    for (int k = 0; k < 3; ++k)
      in[k] = {camera.ToCamera(mesh.vertices[tri[k]].cast<double>()),
               mesh.colours.empty() ? black : mesh.colours[tri[k]]};
    std::vector<ClipVertex> poly;
    for (int k = 0; k < 3; ++k) {
      const ClipVertex& a = in[k];
      const ClipVertex& b = in[(k + 1) % 3];
      const bool a_in = a.cam.z() >= kNearPlaneMm, b_in = b.cam.z() >= kNearPlaneMm;
      if (a_in) poly.push_back(a);
      if (a_in != b_in) {
        const double s = (kNearPlaneMm - a.cam.z()) / (b.cam.z() - a.cam.z());
        poly.push_back({a.cam + s * (b.cam - a.cam),
                        a.colour * static_cast<float>(1 - s) + b.colour * static_cast<float>(s)});
      }
    }
    for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
      RasterizeTriangle(
          ToScreen(camera, poly[0].cam), ToScreen(camera, poly[k].cam),
          ToScreen(camera, poly[k + 1].cam), canvas.width, canvas.height,
          ColourFragment{canvas, label, poly[0].colour, poly[k].colour, poly[k + 1].colour});
    }
  }
}

void DrawSilhouette(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& vertices,
                    const std::vector<Eigen::Vector3i>& triangles, cv::Mat& mask) {
  std::vector<float> uv, depth;
  ProjectPoints(camera, vertices, uv, depth);
  for (const Eigen::Vector3i& tri : triangles) {
    if (depth[tri[0]] < kNearPlaneMm || depth[tri[1]] < kNearPlaneMm ||
        depth[tri[2]] < kNearPlaneMm)
      continue;
    ScreenPoint p[3];
    for (int k = 0; k < 3; ++k) p[k] = {uv[2 * tri[k]], uv[2 * tri[k] + 1], depth[tri[k]]};
    RasterizeTriangle(
        p[0], p[1], p[2], mask.cols, mask.rows,
        [&](int x, int y, float, float, float, float) { mask.at<std::uint8_t>(y, x) = 255; });
  }
}

}  // namespace umbra::sim
