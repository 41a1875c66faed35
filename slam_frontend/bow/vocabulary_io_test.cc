#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "slam_frontend/bow/bow_test_util.h"
#include "slam_frontend/bow/vocabulary.h"

namespace dcslam {
namespace {

// Layout constants of format version 1, spelled out independently of the
// implementation.
constexpr size_t kHeaderSize = 9 + 4 + 4 + 4 + 8 + 8 + 4;
constexpr size_t kNodeSize = 44;

void ExpectErrorContaining(const std::function<void()>& fn,
                           const std::vector<std::string>& needles) {
  try {
    fn();
    FAIL() << "expected an error containing '" << needles[0] << "'";
  } catch (const Error& e) {
    for (const auto& needle : needles) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
          << e.what();
    }
  }
}

uint64_t Fnv1a64(const std::string& bytes) {
  uint64_t hash = 14695981039346656037ull;
  for (const char c : bytes) {
    hash = (hash ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  }
  return hash;
}

// Rewrites the trailing checksum so only the tree checks can object.
std::string WithChecksum(std::string bytes) {
  bytes.resize(bytes.size() - 8);
  const uint64_t hash = Fnv1a64(bytes);
  bytes.append(reinterpret_cast<const char*>(&hash), 8);
  return bytes;
}

template <typename T>
void Poke(std::string* bytes, size_t offset, T value) {
  std::memcpy(&(*bytes)[offset], &value, sizeof(T));
}

size_t NodeOffset(size_t node) { return kHeaderSize + node * kNodeSize; }

Vocabulary TrainSmall() {
  std::mt19937_64 rng(21);
  std::vector<std::vector<OrbDescriptor>> images(30);
  for (auto& image : images) {
    for (int i = 0; i < 100; ++i) image.push_back(RandomDescriptor(&rng));
  }
  VocabularyOptions options;
  options.branching_factor = 5;
  options.depth = 3;
  return Vocabulary::Train(images, options);
}

TEST(VocabularyIo, RoundTrip) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "voc.dcslamvoc");
  const Vocabulary voc = TrainSmall();
  voc.Save(path);
  EXPECT_FALSE(ExistsFile(path + ".tmp"));
  const std::string bytes = ReadTextFile(path);
  EXPECT_EQ(bytes.size(), kHeaderSize + voc.NumNodes() * kNodeSize + 8);
  EXPECT_EQ(bytes.substr(0, 9), "DCSLAMVOC");

  const Vocabulary loaded = Vocabulary::Load(path);
  EXPECT_EQ(loaded.Summary(), voc.Summary());
  EXPECT_EQ(loaded.NumWords(), voc.NumWords());
  EXPECT_EQ(loaded.NumNodes(), voc.NumNodes());
  for (WordId w = 0; w < voc.NumWords(); ++w) {
    EXPECT_EQ(loaded.WordWeight(w), voc.WordWeight(w));
  }
  std::mt19937_64 rng(1);
  std::vector<OrbDescriptor> query;
  for (int i = 0; i < 1000; ++i) query.push_back(RandomDescriptor(&rng));
  for (const auto& d : query) EXPECT_EQ(loaded.Quantize(d), voc.Quantize(d));
  BowVector bow_a, bow_b;
  FeatureVector fv_a, fv_b;
  voc.Transform(query, &bow_a, &fv_a);
  loaded.Transform(query, &bow_b, &fv_b);
  EXPECT_EQ(bow_a.entries, bow_b.entries);
  EXPECT_EQ(fv_a.entries, fv_b.entries);

  const std::string again = JoinPaths(dir, "again.dcslamvoc");
  loaded.Save(again);
  EXPECT_EQ(ReadTextFile(again), bytes);
}

TEST(VocabularyIo, RejectsBadFiles) {
  const std::string dir = CreateTestDir();
  const std::string good_path = JoinPaths(dir, "good.dcslamvoc");
  TrainSmall().Save(good_path);
  const std::string good = ReadTextFile(good_path);
  const std::string path = JoinPaths(dir, "bad.dcslamvoc");
  auto expect_rejected = [&](const std::string& bytes,
                             const std::string& problem) {
    WriteFileAtomic(path, bytes);
    ExpectErrorContaining([&] { Vocabulary::Load(path); }, {path, problem});
  };

  ExpectErrorContaining([&] { Vocabulary::Load(JoinPaths(dir, "none")); },
                        {JoinPaths(dir, "none"), "not found"});
  expect_rejected("ORBVOC" + good.substr(6), "wrong magic");
  expect_rejected("", "truncated");
  expect_rejected(good.substr(0, 5), "truncated");
  std::string version = good;
  Poke<uint32_t>(&version, 9, 2);
  expect_rejected(version, "unsupported vocabulary format version 2");
  for (size_t size :
       {size_t{20}, kHeaderSize, NodeOffset(3) + 7, good.size() - 1}) {
    expect_rejected(good.substr(0, size), "truncated");
  }
  expect_rejected(good + "x", "trailing bytes");
  for (size_t offset : {size_t{15}, NodeOffset(2) + 10, good.size() - 1}) {
    std::string corrupt = good;
    corrupt[offset] ^= 0x10;
    expect_rejected(corrupt, "checksum mismatch");
  }

  // Valid checksums around broken trees.
  std::string tree = good;
  Poke<uint32_t>(&tree, NodeOffset(3), 7);  // Parent after the child.
  expect_rejected(WithChecksum(tree), "inconsistent tree: node 3 has parent 7");
  tree = good;
  Poke<uint32_t>(&tree, NodeOffset(0), 0);  // Root with a parent.
  expect_rejected(WithChecksum(tree), "node 0 is not the root");
  tree = good;
  Poke<uint32_t>(&tree, NodeOffset(1) + 40, 0);  // Internal node with a word.
  expect_rejected(WithChecksum(tree), "internal node 1 has word id 0");
  tree = good;
  const size_t last = (good.size() - kHeaderSize - 8) / kNodeSize - 1;
  const size_t before = last - 1;  // Both leaves of the deepest level.
  uint32_t word;
  std::memcpy(&word, &good[NodeOffset(before) + 40], 4);
  Poke<uint32_t>(&tree, NodeOffset(last) + 40, word);
  expect_rejected(WithChecksum(tree), "is used by nodes");
  tree = good;
  Poke<uint32_t>(&tree, 13, 1);  // k = 1.
  expect_rejected(WithChecksum(tree), "inconsistent tree: k = 1");
  tree = good;
  Poke<uint32_t>(&tree, 13, 2);  // Now the root has too many children.
  expect_rejected(WithChecksum(tree), "more than k = 2 children");
  tree = good;
  Poke<float>(&tree, NodeOffset(last) + 36, -1.f);
  expect_rejected(WithChecksum(tree), "has weight -1");

  // Saving: an empty vocabulary and an unwritable path are errors.
  const std::string missing_dir = JoinPaths(dir, "no/such/dir/voc.bin");
  ExpectErrorContaining([&] { TrainSmall().Save(missing_dir); }, {missing_dir});
  ExpectErrorContaining([&] { Vocabulary().Save(path); }, {path, "empty"});
}

}  // namespace
}  // namespace dcslam
