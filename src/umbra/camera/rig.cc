#include "umbra/camera/rig.h"

#include <utility>

#include "umbra/util/error.h"

namespace umbra::camera {
namespace {

std::string Known(const Rig& rig) {
  std::string s;
  for (const Camera& c : rig) s += (s.empty() ? "" : ", ") + c.name();
  return s.empty() ? "(none)" : s;
}

}  // namespace

Rig::Rig(std::vector<Camera> cameras) {
  cameras_.reserve(cameras.size());
  for (Camera& c : cameras) Add(std::move(c));
}

void Rig::Add(Camera camera) {
  if (IndexOf(camera.name())) {
    throw InputError("camera rig", "camera " + camera.name(), "duplicate camera name");
  }
  cameras_.push_back(std::move(camera));
}

std::vector<std::string> Rig::Names() const {
  std::vector<std::string> names;
  names.reserve(cameras_.size());
  for (const Camera& c : cameras_) names.push_back(c.name());
  return names;
}

std::optional<std::size_t> Rig::IndexOf(std::string_view name) const {
  for (std::size_t i = 0; i < cameras_.size(); ++i) {
    if (cameras_[i].name() == name) return i;
  }
  return std::nullopt;
}

const Camera* Rig::Find(std::string_view name) const {
  const auto i = IndexOf(name);
  return i ? &cameras_[*i] : nullptr;
}

const Camera& Rig::Get(std::string_view name, const std::string& source) const {
  if (const Camera* c = Find(name)) return *c;
  throw InputError(source, "camera " + std::string(name),
                   "no such camera; the rig has " + Known(*this));
}

Rig Rig::Subset(const std::vector<std::string>& names, const std::string& source) const {
  Rig out;
  for (const std::string& name : names) {
    if (out.IndexOf(name)) throw InputError(source, "camera " + name, "camera listed twice");
    out.cameras_.push_back(Get(name, source));
  }
  return out;
}

bool Rig::IsApprox(const Rig& other, double rel_tol) const {
  if (size() != other.size()) return false;
  for (std::size_t i = 0; i < size(); ++i) {
    if (!cameras_[i].IsApprox(other.cameras_[i], rel_tol)) return false;
  }
  return true;
}

}  // namespace umbra::camera
