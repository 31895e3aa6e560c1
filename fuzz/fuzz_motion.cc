// umbra motion files (io/motion_file.h): JSON with a parameter set, a shape and poses.
#include "fuzz_input.h"
#include "umbra/io/motion_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = umbra::fuzz::WriteInput("motion.json", umbra::fuzz::AsText(data, size));
  umbra::fuzz::ExpectReadOrInputError([&] { umbra::io::ReadMotion(path); });
  return 0;
}
