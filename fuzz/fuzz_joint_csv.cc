// Joint CSV files (io/joint_track.h), what umbra eval reads.
#include "fuzz_input.h"
#include "umbra/io/joint_track.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = umbra::fuzz::WriteInput("joints.csv", umbra::fuzz::AsText(data, size));
  umbra::fuzz::ExpectReadOrInputError([&] { umbra::io::ReadJointTrack(path); });
  return 0;
}
