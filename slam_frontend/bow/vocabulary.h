// A vocabulary of binary words (DBoW2-class) for place recognition and
// BoW-guided matching: a k-ary tree of ORB descriptors trained by
// hierarchical k-medians, whose leaves are the words, with TF-IDF weights.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "slam_frontend/features/orb_descriptor.h"

namespace dcslam {

using WordId = uint32_t;
using NodeId = uint32_t;
constexpr WordId kInvalidWordId = 0xFFFFFFFFu;  // Internal nodes.
constexpr NodeId kInvalidNodeId = 0xFFFFFFFFu;  // The root's parent.

// Sorted by word; weights are L1-normalised (sum 1 unless empty). Words with
// zero IDF weight (present in every training image) are left out.
struct BowVector {
  std::vector<std::pair<WordId, float>> entries;
};

// DBoW2 direct index: feature indices grouped by an ancestor node of their
// word. Sorted by node; feature indices ascending.
struct FeatureVector {
  std::vector<std::pair<NodeId, std::vector<uint32_t>>> entries;
};

struct VocabularyOptions {
  int branching_factor = 10;  // k
  int depth = 4;              // L levels below the root
  int max_kmedians_iterations = 10;
  uint64_t random_seed = 0;  // k-means++ seeding
  int num_threads = 1;       // Results are identical for any value.
  bool show_progress = false;
  void Check() const;
};

// Levels above the leaves for the FeatureVector of a depth-4 tree: groups at
// depth 2, i.e. up to k^2 = 100 for k = 10, as ORB-SLAM's 4 levels up on its
// 6-level tree.
constexpr int kDefaultLevelsUp = 2;

// Immutable once trained or loaded: const methods may run concurrently.
class Vocabulary {
 public:
  static constexpr uint32_t kFormatVersion = 1;

  Vocabulary() = default;  // Empty: load or train one before use.

  // Hierarchical k-medians (Hamming distance, bitwise-majority medians,
  // greedy k-means++ seeding), TF-IDF weights with
  // IDF = log(N_images / n_images_containing_word). Empty images are
  // ignored; throws if there are no descriptors at all. A node whose
  // descriptors have at most k distinct values gets one leaf per value.
  static Vocabulary Train(
      const std::vector<std::vector<OrbDescriptor>>& descriptors_per_image,
      const VocabularyOptions& options);

  // Throws dcslam::Error naming the file and the problem (missing, wrong
  // magic, unsupported version, truncated, checksum mismatch, bad tree).
  static Vocabulary Load(const std::string& path);
  // Little-endian binary with a checksum, written via a temporary file and a
  // rename so a crash never leaves a half-written vocabulary.
  void Save(const std::string& path) const;

  size_t NumWords() const { return word_nodes_.size(); }
  size_t NumNodes() const { return parents_.size(); }
  int branching_factor() const { return branching_factor_; }
  int depth() const { return depth_; }
  bool empty() const { return parents_.empty(); }
  uint64_t num_training_images() const { return num_training_images_; }
  uint64_t num_training_descriptors() const {
    return num_training_descriptors_;
  }

  // IDF weight of a word (throws if out of range).
  float WordWeight(WordId word) const;
  // Tree node of a word (its leaf), and a node's parent and depth (root: 0).
  NodeId WordNode(WordId word) const;
  NodeId ParentNode(NodeId node) const;
  int NodeDepth(NodeId node) const;

  // Leaf for one descriptor (greedy descent; ties go to the first child).
  WordId Quantize(const OrbDescriptor& d) const;
  // Word and its ancestor at depth max(0, L - levels_up), or the leaf itself
  // if the leaf is shallower.
  WordId Quantize(const OrbDescriptor& d, int levels_up,
                  NodeId* ancestor) const;

  // BoW of a set of descriptors (either output may be null). The
  // FeatureVector holds every feature, even those whose word has zero weight.
  void Transform(const std::vector<OrbDescriptor>& descriptors, BowVector* bow,
                 FeatureVector* features,
                 int levels_up = kDefaultLevelsUp) const;

  // DBoW2 L1 score in [0,1]: 1 - 0.5 * |a - b|_1 on normalised vectors,
  // computed as the sum over shared words of min(a_i, b_i).
  static double Score(const BowVector& a, const BowVector& b);

  // One line: k, L, words, nodes and training images/descriptors.
  std::string Summary() const;

 private:
  // Validates the tree given by parents_/node_words_ and builds the child
  // index; throws "<context>: inconsistent tree: ..." on failure.
  void BuildIndex(const std::string& context);

  int branching_factor_ = 0;
  int depth_ = 0;
  uint64_t num_training_images_ = 0;
  uint64_t num_training_descriptors_ = 0;
  // Per node, in breadth-first order (node 0 is the root).
  std::vector<NodeId> parents_;
  std::vector<OrbDescriptor> descriptors_;
  std::vector<WordId> node_words_;  // kInvalidWordId for internal nodes.
  // Per word.
  std::vector<float> word_weights_;
  std::vector<NodeId> word_nodes_;
  // Derived by BuildIndex: children of node n are child_nodes_[child_begin_[n]
  // .. child_begin_[n+1]), with their descriptors copied alongside so the
  // descent scans contiguous memory.
  std::vector<uint32_t> child_begin_;
  std::vector<NodeId> child_nodes_;
  std::vector<OrbDescriptor> child_descriptors_;
  std::vector<uint8_t> node_depths_;
};

// Index of the nearest of `count` descriptors (first on ties) and its
// distance. Uses the hardware popcount where the CPU has one.
int NearestDescriptor(const OrbDescriptor* candidates, int count,
                      const OrbDescriptor& d, int* distance);

}  // namespace dcslam
