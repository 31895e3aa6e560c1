// Where the person stands, from the silhouettes alone: a visual hull on a voxel grid over the
// floor (not in the thesis; a first step of the automatic initialisation of its open problem
// 7.2). A voxel is occupied when it projects onto the foreground of every camera that sees it,
// less one when four or more see it (one camera's segmentation may miss a limb; three must
// agree, since two views leave wide wedges round the body), and at least two cameras see it.
// The occupied voxels' largest connected blob is the person: its
// footprint's centre, its top and the principal axes of its upper half.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "umbra/camera/rig.h"
#include "umbra/image/mask.h"

namespace umbra::initialize {

struct HullOptions {
  double floor_z = 0;         // mm, world
  double height_mm = 2200;    // the grid spans floor_z .. floor_z + height_mm
  double coarse_mm = 100;     // voxel edge of the search over the whole visible floor
  double fine_mm = 30;        // voxel edge of the grid round the person found
  double reach_mm = 10000;    // the floor searched lies within this distance of some camera
  int tolerated_misses = 1;   // cameras whose foreground may miss a voxel (when >= 4 see it)
  double min_volume_l = 8.0;  // smaller blobs are not a person (litres)
};

struct Footprint {
  bool found = false;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // centroid of the blob's voxels, floor x/y
  // Centroid of the voxels above the lower 30 % of the blob's height (no feet, no shadows).
  Eigen::Vector2d upper_centre = Eigen::Vector2d::Zero();
  double top_z = 0;     // top of the highest occupied voxel, mm
  double volume_l = 0;  // litres
  int voxels = 0;       // of the fine grid
  // Principal axes of the upper half's voxels on the floor: the major axis (unit) and the ratio
  // of the spreads along the major and the minor axis (>= 1; near 1: no preferred direction).
  Eigen::Vector2d major_axis = Eigen::Vector2d::UnitX();
  double axis_ratio = 1;
  Eigen::Vector3d box_min = Eigen::Vector3d::Zero();  // bounding box of the blob, mm
  Eigen::Vector3d box_max = Eigen::Vector3d::Zero();
  int cameras_seeing = 0;  // cameras whose view holds the blob's centre at mid height
};

// The footprint of the foreground `masks` (one per camera of `rig`, in rig order). `found` is
// false when no blob of at least min_volume_l exists (no foreground, or no two cameras agree).
// Throws InputError when the mask count or a mask size does not match the rig.
Footprint FindFootprint(const camera::Rig& rig, const std::vector<image::Mask>& masks,
                        const HullOptions& options = {});

}  // namespace umbra::initialize
