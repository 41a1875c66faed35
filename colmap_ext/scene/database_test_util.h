// Shared helpers of the database tests.
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/util/check.h"

namespace dcslam {
namespace test {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    std::string pattern =
        (fs::temp_directory_path() / "dcslam_db_test_XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string File(const std::string& name) const {
    return (fs::path(path_) / name).string();
  }

 private:
  std::string path_;
};

// Direct SQLite access, to inspect what actually lands in the file.
class RawDb {
 public:
  explicit RawDb(const std::string& path) {
    EXPECT_EQ(sqlite3_open(path.c_str(), &db_), SQLITE_OK);
  }
  ~RawDb() { sqlite3_close(db_); }
  // Rows of the result, columns joined by '|', NULL as "NULL".
  std::vector<std::string> Query(const std::string& sql) const {
    sqlite3_stmt* stmt = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(db_);
    std::vector<std::string> rows;
    while (stmt != nullptr && sqlite3_step(stmt) == SQLITE_ROW) {
      std::string row;
      for (int i = 0; i < sqlite3_column_count(stmt); ++i) {
        const unsigned char* text = sqlite3_column_text(stmt, i);
        row += (i ? "|" : "") +
               (text ? std::string(reinterpret_cast<const char*>(text))
                     : std::string("NULL"));
      }
      rows.push_back(row);
    }
    sqlite3_finalize(stmt);
    return rows;
  }
  std::string One(const std::string& sql) const {
    const auto rows = Query(sql);
    return rows.empty() ? "<none>" : rows[0];
  }
  void Exec(const std::string& sql) {
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, nullptr),
              SQLITE_OK)
        << sqlite3_errmsg(db_);
  }

 private:
  sqlite3* db_ = nullptr;
};

inline bool HaveColmap() {
  return std::system("command -v colmap > /dev/null 2>&1") == 0;
}

inline int RunColmap(const std::string& args, const std::string& log) {
  const std::string command = "colmap " + args + " > '" + log + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline std::string ReadFileBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  std::stringstream buffer;
  buffer << file.rdbuf();
  return buffer.str();
}

template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const Error& error) {
    return error.what();
  }
  return "<no error>";
}

inline Camera MakeCamera(double f) {
  Camera camera;
  camera.model_id = CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {f, f + 1, 320.5, 240.25};
  camera.has_prior_focal_length = true;
  return camera;
}

inline DatabaseImage MakeImage(const std::string& name, camera_t camera_id) {
  DatabaseImage image;
  image.name = name;
  image.camera_id = camera_id;
  return image;
}

inline FeatureKeypointsBlob RandomKeypoints(int rows, int cols) {
  return FeatureKeypointsBlob::Random(rows, cols) * 300.0f;
}

inline FeatureDescriptorsBlob RandomDescriptors(int rows, int cols) {
  FeatureDescriptorsBlob d(rows, cols);
  for (int i = 0; i < d.size(); ++i) d.data()[i] = (i * 37 + 11) % 256;
  return d;
}

inline FeatureMatchesBlob MakeMatches(int n) {
  FeatureMatchesBlob m(n, 2);
  for (int i = 0; i < n; ++i) m.row(i) << i, 3 * i + 1;
  return m;
}

inline std::string HexOfDouble(
    double value) {  // Little-endian bytes, as SQLite.
  unsigned char bytes[sizeof(double)];
  std::memcpy(bytes, &value, sizeof(value));
  std::string hex;
  for (unsigned char byte : bytes) {
    hex += "0123456789ABCDEF"[byte >> 4];
    hex += "0123456789ABCDEF"[byte & 15];
  }
  return hex;
}

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

// A consistent calibrated geometry for cam2_from_cam1 = (R, t).
inline TwoViewGeometry MakeGeometry() {
  const Eigen::Quaterniond q = Eigen::Quaterniond(
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  const Eigen::Vector3d t(0.5, -0.2, 0.1);
  Eigen::Matrix3d K;
  K << 500, 0, 320, 0, 510, 240, 0, 0, 1;
  TwoViewGeometry g;
  g.config = TwoViewGeometry::kCalibrated;
  g.matches = MakeMatches(20);
  g.E = Skew(t) * q.toRotationMatrix();
  g.F = K.inverse().transpose() * g.E * K.inverse();
  g.H =
      K *
      (q.toRotationMatrix() - t * Eigen::Vector3d(0, 0, 1).transpose() / 4.0) *
      K.inverse();
  g.qvec = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  g.tvec = t;
  return g;
}

inline void ExpectSameGeometry(const TwoViewGeometry& a,
                               const TwoViewGeometry& b, double tol) {
  EXPECT_EQ(a.config, b.config);
  EXPECT_EQ(a.matches, b.matches);
  EXPECT_TRUE(a.F.isApprox(b.F, tol)) << a.F << "\n" << b.F;
  EXPECT_TRUE(a.E.isApprox(b.E, tol));
  EXPECT_TRUE(a.H.isApprox(b.H, tol));
  EXPECT_LT((a.qvec - b.qvec).norm(), tol);
  EXPECT_LT((a.tvec - b.tvec).norm(), tol);
}

// Three images with sensors, times, fragments and tracks.
inline void WriteDcslamSample(Database* db) {
  const camera_t camera_id = db->WriteCamera(MakeCamera(500));
  for (int i = 0; i < 3; ++i) {
    db->WriteImage(MakeImage("img" + std::to_string(i), camera_id));
  }
  DatabaseSensor cam0;
  cam0.sensor_id = 0;
  cam0.name = "cam0";
  cam0.role = kRoleLocalizationLeft;
  cam0.camera_id = camera_id;
  cam0.qvec = Eigen::Vector4d(1, 0, 0, 0);
  cam0.tvec = Eigen::Vector3d::Zero();
  db->WriteSensor(cam0);
  DatabaseSensor cam2;
  cam2.sensor_id = 2;
  cam2.name = "cam2";
  cam2.role = kRoleDocumentation;
  cam2.time_offset_ns = -1234567890123;
  db->WriteSensor(cam2);
  db->WriteImageTimes({{1, 0, 1000}, {2, 2, 500}, {3, 0, 2000}});
  db->WriteFragments({{1, 0, true}, {2, 0, false}, {3, 1, true}});
  db->WriteLandmarkTracks({{7, 1, 0}, {7, 2, 5}, {8, 1, 1}});
}

}  // namespace test
}  // namespace dcslam
