// The documentation mapper's outputs against the real colmap binary (COLMAP
// 3.8): point_triangulator and bundle_adjuster accept fragments/0 with the
// database, and mapper registers the documentation images from our matches
// and two-view geometries. Skips when colmap is not installed.
#include <gtest/gtest.h>

#include <set>

#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"
#include "slam_frontend/documentation/documentation_output.h"
#include "slam_frontend/documentation/documentation_output_test_scene.h"

namespace dcslam {
namespace {

struct Written {
  doc_output_test::Scene scene;
  std::string workspace;
  std::string database;
};

Written WriteSyntheticRun(const std::string& dir) {
  Written written{doc_output_test::MakeScene(JoinPaths(dir, "dataset"), true),
                  JoinPaths(dir, "workspace"), ""};
  const Workspace workspace(written.workspace, true);
  {
    Database database(workspace.DatabasePath());
    doc_output_test::WriteLocalizationRows(&database);
  }
  WriteDocumentationOutputs(workspace, written.scene.dataset,
                            written.scene.run);
  written.database = workspace.DatabasePath();
  return written;
}

std::set<std::string> TrackedNames(const doc_output_test::Scene& scene,
                                   int fragment) {
  std::set<std::string> names;
  for (const DocImageRecord& record : scene.run.images) {
    if (record.tracked && record.fragment_id == fragment) {
      names.insert(record.name);
    }
  }
  return names;
}

TEST(DocumentationOutputColmap, TriangulatorAndBundleAdjusterAcceptFragment) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  const std::string dir = CreateTestDir();
  const Written written = WriteSyntheticRun(dir);
  const std::string fragment = JoinPaths(written.workspace, "fragments/0");
  const Reconstruction ours = ReadModel(fragment);
  const std::string triangulated = JoinPaths(dir, "triangulated");
  const std::string adjusted = JoinPaths(dir, "adjusted");
  CreateDirs(triangulated);
  CreateDirs(adjusted);
  std::string log;
  ASSERT_EQ(RunShell("colmap point_triangulator --database_path " +
                         written.database + " --image_path " +
                         written.scene.dataset.root + " --input_path " +
                         fragment + " --output_path " + triangulated,
                     &log),
            0)
      << log;
  const Reconstruction tri = ReadModel(triangulated);
  EXPECT_EQ(tri.images.size(), ours.images.size());
  // COLMAP keeps our points and adds none that we lack (the matches are
  // exactly our tracks), so the counts agree within its filtering.
  EXPECT_GT(tri.points3D.size(), ours.points3D.size() * 9 / 10);
  for (const auto& [id, point] : tri.points3D) {
    EXPECT_LT(point.error, 0.5) << "point " << id;
  }
  // From our poses alone, COLMAP's tracks (built from our two-view
  // geometries) must be our landmarks, at their positions. Two-view tracks
  // are kept so that every landmark of ours qualifies.
  const std::string retriangulated = JoinPaths(dir, "retriangulated");
  CreateDirs(retriangulated);
  ASSERT_EQ(RunShell("colmap point_triangulator --clear_points 1 "
                     "--Mapper.tri_ignore_two_view_tracks 0 --database_path " +
                         written.database + " --image_path " +
                         written.scene.dataset.root + " --input_path " +
                         fragment + " --output_path " + retriangulated,
                     &log),
            0)
      << log;
  const Reconstruction fresh = ReadModel(retriangulated);
  EXPECT_GE(fresh.points3D.size(), ours.points3D.size() * 98 / 100);
  double worst = 0;
  for (const auto& [id, point] : fresh.points3D) {
    std::set<point3D_t> landmarks;
    for (const TrackElement& el : point.track) {
      landmarks.insert(
          ours.images.at(el.image_id).points2D.at(el.point2D_idx).point3D_id);
    }
    ASSERT_EQ(landmarks.size(), 1u) << "point " << id;
    ASSERT_NE(*landmarks.begin(), kInvalidPoint3DId);
    worst = std::max(
        worst, (point.xyz - ours.points3D.at(*landmarks.begin()).xyz).norm());
  }
  EXPECT_LT(worst, 1e-4);
  ASSERT_EQ(RunShell("colmap bundle_adjuster --input_path " + fragment +
                         " --output_path " + adjusted,
                     &log),
            0)
      << log;
  const Reconstruction ba = ReadModel(adjusted);
  EXPECT_EQ(ba.points3D.size(), ours.points3D.size());
  // Exact observations: the adjusted cameras stay where they were.
  for (const auto& [id, image] : ba.images) {
    EXPECT_LT((image.ProjectionCenter() - ours.images.at(id).ProjectionCenter())
                  .norm(),
              1e-3)
        << image.name;
  }
}

TEST(DocumentationOutputColmap, MapperRegistersTheDocumentationImages) {
  if (!HasColmap()) GTEST_SKIP() << "colmap binary not found on PATH";
  const std::string dir = CreateTestDir();
  const Written written = WriteSyntheticRun(dir);
  const std::string sparse = JoinPaths(dir, "sparse");
  CreateDirs(sparse);
  std::string log;
  // Fragment 1 has 4 images, below the default min_model_size of 10.
  ASSERT_EQ(
      RunShell("colmap mapper --database_path " + written.database +
                   " --image_path " + written.scene.dataset.root +
                   " --output_path " + sparse + " --Mapper.min_model_size 3",
               &log),
      0)
      << log;
  std::set<std::string> registered;
  std::vector<std::set<std::string>> models;
  for (const std::string& model_dir : ListDirs(sparse)) {
    std::set<std::string> names;
    for (const auto& [id, image] : ReadModel(model_dir).images) {
      names.insert(image.name);
      registered.insert(image.name);
    }
    models.push_back(names);
  }
  // Each fragment becomes its own model (they share no matches).
  std::set<std::string> expected = TrackedNames(written.scene, 0);
  const std::set<std::string> second = TrackedNames(written.scene, 1);
  expected.insert(second.begin(), second.end());
  EXPECT_EQ(registered, expected) << log;
  EXPECT_EQ(models.size(), 2u);
}

}  // namespace
}  // namespace dcslam
