// Calibration files (camera/calibration_io.h): the first byte picks the format, the rest is the
// file: OpenCV XML, OpenCV YAML or a Pose2Sim TOML rig.
#include "fuzz_input.h"
#include "umbra/camera/calibration_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const char* const kNames[] = {"config.xml", "config.yml", "Calib.toml"};
  const auto path =
      umbra::fuzz::WriteInput(kNames[data[0] % 3], umbra::fuzz::AsText(data + 1, size - 1));
  umbra::fuzz::ExpectReadOrInputError([&] { umbra::camera::ReadRig(path); });
  return 0;
}
