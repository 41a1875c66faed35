// Inverted index over bag-of-words vectors for loop and relocalization
// candidates: for each word, the stored ids that contain it and its weight
// there. Thread-safe (one internal mutex).
#pragma once

#include <cstdint>
#include <mutex>
#include <unordered_map>
#include <unordered_set>
#include <utility>
#include <vector>

#include "slam_frontend/bow/vocabulary.h"

namespace dcslam {

class BowDatabase {
 public:
  explicit BowDatabase(size_t num_words);

  // Adding an id that is already stored replaces its vector. Throws if a
  // word is outside [0, num_words).
  void Add(uint64_t id, const BowVector& bow);
  void Erase(uint64_t id);  // No-op if absent.
  void Clear();

  // For each stored id sharing at least one word with `bow`: the number of
  // shared words. Sorted by id.
  std::vector<std::pair<uint64_t, int>> CommonWordCounts(
      const BowVector& bow) const;
  // Ids scored by Vocabulary::Score (identical values), best first (ties by
  // id), only those with >= min_common_words (and >= 1) shared words and not
  // in `exclude`; at most max_results.
  std::vector<std::pair<uint64_t, double>> Query(
      const BowVector& bow, int min_common_words, size_t max_results,
      const std::unordered_set<uint64_t>& exclude) const;

  size_t size() const;
  size_t num_words() const { return inverted_.size(); }
  bool Contains(uint64_t id) const;

 private:
  struct Posting {
    uint64_t id;
    float weight;
  };
  struct Overlap {
    int common_words = 0;
    double score = 0.0;
  };
  // Shared-word counts and scores of every stored id overlapping `bow`.
  // Requires mutex_.
  std::unordered_map<uint64_t, Overlap> Overlaps(const BowVector& bow) const;
  void EraseLocked(uint64_t id);

  mutable std::mutex mutex_;
  std::vector<std::vector<Posting>> inverted_;  // Per word.
  std::unordered_map<uint64_t, BowVector> entries_;
};

}  // namespace dcslam
