// BVH reader (io/bvh.h): hierarchy and motion sections from any bytes.
#include "fuzz_input.h"
#include "umbra/io/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  umbra::fuzz::ExpectReadOrInputError(
      [&] { umbra::io::ParseBvh(umbra::fuzz::AsText(data, size), "fuzz.bvh"); });
  return 0;
}
