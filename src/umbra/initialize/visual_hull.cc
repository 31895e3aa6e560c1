#include "umbra/initialize/visual_hull.h"

#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <string>

#include "umbra/util/error.h"

namespace umbra::initialize {
namespace {

// Per camera: the distance of every pixel to the nearest foreground pixel (0 on it).
struct CameraView {
  const camera::Camera* camera;
  cv::Mat distance;  // CV_32F
  bool any = false;
};

struct Grid {
  Eigen::Vector3d origin;  // centre of voxel (0, 0, 0)
  double edge = 0;
  int nx = 0, ny = 0, nz = 0;
  std::vector<unsigned char> occupied;  // x fastest, then y, then z

  int Index(int x, int y, int z) const { return (z * ny + y) * nx + x; }
  Eigen::Vector3d Centre(int x, int y, int z) const {
    return origin + edge * Eigen::Vector3d(x, y, z);
  }
};

// Whether the voxel of edge `edge` at `p` lies on the foreground of enough cameras.
bool Occupied(const std::vector<CameraView>& views, const Eigen::Vector3d& p, double edge,
              int tolerated_misses) {
  int seen = 0, hits = 0;
  for (const CameraView& v : views) {
    const camera::Camera& cam = *v.camera;
    const double depth = cam.Depth(p);
    if (!(depth > 100.0) || !cam.Projectable(p)) continue;
    const Eigen::Vector2d px = cam.Project(p);
    const int u = static_cast<int>(std::lround(px.x())), w = static_cast<int>(std::lround(px.y()));
    if (u < 0 || w < 0 || u >= cam.width() || w >= cam.height()) continue;
    ++seen;
    // The voxel's projection reaches about half its space diagonal round its centre.
    const double radius = 0.87 * edge * cam.fx() / depth + 0.5;
    if (v.any && v.distance.at<float>(w, u) <= radius) ++hits;
  }
  if (seen < 2) return false;
  // Three views agreeing carve a hull close to the body; two leave wide wedges on either side.
  return hits >= std::max(std::min(seen, 3), seen - tolerated_misses);
}

void Fill(Grid& g, const std::vector<CameraView>& views, int tolerated_misses) {
  g.occupied.assign(static_cast<size_t>(g.nx) * g.ny * g.nz, 0);
  tbb::parallel_for(0, g.nz, [&](int z) {
    for (int y = 0; y < g.ny; ++y)
      for (int x = 0; x < g.nx; ++x)
        g.occupied[g.Index(x, y, z)] =
            Occupied(views, g.Centre(x, y, z), g.edge, tolerated_misses) ? 1 : 0;
  });
}

// The voxels of the largest 26-connected blob of occupied voxels (the lowest index among
// equals, so the result does not depend on anything but the grid).
std::vector<int> LargestBlob(const Grid& g) {
  std::vector<int> label(g.occupied.size(), -1);
  std::vector<int> best, blob, stack;
  int next = 0;
  for (int start = 0; start < static_cast<int>(g.occupied.size()); ++start) {
    if (!g.occupied[start] || label[start] >= 0) continue;
    blob.clear();
    stack.assign(1, start);
    label[start] = next;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      blob.push_back(i);
      const int x = i % g.nx, y = (i / g.nx) % g.ny, z = i / (g.nx * g.ny);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const int X = x + dx, Y = y + dy, Z = z + dz;
            if (X < 0 || Y < 0 || Z < 0 || X >= g.nx || Y >= g.ny || Z >= g.nz) continue;
            const int j = g.Index(X, Y, Z);
            if (g.occupied[j] && label[j] < 0) {
              label[j] = next;
              stack.push_back(j);
            }
          }
    }
    ++next;
    if (blob.size() > best.size()) best = blob;
  }
  return best;
}

// The floor area that foreground rays cross within the grid's height: the union over cameras of
// the segments of (a sample of) their foreground pixels' rays inside the slab, up to `reach`.
bool ForegroundArea(const std::vector<CameraView>& views, const std::vector<image::Mask>& masks,
                    const HullOptions& o, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo.setConstant(std::numeric_limits<double>::infinity());
  hi.setConstant(-std::numeric_limits<double>::infinity());
  const double z0 = o.floor_z, z1 = o.floor_z + o.height_mm;
  for (size_t c = 0; c < views.size(); ++c) {
    const camera::Camera& cam = *views[c].camera;
    const int step = std::max(1, cam.height() / 96);
    for (int y = 0; y < masks[c].height(); y += step)
      for (const image::Span& s : masks[c].Row(y))
        for (const int x : {s.x0, (s.x0 + s.x1 - 1) / 2, s.x1 - 1}) {
          const camera::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
          // The part of the ray within the slab z0..z1 and 300 mm .. reach from the camera.
          double s0 = 300.0, s1 = o.reach_mm;
          const double dz = ray.direction.z();
          if (std::abs(dz) > 1e-9) {
            double a = (z0 - ray.origin.z()) / dz, b = (z1 - ray.origin.z()) / dz;
            if (a > b) std::swap(a, b);
            s0 = std::max(s0, a);
            s1 = std::min(s1, b);
          } else if (ray.origin.z() < z0 || ray.origin.z() > z1) {
            continue;
          }
          if (s0 > s1) continue;
          for (const double sv : {s0, s1}) {
            const Eigen::Vector3d p = ray.At(sv);
            lo = lo.cwiseMin(p.head<2>());
            hi = hi.cwiseMax(p.head<2>());
          }
        }
  }
  return lo.x() <= hi.x() && lo.y() <= hi.y();
}

}  // namespace

Footprint FindFootprint(const camera::Rig& rig, const std::vector<image::Mask>& masks,
                        const HullOptions& o) {
  if (masks.size() != rig.size())
    throw InputError("visual hull", "",
                     std::to_string(masks.size()) + " foreground masks for " +
                         std::to_string(rig.size()) + " cameras");
  std::vector<CameraView> views(rig.size());
  for (size_t c = 0; c < rig.size(); ++c) {
    const camera::Camera& cam = rig[c];
    if (masks[c].width() != cam.width() || masks[c].height() != cam.height())
      throw InputError("visual hull", "camera " + cam.name(),
                       "foreground is " + std::to_string(masks[c].width()) + "x" +
                           std::to_string(masks[c].height()) + ", the calibration " +
                           std::to_string(cam.width()) + "x" + std::to_string(cam.height()));
    views[c].camera = &cam;
    views[c].any = !masks[c].None();
    if (views[c].any) {
      const cv::Mat background = 255 - masks[c].ToMat(255);  // zero on the foreground
      cv::distanceTransform(background, views[c].distance, cv::DIST_L2, 3, CV_32F);
    }
  }
  Footprint f;
  Eigen::Vector2d lo, hi;
  if (!ForegroundArea(views, masks, o, lo, hi)) return f;

  // Coarse search over the whole area, then a fine grid round the largest blob.
  Grid coarse;
  coarse.edge = o.coarse_mm;
  coarse.origin = Eigen::Vector3d(lo.x(), lo.y(), o.floor_z + o.coarse_mm / 2);
  coarse.nx = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / o.coarse_mm)) + 1);
  coarse.ny = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / o.coarse_mm)) + 1);
  coarse.nz = std::max(1, static_cast<int>(std::ceil(o.height_mm / o.coarse_mm)));
  Fill(coarse, views, o.tolerated_misses);
  const std::vector<int> rough = LargestBlob(coarse);
  if (rough.size() * std::pow(o.coarse_mm / 100.0, 3) < o.min_volume_l) return f;
  Eigen::Vector3d rmin = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d rmax = -rmin;
  for (const int i : rough) {
    const Eigen::Vector3d p =
        coarse.Centre(i % coarse.nx, (i / coarse.nx) % coarse.ny, i / (coarse.nx * coarse.ny));
    rmin = rmin.cwiseMin(p);
    rmax = rmax.cwiseMax(p);
  }
  Grid fine;
  fine.edge = o.fine_mm;
  const double margin = 1.5 * o.coarse_mm;
  fine.origin = Eigen::Vector3d(rmin.x() - margin, rmin.y() - margin, o.floor_z + o.fine_mm / 2);
  fine.nx = static_cast<int>(std::ceil((rmax.x() - rmin.x() + 2 * margin) / o.fine_mm)) + 1;
  fine.ny = static_cast<int>(std::ceil((rmax.y() - rmin.y() + 2 * margin) / o.fine_mm)) + 1;
  fine.nz = std::max(1, static_cast<int>(std::ceil(o.height_mm / o.fine_mm)));
  Fill(fine, views, o.tolerated_misses);
  const std::vector<int> blob = LargestBlob(fine);
  const double voxel_l = std::pow(o.fine_mm / 100.0, 3);
  if (blob.size() * voxel_l < o.min_volume_l) return f;

  std::vector<Eigen::Vector3d> points;
  points.reserve(blob.size());
  f.box_min.setConstant(std::numeric_limits<double>::infinity());
  f.box_max = -f.box_min;
  for (const int i : blob) {
    points.push_back(fine.Centre(i % fine.nx, (i / fine.nx) % fine.ny, i / (fine.nx * fine.ny)));
    f.box_min = f.box_min.cwiseMin(points.back());
    f.box_max = f.box_max.cwiseMax(points.back());
  }
  f.box_min.array() -= o.fine_mm / 2;
  f.box_max.array() += o.fine_mm / 2;
  f.found = true;
  f.voxels = static_cast<int>(blob.size());
  f.volume_l = blob.size() * voxel_l;
  f.top_z = f.box_max.z();
  Eigen::Vector2d sum = Eigen::Vector2d::Zero(), upper_sum = Eigen::Vector2d::Zero();
  int upper_n = 0;
  const double upper_from = o.floor_z + 0.3 * (f.top_z - o.floor_z);
  for (const Eigen::Vector3d& p : points) {
    sum += p.head<2>();
    if (p.z() >= upper_from) {
      upper_sum += p.head<2>();
      ++upper_n;
    }
  }
  f.centre = sum / static_cast<double>(points.size());
  f.upper_centre = upper_n > 0 ? Eigen::Vector2d(upper_sum / upper_n) : f.centre;
  // Principal axes of the upper half (torso, arms, head) on the floor.
  const double half = o.floor_z + 0.5 * (f.top_z - o.floor_z);
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  int n = 0;
  for (const Eigen::Vector3d& p : points)
    if (p.z() >= half) {
      mean += p.head<2>();
      ++n;
    }
  if (n >= 3) {
    mean /= n;
    for (const Eigen::Vector3d& p : points)
      if (p.z() >= half) {
        const Eigen::Vector2d d = p.head<2>() - mean;
        cov += d * d.transpose();
      }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov / n);
    f.major_axis = eig.eigenvectors().col(1).normalized();
    const double minor = std::max(eig.eigenvalues()[0], 1e-9);
    f.axis_ratio = std::sqrt(std::max(eig.eigenvalues()[1], minor) / minor);
  }
  const Eigen::Vector3d mid(f.centre.x(), f.centre.y(), 0.5 * (o.floor_z + f.top_z));
  for (const camera::Camera& cam : rig)
    if (cam.Projectable(mid) && cam.InImage(cam.Project(mid))) ++f.cameras_seeing;
  return f;
}

}  // namespace umbra::initialize
