#include "umbra/io/capture_digest.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>
#include <vector>

namespace umbra::io {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kVideoPartBytes = 1 << 20;  // the first and last MiB of a video

// 64-bit FNV-1a (Fowler, Noll, Vo): no dependency, fast, and stable across machines.
class Fnv1a {
 public:
  void Add(std::string_view bytes) {
    for (unsigned char c : bytes) {
      hash_ ^= c;
      hash_ *= 1099511628211ull;
    }
  }
  void Add(std::uint64_t v) {
    char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    Add(std::string_view(b, 8));
  }
  // A field: its name and length first, so that no two different inputs run together.
  void Field(std::string_view name, std::string_view bytes) {
    Add(static_cast<std::uint64_t>(name.size()));
    Add(name);
    Add(static_cast<std::uint64_t>(bytes.size()));
    Add(bytes);
  }
  std::string Hex() const {
    char s[17];
    std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(hash_));
    return s;
  }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

constexpr std::uint64_t kMissing = ~std::uint64_t{0};

std::uint64_t SizeOf(const fs::path& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  return ec ? kMissing : static_cast<std::uint64_t>(size);
}

// `length` bytes of `path` from `offset` (fewer at its end; empty when it cannot be read).
std::string ReadPart(const fs::path& path, std::uint64_t offset, std::uint64_t length) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  in.seekg(static_cast<std::streamoff>(offset));
  std::string bytes(length, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(length));
  bytes.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
  return bytes;
}

void AddWholeFile(Fnv1a& h, const std::string& name, const fs::path& path) {
  const std::uint64_t size = SizeOf(path);
  h.Add(size);
  h.Field(name, size == kMissing ? std::string() : ReadPart(path, 0, size));
}

// An image sequence's frame files numbered first..first+count-1, or a video file.
void AddStream(Fnv1a& h, const Capture& c, const std::string& name, const std::string& source,
               int first, int count) {
  if (source.empty()) return;
  h.Field("stream", name);
  if (!IsFramePattern(source)) {
    const fs::path video = c.Resolve(source);
    const std::uint64_t size = SizeOf(video);
    h.Add(size);
    if (size == kMissing) return;
    h.Field("head", ReadPart(video, 0, kVideoPartBytes));
    h.Field("tail",
            ReadPart(video, size > kVideoPartBytes ? size - kVideoPartBytes : 0, kVideoPartBytes));
    return;
  }
  if (count <= 0) return;
  for (int n = first; n < first + count; ++n) h.Add(SizeOf(c.Resolve(FormatFramePath(source, n))));
  AddWholeFile(h, "first", c.Resolve(FormatFramePath(source, first)));
  AddWholeFile(h, "last", c.Resolve(FormatFramePath(source, first + count - 1)));
}

}  // namespace

std::string CaptureDigest(const Capture& c, int start, int count) {
  Fnv1a h;
  h.Field("range", std::to_string(start) + "+" + std::to_string(count));
  AddWholeFile(h, "capture.toml", c.root / "capture.toml");
  // Calibrations and shape files, each file once (cameras may share a rig file).
  std::set<std::string> seen;
  auto add_once = [&](const std::string& name, const std::string& relative) {
    if (relative.empty()) return;
    const fs::path p = c.Resolve(relative);
    if (seen.insert(p.lexically_normal().string()).second) AddWholeFile(h, name, p);
  };
  add_once("rig calibration", c.rig_calibration);
  for (const CaptureCamera& cam : c.cameras) add_once("calibration " + cam.name, cam.calibration);
  for (const CaptureSubject& s : c.subjects) add_once("shape " + s.name, s.shape_file);
  for (const CaptureCamera& cam : c.cameras) {
    AddStream(h, c, "images " + cam.name, cam.images, start + cam.frame_offset, count);
    AddStream(h, c, "silhouettes " + cam.name, cam.silhouettes, start, count);
    AddStream(h, c, "background " + cam.name, cam.background, 0, cam.background_frames);
  }
  return h.Hex();
}

}  // namespace umbra::io
