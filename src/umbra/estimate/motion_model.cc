#include "umbra/estimate/motion_model.h"

namespace umbra::estimate {

MotionModel::MotionModel(const body::ParameterSet& set, double fps, double cap_deg,
                         double translation_cap_mm)
    : set_(&set), sigma_(set.InterFrameSigma(fps, cap_deg, translation_cap_mm)) {
  wraps_.resize(set.size());
  for (int i = 0; i < set.size(); ++i) {
    const body::Parameter& p = set.parameter(i);
    wraps_[i] = p.kind == body::Parameter::Kind::kRotation && p.part == body::kBEC;
  }
}

void MotionModel::Diffuse(Eigen::VectorXd& pose, const std::vector<int>& params, double scale,
                          KeyedRng& rng) const {
  for (int j : params) pose[j] += scale * sigma_[j] * rng.Normal();  // Eq. 4.19
  set_->Clamp(pose);
}

}  // namespace umbra::estimate
