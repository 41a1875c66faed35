// Per-stage wall-clock samples (ms) for the run report: mean, median, total.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "colmap_ext/util/json.h"

namespace dcslam {

class StageTimer {
 public:
  void Add(const std::string& stage, double ms);
  // {stage: {count, mean_ms, median_ms, max_ms, total_s}}.
  Json ToJson() const;
  double TotalSeconds(const std::string& stage) const;
  void Merge(const StageTimer& other);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::vector<double>> samples_;
};

}  // namespace dcslam
