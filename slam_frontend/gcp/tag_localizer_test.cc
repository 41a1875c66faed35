#include "slam_frontend/gcp/tag_localizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

double GroundHeight(double x, double y) {
  return 0.03 * std::sin(1.1 * x) + 0.02 * std::cos(0.7 * y);
}

struct PlacedTag {
  int id;
  Eigen::Vector3d center;
  std::array<Eigen::Vector3d, 4> corners;
};

// A flat 0.16 m tag at (x, y) on the ground (the simulator flattens the
// terrain under tags; here the tag lies at the local height).
PlacedTag MakeTag(int id, double x, double y) {
  PlacedTag t;
  t.id = id;
  t.center = Eigen::Vector3d(x, y, GroundHeight(x, y));
  const double h = 0.08;
  const Eigen::Vector2d offsets[4] = {{-h, h}, {h, h}, {h, -h}, {-h, -h}};
  for (int k = 0; k < 4; ++k) {
    t.corners[k] =
        t.center + Eigen::Vector3d(offsets[k].x(), offsets[k].y(), 0);
  }
  return t;
}

// A survey-like scene: ground points (with the tags' flat spots), an
// OPENCV camera looking down from 1.5 m along a grid of positions.
class TagLocalizerScene : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(-0.5, 4.5), uy(-0.5, 3.5);
    std::normal_distribution<double> noise(0.0, 0.0005);
    tags_ = {MakeTag(0, 0.5, 0.5), MakeTag(3, 3.5, 0.6), MakeTag(7, 2.0, 2.4),
             MakeTag(9, 3.2, 2.9)};
    for (int k = 0; k < 60000; ++k) {
      const double x = ux(rng), y = uy(rng);
      double z = GroundHeight(x, y);
      for (const PlacedTag& t : tags_) {
        if ((Eigen::Vector2d(x, y) - t.center.head<2>()).norm() < 0.2) {
          z = t.center.z();
        }
      }
      points_.emplace_back(x, y, z + noise(rng));
    }
    Camera camera = Camera::CreateFromModelName(1, "OPENCV", 1100.0, 1280, 720);
    camera.params = {1100.0, 1105.0, 641.3, 358.2, -0.05, 0.01, 0.001, -0.002};
    model_.cameras[1] = camera;
    image_t id = 1;
    std::uniform_real_distribution<double> jitter(-0.05, 0.05);
    for (double y = 0.0; y <= 3.0; y += 0.5) {
      for (double x = 0.0; x <= 4.0; x += 0.4) {
        Image image;
        image.image_id = id;
        image.name = "img" + std::to_string(id) + ".jpg";
        image.camera_id = 1;
        // Looking down (camera z = world -z) with a little tilt.
        const Eigen::Quaterniond world_from_cam =
            Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitX()) *
            Eigen::AngleAxisd(jitter(rng), Eigen::Vector3d::UnitY());
        const Rigid3d pose(world_from_cam, Eigen::Vector3d(x, y, 1.5));
        image.cam_from_world = pose.Inverse();
        model_.images[id] = image;
        ++id;
      }
    }
    centers_.clear();
    for (const auto& [i, image] : model_.images) {
      centers_.push_back(image.ProjectionCenter());
    }
  }

  // Projections of the tags into every image that sees them whole.
  std::map<image_t, std::vector<AprilTagDetection>> Detect(
      double pixel_noise, uint64_t seed) const {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0.0, pixel_noise);
    std::map<image_t, std::vector<AprilTagDetection>> detections;
    const Camera& camera = model_.cameras.at(1);
    for (const auto& [id, image] : model_.images) {
      for (const PlacedTag& t : tags_) {
        AprilTagDetection d;
        d.id = t.id;
        bool inside = true;
        auto project = [&](const Eigen::Vector3d& x) {
          const Eigen::Vector2d p =
              camera.ImgFromCam(image.cam_from_world * x) +
              Eigen::Vector2d(noise(rng), noise(rng));
          inside =
              inside && p.x() > 10 && p.y() > 10 && p.x() < 1270 && p.y() < 710;
          return p;
        };
        d.center = project(t.center);
        for (int k = 0; k < 4; ++k) d.corners[k] = project(t.corners[k]);
        if (inside) detections[id].push_back(d);
      }
    }
    return detections;
  }

  SurfaceMesh Mesh() const { return SurfaceMesh::Fit(points_, centers_, {}); }

  std::vector<PlacedTag> tags_;
  std::vector<Eigen::Vector3d> points_, centers_;
  Reconstruction model_;
};

class TagLocalizerSources : public TagLocalizerScene,
                            public ::testing::WithParamInterface<const char*> {
};

TEST_P(TagLocalizerSources, RecoversTagsFromNoisyViews) {
  const SurfaceMesh mesh = Mesh();
  auto detections = Detect(0.3, 1);
  // One view of tag 7 is off by 40 px (a misdetection): an outlier.
  image_t outlier_image = kInvalidImageId;
  for (auto& [id, list] : detections) {
    for (AprilTagDetection& d : list) {
      if (d.id == 7 && outlier_image == kInvalidImageId) {
        d.center += Eigen::Vector2d(40, 0);
        outlier_image = id;
      }
    }
  }
  ASSERT_NE(outlier_image, kInvalidImageId);
  TagLocalizerOptions options;
  options.position_source = GetParam();
  const std::vector<TagEstimate> tags =
      LocalizeTags(model_, detections, mesh, options);
  ASSERT_EQ(tags.size(), tags_.size());
  for (size_t k = 0; k < tags.size(); ++k) {
    const TagEstimate& t = tags[k];
    EXPECT_EQ(t.tag_id, tags_[k].id);
    EXPECT_TRUE(t.usable);
    EXPECT_GE(t.num_inliers, 3);
    EXPECT_LT((t.center - tags_[k].center).norm(), 0.001) << t.tag_id;
    EXPECT_LT(t.spread_rms, 0.002);
    ASSERT_TRUE(t.has_corners);
    EXPECT_NEAR(t.side_length, 0.16, 0.001);
    for (int c = 0; c < 4; ++c) {
      EXPECT_LT((t.corners[c] - tags_[k].corners[c]).norm(), 0.0015);
    }
    ASSERT_TRUE(t.triangulated);
    EXPECT_LT((t.triangulated_center - tags_[k].center).norm(), 0.002);
    EXPECT_LT(t.mesh_minus_triangulated, 0.002);
    EXPECT_EQ(t.source, options.position_source);
    EXPECT_LT((t.mesh_center - tags_[k].center).norm(), 0.001);
  }
  const TagEstimate& seven = tags[2];
  int outliers = 0;
  for (const TagView& v : seven.views) {
    if (!v.inlier) {
      ++outliers;
      EXPECT_EQ(v.image_id, outlier_image);
    }
  }
  EXPECT_EQ(outliers, 1);
  EXPECT_EQ(seven.num_inliers + 1, static_cast<int>(seven.views.size()));
}

INSTANTIATE_TEST_SUITE_P(Sources, TagLocalizerSources,
                         ::testing::Values("mesh", "triangulation"));

TEST_F(TagLocalizerScene, SingleViewTagsAreNotUsable) {
  const SurfaceMesh mesh = Mesh();
  auto all = Detect(0.0, 2);
  std::map<image_t, std::vector<AprilTagDetection>> one;
  for (const auto& [id, list] : all) {
    for (const AprilTagDetection& d : list) {
      if (d.id == 3 && one.empty()) one[id].push_back(d);
    }
  }
  TagLocalizerOptions options;
  const auto tags = LocalizeTags(model_, one, mesh, options);
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0].num_inliers, 1);
  EXPECT_FALSE(tags[0].usable);
  EXPECT_FALSE(tags[0].triangulated);
  EXPECT_EQ(tags[0].source, "mesh");  // The fallback.
  // Still located (one view on the mesh is enough for a position).
  EXPECT_LT((tags[0].center - tags_[1].center).norm(), 0.001);
  options.min_views = 1;
  EXPECT_TRUE(LocalizeTags(model_, one, mesh, options)[0].usable);
}

TEST_F(TagLocalizerScene, SkipsBorderDetectionsAndUnknownImages) {
  const SurfaceMesh mesh = Mesh();
  std::map<image_t, std::vector<AprilTagDetection>> detections;
  AprilTagDetection d;
  d.id = 5;
  d.center = Eigen::Vector2d(640, 360);
  d.corners = {Eigen::Vector2d(1, 300), Eigen::Vector2d(60, 300),
               Eigen::Vector2d(60, 360), Eigen::Vector2d(1, 360)};
  detections[1].push_back(d);
  detections[9999].push_back(d);  // Not in the model: ignored.
  const auto tags = LocalizeTags(model_, detections, mesh, {});
  ASSERT_EQ(tags.size(), 1u);
  EXPECT_EQ(tags[0].num_detections, 1);
  EXPECT_EQ(tags[0].num_skipped, 1);
  EXPECT_TRUE(tags[0].views.empty());
  EXPECT_FALSE(tags[0].usable);
  EXPECT_FALSE(tags[0].ToJson().contains("center"));
}

TEST(IntersectRays, HandComputed) {
  // Two rays crossing at (1, 2, 3); a third parallel copy of one of them
  // shifted by 0.3 along z moves the least-squares point by 0.1.
  Eigen::Vector3d p;
  ASSERT_TRUE(IntersectRays(
      {Eigen::Vector3d(0, 2, 3), Eigen::Vector3d(1, 0, 3)},
      {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)}, 1e-6, &p));
  EXPECT_LT((p - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  ASSERT_TRUE(IntersectRays({Eigen::Vector3d(0, 2, 3), Eigen::Vector3d(1, 0, 3),
                             Eigen::Vector3d(0, 2, 3.3)},
                            {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                             Eigen::Vector3d(1, 0, 0)},
                            1e-6, &p));
  EXPECT_LT((p - Eigen::Vector3d(1, 2, 3.1)).norm(), 1e-12);
  EXPECT_FALSE(IntersectRays(
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 0)},
      {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(1, 0, 0)}, 1e-6, &p));
  EXPECT_FALSE(IntersectRays({Eigen::Vector3d(0, 0, 0)},
                             {Eigen::Vector3d(1, 0, 0)}, 1e-6, &p));
}

TEST(TagLocalizerOptions, Check) {
  TagLocalizerOptions o;
  o.min_views = 0;
  EXPECT_THROW(o.Check(), Error);
  o = TagLocalizerOptions();
  o.outlier_mad_factor = 0.5;
  EXPECT_THROW(o.Check(), Error);
  o = TagLocalizerOptions();
  o.position_source = "centroid";
  EXPECT_THROW(o.Check(), Error);
}

}  // namespace
}  // namespace dcslam
