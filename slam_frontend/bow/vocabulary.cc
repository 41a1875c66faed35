#include "slam_frontend/bow/vocabulary.h"

#include <algorithm>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "slam_frontend/bow/popcount_dispatch.h"

namespace dcslam {

void VocabularyOptions::Check() const {
  DCSLAM_CHECK(branching_factor >= 2 && branching_factor <= 255,
               "vocabulary branching_factor must be in [2, 255], got "
                   << branching_factor);
  DCSLAM_CHECK(depth >= 1 && depth <= 16,
               "vocabulary depth must be in [1, 16], got " << depth);
  DCSLAM_CHECK(max_kmedians_iterations >= 1,
               "vocabulary max_kmedians_iterations must be >= 1, got "
                   << max_kmedians_iterations);
  DCSLAM_CHECK(num_threads >= 1,
               "vocabulary num_threads must be >= 1, got " << num_threads);
}

DCSLAM_POPCOUNT_CLONES
int NearestDescriptor(const OrbDescriptor* candidates, int count,
                      const OrbDescriptor& d, int* distance) {
  int best = 0;
  int best_distance = 257;
  for (int i = 0; i < count; ++i) {
    const int dist = HammingDistance(candidates[i], d);
    if (dist < best_distance) {
      best_distance = dist;
      best = i;
    }
  }
  if (distance != nullptr) *distance = best_distance;
  return best;
}

void Vocabulary::BuildIndex(const std::string& context) {
  const size_t n = parents_.size();
  const std::string what = context + ": inconsistent tree: ";
  DCSLAM_CHECK(n >= 1, what << "no nodes");
  DCSLAM_CHECK(n < kInvalidNodeId, what << "too many nodes (" << n << ")");
  DCSLAM_CHECK(descriptors_.size() == n && node_words_.size() == n,
               what << "per-node arrays differ in size");
  DCSLAM_CHECK(parents_[0] == kInvalidNodeId,
               what << "node 0 is not the root (parent " << parents_[0] << ")");
  // Parents come first, so one forward pass gives depths and child counts.
  node_depths_.assign(n, 0);
  std::vector<uint32_t> num_children(n, 0);
  for (size_t i = 1; i < n; ++i) {
    const NodeId parent = parents_[i];
    DCSLAM_CHECK(parent < i, what << "node " << i << " has parent " << parent
                                  << ", expected an earlier node");
    const int node_depth = node_depths_[parent] + 1;
    DCSLAM_CHECK(node_depth <= depth_, what << "node " << i << " is at depth "
                                            << node_depth
                                            << " > L = " << depth_);
    node_depths_[i] = static_cast<uint8_t>(node_depth);
    DCSLAM_CHECK(++num_children[parent] <= uint32_t(branching_factor_),
                 what << "node " << parent << " has more than k = "
                      << branching_factor_ << " children");
  }
  child_begin_.assign(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    child_begin_[i + 1] = child_begin_[i] + num_children[i];
  }
  child_nodes_.assign(n - 1, 0);
  child_descriptors_.assign(n - 1, OrbDescriptor{});
  std::vector<uint32_t> fill(child_begin_.begin(), child_begin_.end() - 1);
  for (size_t i = 1; i < n; ++i) {
    const uint32_t slot = fill[parents_[i]]++;
    child_nodes_[slot] = static_cast<NodeId>(i);
    child_descriptors_[slot] = descriptors_[i];
  }
  // Leaves are exactly the nodes with a word; word ids are 0..W-1, once each.
  size_t num_leaves = 0;
  for (size_t i = 0; i < n; ++i) num_leaves += num_children[i] == 0;
  word_nodes_.assign(num_leaves, kInvalidNodeId);
  for (size_t i = 0; i < n; ++i) {
    const WordId word = node_words_[i];
    if (num_children[i] > 0) {
      DCSLAM_CHECK(word == kInvalidWordId,
                   what << "internal node " << i << " has word id " << word);
      continue;
    }
    DCSLAM_CHECK(word < num_leaves, what << "leaf " << i << " has word id "
                                         << word << " outside [0, "
                                         << num_leaves << ")");
    DCSLAM_CHECK(word_nodes_[word] == kInvalidNodeId,
                 what << "word " << word << " is used by nodes "
                      << word_nodes_[word] << " and " << i);
    word_nodes_[word] = static_cast<NodeId>(i);
  }
}

float Vocabulary::WordWeight(WordId word) const {
  DCSLAM_CHECK(word < word_weights_.size(), "vocabulary word "
                                                << word << " out of range ("
                                                << NumWords() << " words)");
  return word_weights_[word];
}

NodeId Vocabulary::WordNode(WordId word) const {
  DCSLAM_CHECK(word < word_nodes_.size(), "vocabulary word "
                                              << word << " out of range ("
                                              << NumWords() << " words)");
  return word_nodes_[word];
}

NodeId Vocabulary::ParentNode(NodeId node) const {
  DCSLAM_CHECK(node < parents_.size(), "vocabulary node "
                                           << node << " out of range ("
                                           << NumNodes() << " nodes)");
  return parents_[node];
}

int Vocabulary::NodeDepth(NodeId node) const {
  DCSLAM_CHECK(node < parents_.size(), "vocabulary node "
                                           << node << " out of range ("
                                           << NumNodes() << " nodes)");
  return node_depths_[node];
}

WordId Vocabulary::Quantize(const OrbDescriptor& d) const {
  NodeId ancestor;
  return Quantize(d, 0, &ancestor);
}

WordId Vocabulary::Quantize(const OrbDescriptor& d, int levels_up,
                            NodeId* ancestor) const {
  DCSLAM_CHECK(!empty(), "Vocabulary::Quantize: the vocabulary is empty");
  DCSLAM_CHECK(levels_up >= 0,
               "Vocabulary: levels_up must be >= 0, got " << levels_up);
  const int target_depth = std::max(0, depth_ - levels_up);
  NodeId node = 0;
  NodeId deepest_within_target = 0;
  while (child_begin_[node] != child_begin_[node + 1]) {
    const uint32_t begin = child_begin_[node];
    const int count = static_cast<int>(child_begin_[node + 1] - begin);
    node = child_nodes_[begin + NearestDescriptor(&child_descriptors_[begin],
                                                  count, d, nullptr)];
    if (node_depths_[node] <= target_depth) deepest_within_target = node;
  }
  if (ancestor != nullptr) *ancestor = deepest_within_target;
  return node_words_[node];
}

void Vocabulary::Transform(const std::vector<OrbDescriptor>& descriptors,
                           BowVector* bow, FeatureVector* features,
                           int levels_up) const {
  if (bow != nullptr) bow->entries.clear();
  if (features != nullptr) features->entries.clear();
  if (descriptors.empty()) return;
  DCSLAM_CHECK(descriptors.size() < (uint64_t{1} << 32),
               "Vocabulary::Transform: too many descriptors");
  // (word << 32 | feature) and (node << 32 | feature), sorted below.
  std::vector<uint64_t> words(descriptors.size());
  std::vector<uint64_t> nodes(descriptors.size());
  for (size_t i = 0; i < descriptors.size(); ++i) {
    NodeId ancestor;
    const WordId word = Quantize(descriptors[i], levels_up, &ancestor);
    words[i] = (uint64_t{word} << 32) | i;
    nodes[i] = (uint64_t{ancestor} << 32) | i;
  }
  if (bow != nullptr) {
    std::sort(words.begin(), words.end());
    double total = 0.0;
    for (size_t i = 0; i < words.size();) {
      const WordId word = static_cast<WordId>(words[i] >> 32);
      size_t j = i;
      while (j < words.size() && (words[j] >> 32) == word) ++j;
      const double weight = double(j - i) * word_weights_[word];
      if (weight > 0.0) {
        bow->entries.emplace_back(word, static_cast<float>(weight));
        total += weight;
      }
      i = j;
    }
    for (auto& entry : bow->entries) {
      entry.second = static_cast<float>(entry.second / total);
    }
  }
  if (features != nullptr) {
    std::sort(nodes.begin(), nodes.end());
    for (const uint64_t packed : nodes) {
      const NodeId node = static_cast<NodeId>(packed >> 32);
      if (features->entries.empty() || features->entries.back().first != node) {
        features->entries.emplace_back(node, std::vector<uint32_t>());
      }
      features->entries.back().second.push_back(
          static_cast<uint32_t>(packed & 0xFFFFFFFFu));
    }
  }
}

double Vocabulary::Score(const BowVector& a, const BowVector& b) {
  // For non-negative vectors summing to 1, 1 - 0.5 |a - b|_1 equals the sum
  // over shared words of min(a_i, b_i); that form also gives 0 for empty
  // vectors and is what BowDatabase accumulates, in the same order.
  double score = 0.0;
  auto ia = a.entries.begin();
  auto ib = b.entries.begin();
  while (ia != a.entries.end() && ib != b.entries.end()) {
    if (ia->first < ib->first) {
      ++ia;
    } else if (ib->first < ia->first) {
      ++ib;
    } else {
      score += std::min(ia->second, ib->second);
      ++ia;
      ++ib;
    }
  }
  return std::clamp(score, 0.0, 1.0);
}

std::string Vocabulary::Summary() const {
  if (empty()) return "empty vocabulary";
  std::ostringstream out;
  out << "vocabulary k=" << branching_factor_ << " L=" << depth_ << ": "
      << NumWords() << " words, " << NumNodes() << " nodes, trained on "
      << num_training_images_ << " images / " << num_training_descriptors_
      << " descriptors";
  return out.str();
}

}  // namespace dcslam
