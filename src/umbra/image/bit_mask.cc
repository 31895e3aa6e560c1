#include "umbra/image/bit_mask.h"

#include <algorithm>
#include <bit>

#include "umbra/image/mask_builder.h"
#include "umbra/util/error.h"

namespace umbra::image::internal {
namespace {

uint64_t LastWordMask(int width) {
  const int rem = width % 64;
  return rem == 0 ? ~uint64_t{0} : (uint64_t{1} << rem) - 1;
}

uint64_t WordAt(const uint64_t* w, int n, int i) { return i >= 0 && i < n ? w[i] : 0; }

// dst |= src shifted by +t and by -t pixels.
void OrShifted(const uint64_t* src, int n, int t, uint64_t* dst) {
  const int words = t / 64, bits = t % 64;
  if (words == 0) {  // the common case: a sub-word shift
    for (int i = 0; i < n; ++i) {
      uint64_t v = (src[i] << bits) | (src[i] >> bits);
      if (i > 0) v |= src[i - 1] >> (64 - bits);
      if (i + 1 < n) v |= src[i + 1] << (64 - bits);
      dst[i] |= v;
    }
    return;
  }
  for (int i = 0; i < n; ++i) {
    uint64_t up = WordAt(src, n, i - words), down = WordAt(src, n, i + words);
    if (bits) {
      up = (up << bits) | (WordAt(src, n, i - words - 1) >> (64 - bits));
      down = (down >> bits) | (WordAt(src, n, i + words + 1) << (64 - bits));
    }
    dst[i] |= up | down;
  }
}

// dst = src dilated horizontally by [-h, h], one shifted copy per offset. (Doubling the radius
// instead would lose the pixels shifted past the left border and leave holes next to it.)
void DilateRow(const uint64_t* src, int n, int h, uint64_t last_mask, uint64_t* dst) {
  std::copy(src, src + n, dst);
  for (int t = 1; t <= h; ++t) OrShifted(src, n, t, dst);
  if (n > 0) dst[n - 1] &= last_mask;
}

}  // namespace

BitMask::BitMask(int width, int height)
    : width_(width),
      height_(height),
      words_((width + 63) / 64),
      bits_(static_cast<size_t>(words_) * height, 0) {}

BitMask BitMask::FromMask(const Mask& m) {
  BitMask b(m.width(), m.height());
  for (int y = 0; y < m.height(); ++y) {
    uint64_t* row = b.row(y);
    for (const Span& r : m.Row(y)) {
      int x = r.x0;
      while (x < r.x1) {
        const int word = x / 64, bit = x % 64;
        const int n = std::min(64 - bit, r.x1 - x);
        const uint64_t ones = n == 64 ? ~uint64_t{0} : ((uint64_t{1} << n) - 1);
        row[word] |= ones << bit;
        x += n;
      }
    }
  }
  return b;
}

Mask BitMask::ToMask() const {
  // Run starts are set pixels whose left neighbour is clear, run ends clear pixels whose left
  // neighbour is set (bits past the width are clear, so a run reaching the width ends there
  // unless the width is a multiple of 64). Count the starts first to allocate once.
  auto starts_ends = [](uint64_t w, uint64_t& carry, uint64_t* starts, uint64_t* ends) {
    const uint64_t left = (w << 1) | carry;
    carry = w >> 63;
    *starts = w & ~left;
    *ends = ~w & left;
  };
  size_t num_runs = 0;
  for (int y = 0; y < height_; ++y) {
    const uint64_t* r = row(y);
    uint64_t carry = 0, starts, ends;
    for (int i = 0; i < words_; ++i) {
      starts_ends(r[i], carry, &starts, &ends);
      num_runs += static_cast<size_t>(std::popcount(starts));
    }
  }
  MaskBuilder out(width_, height_, num_runs);
  for (int y = 0; y < height_; ++y) {
    const uint64_t* r = row(y);
    uint64_t carry = 0, starts, ends;
    int32_t x0 = 0;
    bool open = false;  // starts and ends alternate
    for (int i = 0; i < words_; ++i) {
      starts_ends(r[i], carry, &starts, &ends);
      while (true) {
        if (!open) {
          if (starts == 0) break;
          x0 = 64 * i + std::countr_zero(starts);
          starts &= starts - 1;
        } else {
          if (ends == 0) break;
          out.Append(x0, 64 * i + std::countr_zero(ends));
          ends &= ends - 1;
        }
        open = !open;
      }
    }
    if (open) out.Append(x0, width_);  // a run up to a width that is a multiple of 64
    out.EndRow();
  }
  return out.Finish();
}

int64_t BitMask::Count() const {
  int64_t n = 0;
  for (uint64_t w : bits_) n += std::popcount(w);
  return n;
}

void Xor(const BitMask& a, const BitMask& b, BitMask* out) {
  UMBRA_CHECK(a.width() == b.width() && a.height() == b.height(), "BitMask sizes differ");
  if (out->width() != a.width() || out->height() != a.height())
    *out = BitMask(a.width(), a.height());
  const size_t n = static_cast<size_t>(a.words_per_row()) * a.height();
  const uint64_t* pa = a.row(0);
  const uint64_t* pb = b.row(0);
  uint64_t* po = out->row(0);
  for (size_t i = 0; i < n; ++i) po[i] = pa[i] ^ pb[i];
}

int64_t CountXor(const BitMask& a, const BitMask& b) {
  UMBRA_CHECK(a.width() == b.width() && a.height() == b.height(), "BitMask sizes differ");
  const size_t n = static_cast<size_t>(a.words_per_row()) * a.height();
  const uint64_t* pa = a.row(0);
  const uint64_t* pb = b.row(0);
  int64_t c = 0;
  for (size_t i = 0; i < n; ++i) c += std::popcount(pa[i] ^ pb[i]);
  return c;
}

BitMask Not(const BitMask& a) {
  BitMask out(a.width(), a.height());
  const uint64_t last_mask = LastWordMask(a.width());
  const int n = a.words_per_row();
  for (int y = 0; y < a.height(); ++y) {
    const uint64_t* src = a.row(y);
    uint64_t* dst = out.row(y);
    for (int i = 0; i < n; ++i) dst[i] = ~src[i];
    if (n > 0) dst[n - 1] &= last_mask;
  }
  return out;
}

BitMask Dilate(const BitMask& a, int radius, StructuringElement shape) {
  const std::vector<int> h = StructuringElementHalfWidths(shape, radius);
  const int n = a.words_per_row(), height = a.height();
  const uint64_t last_mask = LastWordMask(a.width());
  std::vector<int> widths(h);
  std::sort(widths.begin(), widths.end());
  widths.erase(std::unique(widths.begin(), widths.end()), widths.end());
  BitMask out(a.width(), height);
  BitMask wide(a.width(), height);
  for (int hw : widths) {
    // wide = a dilated horizontally by hw, OR-ed into the rows whose element row has width hw.
    for (int y = 0; y < height; ++y) DilateRow(a.row(y), n, hw, last_mask, wide.row(y));
    for (int dy = -radius; dy <= radius; ++dy) {
      if (h[dy + radius] != hw) continue;
      for (int y = std::max(0, -dy); y < std::min(height, height - dy); ++y) {
        const uint64_t* src = wide.row(y + dy);
        uint64_t* dst = out.row(y);
        for (int i = 0; i < n; ++i) dst[i] |= src[i];
      }
    }
  }
  return out;
}

}  // namespace umbra::image::internal
