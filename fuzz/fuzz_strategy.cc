// Strategy files (estimate/strategy.h): schedules, stages and the sections of the additions.
#include "fuzz_input.h"
#include "umbra/estimate/strategy.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  umbra::fuzz::ExpectReadOrInputError(
      [&] { umbra::estimate::ParseStrategy(umbra::fuzz::AsText(data, size), "fuzz.toml", {}); });
  return 0;
}
