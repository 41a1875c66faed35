#include "slam_frontend/bow/vocabulary.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "slam_frontend/bow/bow_test_util.h"

namespace dcslam {
namespace {

VocabularyOptions SmallOptions(int k, int depth, uint64_t seed = 0) {
  VocabularyOptions options;
  options.branching_factor = k;
  options.depth = depth;
  options.random_seed = seed;
  return options;
}

double BruteForceL1Score(const BowVector& a, const BowVector& b) {
  std::map<WordId, double> diff;
  for (const auto& [w, v] : a.entries) diff[w] += v;
  for (const auto& [w, v] : b.entries) diff[w] -= v;
  double l1 = 0.0;
  for (const auto& [w, v] : diff) l1 += std::abs(v);
  return 1.0 - 0.5 * l1;
}

void ExpectValidBow(const BowVector& bow) {
  double sum = 0.0;
  for (size_t i = 0; i < bow.entries.size(); ++i) {
    if (i > 0) {
      EXPECT_LT(bow.entries[i - 1].first, bow.entries[i].first);
    }
    EXPECT_GT(bow.entries[i].second, 0.f);
    sum += bow.entries[i].second;
  }
  if (!bow.entries.empty()) {
    EXPECT_NEAR(sum, 1.0, 1e-5);
  }
}

TEST(Vocabulary, ClusteredDescriptorsShareWords) {
  // 100 tight clusters laid out as the leaves of a 10-ary depth-2 tree:
  // every cluster must become exactly one word, for several seeds.
  std::mt19937_64 rng(7);
  const auto centres = TwoLevelCentres(10, 12, &rng);
  const auto images = SampleImages(centres, 60, 100, 1, &rng);
  for (uint64_t seed : {0, 1, 2}) {
    const Vocabulary voc = Vocabulary::Train(images, SmallOptions(10, 2, seed));
    EXPECT_EQ(voc.NumWords(), 100u) << "seed " << seed;
    std::set<WordId> words;
    for (const auto& centre : centres) {
      const WordId word = voc.Quantize(centre);
      words.insert(word);
      for (int i = 0; i < 20; ++i) {
        EXPECT_EQ(voc.Quantize(FlipBits(centre, 1 + i % 2, &rng)), word);
      }
    }
    EXPECT_EQ(words.size(), centres.size()) << "seed " << seed;
  }
}

TEST(Vocabulary, TransformScores) {
  std::mt19937_64 rng(3);
  const auto centres = TwoLevelCentres(8, 12, &rng);
  const auto images = SampleImages(centres, 40, 80, 1, &rng);
  const Vocabulary voc = Vocabulary::Train(images, SmallOptions(8, 2));

  // The same set scores 1; sets drawn from disjoint centres score 0.
  std::vector<OrbDescriptor> first, second;
  for (size_t c = 0; c < centres.size(); ++c) {
    auto& set = c < centres.size() / 2 ? first : second;
    for (int i = 0; i < 3; ++i) set.push_back(FlipBits(centres[c], 1, &rng));
  }
  BowVector a, a_again, b;
  voc.Transform(first, &a, nullptr);
  voc.Transform(first, &a_again, nullptr);
  voc.Transform(second, &b, nullptr);
  ExpectValidBow(a);
  ExpectValidBow(b);
  EXPECT_NEAR(Vocabulary::Score(a, a_again), 1.0, 1e-6);
  EXPECT_NEAR(Vocabulary::Score(a, b), 0.0, 1e-9);

  // Random subsets: symmetric, in [0, 1], equal to 1 - |a - b|_1 / 2.
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<OrbDescriptor> x, y;
    for (int i = 0; i < 40; ++i) {
      x.push_back(FlipBits(centres[rng() % centres.size()], 1, &rng));
      y.push_back(FlipBits(centres[rng() % centres.size()], 1, &rng));
    }
    BowVector bx, by;
    voc.Transform(x, &bx, nullptr);
    voc.Transform(y, &by, nullptr);
    const double s = Vocabulary::Score(bx, by);
    EXPECT_EQ(s, Vocabulary::Score(by, bx));
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
    EXPECT_NEAR(s, BruteForceL1Score(bx, by), 1e-6);
  }
  BowVector empty;
  voc.Transform({}, &empty, nullptr);
  EXPECT_TRUE(empty.entries.empty());
  EXPECT_EQ(Vocabulary::Score(empty, a), 0.0);
}

TEST(Vocabulary, FeatureVectorGroupsByAncestor) {
  std::mt19937_64 rng(5);
  std::vector<std::vector<OrbDescriptor>> images(20);
  for (auto& image : images) {
    for (int i = 0; i < 300; ++i) image.push_back(RandomDescriptor(&rng));
  }
  const Vocabulary voc = Vocabulary::Train(images, SmallOptions(5, 4));
  std::vector<OrbDescriptor> query;
  for (int i = 0; i < 500; ++i) query.push_back(RandomDescriptor(&rng));
  for (int levels_up : {0, 1, 2, 4, 9}) {
    FeatureVector fv;
    voc.Transform(query, nullptr, &fv, levels_up);
    std::vector<int> seen(query.size(), 0);
    for (size_t e = 0; e < fv.entries.size(); ++e) {
      const auto& [node, features] = fv.entries[e];
      if (e > 0) {
        EXPECT_LT(fv.entries[e - 1].first, node);
      }
      EXPECT_TRUE(std::is_sorted(features.begin(), features.end()));
      for (const uint32_t f : features) {
        ++seen[f];
        // The group node is the word's ancestor at depth L - levels_up (or
        // the leaf itself when the leaf is shallower).
        NodeId n = voc.WordNode(voc.Quantize(query[f]));
        const int target = std::max(0, voc.depth() - levels_up);
        while (voc.NodeDepth(n) > target) n = voc.ParentNode(n);
        EXPECT_EQ(n, node);
      }
    }
    EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), int(query.size()));
  }
  EXPECT_THROW(voc.Transform(query, nullptr, nullptr, -1), Error);
}

TEST(Vocabulary, IdfWeights) {
  // Centre 0 appears in every image; the others in some.
  std::mt19937_64 rng(11);
  const auto centres = TwoLevelCentres(6, 12, &rng);
  auto images = SampleImages(centres, 30, 20, 1, &rng);
  for (auto& image : images) image.push_back(FlipBits(centres[0], 1, &rng));
  images.emplace_back();  // Empty images are ignored.
  const Vocabulary voc = Vocabulary::Train(images, SmallOptions(6, 2));
  EXPECT_EQ(voc.num_training_images(), 30u);
  const WordId common = voc.Quantize(centres[0]);
  EXPECT_NEAR(voc.WordWeight(common), 0.0, 1e-7);

  std::map<WordId, int> images_with_word;
  for (const auto& image : images) {
    std::set<WordId> words;
    for (const auto& d : image) words.insert(voc.Quantize(d));
    for (const WordId w : words) ++images_with_word[w];
  }
  EXPECT_EQ(images_with_word.size(), voc.NumWords());
  for (const auto& [w, n] : images_with_word) {
    EXPECT_NEAR(voc.WordWeight(w), std::log(30.0 / n), 1e-6) << "word " << w;
  }
  // A zero-weight word is left out of the BoW but kept in the direct index.
  BowVector bow;
  FeatureVector fv;
  voc.Transform({centres[0], centres[1]}, &bow, &fv);
  ASSERT_EQ(bow.entries.size(), 1u);
  EXPECT_EQ(bow.entries[0].first, voc.Quantize(centres[1]));
  EXPECT_FLOAT_EQ(bow.entries[0].second, 1.f);
  size_t features = 0;
  for (const auto& entry : fv.entries) features += entry.second.size();
  EXPECT_EQ(features, 2u);
}

TEST(Vocabulary, DegenerateInput) {
  const VocabularyOptions options = SmallOptions(4, 3);
  EXPECT_THROW(Vocabulary::Train({}, options), Error);
  EXPECT_THROW(Vocabulary::Train({{}, {}}, options), Error);
  std::mt19937_64 rng(1);
  const OrbDescriptor a = RandomDescriptor(&rng);
  const OrbDescriptor b = RandomDescriptor(&rng);
  const OrbDescriptor c = RandomDescriptor(&rng);

  // One distinct value: the root is the only word.
  const Vocabulary single = Vocabulary::Train({{a, a}, {}, {a}}, options);
  EXPECT_EQ(single.NumWords(), 1u);
  EXPECT_EQ(single.Quantize(b), 0u);
  EXPECT_EQ(single.num_training_images(), 2u);
  EXPECT_EQ(single.num_training_descriptors(), 3u);

  // Fewer distinct values than k, with duplicates: one word per value.
  const Vocabulary few = Vocabulary::Train({{a, b, a}, {c, c, b}}, options);
  EXPECT_EQ(few.NumWords(), 3u);
  std::set<WordId> words = {few.Quantize(a), few.Quantize(b), few.Quantize(c)};
  EXPECT_EQ(words.size(), 3u);
  EXPECT_NEAR(few.WordWeight(few.Quantize(b)), 0.0, 1e-7);
  EXPECT_NEAR(few.WordWeight(few.Quantize(a)), std::log(2.0), 1e-6);

  // Many duplicates of a few values plus a little noise still train.
  std::vector<std::vector<OrbDescriptor>> images(10);
  for (auto& image : images) {
    for (int i = 0; i < 50; ++i) image.push_back(i % 7 ? a : b);
    image.push_back(FlipBits(c, 3, &rng));
  }
  const Vocabulary dup = Vocabulary::Train(images, options);
  EXPECT_GE(dup.NumWords(), 3u);
  EXPECT_NE(dup.Quantize(a), dup.Quantize(b));

  VocabularyOptions bad = options;
  bad.branching_factor = 1;
  EXPECT_THROW(Vocabulary::Train({{a, b}}, bad), Error);
  bad = options;
  bad.depth = 0;
  EXPECT_THROW(bad.Check(), Error);
  bad = options;
  bad.num_threads = 0;
  EXPECT_THROW(bad.Check(), Error);

  const Vocabulary empty;
  EXPECT_TRUE(empty.empty());
  EXPECT_THROW(empty.Quantize(a), Error);
  BowVector bow;
  EXPECT_THROW(empty.Transform({a}, &bow, nullptr), Error);
  EXPECT_EQ(empty.Summary(), "empty vocabulary");
}

TEST(Vocabulary, TreeShape) {
  std::mt19937_64 rng(9);
  std::vector<std::vector<OrbDescriptor>> images(50);
  for (auto& image : images) {
    for (int i = 0; i < 200; ++i) image.push_back(RandomDescriptor(&rng));
  }
  const Vocabulary voc = Vocabulary::Train(images, SmallOptions(6, 3));
  EXPECT_EQ(voc.branching_factor(), 6);
  EXPECT_EQ(voc.depth(), 3);
  EXPECT_LE(voc.NumWords(), 216u);
  EXPECT_GE(voc.NumWords(), 150u);  // Random data fills most of the tree.
  std::map<NodeId, int> children;
  for (NodeId n = 1; n < voc.NumNodes(); ++n) ++children[voc.ParentNode(n)];
  for (const auto& [node, count] : children) EXPECT_LE(count, 6);
  for (WordId w = 0; w < voc.NumWords(); ++w) {
    EXPECT_EQ(voc.NodeDepth(voc.WordNode(w)), 3);
    EXPECT_EQ(children.count(voc.WordNode(w)), 0u);
  }
  EXPECT_NE(voc.Summary().find("k=6 L=3"), std::string::npos);
  EXPECT_NE(voc.Summary().find("10000 descriptors"), std::string::npos);
}

std::string TrainedBytes(const std::vector<std::vector<OrbDescriptor>>& images,
                         VocabularyOptions options, const std::string& path) {
  Vocabulary::Train(images, options).Save(path);
  return ReadTextFile(path);
}

TEST(Vocabulary, Deterministic) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "voc.bin");
  std::mt19937_64 rng(13);
  std::vector<std::vector<OrbDescriptor>> images(40);
  for (auto& image : images) {
    for (int i = 0; i < 250; ++i) image.push_back(RandomDescriptor(&rng));
  }
  VocabularyOptions options = SmallOptions(8, 3, 42);
  const std::string once = TrainedBytes(images, options, path);
  EXPECT_EQ(TrainedBytes(images, options, path), once);
  options.num_threads = 2;
  EXPECT_EQ(TrainedBytes(images, options, path), once);
  options.num_threads = 3;
  EXPECT_EQ(TrainedBytes(images, options, path), once);
  options.random_seed = 43;
  EXPECT_NE(TrainedBytes(images, options, path), once);
}

}  // namespace
}  // namespace dcslam
