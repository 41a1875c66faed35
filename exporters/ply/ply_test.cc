#include "exporters/ply/ply.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

template <typename T>
void Put(T value, std::string* out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

// UTM-sized coordinates whose millimetres (and beyond) must survive.
PlyPointCloud MakeCloud() {
  PlyPointCloud cloud;
  cloud.points = {{500000.123456789, 5400000.987654321, 312.0001},
                  {-1.0 / 3.0, 1e-300, -0.0},
                  {499999.0000001, 5399999.9999999, 1e6 + 0.001}};
  cloud.colors = {PlyColor(255, 0, 7), PlyColor(1, 2, 3),
                  PlyColor(0, 128, 255)};
  cloud.normals = {{0, 0, 1}, {0.6, 0.8, 0}, {0.1, 0.2, 0.9747}};
  return cloud;
}

PlyMesh MakeMesh() {
  PlyMesh mesh;
  mesh.vertices = {{500000.5, 5400000.25, 10},
                   {500001.125, 5400000.25, 10},
                   {500000.5, 5400001.0625, 11},
                   {500001.125, 5400001.0625, 12.001}};
  mesh.faces = {{0, 1, 2}, {1, 3, 2}};
  mesh.vertex_colors = {PlyColor(10, 20, 30), PlyColor(40, 50, 60),
                        PlyColor(70, 80, 90), PlyColor(100, 110, 120)};
  return mesh;
}

void ExpectCloudsEqual(const PlyPointCloud& expected,
                       const PlyPointCloud& actual) {
  ASSERT_EQ(actual.points.size(), expected.points.size());
  ASSERT_EQ(actual.colors.size(), expected.colors.size());
  ASSERT_EQ(actual.normals.size(), expected.normals.size());
  for (size_t i = 0; i < expected.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(actual.points[i][k], expected.points[i][k]) << i << "," << k;
      EXPECT_EQ(actual.colors[i][k], expected.colors[i][k]) << i << "," << k;
      // Normals are stored as float: exactly the float-rounded value.
      EXPECT_EQ(
          actual.normals[i][k],
          static_cast<double>(static_cast<float>(expected.normals[i][k])));
    }
  }
}

TEST(Ply, PointCloudRoundTripIsExactInBinaryAndAscii) {
  const std::string dir = CreateTestDir();
  const PlyPointCloud cloud = MakeCloud();
  for (const bool binary : {true, false}) {
    const std::string path = JoinPaths(dir, binary ? "b.ply" : "a.ply");
    WritePlyPointCloud(path, cloud, binary);
    ExpectCloudsEqual(cloud, ReadPlyPointCloud(path));
    EXPECT_FALSE(ExistsFile(path + ".tmp"));
  }
  // The binary file is the header plus 3 x (3 doubles + 3 floats + 3 bytes).
  const std::string text = ReadTextFile(JoinPaths(dir, "b.ply"));
  EXPECT_EQ(text.size() - text.find("end_header\n") - 11, 3u * (24 + 12 + 3));
}

TEST(Ply, PointCloudWithoutColorsOrNormals) {
  const std::string dir = CreateTestDir();
  PlyPointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  WritePlyPointCloud(JoinPaths(dir, "p.ply"), cloud);
  const PlyPointCloud back = ReadPlyPointCloud(JoinPaths(dir, "p.ply"));
  ASSERT_EQ(back.points.size(), 2u);
  EXPECT_EQ(back.points[1], Eigen::Vector3d(4, 5, 6));
  EXPECT_TRUE(back.colors.empty());
  EXPECT_TRUE(back.normals.empty());
}

TEST(Ply, MeshRoundTripInBinaryAndAscii) {
  const std::string dir = CreateTestDir();
  const PlyMesh mesh = MakeMesh();
  for (const bool binary : {true, false}) {
    const std::string path = JoinPaths(dir, binary ? "b.ply" : "a.ply");
    WritePlyMesh(path, mesh, binary);
    const PlyMesh back = ReadPlyMesh(path);
    ASSERT_EQ(back.vertices.size(), 4u);
    ASSERT_EQ(back.faces.size(), 2u);
    ASSERT_EQ(back.vertex_colors.size(), 4u);
    for (size_t i = 0; i < 4; ++i) {
      EXPECT_EQ(back.vertices[i], mesh.vertices[i]);
      EXPECT_EQ(back.vertex_colors[i], mesh.vertex_colors[i]);
    }
    EXPECT_EQ(back.faces[0], Eigen::Vector3i(0, 1, 2));
    EXPECT_EQ(back.faces[1], Eigen::Vector3i(1, 3, 2));
    // A mesh file also reads as a point cloud (faces ignored).
    EXPECT_EQ(ReadPlyPointCloud(path).points.size(), 4u);
  }
}

TEST(Ply, HeaderTextIsExact) {
  const std::string dir = CreateTestDir();
  WritePlyPointCloud(JoinPaths(dir, "cloud.ply"), MakeCloud());
  const std::string cloud_header =
      "ply\n"
      "format binary_little_endian 1.0\n"
      "comment Written by DC-SLAM\n"
      "element vertex 3\n"
      "property double x\nproperty double y\nproperty double z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      "end_header\n";
  EXPECT_EQ(
      ReadTextFile(JoinPaths(dir, "cloud.ply")).substr(0, cloud_header.size()),
      cloud_header);
  PlyMesh mesh = MakeMesh();
  mesh.vertex_colors.clear();
  WritePlyMesh(JoinPaths(dir, "mesh.ply"), mesh, /*binary=*/false);
  EXPECT_EQ(ReadTextFile(JoinPaths(dir, "mesh.ply")),
            "ply\n"
            "format ascii 1.0\n"
            "comment Written by DC-SLAM\n"
            "element vertex 4\n"
            "property double x\nproperty double y\nproperty double z\n"
            "element face 2\n"
            "property list uchar int vertex_indices\n"
            "end_header\n"
            "500000.5 5400000.25 10\n"
            "500001.125 5400000.25 10\n"
            "500000.5 5400001.0625 11\n"
            "500001.125 5400001.0625 12.001\n"
            "3 0 1 2\n"
            "3 1 3 2\n");
}

TEST(Ply, ReadsHandWrittenAsciiWithFloatsAndUnknownParts) {
  const std::string path = JoinPaths(CreateTestDir(), "hand.ply");
  WriteFileAtomic(path,
                  "ply\r\n"
                  "format ascii 1.0\r\n"
                  "comment made by hand\r\n"
                  "obj_info nothing\r\n"
                  "element camera 1\r\n"
                  "property float focal\r\n"
                  "property list uchar float distortion\r\n"
                  "element vertex 4\r\n"
                  "property float confidence\r\n"
                  "property float x\r\nproperty float y\r\n"
                  "property float z\r\n"
                  "property uchar red\r\nproperty uchar green\r\n"
                  "property uchar blue\r\n"
                  "property list uchar int neighbours\r\n"
                  "element face 1\r\n"
                  "property int flags\r\n"
                  "property list uchar uint vertex_index\r\n"
                  "end_header\r\n"
                  "500 3 0.1 0.2 0.3\r\n"
                  "0.9 1.5 -2.25 +3 255 0 10 2 1 2\r\n"
                  "0.8 0 0 0 1 2 3 0\r\n"
                  "0.7 1 0 0 4 5 6 1 3\r\n"
                  "0.6 1 1 0 7 8 9 0\r\n"
                  "7 4 0 1 3 2\r\n");
  const PlyMesh mesh = ReadPlyMesh(path);
  ASSERT_EQ(mesh.vertices.size(), 4u);
  EXPECT_EQ(mesh.vertices[0], Eigen::Vector3d(1.5, -2.25, 3));
  EXPECT_EQ(mesh.vertices[3], Eigen::Vector3d(1, 1, 0));
  ASSERT_EQ(mesh.vertex_colors.size(), 4u);
  EXPECT_EQ(mesh.vertex_colors[0], PlyColor(255, 0, 10));
  EXPECT_EQ(mesh.vertex_colors[2], PlyColor(4, 5, 6));
  // The quad becomes a triangle fan.
  ASSERT_EQ(mesh.faces.size(), 2u);
  EXPECT_EQ(mesh.faces[0], Eigen::Vector3i(0, 1, 3));
  EXPECT_EQ(mesh.faces[1], Eigen::Vector3i(0, 3, 2));
}

TEST(Ply, ReadsBinaryWithFloatVerticesAndSkippedLists) {
  std::string data =
      "ply\nformat binary_little_endian 1.0\n"
      "element vertex 2\n"
      "property float x\nproperty float y\nproperty list ushort float w\n"
      "property float z\nproperty float nx\nproperty float ny\n"
      "property float nz\nproperty short extra\n"
      "element face 1\nproperty list int int vertex_indices\n"
      "element extra 1000000000000\n"
      "end_header\n";
  for (int i = 0; i < 2; ++i) {
    Put<float>(0.5f + i, &data);
    Put<float>(-1.25f, &data);
    Put<uint16_t>(i + 1, &data);  // list of i+1 floats to skip
    for (int k = 0; k <= i; ++k) Put<float>(99.0f, &data);
    Put<float>(1e6f, &data);
    Put<float>(0, &data);
    Put<float>(1, &data);
    Put<float>(0, &data);
    Put<int16_t>(-5, &data);
  }
  Put<int32_t>(3, &data);
  for (int32_t index : {1, 0, 1}) Put(index, &data);
  const std::string path = JoinPaths(CreateTestDir(), "bin.ply");
  WriteFileAtomic(path, data);
  const PlyPointCloud cloud = ReadPlyPointCloud(path);
  ASSERT_EQ(cloud.points.size(), 2u);
  EXPECT_EQ(cloud.points[1], Eigen::Vector3d(1.5, -1.25, 1e6));
  ASSERT_EQ(cloud.normals.size(), 2u);
  EXPECT_EQ(cloud.normals[0], Eigen::Vector3d(0, 1, 0));
  EXPECT_TRUE(cloud.colors.empty());
  const PlyMesh mesh = ReadPlyMesh(path);
  ASSERT_EQ(mesh.faces.size(), 1u);
  EXPECT_EQ(mesh.faces[0], Eigen::Vector3i(1, 0, 1));
}

// Expects ReadPlyMesh to throw an Error naming the file and `problem`.
void ExpectReadError(const std::string& path, const std::string& contents,
                     const std::string& problem) {
  WriteFileAtomic(path, contents);
  try {
    ReadPlyMesh(path);
    ADD_FAILURE() << "no error for " << problem;
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  }
}

TEST(Ply, MalformedFilesGiveClearErrors) {
  const std::string path = JoinPaths(CreateTestDir(), "bad.ply");
  const std::string xyz =
      "element vertex 2\nproperty double x\nproperty double y\n"
      "property double z\n";
  ExpectReadError(path, "", "missing 'ply' magic");
  ExpectReadError(path, "plyx\nformat ascii 1.0\nend_header\n", "magic");
  ExpectReadError(path, "ply\nformat binary_middle_endian 1.0\nend_header\n",
                  "unknown format");
  ExpectReadError(path, "ply\nformat binary_big_endian 1.0\nend_header\n",
                  "not supported");
  ExpectReadError(path, "ply\nformat ascii 1.0\n" + xyz, "no end_header");
  ExpectReadError(path, "ply\n" + xyz + "end_header\n", "before the format");
  ExpectReadError(path,
                  "ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float128 x\nend_header\n1\n",
                  "known type");
  ExpectReadError(path,
                  "ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float x\nproperty float y\nend_header\n1 2\n",
                  "only some of x/y/z");
  ExpectReadError(path,
                  "ply\nformat ascii 1.0\nelement vertex 1\n"
                  "property float u\nend_header\n1\n",
                  "no x/y/z");
  ExpectReadError(path,
                  "ply\nformat ascii 1.0\nelement face 0\n"
                  "property list uchar int vertex_indices\nend_header\n",
                  "no vertex element");
  ExpectReadError(
      path, "ply\nformat ascii 1.0\n" + xyz + "end_header\n1 2 3\n4 5 six\n",
      "bad number 'six'");
  ExpectReadError(path,
                  "ply\nformat ascii 1.0\n" + xyz + "end_header\n1 2 3\n4 5\n",
                  "truncated");
  ExpectReadError(path,
                  "ply\nformat binary_little_endian 1.0\n"
                  "element vertex 999999999999\nproperty double x\n"
                  "property double y\nproperty double z\nend_header\n" +
                      std::string(48, '\0'),
                  "claims 999999999999 items");
  const std::string faces =
      "element face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n1 2 3\n4 5 6\n";
  ExpectReadError(path, "ply\nformat ascii 1.0\n" + xyz + faces + "3 0 1 7\n",
                  "index 7 out of range");
  ExpectReadError(path, "ply\nformat ascii 1.0\n" + xyz + faces + "3 0 -1 1\n",
                  "bad vertex index -1");
  ExpectReadError(path, "ply\nformat ascii 1.0\n" + xyz + faces + "2 0 1\n",
                  "face has 2 vertices");
  ExpectReadError(path, "ply\nformat ascii 1.0\n" + xyz + faces + "200 0 1\n",
                  "bad list length 200");
  EXPECT_THROW(ReadPlyMesh(path + ".missing"), Error);
}

TEST(Ply, TruncatedBinaryAlwaysThrows) {
  const std::string dir = CreateTestDir();
  const std::string good = JoinPaths(dir, "good.ply");
  WritePlyMesh(good, MakeMesh());
  const std::string data = ReadTextFile(good);
  const std::string cut = JoinPaths(dir, "cut.ply");
  for (size_t size = 0; size < data.size(); ++size) {
    WriteFileAtomic(cut, data.substr(0, size));
    EXPECT_THROW(ReadPlyMesh(cut), Error) << "size " << size;
  }
  EXPECT_EQ(ReadPlyMesh(good).faces.size(), 2u);
}

// Random byte corruption must give a mesh or a dcslam::Error, nothing else
// (no crash, no bad_alloc, no out-of-range face indices).
TEST(Ply, CorruptBytesNeverCrash) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "c.ply");
  std::mt19937 rng(42);
  for (const bool binary : {true, false}) {
    WritePlyMesh(path, MakeMesh(), binary);
    const std::string data = ReadTextFile(path);
    for (int trial = 0; trial < 500; ++trial) {
      std::string corrupt = data;
      for (int k = 0; k < 3; ++k) {
        corrupt[rng() % corrupt.size()] = static_cast<char>(rng() % 256);
      }
      WriteFileAtomic(path, corrupt);
      try {
        const PlyMesh mesh = ReadPlyMesh(path);
        for (const Eigen::Vector3i& face : mesh.faces) {
          EXPECT_TRUE(face.minCoeff() >= 0 &&
                      face.maxCoeff() < static_cast<int>(mesh.vertices.size()));
        }
      } catch (const Error&) {
      }
    }
  }
}

TEST(Ply, WriterRejectsInconsistentInput) {
  const std::string dir = CreateTestDir();
  const std::string path = JoinPaths(dir, "out.ply");
  PlyPointCloud cloud = MakeCloud();
  cloud.colors.pop_back();
  EXPECT_THROW(WritePlyPointCloud(path, cloud), Error);
  cloud = MakeCloud();
  cloud.normals.push_back({0, 0, 1});
  EXPECT_THROW(WritePlyPointCloud(path, cloud), Error);
  cloud = MakeCloud();
  cloud.normals[1].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(WritePlyPointCloud(path, cloud), Error);
  PlyMesh mesh = MakeMesh();
  mesh.faces.push_back({0, 1, 4});
  try {
    WritePlyMesh(path, mesh);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("index 4 out of range"),
              std::string::npos)
        << e.what();
  }
  mesh.faces.back() = {-1, 0, 1};
  EXPECT_THROW(WritePlyMesh(path, mesh), Error);
  EXPECT_FALSE(ExistsFile(path));
  EXPECT_FALSE(ExistsFile(path + ".tmp"));
}

// COLMAP 3.8 reads PLY point clouds in poisson_mesher (with normals) and
// writes a PLY mesh, which we read back.
TEST(Ply, ColmapPoissonMesherReadsOurPointCloud) {
  if (!HasColmap()) GTEST_SKIP() << "colmap is not on PATH";
  const std::string dir = CreateTestDir();
  const Eigen::Vector3d center(500000, 5400000, 300);
  const double radius = 2.0;
  PlyPointCloud cloud;
  for (int i = 0; i < 2000; ++i) {  // Fibonacci sphere
    const double z = 1 - (i + 0.5) / 1000.0;
    const double phi = i * 2.399963229728653;
    const Eigen::Vector3d n(std::sqrt(1 - z * z) * std::cos(phi),
                            std::sqrt(1 - z * z) * std::sin(phi), z);
    cloud.points.push_back(center + radius * n);
    cloud.normals.push_back(n);
    cloud.colors.push_back(PlyColor(200, 100, 50));
  }
  const std::string in = JoinPaths(dir, "cloud.ply");
  const std::string out = JoinPaths(dir, "mesh.ply");
  WritePlyPointCloud(in, cloud);
  std::string log;
  ASSERT_EQ(RunShell("colmap poisson_mesher --input_path " + in +
                         " --output_path " + out +
                         " --PoissonMeshing.depth 6 --PoissonMeshing.trim 0"
                         " --PoissonMeshing.num_threads 1",
                     &log),
            0)
      << log;
  const PlyMesh mesh = ReadPlyMesh(out);
  ASSERT_GT(mesh.vertices.size(), 100u);
  ASSERT_GT(mesh.faces.size(), 100u);
  double mean_radius = 0;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    mean_radius += (v - center).norm() / mesh.vertices.size();
  }
  EXPECT_NEAR(mean_radius, radius, 0.1 * radius);
}

}  // namespace
}  // namespace dcslam
