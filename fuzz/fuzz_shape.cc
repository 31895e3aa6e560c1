// Body shape inputs: the first byte picks the reader, the rest is the file: an umbra shape file
// (io/capture.h ReadShapeFile, which also takes a motion file's shape), a PCA shape space
// (body/shape_space.h ShapeSpace::Load) or an ANSUR II measurement table (body/shape_space.h
// ReadAnsur), which a user may bring to build a shape space of their own.
#include "fuzz_input.h"
#include "umbra/body/shape_space.h"
#include "umbra/io/capture.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view text = umbra::fuzz::AsText(data + 1, size - 1);
  switch (data[0] % 3) {
    case 0: {
      const auto path = umbra::fuzz::WriteInput("shape.json", text);
      umbra::fuzz::ExpectReadOrInputError([&] { umbra::io::ReadShapeFile(path); });
      break;
    }
    case 1: {
      const auto path = umbra::fuzz::WriteInput("shape_space.json", text);
      umbra::fuzz::ExpectReadOrInputError([&] { umbra::body::ShapeSpace::Load(path); });
      break;
    }
    default: {
      const auto path = umbra::fuzz::WriteInput("ansur.csv", text);
      umbra::fuzz::ExpectReadOrInputError([&] { umbra::body::ReadAnsur(path); });
      break;
    }
  }
  return 0;
}
