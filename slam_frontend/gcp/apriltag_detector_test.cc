#include "slam_frontend/gcp/apriltag_detector.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/gcp/apriltag_refine.h"
#include "slam_frontend/gcp/apriltag_test_util.h"

namespace dcslam {
namespace apriltag_test {
namespace {

TEST(AprilTagFamily, InfoAndBitmap) {
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  EXPECT_EQ(info.total_width, 10);
  EXPECT_EQ(info.width_at_border, 8);
  EXPECT_FALSE(info.reversed_border);
  EXPECT_EQ(info.num_codes, 587);
  const cv::Mat bitmap = AprilTagBitmap("tag36h11", 5);
  ASSERT_EQ(bitmap.type(), CV_8UC1);
  ASSERT_EQ(bitmap.rows, 10);
  ASSERT_EQ(bitmap.cols, 10);
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) {
      const int v = bitmap.at<uint8_t>(i, j);
      EXPECT_TRUE(v == 0 || v == 255);
      const int ring = std::min({i, j, 9 - i, 9 - j});
      if (ring <= 1) {
        EXPECT_EQ(v, ring == 0 ? 255 : 0);  // White, then black border.
      }
    }
  }
  const auto corners = AprilTagCornersInBitmap("tag36h11");
  EXPECT_EQ(corners[0], Eigen::Vector2d(1, 9));
  EXPECT_EQ(corners[1], Eigen::Vector2d(9, 9));
  EXPECT_EQ(corners[2], Eigen::Vector2d(9, 1));
  EXPECT_EQ(corners[3], Eigen::Vector2d(1, 1));

  const AprilTagFamilyInfo standard = GetFamilyInfo("tagStandard41h12");
  EXPECT_EQ(standard.total_width, 9);
  EXPECT_EQ(standard.width_at_border, 5);
  EXPECT_TRUE(standard.reversed_border);
  EXPECT_EQ(AprilTagCornersInBitmap("tagStandard41h12")[3],
            Eigen::Vector2d(2, 2));
}

TEST(AprilTagFamily, TagFrame) {
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  const auto in_bitmap = AprilTagCornersInBitmap("tag36h11");
  const auto in_tag = AprilTagCornersInTagFrame(0.2);
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((TagPlaneToBitmap(info, 0.2, in_tag[k].head<2>()) - in_bitmap[k])
                  .norm(),
              1e-12);
  }
  EXPECT_LT((TagPlaneToBitmap(info, 0.2, Eigen::Vector2d::Zero()) -
             Eigen::Vector2d(5, 5))
                .norm(),
            1e-12);
}

TEST(AprilTagFamily, BadInputs) {
  EXPECT_THROW(GetFamilyInfo("tag99h1"), Error);
  EXPECT_THROW(AprilTagBitmap("tag36h11", -1), Error);
  EXPECT_THROW(AprilTagBitmap("tag36h11", 587), Error);
  EXPECT_THROW(AprilTagCornersInBitmap("nope"), Error);
  EXPECT_THROW(AprilTagCornersInTagFrame(0.0), Error);
  try {
    AprilTagDetectorOptions options;
    options.family = "tag36h12";
    options.Check();
    FAIL() << "no error";
  } catch (const Error& error) {
    EXPECT_NE(std::string(error.what()).find("tagStandard41h12"),
              std::string::npos)
        << error.what();
  }
}

TEST(AprilTagDetector, BadOptionsAndImages) {
  for (const auto& mutate : std::vector<void (*)(AprilTagDetectorOptions*)>{
           [](AprilTagDetectorOptions* o) { o->family = "bad"; },
           [](AprilTagDetectorOptions* o) { o->quad_decimate = 2.5; },
           [](AprilTagDetectorOptions* o) { o->quad_decimate = 0.5; },
           [](AprilTagDetectorOptions* o) { o->num_threads = 0; },
           [](AprilTagDetectorOptions* o) { o->max_hamming = 3; },
           [](AprilTagDetectorOptions* o) { o->min_decision_margin = -1; },
           [](AprilTagDetectorOptions* o) {
             o->family = "tagCircle49h12";  // 7.5 GiB decode table.
             o->max_hamming = 2;
           }}) {
    AprilTagDetectorOptions options;
    mutate(&options);
    EXPECT_THROW(AprilTagDetector detector(options), Error);
  }
  const AprilTagDetector detector;
  EXPECT_THROW(detector.Detect(cv::Mat()), Error);
  EXPECT_THROW(detector.Detect(cv::Mat(64, 64, CV_8UC3, cv::Scalar(0))), Error);
  EXPECT_THROW(detector.Detect(cv::Mat(64, 64, CV_16UC1, cv::Scalar(0))),
               Error);
  EXPECT_THROW(detector.Detect(cv::Mat(64, 64, CV_32FC1, cv::Scalar(0))),
               Error);
  // Tiny images (which crash libapriltag 3.3) are valid input without tags.
  for (double decimate : {1.0, 1.5, 2.0, 4.0}) {
    AprilTagDetectorOptions options;
    options.quad_decimate = decimate;
    const AprilTagDetector small_detector(options);
    for (int rows = 1; rows <= 12; ++rows) {
      for (int cols : {1, 2, 3, 5, 8, 12, 100}) {
        cv::Mat image(rows, cols, CV_8UC1);
        cv::randu(image, 0, 256);
        EXPECT_TRUE(small_detector.Detect(image).empty());
        EXPECT_TRUE(small_detector.Detect(image.t()).empty());
      }
    }
  }
}

// Raw libapriltag corners (no subpixel_refine) against the exact geometry:
// the measurement behind kColmapFromAprilTagPixelOffset. If libapriltag used
// OpenCV's convention, the mean raw offset would be -0.5 px in x and y.
TEST(AprilTagDetector, PixelConventionMeasured) {
  for (double decimate : {1.0, 2.0}) {
    for (double blur : {0.0, 0.8}) {
      AprilTagDetectorOptions options;
      options.quad_decimate = decimate;
      options.subpixel_refine = false;
      RenderOptions render;
      render.blur_sigma = blur;
      // Linear levels: the exact reference for libapriltag's own fit, whose
      // edges sRGB encoding would move (SrgbEdgesAreLocatedInLinearLight).
      render.srgb = false;
      TrialOptions trials;
      trials.count = 30;
      trials.seed = 7;
      const ErrorStats stats = RandomTrials(options, render, trials);
      stats.Print("libapriltag, decimate " + std::to_string(decimate) +
                  ", blur " + std::to_string(blur));
      EXPECT_EQ(stats.missed, 0);
      for (int axis = 0; axis < 2; ++axis) {
        EXPECT_NEAR(stats.MeanRawOffset()[axis],
                    -kColmapFromAprilTagPixelOffset, 0.02);
      }
      EXPECT_LT(stats.Mean(), 0.1);
      EXPECT_LT(stats.Max(), 0.5);
    }
  }
  // Without refine_edges the quad fit itself is biased (and ~1 px off).
  AprilTagDetectorOptions options;
  options.refine_edges = false;
  options.subpixel_refine = false;
  TrialOptions trials;
  trials.count = 30;
  RenderOptions linear;
  linear.srgb = false;
  RandomTrials(options, linear, trials)
      .Print("libapriltag, decimate 2, no refine_edges");
}

// Default options on sRGB renders: ids exact, corners and centre within
// 0.15 px (0.3 px with strong noise).
TEST(AprilTagDetector, CornerAccuracy) {
  struct Case {
    const char* label;
    double blur, noise, perspective, max_mean, max_error;
  };
  // sRGB renders (as cameras). Decoding to linear light amplifies the
  // bright side's noise ~2x, hence the looser bounds with noise 4.
  for (const Case& c : {Case{"sharp", 0.0, 0.0, 0.08, 0.05, 0.15},
                        Case{"blur 0.8", 0.8, 0.0, 0.08, 0.05, 0.15},
                        Case{"blur 1.2 + noise 4", 1.2, 4.0, 0.08, 0.1, 0.3},
                        Case{"perspective 0.15 + blur 0.6 + noise 2", 0.6, 2.0,
                             0.15, 0.05, 0.15}}) {
    RenderOptions render;
    render.blur_sigma = c.blur;
    render.noise_sigma = c.noise;
    TrialOptions trials;
    trials.count = 30;
    trials.perspective = c.perspective;
    trials.seed = 11;
    const ErrorStats stats =
        RandomTrials(AprilTagDetectorOptions(), render, trials);
    stats.Print(c.label);
    EXPECT_EQ(stats.missed, 0) << c.label;
    EXPECT_EQ(stats.unrefined, 0) << c.label;
    EXPECT_LT(stats.Mean(), c.max_mean) << c.label;
    EXPECT_LT(stats.Max(), c.max_error) << c.label;
    EXPECT_LT(stats.max_center_error, 0.15) << c.label;
  }
}

// Cameras blur in linear light and then encode as sRGB, which moves edges
// in grey levels towards the dark side: tags look smaller. The re-fit
// decodes sRGB first (srgb_input, the default).
TEST(AprilTagDetector, SrgbEdgesAreLocatedInLinearLight) {
  auto mean_radial = [](const ErrorStats& stats) {
    double sum = 0;
    for (double r : stats.radial_errors) sum += r;
    return sum / std::max<size_t>(1, stats.radial_errors.size());
  };
  RenderOptions render;  // sRGB-encoded, as a camera.
  render.blur_sigma = 1.2;
  TrialOptions trials;
  trials.count = 30;
  trials.seed = 5;
  AprilTagDetectorOptions options;
  const ErrorStats srgb = RandomTrials(options, render, trials);
  srgb.Print("sRGB render, blur 1.2, srgb_input 1");
  EXPECT_EQ(srgb.unrefined, 0);
  EXPECT_LT(std::abs(mean_radial(srgb)), 0.03);
  EXPECT_LT(srgb.Mean(), 0.06);
  options.srgb_input = false;
  const ErrorStats grey = RandomTrials(options, render, trials);
  grey.Print("sRGB render, blur 1.2, srgb_input 0");
  EXPECT_LT(mean_radial(grey), -0.1);  // Inward: the tag shrinks.
  render.srgb = false;
  const ErrorStats linear = RandomTrials(options, render, trials);
  linear.Print("linear render, blur 1.2, srgb_input 0");
  EXPECT_LT(std::abs(mean_radial(linear)), 0.03);
}

// Corner k is AprilTagCornersInBitmap()[k] whatever the in-plane rotation.
TEST(AprilTagDetector, CornerOrderForAllRotations) {
  for (const std::string family : {"tag36h11", "tagStandard41h12"}) {
    AprilTagDetectorOptions options;
    options.family = family;
    const AprilTagDetector detector(options);
    const AprilTagFamilyInfo info = GetFamilyInfo(family);
    const auto bitmap_corners = AprilTagCornersInBitmap(family);
    std::mt19937_64 rng(3);
    for (int degrees = 0; degrees < 360; degrees += 15) {
      const TagPlacement tag =
          MakePlacement(family, 42,
                        MakeHomography(info, Eigen::Vector2d(160, 160), 120,
                                       degrees * M_PI / 180, 0.05, &rng));
      const auto detections =
          detector.Detect(Render(320, 320, {tag}, RenderOptions()));
      ASSERT_EQ(detections.size(), 1u) << family << " " << degrees;
      EXPECT_EQ(detections[0].id, 42);
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d truth =
            ApplyHomography(tag.image_from_bitmap, bitmap_corners[k]);
        EXPECT_LT((detections[0].corners[k] - truth).norm(), 0.15)
            << family << " " << degrees << " deg, corner " << k;
      }
    }
  }
}

// Every family, first, middle and last id: validates the reversed-border
// geometry of AprilTagCornersInBitmap too.
TEST(AprilTagDetector, AllFamilies) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  for (const std::string& family : SupportedAprilTagFamilies()) {
    AprilTagDetectorOptions options;
    options.family = family;
    options.max_hamming = 0;  // Small decode tables for the big families.
    const AprilTagDetector detector(options);
    const AprilTagFamilyInfo info = GetFamilyInfo(family);
    for (int id : {0, info.num_codes / 2, info.num_codes - 1}) {
      const TagPlacement tag =
          MakePlacement(family, id,
                        MakeHomography(info, Eigen::Vector2d(150, 150), 100,
                                       angle(rng), 0.05, &rng));
      RenderOptions render;
      render.blur_sigma = 0.6;
      const auto detections = detector.Detect(Render(300, 300, {tag}, render));
      ASSERT_EQ(detections.size(), 1u) << family << " " << id;
      ErrorStats stats;
      stats.Add(family, tag, detections);
      EXPECT_EQ(stats.missed, 0) << family << " " << id;
      EXPECT_LT(stats.Max(), 0.15) << family << " " << id;
      EXPECT_LT(stats.max_center_error, 0.15) << family << " " << id;
    }
  }
}

// The tag-frame contract of the header: a tag lying face-up on z-up ground
// with world_from_tag rotation diag(1, -1, -1) (times a yaw), seen by a
// downward pinhole camera, is detected at the projections of
// AprilTagCornersInTagFrame; with the identity rotation (face down) it is
// seen mirrored and does not decode.
TEST(AprilTagDetector, TagFrameThroughPinholeCamera) {
  const std::string family = "tag36h11";
  const AprilTagFamilyInfo info = GetFamilyInfo(family);
  const double tag_size_m = 0.3;
  Eigen::Matrix3d k;
  k << 800, 0, 320, 0, 800, 240, 0, 0, 1;
  const Eigen::Matrix3d face_up = Eigen::Vector3d(1, -1, -1).asDiagonal();
  // Downward camera 2 m above the ground, tilted and yawed.
  const Eigen::Matrix3d world_from_cam_rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      face_up *
      Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d world_from_cam_translation(0.1, 0.3, 2.0);
  // Tag plane (metres) from bitmap: the inverse of TagPlaneToBitmap.
  const Eigen::Vector2d origin = TagPlaneToBitmap(info, tag_size_m, {0, 0});
  const double m_per_cell =
      1.0 / (TagPlaneToBitmap(info, tag_size_m, {1, 0}).x() - origin.x());
  Eigen::Matrix3d tag_from_bitmap;
  tag_from_bitmap << m_per_cell, 0, -m_per_cell * origin.x(), 0, m_per_cell,
      -m_per_cell * origin.y(), 0, 0, 1;

  for (bool face_down : {false, true}) {
    const Eigen::Matrix3d world_from_tag_rotation =
        Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
        (face_down ? Eigen::Matrix3d::Identity() : face_up);
    // Where the optical axis meets the ground, shifted a little.
    const Eigen::Vector3d axis = world_from_cam_rotation.col(2);
    const Eigen::Vector3d world_from_tag_translation =
        world_from_cam_translation -
        world_from_cam_translation.z() / axis.z() * axis +
        Eigen::Vector3d(0.05, -0.03, 0);
    const Eigen::Matrix3d cam_from_tag_rotation =
        world_from_cam_rotation.transpose() * world_from_tag_rotation;
    const Eigen::Vector3d cam_from_tag_translation =
        world_from_cam_rotation.transpose() *
        (world_from_tag_translation - world_from_cam_translation);
    Eigen::Matrix3d plane;  // [r1 r2 t]: tag plane (x, y, 1) to camera.
    plane << cam_from_tag_rotation.leftCols<2>(), cam_from_tag_translation;
    const TagPlacement tag =
        MakePlacement(family, 77, k * plane * tag_from_bitmap);
    const auto detections =
        AprilTagDetector().Detect(Render(640, 480, {tag}, RenderOptions()));
    if (face_down) {
      EXPECT_TRUE(detections.empty());
      continue;
    }
    ASSERT_EQ(detections.size(), 1u);
    const auto corners = AprilTagCornersInTagFrame(tag_size_m);
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector2d projected =
          (k * (cam_from_tag_rotation * corners[i] + cam_from_tag_translation))
              .hnormalized();
      EXPECT_LT((detections[0].corners[i] - projected).norm(), 0.15) << i;
    }
  }
}

// A mirrored tag (wrong handedness of the rendering) does not decode.
TEST(AprilTagDetector, MirroredTagNotDetected) {
  const AprilTagDetector detector;
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  std::mt19937_64 rng(9);
  for (int degrees = 0; degrees < 360; degrees += 45) {
    const TagPlacement tag = MakePlacement(
        "tag36h11", 42,
        MakeHomography(info, Eigen::Vector2d(160, 160), 120,
                       degrees * M_PI / 180, 0.0, &rng, /*mirror=*/true));
    const auto detections =
        detector.Detect(Render(320, 320, {tag}, RenderOptions()));
    for (const AprilTagDetection& det : detections) {
      ADD_FAILURE() << "mirrored tag decoded as id " << det.id;
    }
  }
}

TEST(AprilTagDetector, NoDetectionsOnBlankOrNoise) {
  std::vector<cv::Mat> images;
  for (int value : {0, 128, 255}) {
    images.emplace_back(480, 640, CV_8UC1, cv::Scalar(value));
  }
  cv::RNG rng(17);
  for (int i = 0; i < 3; ++i) {
    cv::Mat uniform(480, 640, CV_8UC1), gaussian(480, 640, CV_8UC1);
    rng.fill(uniform, cv::RNG::UNIFORM, 0, 256);
    rng.fill(gaussian, cv::RNG::NORMAL, 128, 40);
    // Random black/white blocks look most like tag cells.
    cv::Mat small(480 / (4 + 4 * i), 640 / (4 + 4 * i), CV_8UC1), blocks;
    rng.fill(small, cv::RNG::UNIFORM, 0, 2);
    cv::resize(small * 255, blocks, cv::Size(640, 480), 0, 0,
               cv::INTER_NEAREST);
    images.insert(images.end(), {uniform, gaussian, blocks});
  }
  AprilTagDetectorOptions all;
  all.min_decision_margin = 0;
  const AprilTagDetector detector, unfiltered(all);
  double max_margin = 0;
  for (const cv::Mat& image : images) {
    EXPECT_TRUE(detector.Detect(image).empty());
    for (const AprilTagDetection& det : unfiltered.Detect(image)) {
      max_margin = std::max(max_margin, det.decision_margin);
    }
  }
  std::cout << "largest false-positive decision margin: " << max_margin
            << std::endl;
  EXPECT_LT(max_margin, AprilTagDetectorOptions().min_decision_margin);
}

// A documentation-camera-sized image with six tags, sorted by id.
TEST(AprilTagDetector, LargeImageWithSeveralTags) {
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  const std::vector<int> ids = {586, 3, 250, 17, 400, 101};
  const std::vector<double> sizes = {40, 80, 150, 250, 400, 60};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI);
  std::vector<TagPlacement> tags;
  for (size_t i = 0; i < ids.size(); ++i) {
    const Eigen::Vector2d center(400 + 1300 * (i % 3), 600 + 1000 * (i / 3));
    tags.push_back(MakePlacement(
        "tag36h11", ids[i],
        MakeHomography(info, center, sizes[i], angle(rng), 0.08, &rng)));
  }
  RenderOptions render;
  render.blur_sigma = 0.7;
  render.noise_sigma = 2;
  const cv::Mat image = Render(4096, 2160, tags, render);

  for (bool subpixel : {true, false}) {
    AprilTagDetectorOptions options;  // quad_decimate 2, 1 thread.
    options.subpixel_refine = subpixel;
    const AprilTagDetector detector(options);
    std::vector<AprilTagDetection> detections;
    double best_ms = 1e9;
    for (int run = 0; run < (subpixel ? 3 : 1); ++run) {
      const Timer timer;
      detections = detector.Detect(image);
      best_ms = std::min(best_ms, timer.ElapsedMs());
    }
    ErrorStats stats;
    for (const TagPlacement& tag : tags) stats.Add("tag36h11", tag, detections);
    stats.Print("4096x2160, subpixel_refine " + std::to_string(subpixel));
    std::cout << "4096x2160 Detect, quad_decimate 2, 1 thread, subpixel_refine "
              << subpixel << ": " << best_ms << " ms" << std::endl;
    ASSERT_EQ(detections.size(), ids.size());
    std::vector<int> sorted_ids = ids;
    std::sort(sorted_ids.begin(), sorted_ids.end());
    for (size_t i = 0; i < ids.size(); ++i) {
      EXPECT_EQ(detections[i].id, sorted_ids[i]);
    }
    // libapriltag's own corners carry the sRGB edge shift (~0.7 px here).
    EXPECT_LT(stats.Max(), subpixel ? 0.15 : 1.0);
  }
}

// ROIs (non-continuous Mats) are read with their step; the input is never
// written, even where libapriltag blurs in place.
TEST(AprilTagDetector, RoiAndInputUntouched) {
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  std::mt19937_64 rng(23);
  const TagPlacement tag = MakePlacement(
      "tag36h11", 7,
      MakeHomography(info, Eigen::Vector2d(237, 203), 90, 0.4, 0.05, &rng));
  const cv::Mat big = Render(500, 400, {tag}, RenderOptions());
  const cv::Mat roi = big(cv::Rect(37, 53, 400, 300));
  ASSERT_FALSE(roi.isContinuous());
  AprilTagDetectorOptions options;
  options.quad_decimate = 1.0;
  options.quad_sigma = 0.8;
  const AprilTagDetector detector(options);
  const cv::Mat before = big.clone();
  const auto from_roi = detector.Detect(roi);
  EXPECT_EQ(cv::norm(big, before, cv::NORM_INF), 0.0);
  const auto from_copy = detector.Detect(roi.clone());
  ASSERT_EQ(from_roi.size(), 1u);
  ASSERT_EQ(from_copy.size(), 1u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_TRUE(from_roi[0].subpixel_refined);
    EXPECT_EQ(from_roi[0].corners[k], from_copy[0].corners[k]);
    const Eigen::Vector2d truth =
        ApplyHomography(tag.image_from_bitmap,
                        AprilTagCornersInBitmap("tag36h11")[k]) -
        Eigen::Vector2d(37, 53);
    EXPECT_LT((from_roi[0].corners[k] - truth).norm(), 0.15);
  }
}

// Concurrent Detect calls on one detector are serialised and give the
// sequential results.
TEST(AprilTagDetector, ConcurrentCallsMatchSequential) {
  const AprilTagFamilyInfo info = GetFamilyInfo("tag36h11");
  std::mt19937_64 rng(29);
  std::vector<cv::Mat> images;
  for (int i = 0; i < 3; ++i) {
    images.push_back(
        Render(300, 300,
               {MakePlacement("tag36h11", 10 * i,
                              MakeHomography(info, Eigen::Vector2d(150, 150),
                                             80, i, 0.05, &rng))},
               RenderOptions()));
  }
  const AprilTagDetector detector;
  std::vector<std::vector<AprilTagDetection>> expected;
  for (const cv::Mat& image : images)
    expected.push_back(detector.Detect(image));
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int repeat = 0; repeat < 3; ++repeat) {
        for (size_t i = 0; i < images.size(); ++i) {
          const auto got = detector.Detect(images[i]);
          if (got.size() != 1 || got[0].id != expected[i][0].id ||
              got[0].corners != expected[i][0].corners) {
            ++mismatches[t];
          }
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(mismatches[t], 0);
}

TEST(AprilTagDetector, MoveOnly) {
  static_assert(!std::is_copy_constructible_v<AprilTagDetector>);
  static_assert(!std::is_copy_assignable_v<AprilTagDetector>);
  static_assert(std::is_nothrow_move_constructible_v<AprilTagDetector>);
  AprilTagDetectorOptions options;
  options.family = "tag25h9";
  AprilTagDetector a(options);
  AprilTagDetector b(std::move(a));
  EXPECT_EQ(b.options().family, "tag25h9");
  EXPECT_THROW(a.Detect(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0))), Error);
  a = std::move(b);
  EXPECT_TRUE(a.Detect(cv::Mat(64, 64, CV_8UC1, cv::Scalar(0))).empty());
}

TEST(AprilTagRefine, FailsCleanlyAndCenter) {
  std::array<Eigen::Vector2d, 4> corners = {
      Eigen::Vector2d(20, 80), Eigen::Vector2d(80, 80), Eigen::Vector2d(80, 20),
      Eigen::Vector2d(20, 20)};
  const auto original = corners;
  const cv::Mat blank(100, 100, CV_8UC1, cv::Scalar(128));
  EXPECT_FALSE(RefineAprilTagCorners(blank, 8, false, &corners));
  EXPECT_EQ(corners, original);
  EXPECT_FALSE(RefineAprilTagCorners(cv::Mat(), 8, false, &corners));
  EXPECT_LT((QuadCenter(corners) - Eigen::Vector2d(50, 50)).norm(), 1e-12);
}
}  // namespace
}  // namespace apriltag_test
}  // namespace dcslam
