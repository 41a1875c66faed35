// Timings at the sizes the SLAM uses (k = 10, L = 4), with generous bounds
// so the test only fails on a real regression; the numbers are printed.
#include <gtest/gtest.h>

#include <cstdio>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/bow/bow_test_util.h"
#include "slam_frontend/bow/vocabulary.h"

namespace dcslam {
namespace {

// Image-like data: descriptors of 20k scene patterns seen ~10 times each
// with 16 flipped bits, in 400 images of 500.
std::vector<std::vector<OrbDescriptor>> TrainingImages(std::mt19937_64* rng) {
  std::vector<OrbDescriptor> patterns;
  for (int i = 0; i < 20000; ++i) patterns.push_back(RandomDescriptor(rng));
  std::vector<std::vector<OrbDescriptor>> images(400);
  for (auto& image : images) {
    for (int i = 0; i < 500; ++i) {
      image.push_back(FlipBits(patterns[(*rng)() % patterns.size()], 16, rng));
    }
  }
  return images;
}

TEST(VocabularySpeed, TrainTransformLoad) {
  std::mt19937_64 rng(99);
  const auto images = TrainingImages(&rng);
  VocabularyOptions options;  // k = 10, L = 4.
  Timer timer;
  const Vocabulary voc = Vocabulary::Train(images, options);
  const double train_s = timer.ElapsedSeconds();
  std::printf("train 200k descriptors (k=10, L=4, 1 thread): %.2f s; %s\n",
              train_s, voc.Summary().c_str());
  EXPECT_LT(train_s, 30.0);
  EXPECT_GT(voc.NumWords(), 5000u);

  std::vector<OrbDescriptor> query;
  for (int i = 0; i < 1000; ++i) query.push_back(images[7][i % 500]);
  BowVector bow;
  FeatureVector fv;
  const int repeats = 200;
  timer.Restart();
  for (int r = 0; r < repeats; ++r) voc.Transform(query, &bow, &fv);
  const double transform_ms = timer.ElapsedMs() / repeats;
  std::printf("Transform of 1000 descriptors (BoW + direct index): %.3f ms\n",
              transform_ms);
  EXPECT_LT(transform_ms, 5.0);

  const std::string path = JoinPaths(CreateTestDir(), "voc.dcslamvoc");
  timer.Restart();
  voc.Save(path);
  const double save_ms = timer.ElapsedMs();
  timer.Restart();
  const Vocabulary loaded = Vocabulary::Load(path);
  const double load_ms = timer.ElapsedMs();
  std::printf("Save %.1f ms, Load %.1f ms (%zu nodes, %zu bytes)\n", save_ms,
              load_ms, loaded.NumNodes(), ReadTextFile(path).size());
  EXPECT_LT(load_ms, 500.0);
  EXPECT_EQ(loaded.NumWords(), voc.NumWords());
}

}  // namespace
}  // namespace dcslam
