#include "colmap_ext/scene/synthetic.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

TEST(Synthetic, SceneIsConsistentAndDeterministic) {
  SyntheticSceneOptions options;
  options.seed = 3;
  const Reconstruction a = SynthesizeScene(options);
  const Reconstruction b = SynthesizeScene(options);
  EXPECT_EQ(a.images.size(), 18u);
  EXPECT_GT(a.points3D.size(), 1500u);
  EXPECT_NO_THROW(a.Validate());
  Reconstruction copy = a;
  EXPECT_LT(copy.UpdateReprojectionErrors(), 1e-9);
  ASSERT_EQ(a.points3D.size(), b.points3D.size());
  EXPECT_EQ(a.points3D.begin()->second.xyz, b.points3D.begin()->second.xyz);
  for (const auto& [id, point] : a.points3D) EXPECT_GE(point.track.size(), 2u);
}

TEST(Synthetic, DatabaseHasMatchesAndGeometries) {
  const std::string dir = CreateTestDir();
  SyntheticSceneOptions options;
  const Reconstruction scene = SynthesizeScene(options);
  Database db(JoinPaths(dir, "database.db"));
  const SyntheticDatabaseStats stats =
      WriteSyntheticDatabase(scene, options, &db);
  EXPECT_EQ(db.NumImages(), scene.images.size());
  EXPECT_GT(stats.num_matched_pairs, 40u);
  EXPECT_EQ(db.NumVerifiedPairs(), stats.num_matched_pairs);
  // The stored F satisfies the epipolar constraint on true matches.
  const auto geometries = db.ReadAllTwoViewGeometries();
  ASSERT_FALSE(geometries.empty());
  image_t id1, id2;
  PairIdToImagePair(geometries[0].first, &id1, &id2);
  const TwoViewGeometry& g = geometries[0].second;
  const Camera& camera = scene.cameras.at(1);
  for (int m = 0; m < g.matches.rows(); ++m) {
    // Undistort to the pinhole plane first: F models the ideal pinhole.
    const Eigen::Vector2d n1 =
        camera.CamFromImg(scene.images.at(id1).points2D[g.matches(m, 0)].xy);
    const Eigen::Vector2d n2 =
        camera.CamFromImg(scene.images.at(id2).points2D[g.matches(m, 1)].xy);
    const double residual = Eigen::Vector3d(n2.x(), n2.y(), 1)
                                .dot(g.E * Eigen::Vector3d(n1.x(), n1.y(), 1));
    EXPECT_NEAR(residual, 0.0, 1e-9);
  }
}

}  // namespace
}  // namespace dcslam
