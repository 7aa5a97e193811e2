#pragma once
// The progress bar of `photic render` and `photic sweep`: one line on stderr with an ETA,
// redrawn at most ten times a second, shown only on a terminal and only once the work has
// run for a second (short work stays silent).
#include <string>

#include "core/timer.h"

namespace photic::cli {

class ProgressBar {
 public:
  // enabled: the caller's wish (false for --quiet); a stderr that is not a terminal also turns it off.
  ProgressBar(std::string label, bool enabled);
  ~ProgressBar() { clear(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // fraction in [0, 1] of the work done; note: free text after the bar (e.g. "frame 3/27").
  void update(double fraction, const std::string& note = "");
  bool enabled() const { return enabled_; }
  // Erases the line if it was drawn (before printing anything else to the terminal).
  void clear();

 private:
  std::string label_;
  bool enabled_;
  bool shown_ = false;
  double lastShown_ = 0;
  Timer timer_;
};

}  // namespace photic::cli
