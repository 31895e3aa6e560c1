#include "umbra/util/progress.h"

#include <unistd.h>

#include <cstdio>

namespace umbra {

ProgressBar::ProgressBar(std::string label, long total, bool quiet)
    : label_(std::move(label)),
      total_(total),
      enabled_(!quiet && isatty(fileno(stderr))),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(long done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (elapsed < 1.0 && done < total_) return;
  if (std::chrono::duration<double>(now - last_draw_).count() < 0.1 && done < total_) return;
  last_draw_ = now;
  const double rate = elapsed > 0 ? done / elapsed : 0.0;
  const double remaining = rate > 0 ? (total_ - done) / rate : 0.0;
  constexpr int kWidth = 30;
  const int filled = total_ > 0 ? static_cast<int>(kWidth * done / total_) : kWidth;
  std::string bar(filled, '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %ld/%ld  %.1f/s  %.0fs left ", label_.c_str(), bar.c_str(), done,
               total_, rate, remaining);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::Finish() {
  if (drawn_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    drawn_ = false;
  }
}

}  // namespace umbra
