// Colour appearance (thesis 5.1): a fast approximate colour representation with bitmasks and
// a colour distribution per surface triangle of the human model.
//
// Colours live in HLS space (hue, luminance, saturation; OpenCV's full-range 8-bit HLS, every
// channel 0..255) cut into 32 bins a channel. A colour C is one bit per channel, a distribution D
// a cuboid of voxels: an interval of set bits per channel (circular for hue). isSimilar(C, D) is
// three bitwise ANDs that must all be non-zero (5.1.1). Before comparing, the test colour is
// dilated where a channel means little to human perception: hue and saturation at very dark or
// very bright luminance, hue at low saturation (Fig. 5.2); the dilated masks of all 32768 voxels
// are precomputed in a look-up table (ColourLut).
//
// TriangleColours holds a distribution per surface triangle, learned from images with a known
// pose through the z-buffered triangle-index rendering (render/triangle_index.h): only visible
// triangles that face the camera learn, and only colours near their current mean (5.1.2). The
// appearance error of a pose is the share of its projected model pixels whose image colour is
// not similar to the colour of the triangle drawn there (Eq. 5.1); shape and appearance weights
// combine as w = alpha w_s + beta w_a (Eq. 5.2-5.4).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "umbra/body/kinematics.h"
#include "umbra/camera/camera.h"
#include "umbra/image/mask.h"
#include "umbra/render/triangle_index.h"

namespace umbra::observe {

inline constexpr int kColourBins = 32;
inline constexpr int kColourVoxels = kColourBins * kColourBins * kColourBins;  // 32768

// Bin indices of one colour, each 0..31.
struct HlsBins {
  int h = 0, l = 0, s = 0;
  // The voxel number h * 1024 + l * 32 + s.
  int Voxel() const { return (h << 10) | (l << 5) | s; }
  static HlsBins FromVoxel(int voxel) { return {voxel >> 10, (voxel >> 5) & 31, voxel & 31}; }
};

// The bins of an 8-bit BGR colour.
HlsBins BinsOfBgr(const cv::Vec3b& bgr);

// One bitmask per channel (bit i = bin i). A colour has one bit set per channel, a cuboid
// distribution an interval (circular for hue).
struct ColourBits {
  std::uint32_t h = 0, l = 0, s = 0;
  bool empty() const { return h == 0 || l == 0 || s == 0; }
  friend bool operator==(const ColourBits&, const ColourBits&) = default;
};

// The single-voxel bitmasks of `bins`.
ColourBits ColourOf(const HlsBins& bins);
// A cuboid: hue bins from h0 up to h1 going round (h1 < h0 wraps past 31), luminance [l0, l1]
// and saturation [s0, s1]. Throws InputError when a bin is outside 0..31 or l1 < l0, s1 < s0.
ColourBits Cuboid(int h0, int h1, int l0, int l1, int s0, int s1);

// isSimilar (5.1.1): every channel shares at least one bin.
inline bool IsSimilar(const ColourBits& c, const ColourBits& d) {
  return (c.h & d.h) != 0 && (c.l & d.l) != 0 && (c.s & d.s) != 0;
}

// Sets every bit within `radius` bins of a set bit; circular wraps round (hue).
std::uint32_t DilateBits(std::uint32_t bits, int radius, bool circular);

// The minimal dilations of a test colour by human perception (Fig. 5.2), in bins either side:
// hue by luminance bin, hue by saturation bin, saturation by luminance bin. The thesis shows them
// as curves estimated in a perception experiment; these tables follow their shape: hue and
// saturation lose all meaning at the darkest and brightest luminance bins (full dilation, as the
// "very dark red" of Table 5.1), hue at the least saturated bins, and neither is dilated in the
// middle (the "bright red" of Table 5.1 keeps single bits).
struct DilationTables {
  std::array<int, kColourBins> hue_by_luminance{};
  std::array<int, kColourBins> hue_by_saturation{};
  std::array<int, kColourBins> saturation_by_luminance{};
  static const DilationTables& Perception();
};

// The dilated bitmasks of every voxel: the perception tables plus optional dilations that
// loosen the comparison (e.g. luminance, to allow for brightness changes; Table 5.1 row 2).
class ColourLut {
 public:
  struct Options {
    int extra_hue = 0;
    int extra_luminance = 0;
    int extra_saturation = 0;
  };
  ColourLut() : ColourLut(Options{}) {}
  explicit ColourLut(const Options& options,
                     const DilationTables& tables = DilationTables::Perception());
  const ColourBits& operator[](int voxel) const { return bits_[voxel]; }
  // The test colour of an 8-bit BGR pixel.
  const ColourBits& Of(const cv::Vec3b& bgr) const { return bits_[BinsOfBgr(bgr).Voxel()]; }

 private:
  std::vector<ColourBits> bits_;  // kColourVoxels
};

// Two observed colours look alike: their dilated masks overlap (symmetric by construction).
inline bool ColoursAlike(const ColourLut& lut, const cv::Vec3b& a, const cv::Vec3b& b) {
  return IsSimilar(lut.Of(a), lut.Of(b));
}

// The voxel number of every pixel of an 8-bit BGR image (CV_16U): the frame's colours C_I,
// converted once per frame; ColourLut gives their dilated bitmasks.
cv::Mat VoxelImage(const cv::Mat& bgr);

// A colour distribution per surface triangle (5.1.2).
class TriangleColours {
 public:
  struct Options {
    // Triangles learn only when the angle between their normal and the line of sight is below
    // this (facing the camera).
    double max_view_angle_deg = 60.0;
    // After `min_samples` samples a colour is accepted only within `outlier_sigmas` standard
    // deviations (at least `outlier_min_bins` bins) of the triangle's mean, per channel.
    int min_samples = 6;
    double outlier_sigmas = 3.0;
    double outlier_min_bins = 3.0;
    // The cuboid spans the mean +- `cuboid_sigmas` standard deviations, at least
    // `cuboid_min_bins` either side.
    double cuboid_sigmas = 2.0;
    int cuboid_min_bins = 1;
    // Samples beyond this count are down-weighted, so the model follows slow changes.
    double max_samples = 400.0;
  };

  TriangleColours() : TriangleColours(Options{}) {}
  explicit TriangleColours(const Options& options);

  int num_triangles() const { return static_cast<int>(stats_.size()); }
  // Triangles that have learned at least one colour.
  int num_learned() const;
  // Samples a triangle has learned (down-weighted, so fractional after many).
  double samples(int triangle) const { return stats_[triangle].n; }

  // Learns from one camera image: `index` is the triangle-index rendering of the posed body
  // (world vertices `world`) in `camera`, `voxels` the frame's VoxelImage, `usable` the pixels
  // that may teach (e.g. foreground and not blocked; empty = all). Returns the samples added.
  int Learn(const camera::Camera& camera, const std::vector<Eigen::Vector3f>& world,
            const body::SurfaceMesh& surface, const render::TriangleIndexImage& index,
            const cv::Mat& voxels, const image::Mask* usable = nullptr);
  // Adds one colour sample to a triangle (no checks but the outlier test).
  bool AddSample(int triangle, const HlsBins& bins);

  // The cuboid D_HLS of a triangle (empty bits when it learned nothing).
  const ColourBits& Distribution(int triangle) const { return cuboids_[triangle]; }
  // The mean colour of a triangle, bins (hue may be fractional), for pictures.
  Eigen::Vector3d MeanBins(int triangle) const;
  // The 8-bit BGR colour at the centre of the triangle's cuboid (black when unlearned).
  cv::Vec3b MeanBgr(int triangle) const;

  // The human-appearance look-up table behind I_H (5.2.1): per voxel, whether its dilated test
  // colour is similar to the distribution of any learned triangle (of the parts in `parts`).
  std::vector<std::uint8_t> HumanLookup(const ColourLut& lut,
                                        const body::PartMask& parts = body::PartMask().set()) const;

 private:
  struct Stats {
    double n = 0, cos_h = 0, sin_h = 0, l = 0, l2 = 0, s = 0, s2 = 0;
  };
  void Refresh(int triangle);
  Options options_;
  std::vector<Stats> stats_;
  std::vector<ColourBits> cuboids_;
};

// The appearance error of Eq. 5.1 for one camera: of the model pixels drawn in `index` and not
// blocked (`blocked` set = ignored; may be null), the share whose image colour (the LUT's bits of
// `voxels`) is not similar to the distribution of the triangle drawn there. `drawn` gets the
// number of model pixels counted and `dissimilar` those that differ (both summed over cameras by
// the caller: Eq. 5.1 over all views is sum dissimilar / sum drawn). With `counted` (per
// triangle, non-zero = counted) only those triangles' pixels count; the others were drawn as
// occluders.
void CountAppearance(const render::TriangleIndexImage& index, const cv::Mat& voxels,
                     const ColourLut& lut, const TriangleColours& colours,
                     const image::Mask* blocked, std::int64_t& drawn, std::int64_t& dissimilar,
                     const std::vector<std::uint8_t>* counted = nullptr);

// Eq. 5.2-5.4: the combined weights of a particle set from its shape errors and appearance
// errors, w = alpha w_s + beta w_a with each term normalised over the set as in Eq. 4.27. The
// thesis uses alpha = 0.7, beta = 0.3. Sizes must agree (InputError otherwise).
Eigen::VectorXd CombinedWeights(const Eigen::VectorXd& shape_errors,
                                const Eigen::VectorXd& appearance_errors, double alpha = 0.7,
                                double beta = 0.3);

}  // namespace umbra::observe
