#include "slam_frontend/localization/localization_input.h"

#include <gtest/gtest.h>

#include <thread>

#include "colmap_ext/util/check.h"
#include "slam_frontend/localization/bounded_queue.h"
#include "slam_frontend/localization/stage_timer.h"

namespace dcslam {
namespace {

CameraStream Stream(const std::string& name,
                    const std::vector<int64_t>& times_ms) {
  CameraStream stream;
  stream.name = name;
  for (int64_t t : times_ms) {
    stream.images.push_back({t * 1000000, std::to_string(t) + ".png"});
  }
  return stream;
}

TEST(PairStereoImages, MatchesNearestWithinTolerance) {
  Dataset dataset;
  dataset.root = "/data";
  dataset.cam0 = Stream("cam0", {0, 50, 100, 150, 200});
  // 100 ms has no partner; 151 is 1 ms late; 300 has no left image.
  dataset.cam1 = Stream("cam1", {0, 50, 151, 200, 300});
  std::vector<std::string> warnings;
  const auto pairs = PairStereoImages(dataset, 2000000, &warnings);
  ASSERT_EQ(pairs.size(), 5u);
  EXPECT_EQ(pairs[0].left_path, "/data/cam0/data/0.png");
  EXPECT_EQ(pairs[0].right_path, "/data/cam1/data/0.png");
  EXPECT_TRUE(pairs[2].right_path.empty());
  EXPECT_EQ(pairs[3].right_path, "/data/cam1/data/151.png");
  EXPECT_EQ(pairs[4].right_path, "/data/cam1/data/200.png");
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_NE(warnings[0].find("100.png"), std::string::npos) << warnings[0];
  EXPECT_NE(warnings[1].find("1 cam1 images"), std::string::npos)
      << warnings[1];

  // A tighter tolerance drops the late image too.
  warnings.clear();
  const auto strict = PairStereoImages(dataset, 500000, &warnings);
  EXPECT_TRUE(strict[3].right_path.empty());
}

TEST(PairStereoImages, NeedsALeftCamera) {
  Dataset dataset;
  dataset.root = "/data";
  std::vector<std::string> warnings;
  EXPECT_THROW(PairStereoImages(dataset, 0, &warnings), Error);
}

TEST(LocalizationFrameRate, FromSensorOrTimestamps) {
  Dataset dataset;
  dataset.cam0 = Stream("cam0", {0, 50, 100, 150, 250});
  EXPECT_NEAR(LocalizationFrameRate(dataset), 20.0, 1e-9);
  dataset.cam0->sensor.rate_hz = 60.0;
  EXPECT_EQ(LocalizationFrameRate(dataset), 60.0);
}

TEST(BoundedQueue, PassesItemsInOrderAndCloses) {
  BoundedQueue<int> queue(2);
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) queue.Push(i);
    queue.Close();
  });
  int expected = 0;
  while (std::optional<int> item = queue.Pop()) EXPECT_EQ(*item, expected++);
  producer.join();
  EXPECT_EQ(expected, 100);
  EXPECT_FALSE(queue.Push(5));
}

TEST(StageTimer, MeanMedianAndMerge) {
  StageTimer timer;
  for (double ms : {1.0, 2.0, 10.0}) timer.Add("tracking", ms);
  StageTimer other;
  other.Add("tracking", 3.0);
  other.Add("extraction", 4.0);
  timer.Merge(other);
  const Json json = timer.ToJson();
  EXPECT_EQ(json.at("tracking").at("count").AsInt(), 4);
  EXPECT_DOUBLE_EQ(json.at("tracking").at("mean_ms").AsDouble(), 4.0);
  EXPECT_DOUBLE_EQ(json.at("tracking").at("median_ms").AsDouble(), 2.5);
  EXPECT_DOUBLE_EQ(json.at("tracking").at("max_ms").AsDouble(), 10.0);
  EXPECT_DOUBLE_EQ(timer.TotalSeconds("extraction"), 0.004);
  EXPECT_EQ(timer.TotalSeconds("missing"), 0.0);
}

}  // namespace
}  // namespace dcslam
