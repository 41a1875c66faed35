// Building blocks shared by the matcher's searches: the rotation-consistency
// histogram, best/second-best bookkeeping, and the walk over two feature
// vectors' common vocabulary nodes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace dcslam {

// Votes matches by keypoint angle difference; a true set of matches shares
// one in-plane rotation, so matches outside the dominant bins are wrong.
class RotationHistogram {
 public:
  explicit RotationHistogram(int bins);

  // bin = round(angle_diff_deg / (360 / bins)) mod bins. Non-finite angles
  // are always rejected.
  void Add(float angle_diff_deg, uint32_t match);
  // Matches outside the (up to) three most voted bins; the 2nd and 3rd count
  // only with >= 10% of the first's votes (ORB-SLAM's ComputeThreeMaxima).
  // Ascending order.
  std::vector<uint32_t> Rejected() const;
  int Bin(float angle_diff_deg) const;  // -1 for non-finite.

 private:
  std::vector<std::vector<uint32_t>> bins_;
  std::vector<uint32_t> invalid_;
};

// The best and second-best descriptor distances seen so far, and the levels
// they came from (for the local-map ratio test). Ties keep the earlier one.
struct BestTwo {
  static constexpr int kNone = std::numeric_limits<int>::max();
  int dist1 = kNone;
  int dist2 = kNone;
  int index1 = -1;
  int level1 = -1;
  int level2 = -1;

  void Add(int dist, int index, int level = 0) {
    if (dist < dist1) {
      dist2 = dist1;
      level2 = level1;
      dist1 = dist;
      index1 = index;
      level1 = level;
    } else if (dist < dist2) {
      dist2 = dist;
      level2 = level;
    }
  }
  bool Found() const { return index1 >= 0; }
  // best < ratio * second (passes when there is no second).
  bool PassesRatio(float ratio) const {
    return dist2 == kNone || static_cast<float>(dist1) < ratio * dist2;
  }
};

// Calls fn(indices_a, indices_b) for each node present in both feature
// vectors (entries sorted by node id), skipping ahead with binary search
// like DBoW2's direct-index walk.
template <typename Entries, typename Fn>
void ForEachCommonNode(const Entries& a, const Entries& b, Fn&& fn) {
  auto it_a = a.begin();
  auto it_b = b.begin();
  const auto by_node = [](const auto& entry, const auto& node) {
    return entry.first < node;
  };
  while (it_a != a.end() && it_b != b.end()) {
    if (it_a->first == it_b->first) {
      fn(it_a->second, it_b->second);
      ++it_a;
      ++it_b;
    } else if (it_a->first < it_b->first) {
      it_a = std::lower_bound(it_a, a.end(), it_b->first, by_node);
    } else {
      it_b = std::lower_bound(it_b, b.end(), it_a->first, by_node);
    }
  }
}

}  // namespace dcslam
