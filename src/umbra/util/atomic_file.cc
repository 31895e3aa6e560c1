#include "umbra/util/atomic_file.h"

#include <fstream>
#include <sstream>
#include <system_error>

#include "umbra/util/error.h"

namespace umbra {

void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path.string(), "",
                       "cannot open for writing (no such folder, or no permission)");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();  // a full disk may show only when the last bytes are flushed
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw InputError(path.string(), "", "cannot be written (no permission, or the disk is full)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    // e.g. the target is a folder: leave no temporary file behind.
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError(path.string(), "", "cannot be replaced: " + ec.message());
  }
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace umbra
