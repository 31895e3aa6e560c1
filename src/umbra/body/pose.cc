#include "umbra/body/pose.h"

#include <algorithm>
#include <cmath>

#include "umbra/math/rotation.h"
#include "umbra/util/error.h"

namespace umbra::body {
namespace {

using math::DegToRad;
constexpr const char* kAxisNames[3] = {"t", "n", "b"};
constexpr const char* kGroupNames[kNumSpineGroups] = {"LS", "US", "HS"};

double Range(int part, int axis) {
  return DegToRad(Part(part).max_deg[axis] - Part(part).min_deg[axis]);
}

}  // namespace

const std::vector<int>& SpineGroupParts(int group) {
  static const std::vector<int> kGroups[kNumSpineGroups] = {
      {kULW, kOLW}, {kUBW, kOBW, kUHW}, {kOHW, kKO}};
  return kGroups[group];
}

int SpineGroupOf(int part) {
  for (int g = 0; g < kNumSpineGroups; ++g)
    for (int p : SpineGroupParts(g))
      if (p == part) return g;
  return -1;
}

ParameterSet::ParameterSet(Which which) {
  switch (which) {
    case Which::kRaw:
      name_ = "raw";
      break;
    case Which::kFull:
      name_ = "full";
      break;
    case Which::kTracking:
      name_ = "tracking";
      break;
    case Which::kUpright:
      name_ = "upright";
      break;
    case Which::kUpper:
      name_ = "upper";
      break;
  }
  const bool raw = which == Which::kRaw;
  const bool upper = which == Which::kUpper;
  coupled_groups_ = {!raw && which != Which::kUpright && !upper, !raw, !raw};

  for (int axis = 0; axis < 3; ++axis) {
    params_.push_back({std::string("BEC.") + "xyz"[axis], Parameter::Kind::kTranslation, kBEC, -1,
                       axis, -1e5, 1e5, kRootTranslationVmax});
  }
  auto add_rotation = [&](int part, int axis) {
    const PartDefinition& d = Part(part);
    params_.push_back({std::string(d.name) + ".r" + kAxisNames[axis], Parameter::Kind::kRotation,
                       part, -1, axis, DegToRad(d.min_deg[axis]), DegToRad(d.max_deg[axis]),
                       DegToRad(d.vmax_deg_per_s[axis])});
  };
  for (int axis = 0; axis < 3; ++axis) add_rotation(kBEC, axis);
  for (int g = 0; g < kNumSpineGroups; ++g) {
    if (!coupled_groups_[g]) continue;
    for (int axis = 0; axis < 3; ++axis) {
      // Velocity of q: the mean over the linked joints of vmax / range (3.3.2 applied to 3.3.1).
      double vq = 0;
      int count = 0;
      for (int p : SpineGroupParts(g)) {
        if (Range(p, axis) <= 0) continue;
        vq += DegToRad(Part(p).vmax_deg_per_s[axis]) / Range(p, axis);
        ++count;
      }
      params_.push_back({std::string(kGroupNames[g]) + ".q" + kAxisNames[axis],
                         Parameter::Kind::kSpine, SpineGroupParts(g)[0], g, axis, 0.0, 1.0,
                         count > 0 ? vq / count : 0.0});
    }
  }
  auto in_set = [&](int part) {
    if (raw) return true;
    if (upper) {
      switch (part) {
        case kSBL:
        case kOAL:
        case kUAL:
        case kSBR:
        case kOAR:
        case kUAR:
          return true;
        default:
          return false;
      }
    }
    if (SpineGroupOf(part) >= 0) return false;  // coupled, or fixed at q = 0.5 (upright)
    switch (part) {
      case kBRK:
      case kFBL:
      case kFBR:
        return false;  // fixed in full and below
      case kHAL:
      case kHAR:
      case kFIL:
      case kFIR:
      case kFUL:
      case kFUR:
        return which == Which::kFull;
      default:
        return true;
    }
  };
  for (int part = 1; part < kNumParts; ++part) {
    if (!in_set(part)) continue;
    for (int axis = 0; axis < 3; ++axis)
      if (Part(part).IsFree(axis) && (!upper || Part(part).vmax_deg_per_s[axis] > 0))
        add_rotation(part, axis);
  }
  if (upper) {
    // The lower body stands still (4.6.1.2): the pelvis keeps its position and tilt (vmax 0, so
    // the motion model never moves them) and only turns about the vertical.
    for (Parameter& p : params_)
      if (p.part == kBEC && !(p.kind == Parameter::Kind::kRotation && p.axis == 0)) p.vmax = 0;
  }
  for (const Parameter& p : params_) {
    if (p.kind == Parameter::Kind::kSpine)
      moved_parts_.push_back(SpineGroupParts(p.group));
    else
      moved_parts_.push_back({p.part});
  }
}

const ParameterSet& ParameterSet::Raw() {
  static const ParameterSet s(Which::kRaw);
  return s;
}
const ParameterSet& ParameterSet::Full() {
  static const ParameterSet s(Which::kFull);
  return s;
}
const ParameterSet& ParameterSet::Tracking() {
  static const ParameterSet s(Which::kTracking);
  return s;
}
const ParameterSet& ParameterSet::Upright() {
  static const ParameterSet s(Which::kUpright);
  return s;
}
const ParameterSet& ParameterSet::Upper() {
  static const ParameterSet s(Which::kUpper);
  return s;
}

std::vector<std::string_view> ParameterSet::Names() {
  return {"raw", "full", "tracking", "upright", "upper"};
}

const ParameterSet& ParameterSet::Get(std::string_view name, std::string_view option) {
  if (name == "raw") return Raw();
  if (name == "full") return Full();
  if (name == "tracking") return Tracking();
  if (name == "upright") return Upright();
  if (name == "upper") return Upper();
  throw InputError(std::string(option), "",
                   "unknown parameter set '" + std::string(name) +
                       "'; expected one of raw, full, tracking, upright, upper");
}

int ParameterSet::FreeCount() const {
  int n = 0;
  for (const Parameter& p : params_) n += p.vmax > 0;
  return n;
}

int ParameterSet::Find(std::string_view name) const {
  for (int i = 0; i < size(); ++i)
    if (params_[i].name == name) return i;
  return -1;
}

PoseAngles ParameterSet::ToAngles(const Eigen::VectorXd& pose) const {
  UMBRA_CHECK(pose.size() == size(), "pose vector size does not match parameter set " + name_);
  PoseAngles a;
  for (int g = 0; g < kNumSpineGroups; ++g) {
    if (coupled_groups_[g] || name_ == "raw") continue;
    for (int p : SpineGroupParts(g))  // Eq. 3.22-3.28 at q = 0.5
      a.rotation[p] = DegToRad(1.0) * 0.5 * (Part(p).min_deg + Part(p).max_deg);
  }
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = params_[i];
    switch (p.kind) {
      case Parameter::Kind::kTranslation:
        a.root_translation[p.axis] = pose[i];
        break;
      case Parameter::Kind::kRotation:
        a.rotation[p.part][p.axis] = pose[i];
        break;
      case Parameter::Kind::kSpine:
        for (int part : SpineGroupParts(p.group))  // Eq. 3.22-3.28
          a.rotation[part][p.axis] =
              pose[i] * Range(part, p.axis) + DegToRad(Part(part).min_deg[p.axis]);
        break;
    }
  }
  return a;
}

Eigen::VectorXd ParameterSet::FromAngles(const PoseAngles& angles) const {
  Eigen::VectorXd pose(size());
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = params_[i];
    switch (p.kind) {
      case Parameter::Kind::kTranslation:
        pose[i] = angles.root_translation[p.axis];
        break;
      case Parameter::Kind::kRotation:
        pose[i] = angles.rotation[p.part][p.axis];
        break;
      case Parameter::Kind::kSpine: {
        // Least squares over the linked joints of r' = q * range + min.
        double num = 0, den = 0;
        for (int part : SpineGroupParts(p.group)) {
          const double range = Range(part, p.axis);
          num += range * (angles.rotation[part][p.axis] - DegToRad(Part(part).min_deg[p.axis]));
          den += range * range;
        }
        pose[i] = den > 0 ? num / den : 0.5;
        break;
      }
    }
  }
  return pose;
}

Eigen::VectorXd ParameterSet::ConvertTo(const Eigen::VectorXd& pose,
                                        const ParameterSet& target) const {
  if (&target == this) return pose;
  return target.FromAngles(ToAngles(pose));
}

Eigen::VectorXd ParameterSet::NullPose(const Eigen::Vector3d& root_translation) const {
  Eigen::VectorXd pose = Eigen::VectorXd::Zero(size());
  for (int i = 0; i < size(); ++i) {
    if (params_[i].kind == Parameter::Kind::kSpine) pose[i] = 0.5;
    if (params_[i].kind == Parameter::Kind::kTranslation)
      pose[i] = root_translation[params_[i].axis];
  }
  return pose;
}

void ParameterSet::Clamp(Eigen::VectorXd& pose) const {
  UMBRA_CHECK(pose.size() == size(), "pose vector size does not match parameter set " + name_);
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = params_[i];
    if (p.kind == Parameter::Kind::kRotation && p.part == kBEC)
      pose[i] = math::WrapAngle(pose[i]);
    else
      pose[i] = std::clamp(pose[i], p.min, p.max);
  }
}

bool ParameterSet::WithinLimits(const Eigen::VectorXd& pose, double tolerance) const {
  if (pose.size() != size()) return false;
  for (int i = 0; i < size(); ++i)
    if (pose[i] < params_[i].min - tolerance || pose[i] > params_[i].max + tolerance) return false;
  return true;
}

Eigen::VectorXd ParameterSet::InterFrameSigma(double fps, double cap_deg,
                                              double translation_cap_mm) const {
  UMBRA_CHECK(fps > 0, "fps must be positive");
  const double cap = DegToRad(cap_deg);
  Eigen::VectorXd sigma(size());
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = params_[i];
    const double s = p.vmax / fps;
    switch (p.kind) {
      case Parameter::Kind::kTranslation:
        sigma[i] = std::min(s, translation_cap_mm);
        break;
      case Parameter::Kind::kRotation:
        sigma[i] = std::min(s, cap);
        break;
      case Parameter::Kind::kSpine: {
        double max_range = 0;
        for (int part : SpineGroupParts(p.group))
          max_range = std::max(max_range, Range(part, p.axis));
        sigma[i] = max_range > 0 ? std::min(s, cap / max_range) : 0.0;
        break;
      }
    }
  }
  return sigma;
}

}  // namespace umbra::body
