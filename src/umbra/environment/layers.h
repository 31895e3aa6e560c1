// Layered environment models (thesis 5.2): 2D layers per camera that say which pixels the
// observation model may use.
//
//  * I_B, the blocking layer: set (1) where pixels are processed, unset where a static occluder
//    (a table, car bars) may hide the person. Drawn by the user as polygons per camera
//    (capture.toml `blocking`) or, in a simulated scene, projected from the occluder boxes.
//  * I_H, the human appearance mask: set where a pixel's colour resembles a colour of the
//    person's learned appearance model (observe::TriangleColours::HumanLookup, 5.2.1).
//
// Every frame:  I_F'  = AND(I_F, I_H)                      (Eq. 5.7, non-human foreground out)
//               I_B'  = AND(I_B, NOT(DIFF(I_F, I_F')))     (Eq. 5.8, and blocked: it may occlude)
//               I_B'' = OR(I_B', I_F')                     (Eq. 5.9, human-looking foreground is
//                                                           never blocked, even over a table)
// and the shape and appearance errors are computed on AND(I_F', I_B'') and AND(I_P, I_B'')
// (Eq. 5.5, 5.6): observe::SilhouetteError::SetFrame takes NOT(I_B'') as its blocked mask.
//
// With several people each one's rendered model is a dynamic occluder of the others (5.3.4):
// PersonOcclusion blocks, for one person, the pixels another person's model covers.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "umbra/camera/camera.h"
#include "umbra/image/mask.h"
#include "umbra/io/capture.h"

namespace umbra::environment {

using Polygon = std::vector<Eigen::Vector2d>;

// The pixels (centres) inside any of `polygons` (even-odd per polygon, then united). Throws
// InputError(source, "polygon N", ...) for a polygon of fewer than 3 points or a non-finite
// coordinate.
image::Mask PolygonMask(const std::vector<Polygon>& polygons, int width, int height,
                        const std::string& source);

// The convex hull of each box's projection into `camera` (boxes with a corner behind the camera
// are left out).
std::vector<Polygon> BoxPolygons(const camera::Camera& camera,
                                 const std::vector<io::CaptureBox>& boxes);

// I_B of camera `camera_index` of a capture: NOT(the camera's blocking polygons), or, when it
// has none, NOT(the projections of scene.occluder_boxes); all set when neither is given.
// `grow_px` widens the blocked region (calibration and polygon slack).
image::Mask BlockingLayer(const io::Capture& capture, int camera_index, int grow_px = 0);

// I_H: pixels whose voxel (observe::VoxelImage) is human-looking in `human_lookup`
// (kColourVoxels entries, non-zero = human).
image::Mask HumanMask(const cv::Mat& voxels, const std::vector<std::uint8_t>& human_lookup);

struct Layers {
  image::Mask foreground;  // I_F' (Eq. 5.7)
  image::Mask processed;   // I_B'' (Eq. 5.9)
  image::Mask removed;     // DIFF(I_F, I_F'): the foreground judged not human
  // NOT(I_B''): what observe::SilhouetteError::SetFrame takes as blocked.
  image::Mask Blocked() const { return image::Not(processed); }
};

struct LayerOptions {
  // Non-human regions smaller than this (pixels, 8-connected) stay foreground: single pixels of
  // the person that the appearance model does not know are noise, not a door.
  std::int64_t min_removed_area = 0;
  // Grow the removed regions by this many pixels before blocking them (their borders mix colours).
  int grow_removed_px = 0;
};

// Eq. 5.7-5.9 for one camera. `blocking` is I_B (set = processed; empty mask = all processed),
// `human` is I_H (empty mask = everything looks human: only the static layer applies). Throws
// InputError when sizes differ.
Layers ApplyLayers(const image::Mask& foreground, const image::Mask& blocking,
                   const image::Mask& human, const LayerOptions& options = {});

// Several people (5.3.4): the pixels that must not count for person k because person j covers
// them. `other` is j's rendered silhouette; when j is in front of k (nearer the camera) all of it
// is blocked (k may be hidden there); when j is behind, k is seen in front wherever k is, so only
// the pixels that do not look like k (`looks_like_self` unset; an empty mask = nothing does) are
// blocked. `grow_px` widens `other` (estimates are a few pixels off). Returns the mask of pixels
// to block (set = ignored).
image::Mask PersonOcclusion(const image::Mask& other, bool other_in_front,
                            const image::Mask& looks_like_self, int grow_px = 2);

// A 0/255 picture helper: the layers of one camera as a colour image (grey = blocked,
// white = foreground kept, red = foreground removed as not human).
cv::Mat LayersPicture(const Layers& layers);

}  // namespace umbra::environment
