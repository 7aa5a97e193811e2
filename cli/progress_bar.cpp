#include "cli/progress_bar.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace photic::cli {

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && ::isatty(STDERR_FILENO)) {}

void ProgressBar::update(double fraction, const std::string& note) {
  if (!enabled_) return;
  const double t = timer_.seconds();
  fraction = std::clamp(fraction, 0.0, 1.0);
  if (t < 1.0 || (t - lastShown_ < 0.1 && fraction < 1.0)) return;
  lastShown_ = t;
  shown_ = true;
  const int width = 30, filled = static_cast<int>(fraction * width);
  std::fprintf(stderr, "\r%s [%.*s%*s] %3.0f%%  ETA %.1f s %s ", label_.c_str(), filled,
               "##############################", width - filled, "", 100.0 * fraction,
               fraction > 0 ? t * (1.0 - fraction) / fraction : 0.0, note.c_str());
  std::fflush(stderr);
}

void ProgressBar::clear() {
  if (!shown_) return;
  std::fprintf(stderr, "\r%79s\r", "");
  std::fflush(stderr);
  shown_ = false;
}

}  // namespace photic::cli
