#include "slam_frontend/bow/bow_database.h"

#include <algorithm>

#include "colmap_ext/util/check.h"

namespace dcslam {

BowDatabase::BowDatabase(size_t num_words) : inverted_(num_words) {}

void BowDatabase::Add(uint64_t id, const BowVector& bow) {
  for (const auto& entry : bow.entries) {
    DCSLAM_CHECK(entry.first < inverted_.size(),
                 "BowDatabase::Add: word " << entry.first << " of id " << id
                                           << " outside the " << num_words()
                                           << "-word vocabulary");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  EraseLocked(id);
  for (const auto& entry : bow.entries) {
    inverted_[entry.first].push_back({id, entry.second});
  }
  entries_.emplace(id, bow);
}

void BowDatabase::Erase(uint64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  EraseLocked(id);
}

void BowDatabase::EraseLocked(uint64_t id) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return;
  for (const auto& entry : it->second.entries) {
    // Posting order does not matter: scores accumulate in word order.
    auto& postings = inverted_[entry.first];
    const auto p = std::find_if(postings.begin(), postings.end(),
                                [id](const Posting& q) { return q.id == id; });
    if (p != postings.end()) {
      *p = postings.back();
      postings.pop_back();
    }
  }
  entries_.erase(it);
}

void BowDatabase::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& postings : inverted_) postings.clear();
  entries_.clear();
}

std::unordered_map<uint64_t, BowDatabase::Overlap> BowDatabase::Overlaps(
    const BowVector& bow) const {
  std::unordered_map<uint64_t, Overlap> overlaps;
  for (const auto& entry : bow.entries) {
    if (entry.first >= inverted_.size()) continue;  // Unknown: no postings.
    for (const Posting& posting : inverted_[entry.first]) {
      Overlap& overlap = overlaps[posting.id];
      ++overlap.common_words;
      // Same terms in the same (word) order as Vocabulary::Score.
      overlap.score += std::min(entry.second, posting.weight);
    }
  }
  return overlaps;
}

std::vector<std::pair<uint64_t, int>> BowDatabase::CommonWordCounts(
    const BowVector& bow) const {
  std::vector<std::pair<uint64_t, int>> counts;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, overlap] : Overlaps(bow)) {
      counts.emplace_back(id, overlap.common_words);
    }
  }
  std::sort(counts.begin(), counts.end());
  return counts;
}

std::vector<std::pair<uint64_t, double>> BowDatabase::Query(
    const BowVector& bow, int min_common_words, size_t max_results,
    const std::unordered_set<uint64_t>& exclude) const {
  std::vector<std::pair<uint64_t, double>> results;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, overlap] : Overlaps(bow)) {
      if (overlap.common_words < min_common_words || exclude.count(id)) {
        continue;
      }
      results.emplace_back(id, std::clamp(overlap.score, 0.0, 1.0));
    }
  }
  std::sort(results.begin(), results.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  if (results.size() > max_results) results.resize(max_results);
  return results;
}

size_t BowDatabase::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

bool BowDatabase::Contains(uint64_t id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_.count(id) > 0;
}

}  // namespace dcslam
