#include "slam_frontend/localization/stage_timer.h"

#include <algorithm>
#include <numeric>

namespace dcslam {

void StageTimer::Add(const std::string& stage, double ms) {
  std::lock_guard<std::mutex> lock(mutex_);
  samples_[stage].push_back(ms);
}

double StageTimer::TotalSeconds(const std::string& stage) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = samples_.find(stage);
  if (it == samples_.end()) return 0.0;
  return std::accumulate(it->second.begin(), it->second.end(), 0.0) * 1e-3;
}

void StageTimer::Merge(const StageTimer& other) {
  std::map<std::string, std::vector<double>> copy;
  {
    std::lock_guard<std::mutex> lock(other.mutex_);
    copy = other.samples_;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [stage, values] : copy) {
    auto& mine = samples_[stage];
    mine.insert(mine.end(), values.begin(), values.end());
  }
}

Json StageTimer::ToJson() const {
  std::lock_guard<std::mutex> lock(mutex_);
  Json json = Json::Object();
  for (const auto& [stage, values] : samples_) {
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    const double total = std::accumulate(sorted.begin(), sorted.end(), 0.0);
    const size_t n = sorted.size();
    Json entry = Json::Object();
    entry["count"] = static_cast<int64_t>(n);
    entry["mean_ms"] = n ? total / n : 0.0;
    entry["median_ms"] =
        n ? (n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]))
          : 0.0;
    entry["max_ms"] = n ? sorted.back() : 0.0;
    entry["total_s"] = total * 1e-3;
    json[stage] = entry;
  }
  return json;
}

}  // namespace dcslam
