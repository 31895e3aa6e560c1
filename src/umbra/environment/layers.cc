#include "umbra/environment/layers.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "umbra/image/components.h"
#include "umbra/image/morphology.h"
#include "umbra/util/error.h"

namespace umbra::environment {

image::Mask PolygonMask(const std::vector<Polygon>& polygons, int width, int height,
                        const std::string& source) {
  image::Mask m(width, height);
  std::vector<double> crossings;
  for (size_t p = 0; p < polygons.size(); ++p) {
    const Polygon& poly = polygons[p];
    const std::string where = "polygon " + std::to_string(p);
    if (poly.size() < 3)
      throw InputError(source, where,
                       "expected at least 3 points, got " + std::to_string(poly.size()));
    for (const Eigen::Vector2d& q : poly)
      if (!std::isfinite(q.x()) || !std::isfinite(q.y()) || std::abs(q.x()) > 1e6 ||
          std::abs(q.y()) > 1e6)
        throw InputError(source, where, "expected finite pixel coordinates");
    // Scanlines through the pixel centres (camera.h: integer coordinates are centres); a pixel
    // is inside when its centre is (even-odd rule, edges inclusive).
    for (int y = 0; y < height; ++y) {
      crossings.clear();
      for (size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d& a = poly[i];
        const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
        if ((a.y() <= y && b.y() > y) || (b.y() <= y && a.y() > y))
          crossings.push_back(a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x()));
      }
      std::sort(crossings.begin(), crossings.end());
      for (size_t k = 0; k + 1 < crossings.size(); k += 2) {
        const int x0 = static_cast<int>(std::ceil(crossings[k] - 1e-9));
        const int x1 = static_cast<int>(std::floor(crossings[k + 1] + 1e-9)) + 1;
        if (x1 > x0) m.Fill(y, std::max(0, x0), std::min(width, x1));
      }
    }
  }
  return m;
}

std::vector<Polygon> BoxPolygons(const camera::Camera& cam,
                                 const std::vector<io::CaptureBox>& boxes) {
  std::vector<Polygon> out;
  for (const io::CaptureBox& box : boxes) {
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(box.yaw_deg * 3.14159265358979323846 / 180.0, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    std::vector<cv::Point2f> pts;
    bool in_front = true;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
      const Eigen::Vector3d p = box.centre + r * corner.cwiseProduct(box.size);
      if (!cam.Projectable(p)) in_front = false;
      const Eigen::Vector2d px = cam.Project(p);
      pts.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
    }
    if (!in_front) continue;
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    Polygon poly;
    for (const cv::Point2f& p : hull) poly.emplace_back(p.x, p.y);
    out.push_back(poly);
  }
  return out;
}

image::Mask BlockingLayer(const io::Capture& capture, int camera_index, int grow_px) {
  const io::CaptureCamera& cc = capture.cameras.at(camera_index);
  const camera::Camera& cam = capture.rig[camera_index];
  const std::vector<Polygon> polygons =
      !cc.blocking.empty() ? cc.blocking : BoxPolygons(cam, capture.scene.occluder_boxes);
  image::Mask hidden =
      PolygonMask(polygons, cam.width(), cam.height(),
                  capture.Resolve("capture.toml").string() + " camera " + cc.name + " blocking");
  if (grow_px > 0) hidden = image::Dilate(hidden, grow_px);
  return image::Not(hidden);
}

image::Mask HumanMask(const cv::Mat& voxels, const std::vector<std::uint8_t>& lookup) {
  UMBRA_CHECK(voxels.type() == CV_16U, "voxel image expected");
  UMBRA_CHECK(lookup.size() == 32768, "human look-up table of 32768 voxels expected");
  cv::Mat m(voxels.size(), CV_8U);
  for (int y = 0; y < voxels.rows; ++y) {
    const std::uint16_t* v = voxels.ptr<std::uint16_t>(y);
    std::uint8_t* o = m.ptr<std::uint8_t>(y);
    for (int x = 0; x < voxels.cols; ++x) o[x] = lookup[v[x]] ? 255 : 0;
  }
  return image::Mask::FromMat(m, "human mask");
}

Layers ApplyLayers(const image::Mask& foreground, const image::Mask& blocking,
                   const image::Mask& human, const LayerOptions& options) {
  const int w = foreground.width(), h = foreground.height();
  const image::Mask ib =
      blocking.width() == 0 && blocking.height() == 0 ? image::Mask::Full(w, h) : blocking;
  image::CheckSameSize(foreground, ib);
  Layers out;
  if (human.width() == 0 && human.height() == 0) {
    out.foreground = foreground;
    out.removed = image::Mask(w, h);
  } else {
    image::CheckSameSize(foreground, human);
    out.foreground = image::And(foreground, human);  // Eq. 5.7
    out.removed = image::Diff(foreground, out.foreground);
    if (options.min_removed_area > 1) {
      out.removed = image::RemoveSmallComponents(out.removed, options.min_removed_area);
      out.foreground = image::Diff(foreground, out.removed);
    }
  }
  image::Mask removed = out.removed;
  if (options.grow_removed_px > 0 && !removed.None())
    removed = image::Diff(image::Dilate(removed, options.grow_removed_px), out.foreground);
  const image::Mask ib1 = image::And(ib, image::Not(removed));  // Eq. 5.8
  out.processed = image::Or(ib1, out.foreground);               // Eq. 5.9
  return out;
}

image::Mask PersonOcclusion(const image::Mask& other, bool other_in_front,
                            const image::Mask& looks_like_self, int grow_px) {
  image::Mask region = grow_px > 0 ? image::Dilate(other, grow_px) : other;
  if (other_in_front || (looks_like_self.width() == 0 && looks_like_self.height() == 0))
    return region;
  return image::Diff(region, looks_like_self);
}

cv::Mat LayersPicture(const Layers& layers) {
  const cv::Mat processed = layers.processed.ToMat(), fg = layers.foreground.ToMat(),
                removed = layers.removed.ToMat();
  cv::Mat out(processed.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  out.setTo(cv::Scalar(90, 90, 90), processed == 0);
  out.setTo(cv::Scalar(255, 255, 255), fg);
  out.setTo(cv::Scalar(40, 40, 230), removed);
  return out;
}

}  // namespace umbra::environment
