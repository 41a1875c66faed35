#include "colmap_ext/scene/database.h"

#include <gtest/gtest.h>

#include <cmath>

#include "colmap_ext/scene/database_test_util.h"

namespace dcslam {
namespace {

using namespace test;  // NOLINT: test helpers only.

TEST(DatabasePairId, MatchesColmapFormula) {
  EXPECT_EQ(ImagePairToPairId(1, 2), 2147483647ull + 2);
  EXPECT_EQ(ImagePairToPairId(2, 1), ImagePairToPairId(1, 2));
  const image_t big = 2147483646;
  for (const auto& [a, b] : std::vector<std::pair<image_t, image_t>>{
           {1, 2}, {7, 3}, {0, big}, {big, big - 1}}) {
    image_t id1, id2;
    PairIdToImagePair(ImagePairToPairId(a, b), &id1, &id2);
    EXPECT_EQ(id1, std::min(a, b));
    EXPECT_EQ(id2, std::max(a, b));
  }
  EXPECT_TRUE(SwapImagePair(5, 2));
  EXPECT_FALSE(SwapImagePair(2, 5));
}

TEST(Database, CreatesColmap38SchemaAndDcslamTables) {
  TempDir dir;
  const std::string path = dir.File("db.db");
  { Database db(path); }
  RawDb raw(path);
  EXPECT_EQ(raw.One("PRAGMA user_version"), "3800");
  EXPECT_EQ(raw.One("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.One("PRAGMA auto_vacuum"), "0");
  for (const char* table :
       {"cameras", "images", "keypoints", "descriptors", "matches",
        "two_view_geometries", "dcslam_metadata", "dcslam_sensors",
        "dcslam_image_times", "dcslam_trajectories", "dcslam_fragments",
        "dcslam_landmark_tracks"}) {
    EXPECT_EQ(raw.One(std::string("SELECT COUNT(*) FROM sqlite_master WHERE "
                                  "name='") +
                      table + "'"),
              "1")
        << table;
  }
  EXPECT_EQ(raw.One("SELECT value FROM dcslam_metadata WHERE "
                    "key='dcslam_schema_version'"),
            "1");
  EXPECT_EQ(raw.One("PRAGMA foreign_key_check"), "<none>");
}

TEST(Database, CameraRoundTrip) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const camera_t id1 = db.WriteCamera(MakeCamera(500));
  Camera explicit_camera = MakeCamera(600);
  explicit_camera.camera_id = 42;
  explicit_camera.model_id = CameraModelId::kSimpleRadial;
  explicit_camera.params = {600, 320, 240, -0.01};
  explicit_camera.has_prior_focal_length = false;
  EXPECT_EQ(db.WriteCamera(explicit_camera, /*use_camera_id=*/true), 42u);
  EXPECT_NE(ErrorOf([&] {
              db.WriteCamera(explicit_camera, true);
            }).find("UNIQUE constraint failed"),
            std::string::npos);
  EXPECT_EQ(db.NumCameras(), 2u);
  EXPECT_TRUE(db.ExistsCamera(id1));
  EXPECT_FALSE(db.ExistsCamera(7));

  Camera read = db.ReadCamera(42);
  EXPECT_EQ(read, explicit_camera);
  read.params[3] = 0.02;
  read.has_prior_focal_length = true;
  db.UpdateCamera(read);
  EXPECT_EQ(db.ReadCamera(42), read);
  const auto all = db.ReadAllCameras();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].camera_id, id1);
  EXPECT_EQ(all[0].params, MakeCamera(500).params);

  const std::string error = ErrorOf([&] { db.ReadCamera(7); });
  EXPECT_NE(error.find(dir.File("db.db") + ": no such camera (reading camera "
                                           "7)"),
            std::string::npos)
      << error;
  Camera bad = MakeCamera(1);
  bad.params.pop_back();
  EXPECT_NE(ErrorOf([&] { db.WriteCamera(bad); }).find("parameters"),
            std::string::npos);
}

TEST(Database, ImageRoundTripWithPriors) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const camera_t camera_id = db.WriteCamera(MakeCamera(500));
  DatabaseImage a = MakeImage("cam0/000001.png", camera_id);
  DatabaseImage b = MakeImage("cam1/000001.png", camera_id);
  b.prior_qvec = Eigen::Vector4d(1, 0, 0, 0);
  b.prior_tvec = Eigen::Vector3d(1.5, std::nan(""), -2);
  a.image_id = db.WriteImage(a);
  b.image_id = 10;
  EXPECT_EQ(db.WriteImage(b, /*use_image_id=*/true), 10u);
  EXPECT_EQ(db.NumImages(), 2u);

  const DatabaseImage ra = db.ReadImage(a.image_id);
  EXPECT_EQ(ra.name, a.name);
  EXPECT_TRUE(ra.prior_qvec.array().isNaN().all());
  const DatabaseImage rb = db.ReadImageWithName("cam1/000001.png");
  EXPECT_EQ(rb.image_id, 10u);
  EXPECT_EQ(rb.prior_qvec, b.prior_qvec);
  EXPECT_EQ(rb.prior_tvec(0), 1.5);
  EXPECT_TRUE(std::isnan(rb.prior_tvec(1)));
  EXPECT_TRUE(db.ExistsImageWithName(a.name));
  EXPECT_FALSE(db.ExistsImageWithName("nope"));

  b.name = "renamed.png";
  b.prior_tvec = Eigen::Vector3d(1, 2, 3);
  db.UpdateImage(b);
  EXPECT_EQ(db.ReadImage(10).prior_tvec, b.prior_tvec);
  EXPECT_EQ(db.ReadAllImages().back().name, "renamed.png");
  RawDb raw(dir.File("db.db"));
  EXPECT_EQ(raw.One("SELECT prior_qw, prior_tx FROM images WHERE image_id=1"),
            "NULL|NULL");

  EXPECT_NE(ErrorOf([&] { db.WriteImage(a); }).find("UNIQUE"),
            std::string::npos);
  // Foreign keys are on, as in COLMAP.
  EXPECT_NE(ErrorOf([&] {
              db.WriteImage(MakeImage("x.png", 99));
            }).find("FOREIGN KEY"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              db.ReadImageWithName("nope");
            }).find("reading image 'nope'"),
            std::string::npos);
}

TEST(Database, KeypointsAndDescriptorsKeepTheirWidth) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const camera_t camera_id = db.WriteCamera(MakeCamera(500));
  std::vector<image_t> ids;
  for (int i = 0; i < 4; ++i) {
    ids.push_back(db.WriteImage(MakeImage(std::to_string(i), camera_id)));
  }
  const std::vector<int> widths = {2, 4, 6};
  for (size_t i = 0; i < widths.size(); ++i) {
    const FeatureKeypointsBlob kp = RandomKeypoints(50 + i, widths[i]);
    db.WriteKeypoints(ids[i], kp);
    EXPECT_EQ(db.ReadKeypoints(ids[i]), kp);
  }
  db.WriteKeypoints(ids[3], FeatureKeypointsBlob(0, 6));
  EXPECT_EQ(db.ReadKeypoints(ids[3]).rows(), 0);
  EXPECT_EQ(db.ReadKeypoints(ids[3]).cols(), 6);
  EXPECT_EQ(db.NumKeypoints(), 50u + 51 + 52);
  EXPECT_NE(ErrorOf([&] {
              db.WriteKeypoints(99, RandomKeypoints(1, 3));
            }).find("2, 4 or 6 columns"),
            std::string::npos);
  EXPECT_EQ(db.ReadKeypoints(12345).size(), 0);

  const FeatureDescriptorsBlob orb = RandomDescriptors(50, 32);
  const FeatureDescriptorsBlob sift = RandomDescriptors(51, 128);
  db.WriteDescriptors(ids[0], orb);
  db.WriteDescriptors(ids[1], sift);
  EXPECT_EQ(db.ReadDescriptors(ids[0]), orb);
  EXPECT_EQ(db.ReadDescriptors(ids[1]), sift);
  EXPECT_TRUE(db.ExistsDescriptors(ids[1]));
  EXPECT_FALSE(db.ExistsDescriptors(ids[2]));
  EXPECT_EQ(db.NumDescriptors(), 101u);

  // Replacing features (a rerun with --overwrite) deletes the old rows.
  db.DeleteKeypoints(ids[0]);
  db.DeleteDescriptors(ids[0]);
  db.DeleteKeypoints(ids[0]);  // No-op.
  EXPECT_FALSE(db.ExistsKeypoints(ids[0]));
  EXPECT_FALSE(db.ExistsDescriptors(ids[0]));
  EXPECT_EQ(db.NumDescriptors(), 51u);
  db.WriteKeypoints(ids[0], RandomKeypoints(7, 4));
  EXPECT_EQ(db.ReadKeypoints(ids[0]).rows(), 7);
  db.WriteDescriptors(ids[0], orb);
  RawDb raw(dir.File("db.db"));
  EXPECT_EQ(raw.One("SELECT rows, cols, length(data) FROM descriptors WHERE "
                    "image_id=" +
                    std::to_string(ids[0])),
            "50|32|1600");
}

TEST(Database, MatchesAreStoredSmallerIdFirst) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const FeatureMatchesBlob m = MakeMatches(5);
  db.WriteMatches(5, 2, m);
  db.WriteMatches(1, 3, MakeMatches(2));
  db.WriteMatches(3, 4, FeatureMatchesBlob(0, 2));
  const FeatureMatchesBlob swapped = db.ReadMatches(2, 5);
  EXPECT_EQ(swapped.col(0), m.col(1));
  EXPECT_EQ(swapped.col(1), m.col(0));
  EXPECT_EQ(db.ReadMatches(5, 2), m);
  EXPECT_TRUE(db.ExistsMatches(2, 5));
  EXPECT_EQ(db.NumMatchedPairs(), 3u);
  EXPECT_EQ(db.ReadMatches(3, 4).rows(), 0);
  EXPECT_EQ(db.ReadMatches(8, 9).rows(), 0);

  const auto all = db.ReadAllMatches();
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].first, ImagePairToPairId(1, 3));
  EXPECT_EQ(all[1].first, ImagePairToPairId(2, 5));
  EXPECT_EQ(all[1].second, swapped);

  RawDb raw(dir.File("db.db"));
  EXPECT_EQ(raw.One("SELECT rows, cols, data IS NULL FROM matches WHERE "
                    "pair_id=" +
                    std::to_string(ImagePairToPairId(3, 4))),
            "0|2|1");
  db.DeleteMatches(5, 2);
  EXPECT_FALSE(db.ExistsMatches(2, 5));
  db.ClearMatches();
  EXPECT_EQ(db.NumMatchedPairs(), 0u);
}

TEST(Database, DeleteImageRemovesEverythingReferringToIt) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const camera_t camera_id = db.WriteCamera(MakeCamera(500));
  std::vector<image_t> ids;
  for (int i = 0; i < 3; ++i) {
    ids.push_back(db.WriteImage(MakeImage(std::to_string(i), camera_id)));
    db.WriteKeypoints(ids[i], RandomKeypoints(10 + i, 4));
    db.WriteDescriptors(ids[i], RandomDescriptors(10 + i, 32));
  }
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.matches = MakeMatches(4);
  for (const auto& [a, b] : {std::pair{0, 1}, {1, 2}, {0, 2}}) {
    db.WriteMatches(ids[a], ids[b], MakeMatches(4));
    db.WriteTwoViewGeometry(ids[b], ids[a], geometry);
  }
  DatabaseSensor sensor;
  sensor.sensor_id = 0;
  sensor.name = "cam0";
  sensor.role = kRoleLocalizationLeft;
  db.WriteSensor(sensor);
  db.WriteImageTimes({{ids[1], 0, 100}});
  db.WriteFragments({{ids[1], 3, true}});
  db.WriteLandmarkTracks({{7, ids[1], 2}, {7, ids[0], 1}});

  db.DeleteImage(ids[1]);
  EXPECT_FALSE(db.ExistsImage(ids[1]));
  EXPECT_EQ(db.NumImages(), 2u);
  EXPECT_FALSE(db.ExistsKeypoints(ids[1]));
  EXPECT_FALSE(db.ExistsDescriptors(ids[1]));
  EXPECT_EQ(db.NumKeypoints(), 10u + 12);
  EXPECT_EQ(db.NumMatchedPairs(), 1u);
  EXPECT_TRUE(db.ExistsMatches(ids[0], ids[2]));
  EXPECT_EQ(db.NumVerifiedPairs(), 1u);
  EXPECT_TRUE(db.ExistsTwoViewGeometry(ids[2], ids[0]));
  EXPECT_FALSE(db.ReadImageTime(ids[1]).has_value());
  EXPECT_TRUE(db.ReadAllFragments().empty());
  ASSERT_EQ(db.ReadAllLandmarkTracks().size(), 1u);
  EXPECT_EQ(db.ReadAllLandmarkTracks()[0].image_id, ids[0]);
  db.DeleteImage(12345);  // No-op.
  EXPECT_EQ(db.NumImages(), 2u);
}

TEST(Database, TwoViewGeometryRoundTripAndInversion) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const TwoViewGeometry g = MakeGeometry();
  db.WriteTwoViewGeometry(2, 7, g);
  db.WriteTwoViewGeometry(9, 4, g);  // Stored inverted.
  ExpectSameGeometry(db.ReadTwoViewGeometry(2, 7), g, 1e-12);
  ExpectSameGeometry(db.ReadTwoViewGeometry(9, 4), g, 1e-9);

  const TwoViewGeometry inv = db.ReadTwoViewGeometry(4, 9);
  ExpectSameGeometry(inv, g.Inverse(), 1e-9);
  EXPECT_TRUE(inv.F.isApprox(g.F.transpose()));
  EXPECT_TRUE(inv.H.isApprox(g.H.inverse()));
  const Eigen::Quaterniond q(g.qvec(0), g.qvec(1), g.qvec(2), g.qvec(3));
  EXPECT_LT((inv.tvec + q.conjugate().toRotationMatrix() * g.tvec).norm(),
            1e-12);
  EXPECT_EQ(inv.matches.col(0), g.matches.col(1));
  // The inverted pose maps a point from image 2's frame back to image 1's.
  const Eigen::Vector3d x1(0.3, -0.1, 4.0);
  const Eigen::Vector3d x2 = q * x1 + g.tvec;
  const Eigen::Quaterniond qi(inv.qvec(0), inv.qvec(1), inv.qvec(2),
                              inv.qvec(3));
  EXPECT_LT((qi * x2 + inv.tvec - x1).norm(), 1e-12);

  // Blobs are 9 row-major float64: F(0,1) is the second value.
  RawDb raw(dir.File("db.db"));
  EXPECT_EQ(raw.One("SELECT hex(substr(F, 9, 8)) FROM two_view_geometries "
                    "WHERE pair_id=" +
                    std::to_string(ImagePairToPairId(2, 7))),
            HexOfDouble(g.F(0, 1)));
  EXPECT_EQ(raw.One("SELECT length(F), length(qvec), length(tvec), config "
                    "FROM two_view_geometries WHERE pair_id=" +
                    std::to_string(ImagePairToPairId(2, 7))),
            "72|32|24|2");
  const auto stored = db.ReadAllTwoViewGeometries();
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_EQ(stored[0].first, ImagePairToPairId(2, 7));
  ExpectSameGeometry(stored[1].second, inv, 1e-12);
  EXPECT_EQ(db.NumVerifiedPairs(), 2u);
  EXPECT_TRUE(db.ExistsTwoViewGeometry(9, 4));
  db.DeleteTwoViewGeometry(9, 4);
  EXPECT_FALSE(db.ExistsTwoViewGeometry(4, 9));
  db.ClearTwoViewGeometries();
  EXPECT_EQ(db.NumVerifiedPairs(), 0u);
}

TEST(Database, TwoViewGeometryWritesColmap38Sentinels) {
  TempDir dir;
  Database db(dir.File("db.db"));
  TwoViewGeometry unset;  // What 3.8's matcher writes without a pose.
  unset.config = TwoViewGeometry::kUncalibrated;
  unset.matches = MakeMatches(3);
  unset.F = MakeGeometry().F;
  db.WriteTwoViewGeometry(1, 2, unset);
  db.WriteTwoViewGeometry(4, 3, unset);
  TwoViewGeometry degenerate;
  degenerate.config = TwoViewGeometry::kDegenerate;
  db.WriteTwoViewGeometry(5, 6, degenerate);

  RawDb raw(dir.File("db.db"));
  EXPECT_EQ(raw.One("SELECT hex(qvec), hex(tvec), hex(H) = '" +
                    std::string(144, '0') +
                    "' FROM two_view_geometries WHERE pair_id=" +
                    std::to_string(ImagePairToPairId(1, 2))),
            std::string(64, '0') + "|" + std::string(48, '0') + "|1");
  // Swapped: 3.8 conjugates the zero qvec, giving (0, -0, -0, -0), and
  // tvec -0; both still read as the zero sentinel. H stays zero (3.8: NaN).
  const TwoViewGeometry swapped = db.ReadAllTwoViewGeometries()[1].second;
  EXPECT_TRUE(swapped.qvec.isZero(0) && swapped.tvec.isZero(0));
  EXPECT_TRUE(swapped.H.isZero(0));
  EXPECT_TRUE(swapped.F.isApprox(unset.F.transpose()));
  EXPECT_EQ(raw.One("SELECT rows, cols, data, F, E, H, qvec, tvec, config "
                    "FROM two_view_geometries WHERE pair_id=" +
                    std::to_string(ImagePairToPairId(5, 6))),
            "0|2|NULL|NULL|NULL|NULL|NULL|NULL|1");
  const TwoViewGeometry read = db.ReadTwoViewGeometry(6, 5);
  EXPECT_TRUE(read.F.isZero(0) && read.qvec.isZero(0) && read.H.isZero(0));
  EXPECT_EQ(read.matches.cols(), 2);
  EXPECT_TRUE(db.ReadTwoViewGeometry(3, 4).F.isApprox(unset.F.transpose()));
}

TEST(Database, TransactionsCommitRollbackAndNest) {
  TempDir dir;
  Database db(dir.File("db.db"));
  const camera_t camera_id = db.WriteCamera(MakeCamera(500));
  {
    DatabaseTransaction transaction(&db);
    db.WriteImage(MakeImage("rolled_back", camera_id));
  }
  EXPECT_EQ(db.NumImages(), 0u);
  {
    DatabaseTransaction outer(&db);
    db.WriteImage(MakeImage("kept", camera_id));
    {
      DatabaseTransaction inner(&db);
      db.WriteImage(MakeImage("inner_rolled_back", camera_id));
    }
    {
      DatabaseTransaction inner(&db);
      db.WriteImage(MakeImage("inner_kept", camera_id));
      inner.Commit();
    }
    outer.Commit();
  }
  EXPECT_EQ(db.NumImages(), 2u);
  EXPECT_FALSE(db.ExistsImageWithName("inner_rolled_back"));
  db.BeginTransaction();
  EXPECT_TRUE(db.InTransaction());
  db.WriteImage(MakeImage("explicit", camera_id));
  db.EndTransaction();
  EXPECT_FALSE(db.InTransaction());
  EXPECT_EQ(db.NumImages(), 3u);
  // A failing bulk write leaves nothing behind.
  std::vector<DatabaseFragment> fragments = {{1, 0, true}, {999, 0, false}};
  EXPECT_NE(ErrorOf([&] { db.WriteFragments(fragments); }).find("FOREIGN"),
            std::string::npos);
  EXPECT_TRUE(db.ReadAllFragments().empty());
}

TEST(Database, DcslamTablesRoundTrip) {
  TempDir dir;
  Database db(dir.File("db.db"));
  WriteDcslamSample(&db);

  auto sensors = db.ReadAllSensors();
  ASSERT_EQ(sensors.size(), 2u);
  EXPECT_EQ(sensors[0].name, "cam0");
  EXPECT_EQ(sensors[0].qvec, Eigen::Vector4d(1, 0, 0, 0));
  EXPECT_EQ(sensors[1].camera_id, kInvalidCameraId);
  EXPECT_TRUE(sensors[1].qvec.array().isNaN().all());
  EXPECT_EQ(sensors[1].time_offset_ns, -1234567890123);
  sensors[1].tvec = Eigen::Vector3d(0.1, 0.2, 0.3);
  sensors[1].qvec = Eigen::Vector4d(0, 1, 0, 0);
  sensors[1].role = kRoleLocalizationRight;
  db.WriteSensor(sensors[1]);  // Update in place.
  const auto cam2 = db.ReadSensorWithName("cam2");
  ASSERT_TRUE(cam2.has_value());
  EXPECT_EQ(cam2->tvec, sensors[1].tvec);
  EXPECT_EQ(cam2->role, "localization_right");
  EXPECT_FALSE(db.ReadSensorWithName("cam9").has_value());

  db.WriteImageTimes({{2, 2, 600}});
  const auto times = db.ReadAllImageTimes();
  ASSERT_EQ(times.size(), 3u);
  EXPECT_EQ(times[2].timestamp_ns, 600);
  EXPECT_EQ(db.ReadImageTime(3)->timestamp_ns, 2000);
  EXPECT_FALSE(db.ReadImageTime(99).has_value());

  std::vector<DatabaseTrajectoryPose> poses(3);
  for (int i = 0; i < 3; ++i) {
    poses[i].timestamp_ns = 1'700'000'000'000'000'000 + (2 - i) * 33'000'000;
    poses[i].tvec = Eigen::Vector3d(i, 2 * i, -i);
    poses[i].submap_id = i / 2;
    poses[i].status = i == 1 ? TrackingStatus::kLost : TrackingStatus::kTracked;
  }
  db.WriteTrajectory("slam", poses);
  db.WriteTrajectory("gt", {poses[0]});
  db.WriteTrajectory("slam", poses);  // Replaces, no duplicate-key error.
  const auto slam = db.ReadTrajectory("slam");
  ASSERT_EQ(slam.size(), 3u);
  EXPECT_EQ(slam[0].timestamp_ns, poses[2].timestamp_ns);  // Time-ordered.
  EXPECT_EQ(slam[1].status, TrackingStatus::kLost);
  EXPECT_EQ(slam[2].tvec, poses[0].tvec);
  EXPECT_EQ(db.ReadTrajectoryNames(), (std::vector<std::string>{"gt", "slam"}));
  db.DeleteTrajectory("gt");
  EXPECT_TRUE(db.ReadTrajectory("gt").empty());

  const auto fragments = db.ReadAllFragments();
  ASSERT_EQ(fragments.size(), 3u);
  EXPECT_EQ(fragments[2].fragment_id, 1);
  EXPECT_FALSE(fragments[1].is_keyframe);

  db.WriteLandmarkTracks({{9, 2, 5}, {1ull << 63, 3, 2}});  // Re-assigns 2/5.
  const auto tracks = db.ReadAllLandmarkTracks();
  ASSERT_EQ(tracks.size(), 4u);
  EXPECT_EQ(tracks.back().landmark_id, 9u);  // Signed storage of 2^63 first.
  EXPECT_EQ(tracks[0].landmark_id, 1ull << 63);
  db.ClearLandmarkTracks();
  EXPECT_TRUE(db.ReadAllLandmarkTracks().empty());

  db.WriteMetadata("sequence", "lab_2024_05");
  EXPECT_EQ(db.ReadMetadata("sequence"), "lab_2024_05");
  EXPECT_EQ(db.ReadAllMetadata().at("dcslam_schema_version"), "1");
  EXPECT_EQ(db.NumRows("dcslam_sensors"), 2u);
  EXPECT_NE(ErrorOf([&] {
              db.NumRows("x\"; DROP TABLE images; --");
            }).find("no such table"),
            std::string::npos);
}

TEST(Database, IsMovable) {
  TempDir dir;
  Database a(dir.File("db.db"));
  a.WriteCamera(MakeCamera(500));
  Database b = std::move(a);
  EXPECT_EQ(b.NumCameras(), 1u);
  Database c = Database::Open(dir.File("db.db"), OpenMode::kReadOnly);
  c = std::move(b);
  EXPECT_EQ(c.NumCameras(), 1u);
  EXPECT_EQ(c.path(), dir.File("db.db"));
}

}  // namespace
}  // namespace dcslam
