// The anthropometric surface template (thesis 3.1.2) and its instantiation for one subject.
//
// RAMSIS's 962-vertex mesh is proprietary; this template is built the same way: each body part
// carries a stack of planar slices, each slice a ring of K vertices on a superellipse, scaled
// per direction by the six factors (t+, t-, n+, n-, b+, b-) of Eq. 3.15. Consecutive rings of
// a part are stitched into a band of triangles and the two end rings are closed by a cap
// vertex that sticks out along the stacking axis by the end slice's +/- scale, so every part
// mesh is closed. Neighbouring parts overlap (end rings and caps reach into the neighbour) so
// that no gaps open when joints bend.
//
// Radii: ANSUR II (2012) means of the men with stature 1720-1780 mm and weight 70-86 kg
// (n = 625; stature 1748 mm, 79 kg): e.g. thigh circumference 602, calf 381, ankle 224,
// wrist 173, neck 388, head 572, chest 1019, waist 889, buttock 986 mm; breadths and depths
// of chest (283/243), waist (311/222) and hips (336); head 154 x 199; foot 270 x 100; hand
// 192 x 87. In the null pose with the pelvis at z = 1000 the top of the skull KO0 is at 1803.5,
// so the floor (and the soles) lie at z = 1803.5 - 1748 = 55; heights below are given in that
// frame.
#include "umbra/body/surface.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

// One slice of the table. Scales are in mm (t+, t-, n+, n-, b+, b-). The scales along the
// stacking axis are only used by the first (-) and last (+) slice of a part, where they set
// how far the cap vertex sticks out; inner slices carry kU there.
struct SliceRow {
  int part;
  std::array<LengthTerm, 3> origin;  // in the part frame (t, n, b)
  double tau;                        // Eq. 3.16
  std::array<double, 6> scales;      // t+, t-, n+, n-, b+, b-
  int ring;                          // vertices on the ring (a multiple of 4)
  double exponent;                   // superellipse exponent: 2 = ellipse, larger = boxier
};

constexpr LengthTerm L(double coef, int index) { return {coef, index}; }
constexpr LengthTerm Z{0.0, 0};
constexpr double kU = 1.0;  // an unused stacking-axis scale (kept > 0)

// The slice table. Rings lie perpendicular to the part's t axis, except for the thorax BRK
// (t forward, n up) whose rings are horizontal, perpendicular to n (see StackAxis). Paired
// limbs are listed for the left side only; MirrorRow derives the right side. In the null pose
// (kinematics.h): spine parts t = up, n = forward, b = left; thighs and shins t = down,
// n = forward, b = right (medial for the left leg); feet and toes t = forward, n = up,
// b = right; clavicle SBL and left arm t = outwards (10 deg down), n = forward, b = down.
// Rows of a part are ordered along the stacking axis; comments give null-pose positions (mm).
const std::vector<SliceRow>& LeftTable() {
  // clang-format off
  static const std::vector<SliceRow> rows = {
    // part origin t      n            b  tau       t+   t-   n+   n-   b+   b-    K  exp
    // Pelvis BEC (origin between the hip joints, z = 1000): crotch to iliac crest; t by l3. Slices
    // at z = 887, 947, 1016, 1097.
    {kBEC, {L(-0.70, 3),  Z,            Z}, 0.0,  { kU,  25,  55, 115,  95,  95}, 16, 2.2},
    {kBEC, {L(-0.33, 3),  Z,            Z}, 0.0,  { kU,  kU,  85, 145, 168, 168}, 16, 2.7},
    {kBEC, {L(0.10, 3),   Z,            Z}, 0.0,  { kU,  kU, 102, 138, 165, 165}, 16, 2.7},
    {kBEC, {L(0.60, 3),   Z,            Z}, 0.0,  { 10,  kU, 112, 113, 152, 152}, 16, 2.5},
    // Lower lumbar spine ULW (spine at x = -58, z = 1042): lower abdomen; t by l6. Slices at z =
    // 1030, 1142.
    {kULW, {L(-0.15, 6),  Z,            Z}, 0.0,  { kU,   8, 168,  67, 155, 155}, 16, 2.5},
    {kULW, {L(1.20, 6),   Z,            Z}, 1.0,  {  8,  kU, 175,  52, 151, 151}, 16, 2.5},
    // Upper lumbar spine OLW (x = -27, z = 1125): waist; t by l7. Slices at z = 1105, 1245.
    {kOLW, {L(-0.20, 7),  Z,            Z}, 0.0,  { kU,   8, 144,  83, 152, 152}, 16, 2.5},
    {kOLW, {L(1.20, 7),   Z,            Z}, 1.0,  {  8,  kU, 135,  98, 150, 150}, 16, 2.5},
    // Lower thoracic spine UBW (x = -44, z = 1225): lower chest; t by l8. Slices at z = 1205, 1370.
    {kUBW, {L(-0.16, 8),  Z,            Z}, 0.0,  { kU,   8, 154,  76, 150, 150}, 16, 2.5},
    {kUBW, {L(1.18, 8),   Z,            Z}, 1.0,  {  8,  kU, 147, 101, 168, 168}, 16, 2.8},
    // Upper thoracic spine OBW (x = -81, z = 1348): chest and axillae; t by l9. Slices at z = 1330,
    // 1465.
    {kOBW, {L(-0.17, 9),  Z,            Z}, 0.0,  { kU,   8, 186,  59, 158, 158}, 16, 2.7},
    {kOBW, {L(1.08, 9),   Z,            Z}, 1.0,  {  8,  kU, 166,  74, 160, 160}, 16, 2.7},
    // Thorax BRK (origin x = -87, z = 1517; t forward, n up, b right): upper chest and the shoulder
    // girdle; horizontal rings stacked along n (by l9), t+ = front, t- = back. Slices at z = 1390,
    // 1495, 1530.
    {kBRK, {Z,            L(-1.18, 9),  Z}, 0.0,  {187,  63,  kU,  10, 163, 163}, 16, 2.7},
    {kBRK, {Z,            L(-0.20, 9),  Z}, 0.0,  {147,  63,  kU,  kU, 150, 150}, 16, 2.6},
    {kBRK, {Z,            L(0.12, 9),   Z}, 0.0,  {112,  53,  12,  kU, 105, 105}, 16, 2.4},
    // Lower cervical spine UHW (x = -101, z = 1456): neck base; t by l10. Slices at z = 1450, 1510,
    // 1600.
    {kUHW, {L(-0.05, 10), Z,            Z}, 0.0,  { kU,  10, 180,  50, 120, 120}, 12, 2.4},
    {kUHW, {L(0.42, 10),  Z,            Z}, 0.0,  { kU,  kU, 131,  44,  90,  90}, 12, 2.3},
    {kUHW, {L(1.11, 10),  Z,            Z}, 0.0,  { 10,  kU, 106,  19,  61,  61}, 12, 2.2},
    // Upper cervical spine OHW (x = -71, z = 1586): neck, circumference 388; t by l15. Slices at z
    // = 1570, 1660.
    {kOHW, {L(-0.25, 15), Z,            Z}, 0.0,  { kU,  10,  81,  54,  63,  63}, 12, 2.2},
    {kOHW, {L(1.15, 15),  Z,            Z}, 0.0,  { 10,  kU,  76,  47,  60,  60}, 12, 2.2},
    // Head KO (x = -52, z = 1650): chin to skull top KO0 = (l16, 0.23 l17); t by l16. Head length
    // 199 (glabella x = 70 to x = -129), breadth 154; the face reaches forward. Slices at z = 1572,
    // 1610, 1650, 1690, 1735, 1775, 1797.
    {kKO,  {L(-0.51, 16), Z,            Z}, 0.0,  { kU,   8, 102,  38,  48,  48}, 16, 2.2},
    {kKO,  {L(-0.26, 16), Z,            Z}, 0.0,  { kU,  kU, 127,  60,  62,  62}, 16, 2.2},
    {kKO,  {L(0.00, 16),  Z,            Z}, 0.0,  { kU,  kU, 142,  73,  70,  70}, 16, 2.2},
    {kKO,  {L(0.26, 16),  Z,            Z}, 0.0,  { kU,  kU, 122,  77,  75,  75}, 16, 2.2},
    {kKO,  {L(0.55, 16),  Z,            Z}, 0.0,  { kU,  kU, 114,  75,  77,  77}, 16, 2.2},
    {kKO,  {L(0.81, 16),  Z,            Z}, 0.0,  { kU,  kU,  90,  53,  64,  64}, 16, 2.2},
    {kKO,  {L(0.96, 16),  L(0.23, 17),  Z}, 0.0,  {  6,  kU,  33,  37,  38,  38}, 16, 2.2},
    // Left thigh OSL (hip joint y = 81, z = 1000; t down, b medial); t by l20. Slices at z = 1000,
    // 880, 764, 657, 571.
    {kOSL, {L(0.00, 20),  Z,            Z}, 0.0,  { kU,  60,  85, 100,  75,  80}, 12, 2.0},
    {kOSL, {L(0.28, 20),  Z,            Z}, 0.28, { kU,  kU,  98, 114,  85,  88}, 12, 2.0},
    {kOSL, {L(0.55, 20),  Z,            Z}, 0.55, { kU,  kU,  82,  85,  74,  76}, 12, 2.0},
    {kOSL, {L(0.80, 20),  Z,            Z}, 0.80, { kU,  kU,  64,  64,  62,  64}, 12, 2.0},
    {kOSL, {L(1.00, 20),  Z,            Z}, 1.0,  { 35,  kU,  60,  58,  58,  58}, 12, 2.0},
    // Left shin USL (knee z = 571; t down); t by l21. Slices at z = 605, 436, 297, 191, 149.
    {kUSL, {L(-0.08, 21), Z,            Z}, 0.0,  { kU,  25,  56,  54,  55,  55}, 12, 2.0},
    {kUSL, {L(0.32, 21),  Z,            Z}, 0.32, { kU,  kU,  48,  76,  60,  60}, 12, 2.0},
    {kUSL, {L(0.65, 21),  Z,            Z}, 0.65, { kU,  kU,  38,  48,  42,  42}, 12, 2.0},
    {kUSL, {L(0.90, 21),  Z,            Z}, 0.90, { kU,  kU,  32,  39,  35,  35}, 12, 2.0},
    {kUSL, {L(1.00, 21),  Z,            Z}, 1.0,  { 25,  kU,  33,  40,  38,  38}, 12, 2.0},
    // Left foot FUL (ankle x = 0, z = 149; t forward, n up); t by l22, n by l23 (ball 72 lower).
    // Heel at x = -58, sole at z = 55. Slices at x = -45, 0, 64, 142.
    {kFUL, {L(-0.32, 22), Z,            Z}, 0.0,  { kU,  13,  40,  88,  35,  35},  8, 2.5},
    {kFUL, {L(0.00, 22),  Z,            Z}, 0.0,  { kU,  kU,  45,  94,  38,  40},  8, 2.5},
    {kFUL, {L(0.45, 22),  L(-0.50, 23), Z}, 0.0,  { kU,  kU,  30,  58,  46,  46},  8, 2.5},
    {kFUL, {L(1.00, 22),  L(-1.00, 23), Z}, 0.0,  { 12,  kU,  24,  22,  52,  52},  8, 2.5},
    // Left toes FBL (ball x = 142, z = 77); toe tip FBL0 at l24; t by l24. Slices at x = 132, 195.
    {kFBL, {L(-0.15, 24), Z,            Z}, 0.0,  { kU,  10,  21,  22,  49,  49},  8, 2.5},
    {kFBL, {L(0.75, 24),  Z,            Z}, 0.0,  { 17,  kU,  14,  19,  40,  32},  8, 2.5},
    // Left clavicle SBL (origin y = 25, z = 1517; t outwards, n forward, b down): the shoulder
    // slope to the shoulder joint at (l30, -l31); t by l30, n by l31. Slices at y = 44, 119, 182.
    {kSBL, {L(0.12, 30),  L(-0.12, 31), Z}, 0.0,  { kU,  30,  50, 110,  60,  40},  8, 2.2},
    {kSBL, {L(0.60, 30),  L(-0.60, 31), Z}, 0.0,  { kU,  kU,  65, 110,  55,  28},  8, 2.2},
    {kSBL, {L(1.00, 30),  L(-1.00, 31), Z}, 0.0,  { 25,  kU,  58,  65,  45,  35},  8, 2.2},
    // Left upper arm OAL (shoulder y = 182, z = 1489); t by l33.
    {kOAL, {L(0.00, 33),  Z,            Z}, 0.0,  { kU,  45,  55,  55,  52,  52},  8, 2.0},
    {kOAL, {L(0.35, 33),  Z,            Z}, 0.35, { kU,  kU,  50,  50,  48,  48},  8, 2.0},
    {kOAL, {L(0.70, 33),  Z,            Z}, 0.70, { kU,  kU,  46,  46,  45,  45},  8, 2.0},
    {kOAL, {L(1.00, 33),  Z,            Z}, 1.0,  { 30,  kU,  42,  42,  44,  44},  8, 2.0},
    // Left forearm UAL (elbow y = 460); palms face forward, so radius and ulna lie side by side
    // along b; t by l34.
    {kUAL, {L(-0.10, 34), Z,            Z}, 0.0,  { kU,  20,  38,  38,  43,  43},  8, 2.0},
    {kUAL, {L(0.25, 34),  Z,            Z}, 0.25, { kU,  kU,  42,  42,  50,  50},  8, 2.0},
    {kUAL, {L(0.60, 34),  Z,            Z}, 0.60, { kU,  kU,  31,  31,  40,  40},  8, 2.0},
    {kUAL, {L(1.00, 34),  Z,            Z}, 1.0,  { 10,  kU,  23,  23,  32,  32},  8, 2.0},
    // Left hand HAL (wrist y = 703): palm, flat along b; t by l35.
    {kHAL, {L(-0.05, 35), Z,            Z}, 0.0,  { kU,   8,  20,  20,  29,  29},  8, 2.2},
    {kHAL, {L(0.45, 35),  Z,            Z}, 0.45, { kU,  kU,  20,  18,  43,  43},  8, 2.4},
    {kHAL, {L(1.00, 35),  Z,            Z}, 1.0,  {  6,  kU,  16,  16,  44,  44},  8, 2.4},
    // Left fingers FIL (y = 791), tip FIL0 at l36; t by l36.
    {kFIL, {L(-0.05, 36), Z,            Z}, 0.0,  { kU,   6,  13,  13,  43,  43},  8, 2.4},
    {kFIL, {L(0.80, 36),  Z,            Z}, 0.0,  { 20,  kU,   9,   9,  34,  34},  8, 2.4},
  };
  // clang-format on
  return rows;
}

// Axis along which a part's slices are stacked (0 = t, 1 = n, 2 = b). The ring lies in the
// plane of the two following axes in cyclic order, which keeps the triangulation's outward
// orientation the same for every part.
int StackAxis(int part) { return part == kBRK ? 1 : 0; }

// The right-side counterpart of a left-side part, or -1 (Table 3.1 lists each side's leg and
// arm parts in the same order).
int RightPart(int part) {
  if (part >= kOSL && part <= kFBL) return part + (kOSR - kOSL);
  if (part >= kSBL && part <= kFIL) return part + (kSBR - kSBL);
  return -1;
}

// Left-side length indices and their right-side counterparts (Table 3.2: l20..l24 -> l25..l29,
// l30..l36 -> l37..l43).
int RightLength(int index) {
  if (index >= 20 && index <= 24) return index + 5;
  if (index >= 30 && index <= 36) return index + 7;
  return index;
}

// Mirror image of a left-side row. In the null pose every right part frame is the mirror
// image of the left one with b negated (thighs: b = right on both sides; arms: b = down on the
// left, up on the right), so the right side swaps b+ and b- and negates the b origin.
SliceRow MirrorRow(const SliceRow& row) {
  SliceRow r = row;
  r.part = RightPart(row.part);
  for (auto& term : r.origin) term.index = RightLength(term.index);
  r.origin[2].coef = -r.origin[2].coef;
  std::swap(r.scales[4], r.scales[5]);
  return r;
}

std::vector<SliceRow> FullTable() {
  std::vector<SliceRow> rows = LeftTable();
  for (const SliceRow& row : LeftTable())
    if (RightPart(row.part) >= 0) rows.push_back(MirrorRow(row));
  std::stable_sort(rows.begin(), rows.end(),
                   [](const SliceRow& a, const SliceRow& b) { return a.part < b.part; });
  return rows;
}

}  // namespace

const SurfaceTemplate& SurfaceTemplate::Get() {
  static const SurfaceTemplate t;
  return t;
}

SurfaceTemplate::SurfaceTemplate() {
  const std::vector<SliceRow> rows = FullTable();
  const auto& mean = MeanMaleLengths();
  std::array<int, kNumParts> count{};
  for (const SliceRow& row : rows) {
    SliceDefinition s;
    s.part = row.part;
    s.name = std::string(Part(row.part).name) + "." + std::to_string(count[row.part]++);
    s.origin = row.origin;
    s.tau = row.tau;
    for (int i = 0; i < 6; ++i) s.mean_scales[i] = row.scales[i];
    UMBRA_CHECK(row.ring >= 4 && row.ring % 4 == 0, s.name + ": ring size must be 4k");
    UMBRA_CHECK(row.tau >= 0.0 && row.tau <= 1.0, s.name + ": tau outside [0, 1]");
    slices_.push_back(s);
  }

  // Ring vertices, per part in slice order; caps on the first and last ring.
  // ring_start[i] = first ring vertex of slice i.
  std::vector<int> ring_start(rows.size()), ring_size(rows.size());
  int slice = 0;
  for (int part = 0; part < kNumParts; ++part) {
    part_first_vertex_[part] = num_vertices();
    part_first_triangle_[part] = num_triangles();
    const int first = slice;
    while (slice < static_cast<int>(rows.size()) && rows[slice].part == part) ++slice;
    const int last = slice - 1;
    if (last < first) continue;  // no surface (line of sight SEH)
    UMBRA_CHECK(last > first, std::string(Part(part).name) + ": a part needs two slices");
    const int s = StackAxis(part), u = (s + 1) % 3, v = (s + 2) % 3;
    for (int i = first; i <= last; ++i) {
      if (i > first) {
        const double prev = rows[i - 1].origin[s].Evaluate(mean);
        UMBRA_CHECK(rows[i].origin[s].Evaluate(mean) > prev,
                    slices_[i].name + ": slices must be ordered along the stacking axis");
      }
      if (i == first) {  // cap vertex below the first ring (scaled by the - scale)
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        c[s] = -1.0;
        relative_.push_back(c);
        vertex_slice_.push_back(i);
      }
      ring_start[i] = num_vertices();
      ring_size[i] = rows[i].ring;
      const double e = 2.0 / rows[i].exponent;
      for (int k = 0; k < rows[i].ring; ++k) {
        // Superellipse |u|^p + |v|^p = 1, counter-clockwise about the stacking axis.
        const double a = 2.0 * math::kPi * k / rows[i].ring;
        const double ca = std::cos(a), sa = std::sin(a);
        Eigen::Vector3d p = Eigen::Vector3d::Zero();
        p[u] = std::copysign(std::pow(std::abs(ca), e), ca);
        p[v] = std::copysign(std::pow(std::abs(sa), e), sa);
        if (std::abs(p[u]) < 1e-12) p[u] = 0.0;
        if (std::abs(p[v]) < 1e-12) p[v] = 0.0;
        relative_.push_back(p);
        vertex_slice_.push_back(i);
      }
      if (i == last) {  // cap vertex above the last ring
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        c[s] = 1.0;
        relative_.push_back(c);
        vertex_slice_.push_back(i);
      }
    }
    // Bottom cap fan, normal along -stack.
    const int bottom = ring_start[first] - 1;
    for (int k = 0; k < ring_size[first]; ++k) {
      const int a = ring_start[first] + k;
      const int b = ring_start[first] + (k + 1) % ring_size[first];
      triangles_.emplace_back(bottom, b, a);
    }
    // Bands between consecutive rings; rings of different sizes are merged by angle.
    for (int i = first; i < last; ++i) {
      const int na = ring_size[i], nb = ring_size[i + 1];
      const int a0 = ring_start[i], b0 = ring_start[i + 1];
      int ia = 0, ib = 0;
      while (ia < na || ib < nb) {
        // Advance on the ring whose next vertex comes first in angle (ties: ring a).
        const bool step_a = ib == nb || (ia < na && (ia + 1) * nb <= (ib + 1) * na);
        const int a = a0 + ia % na, b = b0 + ib % nb;
        if (step_a) {
          triangles_.emplace_back(a, a0 + (ia + 1) % na, b);
          ++ia;
        } else {
          triangles_.emplace_back(a, b0 + (ib + 1) % nb, b);
          ++ib;
        }
      }
    }
    // Top cap fan, normal along +stack.
    const int top = ring_start[last] + ring_size[last];
    for (int k = 0; k < ring_size[last]; ++k) {
      const int a = ring_start[last] + k;
      const int b = ring_start[last] + (k + 1) % ring_size[last];
      triangles_.emplace_back(top, a, b);
    }
    part_num_vertices_[part] = num_vertices() - part_first_vertex_[part];
    part_num_triangles_[part] = num_triangles() - part_first_triangle_[part];
  }
}

Eigen::VectorXd SurfaceTemplate::MeanScales() const {
  Eigen::VectorXd s(6 * num_slices());
  for (int i = 0; i < num_slices(); ++i) s.segment<6>(6 * i) = slices_[i].mean_scales;
  return s;
}

SurfaceMesh SurfaceMesh::Build(const Eigen::Matrix<double, kNumLengths, 1>& lengths,
                               const Eigen::VectorXd& slice_scales) {
  const SurfaceTemplate& layout = SurfaceTemplate::Get();
  const int num_slices = layout.num_slices();
  const Eigen::VectorXd scales = slice_scales.size() == 0 ? layout.MeanScales() : slice_scales;
  if (scales.size() != 6 * num_slices)
    throw InputError("shape", "slice_scales",
                     "expected " + std::to_string(6 * num_slices) + " values (6 per slice, " +
                         std::to_string(num_slices) + " slices), got " +
                         std::to_string(scales.size()));
  for (int i = 0; i < scales.size(); ++i)
    if (!(scales[i] > 0.0) || !std::isfinite(scales[i]))
      throw InputError("shape", "slice_scales[" + std::to_string(i) + "]",
                       "expected a positive finite scale in mm (slice " +
                           layout.slices()[i / 6].name + "), got " + std::to_string(scales[i]));

  SurfaceMesh m;
  m.layout = &layout;
  std::vector<Eigen::Vector3d> origins(num_slices);
  m.slice_tau.resize(num_slices);
  m.slice_part.resize(num_slices);
  for (int i = 0; i < num_slices; ++i) {
    const SliceDefinition& s = layout.slices()[i];
    for (int axis = 0; axis < 3; ++axis) origins[i][axis] = s.origin[axis].Evaluate(lengths);
    m.slice_tau[i] = static_cast<float>(s.tau);
    m.slice_part[i] = s.part;
  }
  m.vertex_slice = layout.vertex_slice();
  m.local_vertices.resize(layout.num_vertices());
  for (int v = 0; v < layout.num_vertices(); ++v) {
    const int i = m.vertex_slice[v];
    const Eigen::Vector3d& rel = layout.relative_vertices()[v];
    Eigen::Vector3d p = origins[i];
    // Each component is scaled by the factor of the side it points to (Eq. 3.15).
    for (int axis = 0; axis < 3; ++axis)
      p[axis] += rel[axis] * scales[6 * i + 2 * axis + (rel[axis] > 0.0 ? 0 : 1)];
    m.local_vertices[v] = p.cast<float>();
  }
  m.triangles = layout.triangles();
  return m;
}

}  // namespace umbra::body
