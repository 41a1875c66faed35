#include "colmap_ext/util/progress.h"

#include <cstdio>

#include "colmap_ext/util/logging.h"

namespace dcslam {

ProgressReporter::ProgressReporter(std::string label, int64_t total,
                                   double interval_s)
    : label_(std::move(label)), total_(total), interval_s_(interval_s) {}

void ProgressReporter::Increment(int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += n;
  const double now = timer_.ElapsedSeconds();
  if (now - last_print_s_ >= interval_s_ && done_ < total_) {
    last_print_s_ = now;
    Print(false);
  }
}

void ProgressReporter::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  Print(true);
}

void ProgressReporter::Print(bool final_line) {
  const double elapsed = timer_.ElapsedSeconds();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  char buf[256];
  if (final_line) {
    std::snprintf(buf, sizeof(buf), "%s: %lld/%lld done in %.1f s (%.1f/s)",
                  label_.c_str(), static_cast<long long>(done_),
                  static_cast<long long>(total_), elapsed, rate);
  } else {
    const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
    std::snprintf(buf, sizeof(buf),
                  "%s: %lld/%lld (%.0f%%), %.1f/s, ETA %.0f s", label_.c_str(),
                  static_cast<long long>(done_), static_cast<long long>(total_),
                  total_ > 0 ? 100.0 * done_ / total_ : 100.0, rate, eta);
  }
  DCSLAM_LOG(INFO) << buf;
}

}  // namespace dcslam
