#include "umbra/io/motion_file.h"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <nlohmann/json.hpp>

#include "umbra/body/kinematics.h"
#include "umbra/math/rotation.h"
#include "umbra/util/atomic_file.h"
#include "umbra/util/error.h"

namespace umbra::io {
namespace {

using Json = nlohmann::json;
constexpr const char* kFormat = "umbra-motion";
constexpr int kVersion = 1;

bool IsAngle(const body::Parameter& p) { return p.kind == body::Parameter::Kind::kRotation; }

std::vector<double> ReadNumbers(const Json& j, const std::string& file, const std::string& key,
                                size_t expected) {
  if (!j.is_array()) throw InputError(file, "key " + key, "expected an array of numbers");
  if (expected > 0 && j.size() != expected)
    throw InputError(
        file, "key " + key,
        "expected " + std::to_string(expected) + " numbers, found " + std::to_string(j.size()));
  std::vector<double> v;
  v.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) {
    if (!j[i].is_number())
      throw InputError(file, "key " + key + "[" + std::to_string(i) + "]", "expected a number");
    v.push_back(j[i].get<double>());
    // Angles (deg), positions and lengths (mm): beyond 1e9 a value only overflows the
    // kinematics into NaN.
    if (!std::isfinite(v.back()) || std::abs(v.back()) > 1e9)
      throw InputError(file, "key " + key + "[" + std::to_string(i) + "]",
                       "expected a finite number within +-1e9, got " + j[i].dump());
  }
  return v;
}

}  // namespace

Eigen::VectorXd PoseToFileUnits(const body::ParameterSet& set, const Eigen::VectorXd& pose) {
  Eigen::VectorXd v = pose;
  for (int i = 0; i < set.size(); ++i)
    if (IsAngle(set.parameter(i))) v[i] = math::RadToDeg(pose[i]);
  return v;
}

Eigen::VectorXd PoseFromFileUnits(const body::ParameterSet& set, const Eigen::VectorXd& values) {
  Eigen::VectorXd v = values;
  for (int i = 0; i < set.size(); ++i)
    if (IsAngle(set.parameter(i))) v[i] = math::DegToRad(values[i]);
  return v;
}

JointTrack ComputeJointTrack(const Motion& motion) {
  const body::BodyModel model(motion.shape);
  body::PoseState state(model);
  JointTrack track;
  track.names = UmbraJointNames();
  for (int f = 0; f < motion.num_frames(); ++f) {
    state.Update(motion.set->ToAngles(motion.poses[f]));
    const auto points = state.JointPoints();
    Eigen::Matrix3Xd m(3, points.size());
    for (size_t i = 0; i < points.size(); ++i) m.col(i) = points[i];
    const int frame = motion.first_frame + f;
    track.AddFrame(frame, frame / motion.fps, m);
  }
  return track;
}

void WriteMotion(const std::filesystem::path& path, const Motion& motion) {
  Json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["parameter_set"] = std::string(motion.set->name());
  j["fps"] = motion.fps;
  j["first_frame"] = motion.first_frame;
  j["units"] = {{"translation", "mm"}, {"angle", "deg"}, {"spine", "q in [0,1]"}};
  Json names = Json::array();
  for (const auto& p : motion.set->parameters()) names.push_back(p.name);
  j["parameters"] = names;
  j["shape"]["lengths_mm"] =
      std::vector<double>(motion.shape.lengths.data(), motion.shape.lengths.data() + 43);
  j["shape"]["slice_scales_mm"] =
      std::vector<double>(motion.shape.slice_scales.data(),
                          motion.shape.slice_scales.data() + motion.shape.slice_scales.size());
  Json frames = Json::array();
  for (const auto& pose : motion.poses) {
    const Eigen::VectorXd v = PoseToFileUnits(*motion.set, pose);
    frames.push_back(std::vector<double>(v.data(), v.data() + v.size()));
  }
  j["frames"] = frames;
  WriteFileAtomically(path, j.dump(1) + '\n');
}

Motion ReadMotion(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path);
  if (!in) throw InputError(file, "", "cannot open the motion file");
  Json j;
  try {
    j = Json::parse(in);
  } catch (const Json::parse_error& e) {
    throw InputError(file, "byte " + std::to_string(e.byte), "not valid JSON");
  } catch (const Json::exception& e) {  // e.g. a number beyond double (found by fuzzing)
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  auto require = [&](const char* key) -> const Json& {
    if (!j.contains(key)) throw InputError(file, std::string("key ") + key, "missing");
    return j[key];
  };
  if (require("format") != kFormat)
    throw InputError(file, "key format", std::string("expected \"") + kFormat + "\"");
  if (!require("version").is_number_integer() || j["version"].get<std::int64_t>() != kVersion)
    throw InputError(file, "key version", "expected version 1");
  Motion m;
  if (!require("parameter_set").is_string())
    throw InputError(file, "key parameter_set", "expected a string");
  m.set =
      &body::ParameterSet::Get(j["parameter_set"].get<std::string>(), file + ", key parameter_set");
  if (!require("fps").is_number() || !(j["fps"].get<double>() > 0) ||
      !(j["fps"].get<double>() <= 1000))
    throw InputError(file, "key fps", "expected a positive number of at most 1000");
  m.fps = j["fps"].get<double>();
  if (j.contains("first_frame")) {
    if (!j["first_frame"].is_number_integer() || j["first_frame"].get<std::int64_t>() < 0 ||
        j["first_frame"].get<std::int64_t>() > 1000000000)
      throw InputError(file, "key first_frame", "expected an integer from 0 to 1000000000");
    m.first_frame = j["first_frame"].get<int>();
  }
  const Json& names = require("parameters");
  if (!names.is_array() || static_cast<int>(names.size()) != m.set->size())
    throw InputError(file, "key parameters",
                     "expected the " + std::to_string(m.set->size()) + " parameter names of set " +
                         std::string(m.set->name()));
  for (int i = 0; i < m.set->size(); ++i)
    if (!names[i].is_string() || names[i].get<std::string>() != m.set->parameter(i).name)
      throw InputError(file, "key parameters[" + std::to_string(i) + "]",
                       "expected \"" + m.set->parameter(i).name + "\"");
  if (j.contains("shape")) {
    const Json& shape = j["shape"];
    if (!shape.contains("lengths_mm")) throw InputError(file, "key shape.lengths_mm", "missing");
    const auto lengths = ReadNumbers(shape["lengths_mm"], file, "shape.lengths_mm", 43);
    for (int i = 0; i < 43; ++i) m.shape.lengths[i] = lengths[i];
    if (shape.contains("slice_scales_mm")) {
      const auto scales = ReadNumbers(shape["slice_scales_mm"], file, "shape.slice_scales_mm", 0);
      m.shape.slice_scales = Eigen::Map<const Eigen::VectorXd>(scales.data(), scales.size());
    }
    try {
      body::BodyModel check(m.shape);  // validates the slice scales
    } catch (const InputError& e) {
      throw InputError(file, "key shape", e.what());
    }
  }
  const Json& frames = require("frames");
  if (!frames.is_array()) throw InputError(file, "key frames", "expected an array of frames");
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto v = ReadNumbers(frames[f], file, "frames[" + std::to_string(f) + "]", m.set->size());
    m.poses.push_back(
        PoseFromFileUnits(*m.set, Eigen::Map<const Eigen::VectorXd>(v.data(), v.size())));
  }
  return m;
}

}  // namespace umbra::io
