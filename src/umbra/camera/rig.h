// A set of cameras with unique names, in a fixed order (the order of the calibration file).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "umbra/camera/camera.h"

namespace umbra::camera {

class Rig {
 public:
  Rig() = default;
  // Throws umbra::InputError (source "camera rig") when two cameras share a name.
  explicit Rig(std::vector<Camera> cameras);

  // Appends a camera; throws InputError when its name is already taken.
  void Add(Camera camera);

  std::size_t size() const { return cameras_.size(); }
  bool empty() const { return cameras_.empty(); }
  const Camera& operator[](std::size_t i) const { return cameras_[i]; }
  const std::vector<Camera>& cameras() const { return cameras_; }
  std::vector<Camera>::const_iterator begin() const { return cameras_.begin(); }
  std::vector<Camera>::const_iterator end() const { return cameras_.end(); }
  std::vector<std::string> Names() const;

  // Index of the camera called `name`, or nullopt.
  std::optional<std::size_t> IndexOf(std::string_view name) const;
  // The camera called `name`, or nullptr.
  const Camera* Find(std::string_view name) const;
  // The camera called `name`; throws InputError(`source`, "camera <name>", ...) listing the
  // known names when there is none. `source` names where the name came from (an option, file).
  const Camera& Get(std::string_view name, const std::string& source = "camera rig") const;

  // The cameras called `names`, in that order. Throws InputError(`source`, "camera <name>", ...)
  // for a name not in the rig (listing the known ones) or a name given twice.
  Rig Subset(const std::vector<std::string>& names,
             const std::string& source = "camera list") const;

  // Same names in the same order and Camera::IsApprox for each.
  bool IsApprox(const Rig& other, double rel_tol = 1e-9) const;

 private:
  std::vector<Camera> cameras_;
};

}  // namespace umbra::camera
