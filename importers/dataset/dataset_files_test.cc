#include "importers/dataset/dataset_files.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

void ExpectErrorContaining(const std::function<void()>& fn,
                           const std::string& needle) {
  try {
    fn();
    FAIL() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
        << e.what();
  }
}

TEST(DataCsv, RoundTripAndValidation) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "data.csv");
  WriteDataCsv(
      path, {{1700000000000000000, "a.png"}, {1700000000016666667, "b.png"}});
  const auto entries = ReadDataCsv(path);
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[1].timestamp_ns, 1700000000016666667);
  EXPECT_EQ(entries[1].filename, "b.png");

  WriteFileAtomic(path, "#timestamp [ns],filename\n10,a.png\n10,b.png\n");
  ExpectErrorContaining([&] { ReadDataCsv(path); }, ":3: duplicate timestamp");
  WriteFileAtomic(path, "#timestamp [ns],filename\n10,a.png\n5,b.png\n");
  ExpectErrorContaining([&] { ReadDataCsv(path); },
                        ":3: timestamp 5 is earlier");
  WriteFileAtomic(path, "#timestamp [ns],filename\n10,a.png,extra\n");
  ExpectErrorContaining([&] { ReadDataCsv(path); }, ":2: expected");
  WriteFileAtomic(path, "#timestamp [ns],filename\n1.5,a.png\n");
  ExpectErrorContaining([&] { ReadDataCsv(path); }, ":2: bad timestamp");
  WriteFileAtomic(path, "#timestamp [ns],filename\n1,a.png\n2,a.png\n");
  ExpectErrorContaining([&] { ReadDataCsv(path); }, "listed twice");
}

TEST(GcpCsv, RoundTripAndValidation) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "gcp.csv");
  WriteGcpCsv(path, {{0, Eigen::Vector3d(1.5, -2.25, 0.125), 0.003},
                     {7, Eigen::Vector3d(3, 4, 0), 0.02}});
  const auto gcps = ReadGcpCsv(path);
  ASSERT_EQ(gcps.size(), 2u);
  EXPECT_EQ(gcps[1].tag_id, 7);
  EXPECT_EQ(gcps[0].xyz, Eigen::Vector3d(1.5, -2.25, 0.125));
  EXPECT_EQ(gcps[0].sigma, 0.003);
  WriteFileAtomic(path, "id,x,y,z\n0,1,2,3\n");
  ExpectErrorContaining([&] { ReadGcpCsv(path); }, "expected the header");
  WriteFileAtomic(path, "tag_id,x,y,z,sigma\n0,1,2,nope,0.1\n");
  ExpectErrorContaining([&] { ReadGcpCsv(path); }, ":2: bad coordinate 'nope'");
  WriteFileAtomic(path, "");
  ExpectErrorContaining([&] { ReadGcpCsv(path); }, "empty file");
}

TEST(TumTrajectory, RoundTripIsExactInTime) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "traj.txt");
  std::vector<TimedPose> poses;
  for (int i = 0; i < 5; ++i) {
    TimedPose p;
    p.timestamp_ns = 1700000000000000001 + i * 16666667;
    p.world_from_cam = Rigid3d(ExpSO3<double>(Eigen::Vector3d(0.1 * i, 0, 0.2)),
                               Eigen::Vector3d(i, 2 * i, 0.5));
    poses.push_back(p);
  }
  WriteTumTrajectory(path, poses);
  const auto back = ReadTumTrajectory(path);
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(back[i].timestamp_ns, poses[i].timestamp_ns);
    EXPECT_LT(
        (back[i].world_from_cam.ToMatrix() - poses[i].world_from_cam.ToMatrix())
            .norm(),
        1e-10);
  }
  WriteFileAtomic(path, "1.0 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  ExpectErrorContaining([&] { ReadTumTrajectory(path); }, ":2: timestamps");
  WriteFileAtomic(path, "1.0 0 0 0 0 0 0 2\n");
  ExpectErrorContaining([&] { ReadTumTrajectory(path); }, "unit length");
}

}  // namespace
}  // namespace dcslam
