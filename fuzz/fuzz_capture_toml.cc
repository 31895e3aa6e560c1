// capture.toml (io/capture.h): the capture description, read without its images.
#include "fuzz_input.h"
#include "umbra/io/capture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = umbra::fuzz::WriteInput("capture.toml", umbra::fuzz::AsText(data, size));
  umbra::fuzz::ExpectReadOrInputError([&] { umbra::io::ReadCapture(path); });
  return 0;
}
