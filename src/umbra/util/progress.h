// A terminal progress bar for long loops: shows done/total, rate and remaining time on stderr.
// It draws only when stderr is a terminal, the run has lasted over a second, and it is not quiet,
// so logs and CI output stay clean.
#pragma once

#include <chrono>
#include <string>

namespace umbra {

class ProgressBar {
 public:
  ProgressBar(std::string label, long total, bool quiet);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Reports that `done` of `total` units are finished; cheap to call every iteration.
  void Update(long done);
  // Clears the bar line (called by the destructor too).
  void Finish();

 private:
  std::string label_;
  long total_;
  bool enabled_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace umbra
