#include "umbra/observe/appearance.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <unordered_set>

#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::observe {
namespace {

constexpr std::uint32_t kAllBits = 0xFFFFFFFFu;
constexpr double kTwoPi = 6.283185307179586;

std::uint32_t IntervalBits(int from, int to) {  // [from, to], 0 <= from <= to <= 31
  const std::uint32_t upto = to >= 31 ? kAllBits : ((1u << (to + 1)) - 1u);
  return upto & ~((1u << from) - 1u);
}

int Bin(int value) { return std::clamp(value, 0, 255) >> 3; }  // 256 levels / 32 bins

}  // namespace

HlsBins BinsOfBgr(const cv::Vec3b& bgr) {
  cv::Mat in(1, 1, CV_8UC3, cv::Scalar(bgr[0], bgr[1], bgr[2])), out;
  cv::cvtColor(in, out, cv::COLOR_BGR2HLS_FULL);
  const cv::Vec3b hls = out.at<cv::Vec3b>(0, 0);
  return {Bin(hls[0]), Bin(hls[1]), Bin(hls[2])};
}

ColourBits ColourOf(const HlsBins& b) {
  UMBRA_CHECK(b.h >= 0 && b.h < 32 && b.l >= 0 && b.l < 32 && b.s >= 0 && b.s < 32,
              "colour bin out of range");
  return {1u << b.h, 1u << b.l, 1u << b.s};
}

ColourBits Cuboid(int h0, int h1, int l0, int l1, int s0, int s1) {
  for (int v : {h0, h1, l0, l1, s0, s1})
    if (v < 0 || v >= kColourBins)
      throw InputError("colour cuboid", "", "bin " + std::to_string(v) + " is outside 0..31");
  if (l1 < l0 || s1 < s0)
    throw InputError("colour cuboid", "", "luminance and saturation intervals must not be empty");
  ColourBits c;
  c.h = h1 >= h0 ? IntervalBits(h0, h1) : (IntervalBits(h0, 31) | IntervalBits(0, h1));
  c.l = IntervalBits(l0, l1);
  c.s = IntervalBits(s0, s1);
  return c;
}

std::uint32_t DilateBits(std::uint32_t bits, int radius, bool circular) {
  if (radius <= 0 || bits == 0) return bits;
  if (radius >= 31) return kAllBits;
  std::uint32_t out = bits;
  for (int r = 1; r <= radius; ++r) {
    if (circular) {
      out |= (bits << r) | (bits >> (32 - r));
      out |= (bits >> r) | (bits << (32 - r));
    } else {
      out |= (bits << r) | (bits >> r);
    }
  }
  return out;
}

const DilationTables& DilationTables::Perception() {
  static const DilationTables tables = [] {
    DilationTables t;
    // Bins either side; 16 dilates hue all the way round, 31 covers every saturation bin.
    // Luminance bins 0-3 are near black, 28-31 near white (Fig. 5.2a, c).
    t.hue_by_luminance = {16, 16, 16, 12, 8, 5, 3, 2, 1, 1, 0, 0, 0, 0,  0,  0,
                          0,  0,  0,  0,  0, 0, 1, 1, 1, 2, 3, 5, 8, 12, 16, 16};
    // Hue at low saturation (Fig. 5.2b): greys have no hue.
    t.hue_by_saturation = {16, 16, 16, 10, 6, 4, 3, 2, 1, 1, 1, 0, 0, 0, 0, 0,
                           0,  0,  0,  0,  0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};
    t.saturation_by_luminance = {31, 31, 31, 16, 8, 5, 3, 2, 1, 1, 0, 0, 0, 0,  0,  0,
                                 0,  0,  0,  0,  0, 0, 0, 1, 1, 2, 3, 5, 8, 16, 31, 31};
    return t;
  }();
  return tables;
}

ColourLut::ColourLut(const Options& o, const DilationTables& t) : bits_(kColourVoxels) {
  for (int v = 0; v < kColourVoxels; ++v) {
    const HlsBins b = HlsBins::FromVoxel(v);
    const ColourBits c = ColourOf(b);
    const int hue = std::max(t.hue_by_luminance[b.l], t.hue_by_saturation[b.s]) + o.extra_hue;
    const int sat = t.saturation_by_luminance[b.l] + o.extra_saturation;
    bits_[v] = {DilateBits(c.h, hue, /*circular=*/true),
                DilateBits(c.l, o.extra_luminance, /*circular=*/false),
                DilateBits(c.s, sat, /*circular=*/false)};
  }
}

cv::Mat VoxelImage(const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3)
    throw InputError("image", "", "colour appearance needs 8-bit BGR images");
  cv::Mat hls;
  cv::cvtColor(bgr, hls, cv::COLOR_BGR2HLS_FULL);
  cv::Mat out(bgr.size(), CV_16U);
  for (int y = 0; y < hls.rows; ++y) {
    const cv::Vec3b* in = hls.ptr<cv::Vec3b>(y);
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    for (int x = 0; x < hls.cols; ++x)
      o[x] = static_cast<std::uint16_t>(((in[x][0] >> 3) << 10) | ((in[x][1] >> 3) << 5) |
                                        (in[x][2] >> 3));
  }
  return out;
}

// ---- TriangleColours -------------------------------------------------------------------------

TriangleColours::TriangleColours(const Options& options)
    : options_(options),
      stats_(body::SurfaceTemplate::Get().num_triangles()),
      cuboids_(stats_.size()) {}

int TriangleColours::num_learned() const {
  return static_cast<int>(
      std::count_if(stats_.begin(), stats_.end(), [](const Stats& s) { return s.n > 0; }));
}

Eigen::Vector3d TriangleColours::MeanBins(int t) const {
  const Stats& s = stats_[t];
  if (s.n <= 0) return Eigen::Vector3d::Zero();
  double h = std::atan2(s.sin_h, s.cos_h) / kTwoPi * kColourBins;
  if (h < 0) h += kColourBins;
  return {h, s.l / s.n, s.s / s.n};
}

cv::Vec3b TriangleColours::MeanBgr(int t) const {
  if (stats_[t].n <= 0) return {0, 0, 0};
  const Eigen::Vector3d m = MeanBins(t);
  cv::Mat hls(
      1, 1, CV_8UC3,
      cv::Scalar(std::clamp(m.x() * 8 + 4, 0.0, 255.0), std::clamp(m.y() * 8 + 4, 0.0, 255.0),
                 std::clamp(m.z() * 8 + 4, 0.0, 255.0)));
  cv::Mat bgr;
  cv::cvtColor(hls, bgr, cv::COLOR_HLS2BGR_FULL);
  return bgr.at<cv::Vec3b>(0, 0);
}

bool TriangleColours::AddSample(int t, const HlsBins& b) {
  Stats& s = stats_[t];
  const double angle = kTwoPi * b.h / kColourBins;
  if (s.n >= options_.min_samples) {
    // Only colours reasonably close to the current mean (5.1.2).
    const double ml = s.l / s.n, ms = s.s / s.n;
    const double sl = std::sqrt(std::max(0.0, s.l2 / s.n - ml * ml));
    const double ss = std::sqrt(std::max(0.0, s.s2 / s.n - ms * ms));
    const double k = options_.outlier_sigmas, m = options_.outlier_min_bins;
    if (std::abs(b.l - ml) > std::max(k * sl, m) || std::abs(b.s - ms) > std::max(k * ss, m))
      return false;
    const double r = std::hypot(s.cos_h, s.sin_h) / s.n;
    if (r > 0.5 && ms >= 4) {  // a meaningful hue: compare it too
      const double mean_angle = std::atan2(s.sin_h, s.cos_h);
      double d = std::abs(std::remainder(angle - mean_angle, kTwoPi)) / kTwoPi * kColourBins;
      const double sh = std::sqrt(std::max(0.0, -2.0 * std::log(r))) / kTwoPi * kColourBins;
      if (d > std::max(k * sh, m)) return false;
    }
  }
  if (s.n >= options_.max_samples) {  // forget slowly
    const double f = (options_.max_samples - 1) / s.n;
    s.n *= f;
    s.cos_h *= f;
    s.sin_h *= f;
    s.l *= f;
    s.l2 *= f;
    s.s *= f;
    s.s2 *= f;
  }
  s.n += 1;
  s.cos_h += std::cos(angle);
  s.sin_h += std::sin(angle);
  s.l += b.l;
  s.l2 += double(b.l) * b.l;
  s.s += b.s;
  s.s2 += double(b.s) * b.s;
  Refresh(t);
  return true;
}

void TriangleColours::Refresh(int t) {
  const Stats& s = stats_[t];
  const double k = options_.cuboid_sigmas;
  const int minb = options_.cuboid_min_bins;
  const double ml = s.l / s.n, ms = s.s / s.n;
  const double sl = std::sqrt(std::max(0.0, s.l2 / s.n - ml * ml));
  const double ss = std::sqrt(std::max(0.0, s.s2 / s.n - ms * ms));
  auto interval = [&](double mean, double sd) {
    const int half = std::max(minb, static_cast<int>(std::ceil(k * sd)));
    const int c = static_cast<int>(std::lround(mean));
    return std::pair{std::clamp(c - half, 0, 31), std::clamp(c + half, 0, 31)};
  };
  const auto [l0, l1] = interval(ml, sl);
  const auto [s0, s1] = interval(ms, ss);
  const double r = std::hypot(s.cos_h, s.sin_h) / s.n;
  ColourBits c;
  if (r < 1e-6) {
    c.h = kAllBits;
  } else {
    const double sh = std::sqrt(std::max(0.0, -2.0 * std::log(r))) / kTwoPi * kColourBins;
    const int half = std::max(minb, static_cast<int>(std::ceil(k * sh)));
    double mh = std::atan2(s.sin_h, s.cos_h) / kTwoPi * kColourBins;
    if (mh < 0) mh += kColourBins;
    const int centre = static_cast<int>(std::lround(mh)) % kColourBins;
    c.h = half >= 16 ? kAllBits : DilateBits(1u << centre, half, /*circular=*/true);
  }
  c.l = IntervalBits(l0, l1);
  c.s = IntervalBits(s0, s1);
  cuboids_[t] = c;
}

int TriangleColours::Learn(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world,
                           const body::SurfaceMesh& surface,
                           const render::TriangleIndexImage& index, const cv::Mat& voxels,
                           const image::Mask* usable) {
  UMBRA_CHECK(
      voxels.type() == CV_16U && voxels.cols == index.width() && voxels.rows == index.height(),
      "voxel image and triangle-index image differ");
  const cv::Rect box = index.bounds();
  // Which triangles face the camera: decided once per triangle drawn.
  std::vector<std::int8_t> facing(stats_.size(), -1);
  const double cos_max = std::cos(math::DegToRad(options_.max_view_angle_deg));
  const Eigen::Vector3f eye = camera.Centre().cast<float>();
  int added = 0;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const std::uint16_t* vox = voxels.ptr<std::uint16_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const std::int32_t t = index.at(x, y);
      if (t == render::kNoTriangle) continue;
      if (usable && !usable->Get(x, y)) continue;
      if (facing[t] < 0) {
        const Eigen::Vector3i& tri = surface.triangles[t];
        const Eigen::Vector3f a = world[tri[0]], b = world[tri[1]], c = world[tri[2]];
        const Eigen::Vector3f n = (b - a).cross(c - a);
        const Eigen::Vector3f v = eye - (a + b + c) / 3.0f;
        const double denom = double(n.norm()) * v.norm();
        // Either winding: the visible side of a closed part faces the camera anyway.
        facing[t] = denom > 0 && std::abs(n.dot(v)) / denom >= cos_max;
      }
      if (!facing[t]) continue;
      added += AddSample(t, HlsBins::FromVoxel(vox[x]));
    }
  }
  return added;
}

std::vector<std::uint8_t> TriangleColours::HumanLookup(const ColourLut& lut,
                                                       const body::PartMask& parts) const {
  // Many triangles share a cuboid: test each distinct one once.
  struct Hash {
    size_t operator()(const ColourBits& c) const {
      return (size_t(c.h) * 0x9E3779B97F4A7C15ull) ^ (size_t(c.l) << 32) ^ c.s;
    }
  };
  std::unordered_set<ColourBits, Hash> distinct;
  const body::SurfaceTemplate& layout = body::SurfaceTemplate::Get();
  for (int part = 0; part < body::kNumParts; ++part) {
    if (!parts.test(part)) continue;
    const int t0 = layout.part_first_triangle(part);
    for (int t = t0; t < t0 + layout.part_num_triangles(part); ++t)
      if (stats_[t].n > 0) distinct.insert(cuboids_[t]);
  }
  std::vector<std::uint8_t> human(kColourVoxels, 0);
  for (int v = 0; v < kColourVoxels; ++v)
    for (const ColourBits& d : distinct)
      if (IsSimilar(lut[v], d)) {
        human[v] = 1;
        break;
      }
  return human;
}

void CountAppearance(const render::TriangleIndexImage& index, const cv::Mat& voxels,
                     const ColourLut& lut, const TriangleColours& colours,
                     const image::Mask* blocked, std::int64_t& drawn, std::int64_t& dissimilar,
                     const std::vector<std::uint8_t>* counted) {
  const cv::Rect box = index.bounds();
  for (int y = box.y; y < box.y + box.height; ++y) {
    const std::uint16_t* vox = voxels.ptr<std::uint16_t>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      const std::int32_t t = index.at(x, y);
      if (t == render::kNoTriangle || (counted && !(*counted)[t])) continue;
      if (blocked && blocked->Get(x, y)) continue;  // Eq. 5.6
      // A triangle that never faced a camera has learned nothing: its pixels say nothing.
      const ColourBits& d = colours.Distribution(t);
      if (d.empty()) continue;
      ++drawn;
      dissimilar += !IsSimilar(lut[vox[x]], d);
    }
  }
}

Eigen::VectorXd CombinedWeights(const Eigen::VectorXd& es, const Eigen::VectorXd& ea, double alpha,
                                double beta) {
  if (es.size() != ea.size())
    throw InputError("weights", "", "shape and appearance errors differ in count");
  auto normalised = [](const Eigen::VectorXd& e) {  // Eq. 5.2, 5.3 (as Eq. 4.27)
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (double v : e)
      if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    Eigen::VectorXd w(e.size());
    for (Eigen::Index i = 0; i < e.size(); ++i)
      w[i] = !std::isfinite(e[i]) ? 0.0 : hi > lo ? 1.0 - (e[i] - lo) / (hi - lo) : 1.0;
    return w;
  };
  return alpha * normalised(es) + beta * normalised(ea);  // Eq. 5.4
}

}  // namespace umbra::observe
