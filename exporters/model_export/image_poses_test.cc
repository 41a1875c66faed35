#include "exporters/model_export/image_poses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/testing.h"
#include "colmap_ext/util/timestamp.h"
#include "exporters/model_export/test_models.h"
#include "importers/dataset/dataset_files.h"

namespace dcslam {
namespace {

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines = Split(text, '\n');
  if (!lines.empty() && lines.back().empty()) lines.pop_back();
  return lines;
}

void ExpectAngles(const OmegaPhiKappa& a, double omega, double phi,
                  double kappa) {
  EXPECT_NEAR(a.omega_deg, omega, 1e-9);
  EXPECT_NEAR(a.phi_deg, phi, 1e-9);
  EXPECT_NEAR(a.kappa_deg, kappa, 1e-9);
}

// world_from_cam from the camera axes (COLMAP: x right, y down the image,
// z along the optical axis) given in world coordinates.
Eigen::Matrix3d FromAxes(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                         const Eigen::Vector3d& z) {
  Eigen::Matrix3d r;
  r << x, y, z;
  return r;
}

TEST(OmegaPhiKappa, NadirImageWithTopNorthIsZero) {
  // Looking down (-z), image top towards +y (north): y down = -y.
  ExpectAngles(OmegaPhiKappaFromWorldFromCam(
                   FromAxes({1, 0, 0}, {0, -1, 0}, {0, 0, -1})),
               0, 0, 0);
}

TEST(OmegaPhiKappa, NadirImageWithTopEastIsKappaMinus90) {
  // Image top towards +x: photo y = +x, photo x (right) = -y, photo z = +z;
  // world_from_photo = [[0,1,0],[-1,0,0],[0,0,1]] = Rz(-90 deg).
  ExpectAngles(OmegaPhiKappaFromWorldFromCam(
                   FromAxes({0, -1, 0}, {-1, 0, 0}, {0, 0, -1})),
               0, 0, -90);
}

TEST(OmegaPhiKappa, HorizontalViewNorthIsOmega90) {
  // Looking along +y, image top up: world_from_photo = [[1,0,0],[0,0,-1],
  // [0,1,0]] = Rx(+90 deg).
  ExpectAngles(
      OmegaPhiKappaFromWorldFromCam(FromAxes({1, 0, 0}, {0, 0, -1}, {0, 1, 0})),
      90, 0, 0);
}

TEST(OmegaPhiKappa, NadirTurnedAboutYIsPhi) {
  // The nadir camera (top north) turned 20 deg about +y: the photo axes are
  // Ry(20 deg) times the nadir ones, the optical axis leans west (-x).
  const double c = std::cos(20 * M_PI / 180), s = std::sin(20 * M_PI / 180);
  // Ry(20) columns: x' = (c, 0, -s), y' = (0, 1, 0), z' = (s, 0, c); COLMAP
  // axes are x', -y', -z'.
  ExpectAngles(OmegaPhiKappaFromWorldFromCam(
                   FromAxes({c, 0, -s}, {0, -1, 0}, {-s, 0, -c})),
               0, 20, 0);
}

TEST(OmegaPhiKappa, GeneralAnglesMatchTheWrittenOutMatrix) {
  const double w = 10 * M_PI / 180, p = -20 * M_PI / 180, k = 30 * M_PI / 180;
  const double cw = std::cos(w), sw = std::sin(w), cp = std::cos(p),
               sp = std::sin(p), ck = std::cos(k), sk = std::sin(k);
  // Rx(w) * Ry(p) * Rz(k), multiplied out by hand.
  Eigen::Matrix3d world_from_photo;
  world_from_photo << cp * ck, -cp * sk, sp,                     //
      cw * sk + sw * sp * ck, cw * ck - sw * sp * sk, -sw * cp,  //
      sw * sk - cw * sp * ck, sw * ck + cw * sp * sk, cw * cp;
  const Eigen::Matrix3d world_from_cam =
      world_from_photo * Eigen::Vector3d(1, -1, -1).asDiagonal();
  ExpectAngles(OmegaPhiKappaFromWorldFromCam(world_from_cam), 10, -20, 30);
  EXPECT_LT((WorldFromCamFromOmegaPhiKappa({10, -20, 30}) - world_from_cam)
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
}

TEST(OmegaPhiKappa, RoundTripsRandomRotations) {
  std::srand(3);  // Eigen's UnitRandom draws from std::rand.
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d r =
        Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    const OmegaPhiKappa a = OmegaPhiKappaFromWorldFromCam(r);
    EXPECT_LE(std::abs(a.phi_deg), 90.0);
    EXPECT_LT((WorldFromCamFromOmegaPhiKappa(a) - r).cwiseAbs().maxCoeff(),
              1e-9);
  }
  // Gimbal lock: phi = 90 keeps omega + kappa in kappa.
  const Eigen::Matrix3d locked = WorldFromCamFromOmegaPhiKappa({0, 90, 35});
  const OmegaPhiKappa a = OmegaPhiKappaFromWorldFromCam(locked);
  EXPECT_NEAR(a.phi_deg, 90, 1e-6);
  EXPECT_LT((WorldFromCamFromOmegaPhiKappa(a) - locked).cwiseAbs().maxCoeff(),
            1e-6);
}

TEST(TimestampFromImageName, NumericStemsOnly) {
  EXPECT_EQ(TimestampFromImageName("cam2/data/1700000000000000000.jpg"),
            std::optional<int64_t>(1700000000000000000));
  EXPECT_EQ(TimestampFromImageName("123"), std::optional<int64_t>(123));
  EXPECT_FALSE(TimestampFromImageName("cam2/data/DOC_00001.jpg"));
  EXPECT_FALSE(TimestampFromImageName("cam2/data/-5.png"));
  EXPECT_FALSE(TimestampFromImageName("cam2/data/.png"));
  EXPECT_FALSE(TimestampFromImageName("99999999999999999999.png"));
}

// image_importer keeps decimal-second names; their time must not be cut
// at the first '.' (1700000000 ns).
TEST(TimestampFromImageName, DecimalSecondsAsImageImporterReadsThem) {
  EXPECT_EQ(TimestampFromImageName("cam2/data/1700000000.25.png"),
            std::optional<int64_t>(1700000000250000000));
  EXPECT_EQ(TimestampFromImageName("1700000000.000000001.jpg"),
            std::optional<int64_t>(1700000000000000001));
  EXPECT_FALSE(TimestampFromImageName("cam2/data/17.00.00.png"));
}

TEST(SelectImages, DefaultIsTheLargestCamera) {
  const Reconstruction rec = TwoCameraTestModel();
  std::string what;
  EXPECT_EQ(SelectImages(rec, "", false, "m", &what).size(), 5u);
  EXPECT_EQ(what, "camera 1 (5 images)");
  EXPECT_EQ(SelectImages(rec, "", true, "m").size(), 8u);
  EXPECT_EQ(SelectImages(rec, "2", false, "m"),
            (std::vector<image_t>{1, 2, 3}));
  EXPECT_EQ(SelectImages(rec, "cam0/", false, "m"),
            (std::vector<image_t>{1, 2, 3}));
  EXPECT_EQ(SelectImages(rec, "cam2/", true, "m").size(), 5u);
}

TEST(SelectImages, ErrorsNameTheModelAndTheChoices) {
  Reconstruction rec = TwoCameraTestModel();
  try {
    SelectImages(rec, "7", false, "/m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/m: no images of camera 7"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("camera 2: 3"), std::string::npos);
  }
  EXPECT_THROW(SelectImages(rec, "cam1/", false, "/m"), Error);
  rec.images.at(4).camera_id = 2;  // 4 and 4 images: ambiguous.
  try {
    SelectImages(rec, "", false, "/m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tie"), std::string::npos);
  }
}

TEST(ResolveImageTimes, FileNamesDatabaseOrNone) {
  Reconstruction rec = TestModel();
  const std::vector<image_t> all = SelectImages(rec, "", true, "m");
  ImageTimes t = ResolveImageTimes(rec, all, "");
  EXPECT_EQ(t.source, TimeSource::kFileName);
  for (const image_t id : all)
    EXPECT_EQ(t.timestamp_ns.at(id), TestImageTime(id));

  // The database's times win over the names.
  const std::string db_path = CreateTestDir() + "/database.db";
  {
    Database db(db_path);
    WriteSyntheticDatabase(rec, TestSceneOptions(), &db);
    DatabaseSensor cam2;
    cam2.sensor_id = 2;
    cam2.name = "cam2";
    cam2.role = kRoleDocumentation;
    cam2.camera_id = 1;
    db.WriteSensor(cam2);
    std::vector<DatabaseImageTime> times;
    for (const image_t id : all) {
      if (id != 8) times.push_back({id, 2, 5000 + 10 * id});
    }
    db.WriteImageTimes(times);
  }
  try {
    ResolveImageTimes(rec, all, db_path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(db_path + ": no dcslam_image_times"),
              std::string::npos)
        << e.what();
  }
  const std::vector<image_t> first7(all.begin(), all.end() - 1);
  t = ResolveImageTimes(rec, first7, db_path);
  EXPECT_EQ(t.source, TimeSource::kDatabase);
  for (const image_t id : first7)
    EXPECT_EQ(t.timestamp_ns.at(id), 5000 + 10 * id);

  rec.images.at(2).name = "cam2/data/DOC_00002.png";
  EXPECT_EQ(ResolveImageTimes(rec, all, "").source, TimeSource::kNone);
  EXPECT_THROW(ResolveImageTimes(rec, all, db_path), Error);  // Name unknown.
}

// "0001.png" ... read as nanoseconds would be a 1 GHz camera: frame
// counters give no times, so TUM export asks for the database. A video
// imported without a creation time starts at "0.jpg", and its names are
// real nanoseconds.
TEST(ResolveImageTimes, FrameCountersAreNotTimes) {
  Reconstruction rec = TestModel();
  const std::vector<image_t> all = SelectImages(rec, "", true, "m");
  int counter = 0;
  for (const image_t id : all) {
    char name[32];
    std::snprintf(name, sizeof(name), "cam2/data/%04d.png", ++counter);
    rec.images.at(id).name = name;
  }
  EXPECT_EQ(ResolveImageTimes(rec, all, "").source, TimeSource::kNone);
  try {
    ImageTrajectory(rec, all, ResolveImageTimes(rec, all, ""), "m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame counters"), std::string::npos)
        << e.what();
  }
  counter = 0;
  for (const image_t id : all) {
    rec.images.at(id).name =
        "cam2/data/" + std::to_string(33366666LL * counter++) + ".jpg";
  }
  const ImageTimes t = ResolveImageTimes(rec, all, "");
  EXPECT_EQ(t.source, TimeSource::kFileName);
  EXPECT_EQ(t.timestamp_ns.at(all.back()),
            33366666LL * static_cast<int64_t>(all.size() - 1));
}

TEST(ImageTrajectory, SortedByTimeAndRoundTripsThroughTum) {
  const Reconstruction rec = TestModel();
  const std::vector<image_t> images = SelectImages(rec, "", false, "m");
  const std::vector<TimedPose> poses =
      ImageTrajectory(rec, images, ResolveImageTimes(rec, images, ""), "m");
  ASSERT_EQ(poses.size(), 8u);
  for (size_t k = 0; k < poses.size(); ++k) {
    const image_t id = static_cast<image_t>(8 - k);  // Reverse id order.
    EXPECT_EQ(poses[k].timestamp_ns, TestImageTime(id));
    EXPECT_LT((poses[k].world_from_cam.translation -
               rec.images.at(id).ProjectionCenter())
                  .norm(),
              1e-12);
  }
  const std::string path = CreateTestDir() + "/trajectory.txt";
  WriteFileAtomic(path, TumTrajectoryString(poses));
  const std::vector<TimedPose> read = ReadTumTrajectory(path);
  ASSERT_EQ(read.size(), poses.size());
  for (size_t k = 0; k < read.size(); ++k) {
    EXPECT_EQ(read[k].timestamp_ns, poses[k].timestamp_ns);
    EXPECT_LT((read[k].world_from_cam.translation -
               poses[k].world_from_cam.translation)
                  .norm(),
              1e-9);
    EXPECT_LT(read[k].world_from_cam.rotation.angularDistance(
                  poses[k].world_from_cam.rotation),
              1e-9);
  }
}

TEST(ImageTrajectory, NoTimesOrSharedTimesAreErrors) {
  Reconstruction rec = TestModel();
  const std::vector<image_t> images = SelectImages(rec, "", false, "/m");
  EXPECT_THROW(ImageTrajectory(rec, images, ImageTimes(), "/m"), Error);
  ImageTimes same = ResolveImageTimes(rec, images, "");
  same.timestamp_ns[3] = same.timestamp_ns[4];
  try {
    ImageTrajectory(rec, images, same, "/m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("share timestamp"), std::string::npos);
  }
}

TEST(TrajectoryCsv, HeaderAndExactValues) {
  TimedPose p;
  p.timestamp_ns = 1700000000000000001;
  p.world_from_cam = Rigid3d(Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5),
                             Eigen::Vector3d(500000.125, 5400000.1, -0.3));
  const std::vector<std::string> lines = Lines(TrajectoryCsvString({p}));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "timestamp_ns,tx,ty,tz,qw,qx,qy,qz");
  EXPECT_EQ(lines[1],
            "1700000000000000001,500000.125,5400000.1,-0.3,0.5,0.5,-0.5,0.5");
}

TEST(PoseTable, OneRowPerImageByTime) {
  const Reconstruction rec = TwoCameraTestModel();
  const std::vector<image_t> images = SelectImages(rec, "", true, "m");
  const std::vector<std::string> lines =
      Lines(PoseTableString(rec, images, ResolveImageTimes(rec, images, "")));
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[0],
            "name,timestamp_ns,time_utc,x,y,z,qw,qx,qy,qz,omega_deg,phi_deg,"
            "kappa_deg,num_points3D");
  // First row: the earliest image, id 8.
  const Image& image = rec.images.at(8);
  const std::vector<std::string> f = Split(lines[1], ',');
  ASSERT_EQ(f.size(), 14u);
  EXPECT_EQ(f[0], image.name);
  EXPECT_EQ(f[1], std::to_string(TestImageTime(8)));
  EXPECT_EQ(f[2], FormatIso8601Ns(TestImageTime(8)));
  double v = 0;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(ParseDouble(f[3 + k], &v));
    EXPECT_NEAR(v, image.ProjectionCenter()[k], 5e-7);
  }
  const Eigen::Quaterniond q = image.cam_from_world.Inverse().rotation;
  const Eigen::Vector4d wxyz(q.w(), q.x(), q.y(), q.z());
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(ParseDouble(f[6 + k], &v));
    EXPECT_NEAR(v, wxyz[k], 5e-13);
  }
  const OmegaPhiKappa a = OmegaPhiKappaFromWorldFromCam(q.toRotationMatrix());
  ASSERT_TRUE(ParseDouble(f[12], &v));
  EXPECT_NEAR(v, a.kappa_deg, 5e-10);
  // Image 8 flies back along -x with its image top towards -y; image 1
  // (the last row) flies along +x, top towards +y.
  EXPECT_NEAR(std::abs(v), 180.0, 1e-6);
  ASSERT_TRUE(ParseDouble(Split(lines[8], ',')[12], &v));
  EXPECT_NEAR(v, 0.0, 1e-6);
  EXPECT_EQ(f[13], std::to_string(image.NumPoints3D()));
  EXPECT_GT(image.NumPoints3D(), 0u);
  // The synthetic camera looks straight down: omega = phi = 0.
  for (const int k : {10, 11}) {
    ASSERT_TRUE(ParseDouble(f[k], &v));
    EXPECT_NEAR(v, 0.0, 1e-6) << f[k];
  }
}

TEST(PoseTable, WithoutTimesSortsByNameAndLeavesTimesEmpty) {
  Reconstruction rec = TestModel();
  for (auto& [id, image] : rec.images) {
    image.name = "doc,\"" + std::to_string(10 - id) + "\".jpg";
  }
  const std::vector<image_t> images = SelectImages(rec, "", true, "m");
  const ImageTimes none = ResolveImageTimes(rec, images, "");
  ASSERT_EQ(none.source, TimeSource::kNone);
  const std::vector<std::string> lines =
      Lines(PoseTableString(rec, images, none));
  ASSERT_EQ(lines.size(), 9u);
  EXPECT_EQ(lines[1].substr(0, 17), "\"doc,\"\"2\"\".jpg\",,");
}

}  // namespace
}  // namespace dcslam
