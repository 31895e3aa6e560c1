// The observation at half resolution, for the coarse levels of detail of SilhouetteError
// (coarse-to-fine evaluation, docs/performance.md "Coarse to fine").
//
// Level l + 1 halves level l: every camera's image size (rounded down; an odd last row or
// column is dropped) and its focal lengths, with the principal point moved so that a point
// projects to the half-resolution pixel that covers its full-resolution one. With integer
// pixel coordinates at pixel centres (camera.h), full pixels 2X and 2X + 1 make up half pixel
// X, so u_half = (u + 0.5) / 2 - 0.5: fx' = fx / 2, cx' = (cx + 0.5) / 2 - 0.5 (the same for
// y). Distortion acts on normalised coordinates and is unchanged.
#pragma once

#include "umbra/camera/camera.h"
#include "umbra/camera/rig.h"
#include "umbra/image/mask.h"

namespace umbra::observe {

// The camera at half resolution (see the file comment). InputError (from the Camera
// constructor) when the image is smaller than 2 x 2.
camera::Camera HalfCamera(const camera::Camera& camera);
camera::Rig HalfRig(const camera::Rig& rig);

// A mask at half resolution: a pixel is set when at least `min_set` (1-4) of the 2 x 2 pixels
// it covers are. 2 (the default) keeps a limb one full pixel wide only where it covers half of
// the coarse pixels, so the coarse area is about a quarter of the full one. O(set pixels).
image::Mask HalfMask(const image::Mask& mask, int min_set = 2);

}  // namespace umbra::observe
