// Calibration files (camera/calibration_io.h): the first byte picks the format, the rest is the
// file: OpenCV XML, OpenCV YAML, a Pose2Sim TOML rig, or an EasyMocap pair (intri.yml and
// extri.yml, split at the first line "----8<----").
#include "fuzz_input.h"
#include "umbra/camera/calibration_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = umbra::fuzz::AsText(data + 1, size - 1);
  switch (data[0] % 4) {
    case 0:
    case 1:
    case 2: {
      static const char* const kNames[] = {"config.xml", "config.yml", "Calib.toml"};
      const auto path = umbra::fuzz::WriteInput(kNames[data[0] % 4], text);
      umbra::fuzz::ExpectReadOrInputError([&] { umbra::camera::ReadRig(path); });
      break;
    }
    default: {
      // Both files in one folder, read as a folder (ReadRig) and as the explicit pair.
      constexpr std::string_view kCut = "\n----8<----\n";
      const std::size_t cut = text.find(kCut);
      const std::string_view intri = text.substr(0, cut);
      const std::string_view extri =
          cut == std::string_view::npos ? std::string_view() : text.substr(cut + kCut.size());
      const auto intri_path = umbra::fuzz::WriteInput("easymocap/intri.yml", intri);
      const auto extri_path = umbra::fuzz::WriteInput("easymocap/extri.yml", extri);
      umbra::fuzz::ExpectReadOrInputError(
          [&] { umbra::camera::ReadRig(intri_path.parent_path()); });
      umbra::fuzz::ExpectReadOrInputError([&] {
        umbra::camera::ReadEasyMocap(intri_path, extri_path, umbra::camera::ImageSize{640, 480});
      });
      break;
    }
  }
  return 0;
}
