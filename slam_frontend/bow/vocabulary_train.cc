// Vocabulary training: breadth-first hierarchical k-medians. Every node is
// split with its own RNG seeded from (seed, node id), and node ids are given
// out in a fixed order after each level, so the tree does not depend on how
// the nodes of a level are spread over threads.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <thread>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/progress.h"
#include "slam_frontend/bow/popcount_dispatch.h"
#include "slam_frontend/bow/vocabulary.h"

namespace dcslam {
namespace {

uint64_t SplitMix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

template <typename Fn>
void ParallelFor(size_t n, int num_threads, const Fn& fn) {
  const size_t threads = std::min<size_t>(num_threads, n);
  if (threads <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();
}

// The 8 bits of every byte value, so bit counting adds 8 lanes at once.
constexpr std::array<std::array<uint32_t, 8>, 256> MakeByteBits() {
  std::array<std::array<uint32_t, 8>, 256> table{};
  for (int v = 0; v < 256; ++v) {
    for (int b = 0; b < 8; ++b) table[v][b] = (v >> b) & 1;
  }
  return table;
}
constexpr std::array<std::array<uint32_t, 8>, 256> kByteBits = MakeByteBits();

// Per-bit counts of a set of descriptors; the median is the bitwise majority
// (a bit set in exactly half of them is 0).
class BitCounter {
 public:
  void Add(const OrbDescriptor& d) {
    for (int w = 0; w < 4; ++w) {
      for (int byte = 0; byte < 8; ++byte) {
        const auto& bits = kByteBits[(d[w] >> (8 * byte)) & 0xFF];
        uint32_t* counts = &counts_[64 * w + 8 * byte];
        for (int b = 0; b < 8; ++b) counts[b] += bits[b];
      }
    }
    ++size_;
  }
  uint32_t size() const { return size_; }
  OrbDescriptor Majority() const {
    OrbDescriptor median{};
    for (int i = 0; i < 256; ++i) {
      if (2 * counts_[i] > size_) median[i >> 6] |= uint64_t{1} << (i & 63);
    }
    return median;
  }

 private:
  std::array<uint32_t, 256> counts_{};
  uint32_t size_ = 0;
};

struct Cluster {
  OrbDescriptor centre;
  std::vector<uint32_t> members;  // Indices into the training data.
};

// The first distinct values among the members, at most limit + 1 of them.
std::vector<OrbDescriptor> FirstDistinct(const std::vector<OrbDescriptor>& data,
                                         const std::vector<uint32_t>& members,
                                         size_t limit) {
  std::vector<OrbDescriptor> distinct;
  for (const uint32_t m : members) {
    if (std::find(distinct.begin(), distinct.end(), data[m]) ==
        distinct.end()) {
      distinct.push_back(data[m]);
      if (distinct.size() > limit) break;
    }
  }
  return distinct;
}

// sum_j min(d2[j], |x_j - c|^2) over the members, stopping early once it
// reaches `bound`; with `update`, also stores the minima in d2.
DCSLAM_POPCOUNT_CLONES
uint64_t Potential(const std::vector<OrbDescriptor>& data,
                   const std::vector<uint32_t>& members, const OrbDescriptor& c,
                   uint64_t bound, bool update, std::vector<uint32_t>* d2) {
  uint64_t potential = 0;
  for (size_t j = 0; j < members.size() && potential < bound; ++j) {
    const uint32_t d = HammingDistance(data[members[j]], c);
    const uint32_t m = std::min((*d2)[j], d * d);
    potential += m;
    if (update) (*d2)[j] = m;
  }
  return potential;
}

// Greedy k-means++ (D^2 sampling, best of 2 + ln k candidates per centre by
// the resulting potential): much less likely than plain k-means++ to put two
// seeds in one cluster and none in another.
std::vector<OrbDescriptor> SeedCentres(const std::vector<OrbDescriptor>& data,
                                       const std::vector<uint32_t>& members,
                                       int k, std::mt19937_64* rng) {
  const size_t n = members.size();
  const int trials = 2 + static_cast<int>(std::log(k));
  std::vector<OrbDescriptor> centres = {data[members[(*rng)() % n]]};
  std::vector<uint32_t> d2(n, UINT32_MAX);
  Potential(data, members, centres[0], UINT64_MAX, true, &d2);
  std::vector<uint64_t> cumulative(n);
  while (static_cast<int>(centres.size()) < k) {
    std::partial_sum(d2.begin(), d2.end(), cumulative.begin(),
                     [](uint64_t a, uint64_t b) { return a + b; });
    if (cumulative.back() == 0) break;  // Fewer distinct values than k.
    uint64_t best_potential = UINT64_MAX;
    size_t best = 0;
    for (int t = 0; t < trials; ++t) {
      // upper_bound skips zero-weight entries, so the pick is a new value.
      const uint64_t r = (*rng)() % cumulative.back();
      const size_t pick =
          std::upper_bound(cumulative.begin(), cumulative.end(), r) -
          cumulative.begin();
      const uint64_t potential = Potential(data, members, data[members[pick]],
                                           best_potential, false, &d2);
      if (potential < best_potential) {
        best_potential = potential;
        best = pick;
      }
    }
    centres.push_back(data[members[best]]);
    Potential(data, members, centres.back(), UINT64_MAX, true, &d2);
  }
  return centres;
}

// Nearest centre of every member (first on ties, as Quantize); returns
// whether any assignment changed.
bool Assign(const std::vector<OrbDescriptor>& data,
            const std::vector<uint32_t>& members,
            const std::vector<OrbDescriptor>& centres,
            std::vector<uint32_t>* assignment) {
  bool changed = false;
  for (size_t j = 0; j < members.size(); ++j) {
    const uint32_t c =
        NearestDescriptor(centres.data(), static_cast<int>(centres.size()),
                          data[members[j]], nullptr);
    changed |= c != (*assignment)[j];
    (*assignment)[j] = c;
  }
  return changed;
}

// Children of one node: none (it is a leaf) if its members have a single
// value, one per value if they have at most k, else k-medians clusters.
std::vector<Cluster> SplitNode(const std::vector<OrbDescriptor>& data,
                               const std::vector<uint32_t>& members,
                               const VocabularyOptions& options,
                               uint64_t seed) {
  const int k = options.branching_factor;
  std::vector<OrbDescriptor> centres = FirstDistinct(data, members, k);
  if (centres.size() <= 1) return {};
  const bool cluster = centres.size() > static_cast<size_t>(k);
  if (cluster) {
    std::mt19937_64 rng(seed);
    centres = SeedCentres(data, members, k, &rng);
  }
  std::vector<uint32_t> assignment(members.size(), UINT32_MAX);
  Assign(data, members, centres, &assignment);
  for (int it = 0; cluster && it < options.max_kmedians_iterations; ++it) {
    std::vector<BitCounter> counters(centres.size());
    for (size_t j = 0; j < members.size(); ++j) {
      counters[assignment[j]].Add(data[members[j]]);
    }
    for (size_t c = 0; c < centres.size(); ++c) {
      // An emptied cluster keeps its centre and is dropped below if it
      // stays empty.
      if (counters[c].size() > 0) centres[c] = counters[c].Majority();
    }
    if (!Assign(data, members, centres, &assignment)) break;
  }
  std::vector<Cluster> clusters(centres.size());
  for (size_t c = 0; c < centres.size(); ++c) clusters[c].centre = centres[c];
  for (size_t j = 0; j < members.size(); ++j) {
    clusters[assignment[j]].members.push_back(members[j]);
  }
  // Dropping empty clusters keeps every member's nearest centre (and so the
  // greedy descent) unchanged.
  clusters.erase(
      std::remove_if(clusters.begin(), clusters.end(),
                     [](const Cluster& c) { return c.members.empty(); }),
      clusters.end());
  if (clusters.size() < 2) return {};
  return clusters;
}

struct PendingNode {
  NodeId id;
  std::vector<uint32_t> members;
};

}  // namespace

Vocabulary Vocabulary::Train(
    const std::vector<std::vector<OrbDescriptor>>& descriptors_per_image,
    const VocabularyOptions& options) {
  options.Check();
  std::vector<OrbDescriptor> data;
  uint64_t num_images = 0;
  for (const auto& image : descriptors_per_image) {
    data.insert(data.end(), image.begin(), image.end());
    num_images += !image.empty();
  }
  DCSLAM_CHECK(!data.empty(), "Vocabulary::Train: no descriptors in "
                                  << descriptors_per_image.size()
                                  << " training images");
  DCSLAM_CHECK(
      data.size() < UINT32_MAX,
      "Vocabulary::Train: too many descriptors (" << data.size() << ")");
  Vocabulary voc;
  voc.branching_factor_ = options.branching_factor;
  voc.depth_ = options.depth;
  voc.num_training_images_ = num_images;
  voc.num_training_descriptors_ = data.size();
  voc.parents_ = {kInvalidNodeId};
  voc.descriptors_ = {OrbDescriptor{}};  // The root's is never used.

  std::optional<ProgressReporter> progress;
  if (options.show_progress) {
    progress.emplace("Vocabulary training (descriptor levels)",
                     int64_t(data.size()) * options.depth);
  }
  std::vector<PendingNode> level(1);
  level[0].id = 0;
  level[0].members.resize(data.size());
  std::iota(level[0].members.begin(), level[0].members.end(), 0u);
  for (int d = 0; d < options.depth; ++d) {
    std::vector<std::vector<Cluster>> splits(level.size());
    ParallelFor(level.size(), options.num_threads, [&](size_t i) {
      const uint64_t seed =
          SplitMix64(options.random_seed ^ SplitMix64(level[i].id));
      splits[i] = SplitNode(data, level[i].members, options, seed);
      if (progress) progress->Increment(level[i].members.size());
    });
    size_t active = 0;
    std::vector<PendingNode> next;
    for (size_t i = 0; i < level.size(); ++i) {
      active += level[i].members.size();
      for (Cluster& cluster : splits[i]) {
        const NodeId id = static_cast<NodeId>(voc.parents_.size());
        voc.parents_.push_back(level[i].id);
        voc.descriptors_.push_back(cluster.centre);
        if (d + 1 < options.depth) {
          next.push_back({id, std::move(cluster.members)});
        }
      }
    }
    // Descriptors of nodes that stopped early count as done.
    if (progress) progress->Increment(int64_t(data.size() - active));
    level = std::move(next);
  }
  if (progress) progress->Finish();

  // Leaves (nodes nobody points to) get word ids in node order.
  std::vector<char> has_children(voc.parents_.size(), 0);
  for (size_t i = 1; i < voc.parents_.size(); ++i) {
    has_children[voc.parents_[i]] = 1;
  }
  voc.node_words_.assign(voc.parents_.size(), kInvalidWordId);
  WordId num_words = 0;
  for (size_t i = 0; i < voc.parents_.size(); ++i) {
    if (!has_children[i]) voc.node_words_[i] = num_words++;
  }
  voc.BuildIndex("Vocabulary::Train");

  // IDF from the greedy descent of the training data (what Transform does).
  const size_t num_input_images = descriptors_per_image.size();
  std::vector<std::vector<WordId>> image_words(num_input_images);
  ParallelFor(num_input_images, options.num_threads, [&](size_t i) {
    for (const OrbDescriptor& d : descriptors_per_image[i]) {
      image_words[i].push_back(voc.Quantize(d));
    }
    std::sort(image_words[i].begin(), image_words[i].end());
    image_words[i].erase(
        std::unique(image_words[i].begin(), image_words[i].end()),
        image_words[i].end());
  });
  std::vector<uint64_t> images_with_word(num_words, 0);
  for (const auto& words : image_words) {
    for (const WordId w : words) ++images_with_word[w];
  }
  voc.word_weights_.resize(num_words);
  for (WordId w = 0; w < num_words; ++w) {
    voc.word_weights_[w] =
        images_with_word[w] == 0
            ? 0.f
            : static_cast<float>(
                  std::log(double(num_images) / double(images_with_word[w])));
  }
  return voc;
}

}  // namespace dcslam
