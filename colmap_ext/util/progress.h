// Progress for long work: a line to stderr at most every `interval_s`
// seconds and at completion, with rate and ETA.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>

#include "colmap_ext/util/timer.h"

namespace dcslam {

class ProgressReporter {
 public:
  ProgressReporter(std::string label, int64_t total, double interval_s = 2.0);
  // Thread-safe; call once per finished item.
  void Increment(int64_t n = 1);
  void Finish();
  double ElapsedSeconds() const { return timer_.ElapsedSeconds(); }

 private:
  void Print(bool final_line);

  std::string label_;
  int64_t total_;
  double interval_s_;
  int64_t done_ = 0;
  double last_print_s_ = -1e9;
  bool finished_ = false;
  Timer timer_;
  std::mutex mutex_;
};

}  // namespace dcslam
