#include "umbra/body/shape_space.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "umbra/body/kinematics.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

constexpr double kCalibrated = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kFormat = "umbra-shape-space";
constexpr int kVersion = 1;

struct ColumnInfo {
  std::string_view name;
  double male_mean;       // ANSUR II, all 4082 men, mm
  double reference_mean;  // the 625 reference men (AnsurReferenceMeans)
};

// Indexed by AnsurMeasurement. Means computed from ansur2_male.csv: all men, and the men with
// stature 1720-1780 mm and weight 70-86 kg (inclusive), whom Table 3.3 and the surface
// template represent (checked by ShapeAnsurTest.MeansMatchCsv).
constexpr std::array<ColumnInfo, kNumAnsurMeasurements> kColumns = {{
    {"stature", 1756.215, 1747.749},
    {"acromialheight", 1440.737, 1431.331},
    {"trochanterionheight", 900.931, 896.726},
    {"lateralfemoralepicondyleheight", 491.658, 489.406},
    {"lateralmalleolusheight", 72.904, 72.072},
    {"tragiontopofhead", 131.147, 130.782},
    {"acromionradialelength", 335.244, 333.110},
    {"radialestylionlength", 267.883, 267.098},
    {"handlength", 193.278, 192.389},
    {"handbreadth", 88.261, 87.446},
    {"handcircumference", 212.284, 209.939},
    {"footlength", 271.178, 269.629},
    {"balloffootlength", 200.935, 199.658},
    {"footbreadthhorizontal", 101.859, 100.522},
    {"balloffootcircumference", 252.017, 248.346},
    {"heelanklecircumference", 343.473, 338.912},
    {"anklecircumference", 229.344, 224.410},
    {"biacromialbreadth", 415.676, 411.104},
    {"bideltoidbreadth", 510.425, 496.931},
    {"shouldercircumference", 1178.587, 1154.134},
    {"hipbreadth", 345.733, 335.760},
    {"bicristalbreadth", 275.433, 269.835},
    {"buttockdepth", 245.849, 234.427},
    {"buttockcircumference", 1019.519, 986.114},
    {"chestcircumference", 1058.706, 1018.925},
    {"chestdepth", 253.847, 242.718},
    {"chestbreadth", 289.441, 283.269},
    {"waistcircumference", 940.577, 889.050},
    {"waistdepth", 237.771, 222.038},
    {"waistbreadth", 326.437, 311.026},
    {"thighcircumference", 625.142, 601.938},
    {"lowerthighcircumference", 409.288, 396.350},
    {"calfcircumference", 392.261, 380.781},
    {"bicepscircumferenceflexed", 358.136, 344.683},
    {"forearmcircumferenceflexed", 310.059, 302.195},
    {"wristcircumference", 175.917, 173.205},
    {"neckcircumference", 397.649, 387.798},
    {"neckcircumferencebase", 434.596, 425.430},
    {"headbreadth", 154.330, 153.619},
    {"headlength", 199.505, 198.810},
    {"headcircumference", 574.373, 571.795},
    {"interpupillarybreadth", 64.0156, 63.5739},  // the CSV stores tenths of a mm (640.156)
}};

// ---------------------------------------------------------------------------------------------
// The mapping of the inner lengths (docs/shape-mapping.md, "Inner shape"). L = Table 3.3 value.
//   kConstant: l = value.
//   kDirect:   l = sum(coef * m) + offset; offset = value, or calibrated (kCalibrated) so that
//              the reference men (AnsurReferenceMeans) get L. Landmark differences: the joint
//              centres sit a fixed distance from the surface landmarks.
//   kRatio:    l = L * sum(coef * m) / sum(coef * reference mean).
//   kTorso:    l = L * r_torso; the trunk chain l1+l6+l7+l8+l9+l11 puts the shoulder joint at
//              acromial height + a constant (driver acromial - trochanterion height).
//   kNeck:     l = L * r_neck; l10 + l15 close the chain floor -> top of skull at the stature.
//   kMirror:   l = l_value (the right side copies the left; ANSUR measures one side).
enum class Rule { kConstant, kDirect, kRatio, kTorso, kNeck, kMirror };

struct Term {
  double coef;
  int m;  // AnsurMeasurement
};

struct LengthRule {
  int l;  // 1..43
  Rule rule;
  std::vector<Term> driver;
  double value;
  const char* what;
};

const std::vector<LengthRule>& LengthRules() {
  static const std::vector<LengthRule> rules = [] {
    const std::vector<Term> trunk = {{1, kAcromialHeight}, {-1, kTrochanterionHeight}};
    const std::vector<Term> neck = {{1, kStature}, {-1, kAcromialHeight}, {-1, kTragionTopOfHead}};
    using R = Rule;
    // clang-format off
    return std::vector<LengthRule>{
      {1,  R::kTorso,    trunk, 0, "pelvis -> lower lumbar joint, up"},
      {2,  R::kTorso,    trunk, 0, "pelvis -> lower lumbar joint, backwards"},
      {3,  R::kRatio,    {{1, kBicristalBreadth}}, 0, "hip joint spacing (0.60 x bicristal)"},
      {4,  R::kRatio,    {{1, kBicristalBreadth}}, 0, "pelvis reference point BEC0, down"},
      {5,  R::kRatio,    {{1, kBicristalBreadth}}, 0, "pelvis reference point BEC0, backwards"},
      {6,  R::kTorso,    trunk, 0, "upper lumbar"},
      {7,  R::kTorso,    trunk, 0, "lower thoracic"},
      {8,  R::kTorso,    trunk, 0, "upper thoracic"},
      {9,  R::kTorso,    trunk, 0, "lower cervical"},
      {10, R::kNeck,     neck, 0, "upper cervical (neck)"},
      {11, R::kTorso,    trunk, 0, "lower cervical -> thorax BRK"},
      {12, R::kRatio,    {{1, kBiacromialBreadth}}, 0, "thorax -> sternum, forwards"},
      {13, R::kConstant, {}, 0.0, "unused"},
      {14, R::kRatio,    {{1, kBiacromialBreadth}}, 0, "shoulder blade spacing"},
      {15, R::kNeck,     neck, 0, "neck -> head joint"},
      {16, R::kDirect,   {{1, kTragionTopOfHead}}, kCalibrated, "head joint -> top of skull"},
      {17, R::kRatio,    {{1, kHeadLength}}, 0, "head joint -> eyes, forwards"},
      {18, R::kDirect,   {{1, kInterpupillaryBreadth}}, 0.0, "eye distance"},
      {19, R::kConstant, {}, 500.0, "line-of-sight length"},
      {20, R::kDirect,   {{1, kTrochanterionHeight}, {-1, kLateralFemoralEpicondyleHeight}},
                         kCalibrated, "thigh: hip joint -> knee axis"},
      {21, R::kDirect,   {{1, kLateralFemoralEpicondyleHeight}, {-1, kLateralMalleolusHeight}},
                         kCalibrated, "shank: knee axis (femoral epicondyles) -> ankle"},
      {22, R::kRatio,    {{1, kBallOfFootLength}}, 0, "ankle -> ball of foot, forwards"},
      {23, R::kDirect,   {{1, kLateralMalleolusHeight}}, kCalibrated,
                         "ankle -> ball of foot, down (ankle height minus sole)"},
      {24, R::kDirect,   {{1, kFootLength}, {-1, kBallOfFootLength}}, kCalibrated, "toes"},
      {25, R::kMirror,   {}, 20, "right thigh"},
      {26, R::kMirror,   {}, 21, "right shank"},
      {27, R::kMirror,   {}, 22, "right foot, forwards"},
      {28, R::kMirror,   {}, 23, "right foot, down"},
      {29, R::kMirror,   {}, 24, "right toes"},
      {30, R::kRatio,    {{1, kBiacromialBreadth}}, 0, "shoulder blade -> shoulder, sideways"},
      {31, R::kRatio,    {{1, kBiacromialBreadth}}, 0, "shoulder blade -> shoulder, backwards"},
      {32, R::kConstant, {}, 0.0, "shoulder offset along b"},
      {33, R::kRatio,    {{1, kAcromionRadialeLength}}, 0, "upper arm"},
      {34, R::kRatio,    {{1, kRadialeStylionLength}}, 0, "forearm"},
      {35, R::kRatio,    {{1, kHandLength}}, 0, "wrist -> finger joint"},
      {36, R::kRatio,    {{1, kHandLength}}, 0, "finger joint -> finger tip"},
      {37, R::kMirror,   {}, 30, "right shoulder, sideways"},
      {38, R::kMirror,   {}, 31, "right shoulder, backwards"},
      {39, R::kMirror,   {}, 32, "right shoulder offset along b"},
      {40, R::kMirror,   {}, 33, "right upper arm"},
      {41, R::kMirror,   {}, 34, "right forearm"},
      {42, R::kMirror,   {}, 35, "right hand"},
      {43, R::kMirror,   {}, 36, "right fingers"},
    };
    // clang-format on
  }();
  return rules;
}

double Evaluate(const std::vector<Term>& driver, const AnsurMeasurements& m) {
  double v = 0.0;
  for (const Term& t : driver) v += t.coef * m[t.m];
  return v;
}

double TableLength(int l) { return MeanMaleLengths()[l - 1]; }

// The shoulder joint lies below the shoulder blade by l30 * sin(10 deg) (SBL base rotation).
double ShoulderDrop(const Lengths& l) {
  return l[29] * std::sin(std::abs(Part(kSBL).base_deg[1]) * std::numbers::pi / 180.0);
}

constexpr std::array<int, 6> kTorsoChain = {1, 6, 7, 8, 9, 11};  // hip joint -> BRK, vertical
constexpr std::array<int, 5> kSpineToNeck = {1, 6, 7, 8, 9};     // hip joint -> UHW
constexpr std::array<int, 2> kNeckChain = {10, 15};              // UHW -> KO

// Lengths of the direct, ratio, constant and mirror rules; the chain rules come after.
Lengths PlainLengths(const AnsurMeasurements& m) {
  Lengths l = Lengths::Zero();
  for (const LengthRule& r : LengthRules()) {
    double v = 0.0;
    switch (r.rule) {
      case Rule::kConstant:
        v = r.value;
        break;
      case Rule::kDirect: {
        const double offset = std::isnan(r.value)
                                  ? TableLength(r.l) - Evaluate(r.driver, AnsurReferenceMeans())
                                  : r.value;
        v = Evaluate(r.driver, m) + offset;
        break;
      }
      case Rule::kRatio:
        v = TableLength(r.l) * Evaluate(r.driver, m) / Evaluate(r.driver, AnsurReferenceMeans());
        break;
      default:
        continue;
    }
    l[r.l - 1] = v;
  }
  return l;
}

double HipJointHeight(const Lengths& l) { return SoleThickness() + l[22] + l[20] + l[19]; }

template <std::size_t N>
double SumTable(const std::array<int, N>& chain) {
  double s = 0.0;
  for (int i : chain) s += TableLength(i);
  return s;
}

// Trunk: shoulder joint height = acromial height + constant (calibrated on the male mean).
double TorsoChain(const AnsurMeasurements& m, const Lengths& l) {
  static const double offset = [] {
    const AnsurMeasurements& mean = AnsurReferenceMeans();
    return SumTable(kTorsoChain) - ShoulderDrop(MeanMaleLengths()) -
           (mean[kAcromialHeight] - mean[kTrochanterionHeight]);
  }();
  return m[kAcromialHeight] - m[kTrochanterionHeight] + offset + ShoulderDrop(l);
}

}  // namespace

std::string_view AnsurColumn(int measurement) { return kColumns.at(measurement).name; }

const AnsurMeasurements& AnsurMaleMeans() {
  static const AnsurMeasurements means = [] {
    AnsurMeasurements a;
    for (int i = 0; i < kNumAnsurMeasurements; ++i) a[i] = kColumns[i].male_mean;
    return a;
  }();
  return means;
}

const AnsurMeasurements& AnsurReferenceMeans() {
  static const AnsurMeasurements means = [] {
    AnsurMeasurements a;
    for (int i = 0; i < kNumAnsurMeasurements; ++i) a[i] = kColumns[i].reference_mean;
    return a;
  }();
  return means;
}

double SoleThickness() {
  static const double sole = [] {
    Shape mean;
    mean.lengths = MeanMaleLengths();
    mean.slice_scales = SurfaceTemplate::Get().MeanScales();
    const BodyModel model(mean);
    PoseState state(model);
    state.Update(PoseAngles());
    const auto& vertices = state.WorldVertices();
    if (vertices.empty()) return kSoleThicknessMm;
    float lowest = std::numeric_limits<float>::max();
    for (const auto& v : vertices) lowest = std::min(lowest, v.z());
    return state.JointCentre(kFBL).z() - static_cast<double>(lowest);
  }();
  return sole;
}

Lengths InnerLengthsFromAnsur(const AnsurMeasurements& m) {
  Lengths l = PlainLengths(m);
  // Trunk (kTorso): one ratio for the vertical chain and the lumbar backward offset l2.
  const double r_torso = TorsoChain(m, l) / SumTable(kTorsoChain);
  // Neck (kNeck): floor -> hip joint -> UHW -> KO -> KO0 equals the stature.
  double spine = 0.0;
  for (const LengthRule& r : LengthRules())
    if (r.rule == Rule::kTorso) l[r.l - 1] = TableLength(r.l) * r_torso;
  for (int i : kSpineToNeck) spine += l[i - 1];
  const double neck = m[kStature] - l[15] - HipJointHeight(l) - spine;
  const double r_neck = neck / SumTable(kNeckChain);
  for (const LengthRule& r : LengthRules()) {
    if (r.rule == Rule::kNeck) l[r.l - 1] = TableLength(r.l) * r_neck;
    if (r.rule == Rule::kMirror) l[r.l - 1] = l[static_cast<int>(r.value) - 1];
  }
  return l;
}

// ---------------------------------------------------------------------------------------------
// The mapping of the outer slice scales (docs/shape-mapping.md, "Outer shape"). Every slice
// scale is its template mean times a ratio chosen by the slice's part, by the body direction
// its axis points to in the null pose (depth = forward x, breadth = sideways y, height = up z),
// and, for limbs whose girth changes along the bone, by the slice's position between the part
// origin and the next joint.
namespace {

// A ratio: the mean of m_k / m_k(reference men) over the listed measurements, or the length
// ratio (l_i + offset) / (L_i + offset).
struct Driver {
  std::vector<int> measurements;
  int length = 0;  // 1..43 when the ratio is a length ratio
  double length_offset = 0.0;
};

struct Region {
  int part;
  Driver depth, breadth, height;
  // Optional distal cross-section (girths change along limbs): the ratios move linearly from
  // the drivers above to these, between position `start` and 1 along the part (0 = part
  // origin, 1 = the child joint `toward`). An empty driver keeps the proximal one.
  Driver depth_distal = {}, breadth_distal = {}, height_distal = {};
  double start = 0.0;
  int toward = -1;
};

bool IsSet(const Driver& d) { return d.length > 0 || !d.measurements.empty(); }
Driver M(std::initializer_list<int> ms) { return Driver{std::vector<int>(ms), 0}; }
Driver L(int l) { return Driver{{}, l, 0.0}; }

const std::vector<Region>& Regions() {
  static const std::vector<Region> regions = [] {
    std::vector<Region> r;
    const Driver waist_d = M({kWaistDepth, kWaistCircumference});
    const Driver waist_b = M({kWaistBreadth, kWaistCircumference});
    const Driver chest_d = M({kChestDepth, kChestCircumference});
    const Driver chest_b = M({kChestBreadth, kChestCircumference});
    const Driver head_d = M({kHeadLength, kHeadCircumference});
    const Driver head_b = M({kHeadBreadth, kHeadCircumference});
    // Palms face forward in the null pose: the palm's breadth is vertical (z), its thickness
    // (from the hand circumference) forward (x).
    const Driver hand_d = M({kHandCircumference}), hand_b = M({kHandBreadth});
    r.push_back({kBEC, M({kButtockDepth, kButtockCircumference}),
                 M({kHipBreadth, kButtockCircumference}), L(3)});  // template: t by l3
    r.push_back({kULW, waist_d, waist_b, L(6)});
    r.push_back({kOLW, waist_d, waist_b, L(7)});
    r.push_back({kUBW, waist_d, waist_b, L(8), chest_d, chest_b, {}, 0.0, kOBW});
    r.push_back({kOBW, chest_d, chest_b, L(9)});
    const Driver neck_base = M({kNeckCircumferenceBase});
    r.push_back({kUHW, chest_d, chest_b, L(10), neck_base, neck_base, {}, 0.0, kOHW});
    r.push_back({kBRK, chest_d, chest_b, L(9)});  // template: stacked along n by l9
    r.push_back({kOHW, M({kNeckCircumference}), M({kNeckCircumference}), L(15)});
    r.push_back({kKO, head_d, head_b, L(16)});
    r.push_back({kSEH, head_d, head_b, L(16)});
    for (int side = 0; side < 2; ++side) {
      const int thigh = side == 0 ? kOSL : kOSR, shank = side == 0 ? kUSL : kUSR;
      const int foot = side == 0 ? kFUL : kFUR, toes = side == 0 ? kFBL : kFBR;
      const int blade = side == 0 ? kSBL : kSBR, upper = side == 0 ? kOAL : kOAR;
      const int fore = side == 0 ? kUAL : kUAR, palm = side == 0 ? kHAL : kHAR;
      const int fingers = side == 0 ? kFIL : kFIR;
      const int o = side == 0 ? 0 : 5, a = side == 0 ? 0 : 7;  // right-side length offsets
      const Driver thigh_c = M({kThighCircumference}), calf_c = M({kCalfCircumference});
      const Driver knee_c = M({kLowerThighCircumference}), ankle_c = M({kAnkleCircumference});
      r.push_back({thigh, thigh_c, thigh_c, L(20 + o), knee_c, knee_c, {}, 0.0, shank});
      r.push_back({shank, calf_c, calf_c, L(21 + o), ankle_c, ankle_c, {}, 0.3, foot});
      // Foot height follows the ankle height above the floor (l23 + sole), so the heel stays
      // on the floor.
      r.push_back(
          {foot, L(22 + o), M({kFootBreadthHorizontal}), Driver{{}, 23 + o, SoleThickness()}});
      r.push_back({toes, L(24 + o), M({kFootBreadthHorizontal}), M({kBallOfFootCircumference})});
      r.push_back({blade, M({kShoulderCircumference}), M({kBideltoidBreadth}),
                   M({kShoulderCircumference})});
      const Driver biceps = M({kBicepsCircumferenceFlexed});
      const Driver forearm = M({kForearmCircumferenceFlexed});
      r.push_back({upper, biceps, L(33 + a), biceps});
      const Driver wrist = M({kWristCircumference});
      // Forearm axes: depth x and height z are the cross-section, breadth y the bone.
      r.push_back({fore, forearm, L(34 + a), forearm, wrist, {}, wrist, 0.0, palm});
      r.push_back({palm, hand_d, L(35 + a), hand_b});
      r.push_back({fingers, hand_d, L(36 + a), hand_b});
    }
    return r;
  }();
  return regions;
}

double Ratio(const Driver& d, const AnsurMeasurements& m, const Lengths& l) {
  if (d.length > 0)
    return (l[d.length - 1] + d.length_offset) / (TableLength(d.length) + d.length_offset);
  double s = 0.0;
  for (int k : d.measurements) s += m[k] / AnsurReferenceMeans()[k];
  return s / static_cast<double>(d.measurements.size());
}

// Per part and frame axis (t, n, b): the world direction (0 = x depth, 1 = y breadth,
// 2 = z height) it points to in the null pose.
const std::array<std::array<int, 3>, kNumParts>& AxisDirections() {
  static const auto dirs = [] {
    Shape mean;
    mean.lengths = MeanMaleLengths();
    mean.slice_scales = SurfaceTemplate::Get().MeanScales();
    const BodyModel model(mean);
    const auto frames = ComputePartFrames(model, PoseAngles());
    std::array<std::array<int, 3>, kNumParts> d{};
    for (int p = 0; p < kNumParts; ++p)
      for (int axis = 0; axis < 3; ++axis)
        frames[p].linear().col(axis).cwiseAbs().maxCoeff(&d[p][axis]);
    return d;
  }();
  return dirs;
}

// Position of a slice origin along its part, 0 at the part origin, 1 at `toward` (mean lengths).
double SlicePosition(const SliceDefinition& s, int toward) {
  const Lengths& mean = MeanMaleLengths();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) axis[k] = Part(toward).offset[k].Evaluate(mean);
  Eigen::Vector3d origin;
  for (int k = 0; k < 3; ++k) origin[k] = s.origin[k].Evaluate(mean);
  const double n2 = axis.squaredNorm();
  if (n2 <= 0.0) return std::clamp(s.tau, 0.0, 1.0);
  return std::clamp(origin.dot(axis) / n2, 0.0, 1.0);
}

const Region& RegionOf(int part) {
  for (const Region& r : Regions())
    if (r.part == part) return r;
  UMBRA_CHECK(false, "no outer-shape region for part " + std::string(Part(part).name));
  return Regions().front();
}

}  // namespace

Eigen::VectorXd SliceScalesFromAnsur(const AnsurMeasurements& m, const Lengths& lengths) {
  const auto& slices = SurfaceTemplate::Get().slices();
  Eigen::VectorXd scales(6 * static_cast<Eigen::Index>(slices.size()));
  for (std::size_t s = 0; s < slices.size(); ++s) {
    const SliceDefinition& slice = slices[s];
    const Region& region = RegionOf(slice.part);
    std::array<double, 3> ratio = {Ratio(region.depth, m, lengths),
                                   Ratio(region.breadth, m, lengths),
                                   Ratio(region.height, m, lengths)};
    if (region.toward >= 0) {
      const double pos = SlicePosition(slice, region.toward);
      const double w = std::clamp((pos - region.start) / (1.0 - region.start), 0.0, 1.0);
      const Driver* distal[3] = {&region.depth_distal, &region.breadth_distal,
                                 &region.height_distal};
      for (int d = 0; d < 3; ++d)
        if (IsSet(*distal[d])) ratio[d] = (1.0 - w) * ratio[d] + w * Ratio(*distal[d], m, lengths);
    }
    const auto& dirs = AxisDirections()[slice.part];
    for (int axis = 0; axis < 3; ++axis)
      for (int sign = 0; sign < 2; ++sign) {
        const int i = 2 * axis + sign;  // t+, t-, n+, n-, b+, b-
        scales[6 * static_cast<Eigen::Index>(s) + i] = slice.mean_scales[i] * ratio[dirs[axis]];
      }
  }
  return scales;
}

Shape ShapeFromAnsurRow(const AnsurMeasurements& m) {
  Shape s;
  s.lengths = InnerLengthsFromAnsur(m);
  s.slice_scales = SliceScalesFromAnsur(m, s.lengths);
  return s;
}

// ---------------------------------------------------------------------------------------------
// ANSUR II CSV reading.
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

std::string Trim(std::string s) {
  auto is_space = [](unsigned char c) { return std::isspace(c) != 0; };
  while (!s.empty() && is_space(s.back())) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && is_space(s[b])) ++b;
  return s.substr(b);
}

std::string HeaderName(std::string s, bool first) {
  if (first) {
    // A UTF-8 BOM, or its Latin-1 reading ("\xEF\xBB\xBF" -> "ï»¿" re-encoded), before the name.
    std::size_t b = 0;
    while (b < s.size() && !std::isalnum(static_cast<unsigned char>(s[b]))) ++b;
    s = s.substr(b);
  }
  s = Trim(s);
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

template <typename T>
bool ParseNumber(const std::string& text, T& value) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
  return ec == std::errc() && ptr == t.data() + t.size();
}

}  // namespace

AnsurTable ReadAnsur(const std::filesystem::path& csv) {
  const std::string src = csv.string();
  std::ifstream in(csv, std::ios::binary);
  if (!in) throw InputError(src, "", "cannot open ANSUR II CSV file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(src, "line 1", "empty file, expected a header");
  std::vector<std::string> header = SplitCsv(line);
  std::unordered_map<std::string, int> index;
  for (std::size_t i = 0; i < header.size(); ++i)
    index.emplace(HeaderName(header[i], i == 0), static_cast<int>(i));
  auto column = [&](std::string_view name) {
    auto it = index.find(std::string(name));
    if (it == index.end())
      throw InputError(src, "header",
                       "missing column \"" + std::string(name) + "\" (an ANSUR II measurement)");
    return it->second;
  };
  const int id_col = column("subjectid");
  std::array<int, kNumAnsurMeasurements> cols;
  for (int m = 0; m < kNumAnsurMeasurements; ++m) cols[m] = column(AnsurColumn(m));

  AnsurTable table;
  table.source = csv;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (Trim(line).empty()) continue;
    const std::string where = "line " + std::to_string(line_no);
    const std::vector<std::string> fields = SplitCsv(line);
    if (fields.size() < header.size())
      throw InputError(src, where,
                       "expected " + std::to_string(header.size()) + " fields, found " +
                           std::to_string(fields.size()));
    long long id = 0;
    if (!ParseNumber(fields[id_col], id))
      throw InputError(src, where,
                       "column \"subjectid\": expected an integer, got \"" + fields[id_col] + "\"");
    AnsurMeasurements m;
    for (int k = 0; k < kNumAnsurMeasurements; ++k) {
      const std::string& f = fields[cols[k]];
      double v = 0.0;
      if (!ParseNumber(f, v) || !std::isfinite(v) || v <= 0.0)
        throw InputError(src, where,
                         "column \"" + std::string(AnsurColumn(k)) +
                             "\": expected a positive number (mm), got \"" + f + "\"");
      m[k] = v;
    }
    // ANSUR II stores the interpupillary breadth in tenths of a millimetre.
    m[kInterpupillaryBreadth] /= 10.0;
    if (m[kInterpupillaryBreadth] < 30.0 || m[kInterpupillaryBreadth] > 100.0)
      throw InputError(src, where,
                       "column \"interpupillarybreadth\": " + fields[cols[kInterpupillaryBreadth]] +
                           " is implausible; expected tenths of a millimetre as in ANSUR II");
    table.subject_ids.push_back(id);
    table.rows.push_back(m);
  }
  if (table.rows.empty()) throw InputError(src, "", "no data rows");
  return table;
}

std::vector<Shape> ShapesFromAnsur(const std::filesystem::path& csv) {
  const AnsurTable table = ReadAnsur(csv);
  std::vector<Shape> shapes;
  shapes.reserve(table.rows.size());
  for (const auto& row : table.rows) shapes.push_back(ShapeFromAnsurRow(row));
  return shapes;
}

Shape AnsurSubject(const std::filesystem::path& csv, long long subject_id) {
  const AnsurTable table = ReadAnsur(csv);
  for (std::size_t i = 0; i < table.rows.size(); ++i)
    if (table.subject_ids[i] == subject_id) return ShapeFromAnsurRow(table.rows[i]);
  throw InputError(csv.string(), "column subjectid",
                   "no subject with id " + std::to_string(subject_id));
}

double NullPoseStature(const BodyModel& model, bool* from_surface) {
  PoseState state(model);
  PoseAngles angles;
  angles.root_translation = {0, 0, 1000};
  state.Update(angles);
  const auto points = state.JointPoints();
  const double top = points[FindJointPoint("KO0")].z();
  const auto& vertices = state.WorldVertices();
  if (from_surface) *from_surface = !vertices.empty();
  if (vertices.empty()) {
    const double ball =
        std::min(points[FindJointPoint("FBL")].z(), points[FindJointPoint("FBR")].z());
    return top - (ball - kSoleThicknessMm);
  }
  float lowest = std::numeric_limits<float>::max();
  for (const auto& v : vertices) lowest = std::min(lowest, v.z());
  return top - static_cast<double>(lowest);
}

// ---------------------------------------------------------------------------------------------
// PCA (Eq. 3.17-3.21).

Eigen::VectorXd ShapeSpace::ToVector(const Shape& shape) {
  const Eigen::VectorXd scales =
      shape.slice_scales.size() == 0 ? SurfaceTemplate::Get().MeanScales() : shape.slice_scales;
  Eigen::VectorXd phi(kNumLengths + scales.size());
  phi << shape.lengths, scales;
  return phi;
}

Shape ShapeSpace::FromVector(const Eigen::VectorXd& phi) {
  UMBRA_CHECK(phi.size() >= kNumLengths, "shape vector shorter than the 43 lengths");
  Shape s;
  s.lengths = phi.head<kNumLengths>();
  s.slice_scales = phi.tail(phi.size() - kNumLengths);
  return s;
}

ShapeSpace ShapeSpace::Learn(const std::vector<Shape>& samples, const ShapeSpaceOptions& options) {
  if (samples.size() < 2)
    throw InputError("shape samples", "", "need at least two samples to learn a shape space");
  const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
  const Eigen::Index d = ToVector(samples.front()).size();
  Eigen::MatrixXd x(n, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::VectorXd phi = ToVector(samples[i]);
    if (phi.size() != d)
      throw InputError(
          "shape samples", "sample " + std::to_string(i),
          "dimension " + std::to_string(phi.size()) + " differs from " + std::to_string(d));
    x.row(i) = phi.transpose();
  }
  ShapeSpace space;
  space.num_samples_ = static_cast<int>(n);
  space.mean_ = x.colwise().mean().transpose();  // Eq. 3.18
  x.rowwise() -= space.mean_.transpose();
  Eigen::MatrixXd lower = Eigen::MatrixXd::Zero(d, d);
  lower.selfadjointView<Eigen::Lower>().rankUpdate(x.transpose(), 1.0 / static_cast<double>(n - 1));
  const Eigen::MatrixXd cov = lower.selfadjointView<Eigen::Lower>();  // Eq. 3.17
  space.total_variance_ = cov.trace();

  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);  // Eq. 3.19
  UMBRA_CHECK(eig.info() == Eigen::Success, "eigen decomposition of the shape covariance failed");
  const Eigen::VectorXd values = eig.eigenvalues().reverse();  // descending
  const Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();

  // Rank: eigenvalues above rounding noise; also at most n - 1 (3.2).
  int rank = 0;
  const double tiny = std::max(values[0], 0.0) * 1e-12;
  while (rank < std::min<Eigen::Index>(d, n - 1) && values[rank] > tiny) ++rank;
  rank = std::max(rank, 1);
  int x_count;
  if (options.components > 0) {
    x_count = std::min(options.components, rank);
  } else {
    x_count = 1;
    double cum = values[0];
    while (x_count < rank && x_count < options.max_components &&
           cum < options.variance_fraction * space.total_variance_)
      cum += values[x_count++];
  }
  space.eigenvalues_ = values.head(x_count).cwiseMax(0.0);
  space.basis_ = vectors.leftCols(x_count);
  // Dimensions that never vary (l13, l19, l32, l39) get exact zeros instead of rounding noise.
  for (Eigen::Index j = 0; j < d; ++j)
    if (cov(j, j) <= 1e-18 * std::max(1.0, space.total_variance_)) space.basis_.row(j).setZero();
  for (int c = 0; c < x_count; ++c) {
    auto col = space.basis_.col(c);
    col.normalize();
    Eigen::Index arg;
    col.cwiseAbs().maxCoeff(&arg);
    if (col[arg] < 0) col = -col;  // deterministic sign: largest entry positive
  }
  return space;
}

double ShapeSpace::explained_variance() const {
  return total_variance_ > 0.0 ? eigenvalues_.sum() / total_variance_ : 1.0;
}

Eigen::VectorXd ShapeSpace::Project(const Shape& shape) const {
  const Eigen::VectorXd phi = ToVector(shape);
  if (phi.size() != mean_.size())
    throw InputError("shape", "slice_scales",
                     "shape has " + std::to_string(phi.size()) + " parameters, the space " +
                         std::to_string(mean_.size()));
  return basis_.transpose() * (phi - mean_);  // Eq. 3.20
}

Shape ShapeSpace::Reconstruct(const Eigen::VectorXd& coefficients) const {
  if (coefficients.size() != basis_.cols())
    throw InputError("shape coefficients", "",
                     "expected " + std::to_string(basis_.cols()) + " coefficients, got " +
                         std::to_string(coefficients.size()));
  return FromVector(basis_ * coefficients + mean_);  // Eq. 3.21
}

Shape ShapeSpace::Sample(std::mt19937_64& rng, double sigma_scale) const {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::VectorXd c(num_components());
  for (int i = 0; i < num_components(); ++i)
    c[i] = sigma_scale * std::sqrt(eigenvalues_[i]) * normal(rng);
  return Reconstruct(c);
}

// ---------------------------------------------------------------------------------------------
// JSON I/O. Numbers are written with 7 significant digits; arrays on one line each.
namespace {

std::string Num(double v) {
  UMBRA_CHECK(std::isfinite(v), "non-finite value in a shape space");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

std::string Array(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += Num(v[i]);
  }
  return s + "]";
}

using nlohmann::json;

class JsonReader {
 public:
  JsonReader(const std::filesystem::path& path, const json& root)
      : src_(path.string()), root_(root) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw InputError(src_, "key " + key, what);
  }
  const json& Get(const std::string& key) const {
    if (!root_.contains(key)) Fail(key, "missing");
    return root_.at(key);
  }
  std::string String(const std::string& key) const {
    const json& j = Get(key);
    if (!j.is_string()) Fail(key, "expected a string");
    return j.get<std::string>();
  }
  double Number(const json& j, const std::string& key) const {
    if (!j.is_number()) Fail(key, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(key, "expected a finite number");
    return v;
  }
  double Number(const std::string& key) const { return Number(Get(key), key); }
  long long Integer(const std::string& key) const {
    const json& j = Get(key);
    if (!j.is_number_integer()) Fail(key, "expected an integer");
    return j.get<long long>();
  }
  Eigen::VectorXd Vector(const json& j, const std::string& key, Eigen::Index size) const {
    if (!j.is_array()) Fail(key, "expected an array of numbers");
    if (size >= 0 && static_cast<Eigen::Index>(j.size()) != size)
      Fail(key, "expected " + std::to_string(size) + " numbers, found " + std::to_string(j.size()));
    Eigen::VectorXd v(j.size());
    for (std::size_t i = 0; i < j.size(); ++i)
      v[static_cast<Eigen::Index>(i)] = Number(j[i], key + "[" + std::to_string(i) + "]");
    return v;
  }

 private:
  std::string src_;
  const json& root_;
};

std::string BuiltinFileName(std::string_view sex) { return "ansur2_" + std::string(sex) + ".json"; }

}  // namespace

void ShapeSpace::Save(const std::filesystem::path& path) const {
  const auto& slices = SurfaceTemplate::Get().slices();
  UMBRA_CHECK(static_cast<int>(slices.size()) == slice_count(),
              "shape space and surface template disagree on the slice count");
  json names = json::array();
  for (const auto& s : slices) names.push_back(s.name);
  std::ostringstream o;
  o << "{\n";
  o << "  \"format\": " << json(kFormat).dump() << ",\n";
  o << "  \"version\": " << kVersion << ",\n";
  o << "  \"sex\": " << json(sex).dump() << ",\n";
  o << "  \"source\": " << json(source).dump() << ",\n";
  o << "  \"regenerate\": \"umbra model learn-shape --ansur DIR --out data/shape\",\n";
  o << "  \"mapping\": \"docs/shape-mapping.md\",\n";
  o << "  \"units\": \"mm (lengths l1..l43, then 6 scales t+,t-,n+,n-,b+,b- per slice)\",\n";
  o << "  \"samples\": " << num_samples_ << ",\n";
  o << "  \"stature_mm\": {\"mean\": " << Num(stature_mean) << ", \"sd\": " << Num(stature_sd)
    << "},\n";
  o << "  \"length_count\": " << kNumLengths << ",\n";
  o << "  \"slice_count\": " << slice_count() << ",\n";
  o << "  \"slices\": " << names.dump() << ",\n";
  o << "  \"dimension\": " << dimension() << ",\n";
  o << "  \"components\": " << num_components() << ",\n";
  o << "  \"total_variance\": " << Num(total_variance_) << ",\n";
  o << "  \"explained_variance\": " << Num(explained_variance()) << ",\n";
  o << "  \"mean\": " << Array(mean_) << ",\n";
  o << "  \"eigenvalues\": " << Array(eigenvalues_) << ",\n";
  o << "  \"basis\": [\n";  // one row per principal component e_i (the columns of W)
  for (int c = 0; c < num_components(); ++c)
    o << "    " << Array(basis_.col(c)) << (c + 1 < num_components() ? ",\n" : "\n");
  o << "  ]\n}\n";
  if (!path.parent_path().empty()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  WriteFileAtomically(path, o.str());
}

ShapeSpace ShapeSpace::Load(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(src, "", "cannot open shape space file");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(src, "byte " + std::to_string(e.byte),
                     "not valid JSON: " + std::string(e.what()));
  } catch (const json::exception& e) {  // e.g. a number beyond double
    throw InputError(src, "", "not valid JSON: " + std::string(e.what()));
  }
  if (!root.is_object()) throw InputError(src, "", "expected a JSON object");
  const JsonReader r(path, root);
  if (r.String("format") != kFormat) r.Fail("format", "expected \"" + std::string(kFormat) + "\"");
  if (r.Integer("version") != kVersion)
    r.Fail("version",
           "unsupported version (this build reads version " + std::to_string(kVersion) + ")");
  ShapeSpace s;
  s.sex = r.String("sex");
  s.source = r.String("source");
  const long long samples = r.Integer("samples");
  if (samples < 2) r.Fail("samples", "expected at least 2");
  s.num_samples_ = static_cast<int>(samples);
  const json& stature = r.Get("stature_mm");
  if (!stature.is_object() || !stature.contains("mean") || !stature.contains("sd"))
    r.Fail("stature_mm", "expected {\"mean\": .., \"sd\": ..}");
  s.stature_mean = r.Number(stature["mean"], "stature_mm.mean");
  s.stature_sd = r.Number(stature["sd"], "stature_mm.sd");
  if (r.Integer("length_count") != kNumLengths)
    r.Fail("length_count", "expected " + std::to_string(kNumLengths));
  const long long slice_count = r.Integer("slice_count");
  if (slice_count < 0) r.Fail("slice_count", "expected a non-negative integer");
  const auto& slices = SurfaceTemplate::Get().slices();
  if (slice_count != static_cast<long long>(slices.size()))
    r.Fail("slice_count", "the space was learned for " + std::to_string(slice_count) +
                              " surface slices, the surface template has " +
                              std::to_string(slices.size()) +
                              "; regenerate it with `umbra model learn-shape`");
  const json& names = r.Get("slices");
  if (!names.is_array() || static_cast<long long>(names.size()) != slice_count)
    r.Fail("slices", "expected " + std::to_string(slice_count) + " slice names");
  for (std::size_t i = 0; i < names.size(); ++i)
    if (!names[i].is_string() || names[i].get<std::string>() != slices[i].name)
      r.Fail("slices[" + std::to_string(i) + "]",
             "does not match the surface template's slice \"" + slices[i].name +
                 "\"; regenerate with `umbra model learn-shape`");
  const Eigen::Index d = kNumLengths + 6 * slice_count;
  if (r.Integer("dimension") != d) r.Fail("dimension", "expected " + std::to_string(d));
  s.mean_ = r.Vector(r.Get("mean"), "mean", d);
  s.eigenvalues_ = r.Vector(r.Get("eigenvalues"), "eigenvalues", -1);
  const Eigen::Index x = s.eigenvalues_.size();
  if (x < 1 || x > d) r.Fail("eigenvalues", "expected 1.." + std::to_string(d) + " values");
  if (r.Integer("components") != x) r.Fail("components", "differs from the eigenvalue count");
  for (Eigen::Index i = 0; i < x; ++i) {
    if (s.eigenvalues_[i] < 0) r.Fail("eigenvalues[" + std::to_string(i) + "]", "negative");
    if (i > 0 && s.eigenvalues_[i] > s.eigenvalues_[i - 1])
      r.Fail("eigenvalues[" + std::to_string(i) + "]", "eigenvalues must be descending");
  }
  s.total_variance_ = r.Number("total_variance");
  if (s.total_variance_ < s.eigenvalues_.sum() * (1.0 - 1e-5))
    r.Fail("total_variance", "smaller than the sum of the eigenvalues");
  const json& basis = r.Get("basis");
  if (!basis.is_array() || static_cast<Eigen::Index>(basis.size()) != x)
    r.Fail("basis",
           "expected " + std::to_string(x) + " components of " + std::to_string(d) + " numbers");
  s.basis_.resize(d, x);
  for (Eigen::Index c = 0; c < x; ++c)
    s.basis_.col(c) = r.Vector(basis[c], "basis[" + std::to_string(c) + "]", d);
  const double err =
      (s.basis_.transpose() * s.basis_ - Eigen::MatrixXd::Identity(x, x)).cwiseAbs().maxCoeff();
  if (err > 1e-4) r.Fail("basis", "components are not orthonormal (error " + Num(err) + ")");
  // Modified Gram-Schmidt: undo the rounding of the 7-digit text.
  for (Eigen::Index c = 0; c < x; ++c) {
    for (Eigen::Index k = 0; k < c; ++k)
      s.basis_.col(c) -= s.basis_.col(k).dot(s.basis_.col(c)) * s.basis_.col(k);
    s.basis_.col(c).normalize();
  }
  return s;
}

std::vector<std::filesystem::path> ShapeSpace::BuiltinSearchPath(std::string_view sex) {
  namespace fs = std::filesystem;
  const std::string file = BuiltinFileName(sex);
  std::vector<fs::path> paths;
  if (const char* env = std::getenv("UMBRA_DATA_DIR"); env && *env)
    paths.push_back(fs::path(env) / "shape" / file);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !exe.empty()) {
    const fs::path dir = exe.parent_path();
    paths.push_back((dir / "../../../data/shape" / file).lexically_normal());   // build/<x>/bin
    paths.push_back((dir / "../share/umbra/shape" / file).lexically_normal());  // installed
  }
  // Last resort: the source tree this file was compiled from.
  paths.push_back(
      (fs::path(__FILE__).parent_path() / "../../../data/shape" / file).lexically_normal());
  return paths;
}

ShapeSpace ShapeSpace::Builtin(std::string_view sex) {
  if (sex != "male" && sex != "female")
    throw InputError("sex", "",
                     "expected \"male\" or \"female\", got \"" + std::string(sex) + "\"");
  std::string tried;
  for (const auto& p : BuiltinSearchPath(sex)) {
    if (std::filesystem::is_regular_file(p)) return Load(p);
    tried += (tried.empty() ? "" : ", ") + p.string();
  }
  throw InputError("shape space " + BuiltinFileName(sex), "",
                   "not found (tried " + tried +
                       "); set UMBRA_DATA_DIR to a directory "
                       "containing shape/" +
                       BuiltinFileName(sex));
}

void RegenerateShapeSpaces(const std::filesystem::path& anthropometry_dir,
                           const std::filesystem::path& out_dir) {
  for (const char* sex : {"male", "female"}) {
    const std::filesystem::path csv = anthropometry_dir / ("ansur2_" + std::string(sex) + ".csv");
    const AnsurTable table = ReadAnsur(csv);
    std::vector<Shape> shapes;
    shapes.reserve(table.rows.size());
    double sum = 0.0, sum2 = 0.0;
    for (const auto& row : table.rows) {
      shapes.push_back(ShapeFromAnsurRow(row));
      sum += row[kStature];
      sum2 += row[kStature] * row[kStature];
    }
    ShapeSpace space = ShapeSpace::Learn(shapes);
    const double n = static_cast<double>(table.rows.size());
    space.sex = sex;
    space.source = "ANSUR II 2012 (" + csv.filename().string() + ", " +
                   std::to_string(table.rows.size()) + " subjects), umbra shape mapping v1";
    space.stature_mean = sum / n;
    space.stature_sd = std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1.0)));
    space.Save(out_dir / BuiltinFileName(sex));
  }
}

}  // namespace umbra::body
