// Morphology on run-length masks: dilation, erosion, opening, closing (for cleaning foreground
// masks before they enter the observation model, thesis 4.3).
//
// Structuring elements of radius r are (2r+1) x (2r+1), centred:
//  * kSquare: the full square (cv::MORPH_RECT).
//  * kDisc: OpenCV's cv::MORPH_ELLIPSE of that size, i.e. row dy holds |dx| <= round(sqrt(r^2 -
//    dy^2)); results equal cv::dilate / cv::erode / cv::morphologyEx with that kernel exactly.
// Border: as OpenCV's default, pixels outside the image count as clear for Dilate and as set
// for Erode. A negative radius throws umbra::InputError (source "mask"); r = 0 is the identity.
//
// Cost: on run-length rows O(r * runs log) (each output row merges the runs of its 2r+1
// neighbours), which is the fast path for silhouettes. Raw segmentation output with salt noise
// has so many runs that bit-packed rows win by 30x or more (bench/bench_mask.cc), so masks with
// more than one run per 8 words of 64 pixels are converted, processed 64 pixels at a time, and
// converted back; the result is the same.
#pragma once

#include <vector>

#include "umbra/image/mask.h"

namespace umbra::image {

enum class StructuringElement { kSquare, kDisc };

// Half-widths of the element's rows dy = -r..r (index dy + r).
std::vector<int> StructuringElementHalfWidths(StructuringElement shape, int radius);

Mask Dilate(const Mask& a, int radius, StructuringElement shape = StructuringElement::kSquare);
Mask Erode(const Mask& a, int radius, StructuringElement shape = StructuringElement::kSquare);
// Erode then dilate: removes specks thinner than the element.
Mask Open(const Mask& a, int radius, StructuringElement shape = StructuringElement::kSquare);
// Dilate then erode: closes gaps and holes thinner than the element.
Mask Close(const Mask& a, int radius, StructuringElement shape = StructuringElement::kSquare);

namespace internal {
// The run-length path of Dilate alone, and the rule choosing bit-packed rows instead (for the
// benchmarks and tests).
Mask DilateRuns(const Mask& a, int radius, StructuringElement shape);
bool PreferBits(const Mask& a);
}  // namespace internal

}  // namespace umbra::image
