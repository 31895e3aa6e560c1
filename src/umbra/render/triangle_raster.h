// The z-buffer rasteriser's core, one triangle at a time (used by the capture studio's renderer
// and by the triangle-index rendering of the colour appearance model, thesis 5.1.2).
//
// Pixel convention (camera.h): integer coordinates are pixel centres; a pixel is covered when its
// centre lies inside the projected triangle (edges inclusive). Depth is the camera-frame z in mm
// and is interpolated perspective-correctly (1/z is linear in the image), as are the attributes.
#pragma once

#include <algorithm>
#include <cmath>

namespace umbra::render {

// Nearest distance in front of a camera that is drawn, mm; triangles crossing it are clipped.
inline constexpr float kNearPlaneMm = 50.0f;

// A projected vertex: pixel (x, y) and camera depth z (mm, > 0).
struct ScreenPoint {
  float x, y, z;
};

// Calls fragment(x, y, z, b0, b1, b2) for every pixel centre (x, y) inside the triangle abc that
// lies in [0, width) x [0, height); z is the perspective-correct depth and b the
// perspective-correct barycentric weights of a, b, c. Degenerate triangles draw nothing.
template <class Fragment>
void RasterizeTriangle(const ScreenPoint& a, const ScreenPoint& b, const ScreenPoint& c, int width,
                       int height, Fragment&& fragment) {
  const float area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  if (!(std::abs(area) > 1e-9f)) return;
  const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}))));
  const int x1 = std::min(width - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}))));
  const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}))));
  const int y1 = std::min(height - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}))));
  if (x0 > x1 || y0 > y1) return;
  const float inv_area = 1.0f / area;
  const float iza = 1.0f / a.z, izb = 1.0f / b.z, izc = 1.0f / c.z;
  // Edge functions w_a (opposite a), w_b, w_c as affine functions of (x, y), normalised by the
  // signed area so that inside means all >= 0 for either winding.
  const float wa_dx = (b.y - c.y) * inv_area, wa_dy = (c.x - b.x) * inv_area;
  const float wb_dx = (c.y - a.y) * inv_area, wb_dy = (a.x - c.x) * inv_area;
  const float wa0 = ((b.x - x0) * (c.y - y0) - (b.y - y0) * (c.x - x0)) * inv_area;
  const float wb0 = ((c.x - x0) * (a.y - y0) - (c.y - y0) * (a.x - x0)) * inv_area;
  constexpr float kEps = -1e-6f;
  for (int y = y0; y <= y1; ++y) {
    const float dy = static_cast<float>(y - y0);
    float wa = wa0 + dy * wa_dy;
    float wb = wb0 + dy * wb_dy;
    for (int x = x0; x <= x1; ++x, wa += wa_dx, wb += wb_dx) {
      const float wc = 1.0f - wa - wb;
      if (wa < kEps || wb < kEps || wc < kEps) continue;
      const float la = wa * iza, lb = wb * izb, lc = wc * izc;
      const float iz = la + lb + lc;
      const float z = 1.0f / iz;
      fragment(x, y, z, la * z, lb * z, lc * z);
    }
  }
}

}  // namespace umbra::render
