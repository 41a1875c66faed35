#include "slam_frontend/bow/bow_database.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <thread>

#include "colmap_ext/util/check.h"
#include "slam_frontend/bow/bow_test_util.h"

namespace dcslam {
namespace {

int SharedWords(const BowVector& a, const BowVector& b) {
  int shared = 0;
  for (const auto& [w, v] : a.entries) {
    shared += std::any_of(b.entries.begin(), b.entries.end(),
                          [w = w](const auto& e) { return e.first == w; });
  }
  return shared;
}

class BowDatabaseTest : public testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(17);
    for (int i = 0; i < 400; ++i) pool_.push_back(RandomDescriptor(&rng));
    std::vector<std::vector<OrbDescriptor>> training(40);
    for (auto& image : training) {
      for (int i = 0; i < 100; ++i) {
        image.push_back(FlipBits(pool_[rng() % pool_.size()], 4, &rng));
      }
    }
    VocabularyOptions options;
    options.branching_factor = 6;
    options.depth = 3;
    voc_ = Vocabulary::Train(training, options);
    for (int i = 0; i < 150; ++i) bows_.push_back(RandomBow(&rng));
  }

  // Images drawn from the shared pool so they overlap to varying degrees.
  BowVector RandomBow(std::mt19937_64* rng) const {
    std::vector<OrbDescriptor> image;
    const size_t n = 5 + (*rng)() % 60;
    for (size_t i = 0; i < n; ++i) {
      image.push_back(FlipBits(pool_[(*rng)() % pool_.size()], 3, rng));
    }
    BowVector bow;
    voc_.Transform(image, &bow, nullptr);
    return bow;
  }

  void ExpectMatchesBruteForce(const BowDatabase& db,
                               const std::map<uint64_t, BowVector>& stored,
                               const BowVector& query) const {
    std::vector<std::pair<uint64_t, int>> counts;
    for (const auto& [id, bow] : stored) {
      const int shared = SharedWords(query, bow);
      if (shared > 0) counts.emplace_back(id, shared);
    }
    EXPECT_EQ(db.CommonWordCounts(query), counts);

    for (int min_common : {0, 1, 3, 8}) {
      const std::unordered_set<uint64_t> exclude = {
          counts.empty() ? 0 : counts[0].first, 5, 1000};
      std::vector<std::pair<uint64_t, double>> expected;
      for (const auto& [id, shared] : counts) {
        if (shared >= min_common && !exclude.count(id)) {
          expected.emplace_back(id, Vocabulary::Score(query, stored.at(id)));
        }
      }
      std::sort(expected.begin(), expected.end(), [](auto& a, auto& b) {
        return a.second != b.second ? a.second > b.second : a.first < b.first;
      });
      for (size_t max_results : {size_t{1000}, size_t{5}}) {
        auto truncated = expected;
        if (truncated.size() > max_results) truncated.resize(max_results);
        const auto results = db.Query(query, min_common, max_results, exclude);
        ASSERT_EQ(results.size(), truncated.size());
        for (size_t i = 0; i < results.size(); ++i) {
          EXPECT_EQ(results[i].first, truncated[i].first);
          EXPECT_NEAR(results[i].second, truncated[i].second, 1e-12);
        }
      }
    }
  }

  std::vector<OrbDescriptor> pool_;
  Vocabulary voc_;
  std::vector<BowVector> bows_;
};

TEST_F(BowDatabaseTest, MatchesBruteForce) {
  BowDatabase db(voc_.NumWords());
  std::map<uint64_t, BowVector> stored;
  for (size_t i = 0; i < 100; ++i) {
    db.Add(1000 + 7 * i, bows_[i]);
    stored[1000 + 7 * i] = bows_[i];
  }
  EXPECT_EQ(db.size(), 100u);
  for (size_t q = 100; q < 130; ++q)
    ExpectMatchesBruteForce(db, stored, bows_[q]);
  // A stored vector finds itself first with score 1.
  const auto self = db.Query(bows_[3], 1, 1, {});
  ASSERT_EQ(self.size(), 1u);
  EXPECT_EQ(self[0].first, 1000u + 21);
  EXPECT_NEAR(self[0].second, 1.0, 1e-6);

  // Erase half (and some absent ids), then compare again.
  for (size_t i = 0; i < 100; i += 2) {
    db.Erase(1000 + 7 * i);
    stored.erase(1000 + 7 * i);
  }
  db.Erase(1);
  db.Erase(1000);
  EXPECT_EQ(db.size(), 50u);
  EXPECT_FALSE(db.Contains(1000));
  EXPECT_TRUE(db.Contains(1007));
  for (size_t q = 0; q < 40; ++q) ExpectMatchesBruteForce(db, stored, bows_[q]);

  // Re-adding an id replaces its vector.
  db.Add(1007, bows_[140]);
  stored[1007] = bows_[140];
  EXPECT_EQ(db.size(), 50u);
  for (size_t q = 130; q < 150; ++q)
    ExpectMatchesBruteForce(db, stored, bows_[q]);

  db.Clear();
  EXPECT_EQ(db.size(), 0u);
  EXPECT_TRUE(db.CommonWordCounts(bows_[0]).empty());
}

TEST_F(BowDatabaseTest, RejectsWordsOutsideVocabulary) {
  BowDatabase db(10);
  BowVector bow;
  bow.entries = {{3, 0.5f}, {10, 0.5f}};
  EXPECT_THROW(db.Add(1, bow), Error);
  EXPECT_EQ(db.size(), 0u);
  EXPECT_TRUE(db.Query(bow, 0, 10, {}).empty());
}

TEST_F(BowDatabaseTest, ConcurrentUse) {
  BowDatabase db(voc_.NumWords());
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (size_t i = t; i < bows_.size(); i += 4) {
        db.Add(i, bows_[i]);
        db.Query(bows_[(i * 31) % bows_.size()], 1, 10, {});
        if (i % 3 == 0) db.Erase(i);
      }
    });
  }
  for (auto& thread : threads) thread.join();
  std::map<uint64_t, BowVector> stored;
  for (size_t i = 0; i < bows_.size(); ++i) {
    if (i % 3 != 0) stored[i] = bows_[i];
  }
  EXPECT_EQ(db.size(), stored.size());
  for (size_t q = 0; q < 10; ++q) ExpectMatchesBruteForce(db, stored, bows_[q]);
}

}  // namespace
}  // namespace dcslam
