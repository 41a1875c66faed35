// COLMAP's SQLite feature database in the exact COLMAP 3.8 schema (so the
// Debian colmap 3.8 binary reads and writes it), plus DC-SLAM's own data in
// extra dcslam_* tables that COLMAP ignores.
//
// Conventions follow COLMAP 3.8: blobs are little-endian row-major, matches
// are stored with the smaller image id first, F/E/H and qvec/tvec describe
// image 2 relative to image 1 (cam2_from_cam1), and "unset" geometry is zero.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "colmap_ext/sensor/camera.h"
#include "colmap_ext/util/types.h"

struct sqlite3;
struct sqlite3_stmt;

namespace dcslam {

// Keypoints: 2 (x, y), 4 (x, y, scale, orientation) or 6 (x, y, a11, a12,
// a21, a22) columns. COLMAP writes 6; any of the three is read by COLMAP.
using FeatureKeypointsBlob =
    Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Descriptors: one row per keypoint, any byte width (ORB 32, SIFT 128).
using FeatureDescriptorsBlob =
    Eigen::Matrix<uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
// Matches: (point2D_idx in image 1, point2D_idx in image 2) per row.
using FeatureMatchesBlob =
    Eigen::Matrix<point2D_t, Eigen::Dynamic, 2, Eigen::RowMajor>;

// A row of the images table. NaN prior components are stored as NULL.
struct DatabaseImage {
  image_t image_id = kInvalidImageId;
  std::string name;  // Relative to the image folder; unique.
  camera_t camera_id = kInvalidCameraId;
  // Prior cam_from_world (w, x, y, z) and translation; 3.8's spatial_matcher
  // reads prior_tvec.
  Eigen::Vector4d prior_qvec =
      Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d prior_tvec =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
};

// A row of two_view_geometries, oriented as requested by the caller.
struct TwoViewGeometry {
  // Values of COLMAP's TwoViewGeometry::ConfigurationType.
  enum ConfigurationType : int {
    kUndefined = 0,
    kDegenerate = 1,
    kCalibrated = 2,
    kUncalibrated = 3,
    kPlanar = 4,
    kPanoramic = 5,
    kPlanarOrPanoramic = 6,
    kWatermark = 7,
    kMultiple = 8,
  };

  int config = kUndefined;
  FeatureMatchesBlob matches;  // Inlier matches.
  // Zero means "not estimated", as in COLMAP 3.8.
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector4d qvec = Eigen::Vector4d::Zero();  // cam2_from_cam1 (w,x,y,z)
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();

  // The geometry of the swapped pair, computed as COLMAP 3.8's
  // TwoViewGeometry::Invert does. One deliberate difference: a zero
  // (unset) H stays zero instead of becoming NaN.
  TwoViewGeometry Inverse() const;
};

// ---------------------------------------------------------------------------
// DC-SLAM tables.

using sensor_t = uint32_t;

inline constexpr char kRoleLocalizationLeft[] = "localization_left";
inline constexpr char kRoleLocalizationRight[] = "localization_right";
inline constexpr char kRoleDocumentation[] = "documentation";

// One physical camera of the rig (dcslam_sensors).
struct DatabaseSensor {
  sensor_t sensor_id = 0;
  std::string name;                       // "cam0", "cam1", "cam2"; unique.
  std::string role;                       // kRole*.
  camera_t camera_id = kInvalidCameraId;  // kInvalidCameraId = NULL.
  // sensor_from_body with body = cam0. Any NaN stores NULL (unknown); NULL
  // reads back as all NaN.
  Eigen::Vector4d qvec =
      Eigen::Vector4d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d tvec =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  // Added to this sensor's timestamps gives localization time.
  int64_t time_offset_ns = 0;
};

// An image's timestamp on its own sensor's clock (dcslam_image_times).
struct DatabaseImageTime {
  image_t image_id = kInvalidImageId;
  sensor_t sensor_id = 0;
  int64_t timestamp_ns = 0;
};

enum class TrackingStatus : int {
  kTracked = 0,
  kLost = 1,
  kRelocalized = 2,
  kInterpolated = 3,
};

// One pose of a named trajectory (dcslam_trajectories).
struct DatabaseTrajectoryPose {
  int64_t timestamp_ns = 0;
  Eigen::Vector4d qvec = Eigen::Vector4d(1, 0, 0, 0);  // world_from_cam
  Eigen::Vector3d tvec = Eigen::Vector3d::Zero();
  int64_t submap_id = 0;
  TrackingStatus status = TrackingStatus::kTracked;
};

// Fragment membership of an image (dcslam_fragments).
struct DatabaseFragment {
  image_t image_id = kInvalidImageId;
  int64_t fragment_id = 0;
  bool is_keyframe = false;
};

// One observation of a SLAM landmark (dcslam_landmark_tracks).
struct DatabaseTrackElement {
  uint64_t landmark_id = 0;
  image_t image_id = kInvalidImageId;
  point2D_t point2D_idx = kInvalidPoint2DIdx;
};

// ---------------------------------------------------------------------------

enum class OpenMode {
  kReadWrite,  // Creates the file if missing; adds missing dcslam_* tables.
  kReadOnly,   // The file must exist; nothing is ever written.
};

namespace internal {
class Statement;
}  // namespace internal

// RAII connection. Every failure throws dcslam::Error with the message
// "<path>: <problem> (<operation>)". Not thread-safe: one object per thread.
// Reads of a missing camera/image throw; missing features, matches and
// geometries read as empty, like COLMAP.
class Database {
 public:
  static constexpr int kColmapUserVersion = 3800;
  static constexpr int kDcslamSchemaVersion = 1;

  // Opens `path`. An existing file must be a COLMAP database; a non-SQLite
  // or foreign-schema file is rejected without being modified.
  explicit Database(const std::string& path,
                    OpenMode mode = OpenMode::kReadWrite);
  static Database Open(const std::string& path, OpenMode mode) {
    return Database(path, mode);
  }
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;

  const std::string& path() const { return path_; }
  bool read_only() const { return read_only_; }
  void Close();

  // Explicit transaction, as COLMAP's; prefer DatabaseTransaction.
  void BeginTransaction();
  void EndTransaction();
  void RollbackTransaction();
  bool InTransaction() const;

  // Cameras.
  camera_t WriteCamera(const Camera& camera, bool use_camera_id = false);
  void UpdateCamera(const Camera& camera);
  Camera ReadCamera(camera_t camera_id) const;
  std::vector<Camera> ReadAllCameras() const;
  bool ExistsCamera(camera_t camera_id) const;
  size_t NumCameras() const;

  // Images.
  image_t WriteImage(const DatabaseImage& image, bool use_image_id = false);
  void UpdateImage(const DatabaseImage& image);
  DatabaseImage ReadImage(image_t image_id) const;
  DatabaseImage ReadImageWithName(const std::string& name) const;
  std::vector<DatabaseImage> ReadAllImages() const;
  bool ExistsImage(image_t image_id) const;
  bool ExistsImageWithName(const std::string& name) const;
  size_t NumImages() const;
  // Deletes the image with everything that refers to it: keypoints,
  // descriptors, the matches and two-view geometries of its pairs, and its
  // dcslam_* rows.
  void DeleteImage(image_t image_id);

  // Features. Writing an image's features twice fails (as in COLMAP).
  void WriteKeypoints(image_t image_id, const FeatureKeypointsBlob& keypoints);
  FeatureKeypointsBlob ReadKeypoints(image_t image_id) const;
  bool ExistsKeypoints(image_t image_id) const;
  // No-op if the image has none (a rerun with --overwrite replaces them).
  void DeleteKeypoints(image_t image_id);
  size_t NumKeypoints() const;  // Sum over images.
  void WriteDescriptors(image_t image_id,
                        const FeatureDescriptorsBlob& descriptors);
  FeatureDescriptorsBlob ReadDescriptors(image_t image_id) const;
  bool ExistsDescriptors(image_t image_id) const;
  void DeleteDescriptors(image_t image_id);
  size_t NumDescriptors() const;  // Sum over images.

  // Raw matches; columns follow the (image_id1, image_id2) argument order.
  void WriteMatches(image_t image_id1, image_t image_id2,
                    const FeatureMatchesBlob& matches);
  FeatureMatchesBlob ReadMatches(image_t image_id1, image_t image_id2) const;
  // Stored orientation: PairIdToImagePair gives (smaller, larger) id.
  std::vector<std::pair<image_pair_t, FeatureMatchesBlob>> ReadAllMatches()
      const;
  bool ExistsMatches(image_t image_id1, image_t image_id2) const;
  size_t NumMatchedPairs() const;
  void DeleteMatches(image_t image_id1, image_t image_id2);
  void ClearMatches();

  // Verified geometries; oriented like the (image_id1, image_id2) arguments.
  void WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                            const TwoViewGeometry& geometry);
  TwoViewGeometry ReadTwoViewGeometry(image_t image_id1,
                                      image_t image_id2) const;
  std::vector<std::pair<image_pair_t, TwoViewGeometry>>
  ReadAllTwoViewGeometries() const;  // Stored orientation.
  bool ExistsTwoViewGeometry(image_t image_id1, image_t image_id2) const;
  size_t NumVerifiedPairs() const;
  void DeleteTwoViewGeometry(image_t image_id1, image_t image_id2);
  void ClearTwoViewGeometries();

  // Row count of any existing table.
  size_t NumRows(const std::string& table) const;
  bool ExistsTable(const std::string& table) const;

  // DC-SLAM data. Bulk writes run in one transaction (nested in the
  // caller's, if any). On a read-only database without dcslam_* tables the
  // reads return nothing.
  void WriteSensor(const DatabaseSensor& sensor);  // Insert or update by id.
  std::vector<DatabaseSensor> ReadAllSensors() const;  // By sensor_id.
  std::optional<DatabaseSensor> ReadSensorWithName(
      const std::string& name) const;

  void WriteImageTimes(const std::vector<DatabaseImageTime>& times);  // Upsert
  std::optional<DatabaseImageTime> ReadImageTime(image_t image_id) const;
  // Ordered by sensor, then timestamp.
  std::vector<DatabaseImageTime> ReadAllImageTimes() const;

  // Replaces the whole trajectory `name`.
  void WriteTrajectory(const std::string& name,
                       const std::vector<DatabaseTrajectoryPose>& poses);
  std::vector<DatabaseTrajectoryPose> ReadTrajectory(
      const std::string& name) const;  // By timestamp.
  std::vector<std::string> ReadTrajectoryNames() const;
  void DeleteTrajectory(const std::string& name);

  void WriteFragments(
      const std::vector<DatabaseFragment>& fragments);     // Upsert
  std::vector<DatabaseFragment> ReadAllFragments() const;  // By image_id.

  // Upsert by (image_id, point2D_idx): a keypoint belongs to one landmark.
  void WriteLandmarkTracks(const std::vector<DatabaseTrackElement>& elements);
  // Ordered by landmark, image, point2D_idx.
  std::vector<DatabaseTrackElement> ReadAllLandmarkTracks() const;
  void ClearLandmarkTracks();

  void WriteMetadata(const std::string& key, const std::string& value);
  std::optional<std::string> ReadMetadata(const std::string& key) const;
  std::map<std::string, std::string> ReadAllMetadata() const;

 private:
  friend class DatabaseTransaction;
  friend class internal::Statement;

  void OpenConnection();
  void InitializeOrValidate();
  void CreateColmapTables();
  void ValidateColmapSchema() const;
  void CreateDcslamTables();
  void CheckDcslamVersion() const;
  bool HasUserTables() const;

  // A cached prepared statement; `what` names the operation in errors.
  internal::Statement Prepare(const std::string& sql, std::string what) const;
  void Exec(const std::string& sql, const std::string& what) const;
  [[noreturn]] void Fail(const std::string& problem,
                         const std::string& what) const;
  void FinalizeStatements();
  size_t QueryCount(const std::string& sql, const std::string& what) const;
  bool QueryExists(const std::string& sql, int64_t id,
                   const std::string& what) const;

  std::string path_;
  bool read_only_ = false;
  bool has_dcslam_tables_ = false;
  sqlite3* db_ = nullptr;
  mutable std::unordered_map<std::string, sqlite3_stmt*> statements_;
};

// Commits on Commit(), rolls back otherwise. Nests: an inner guard becomes a
// SAVEPOINT inside the outer transaction.
class DatabaseTransaction {
 public:
  explicit DatabaseTransaction(Database* database);
  ~DatabaseTransaction();
  DatabaseTransaction(const DatabaseTransaction&) = delete;
  DatabaseTransaction& operator=(const DatabaseTransaction&) = delete;

  void Commit();

 private:
  Database* database_;
  bool outermost_ = false;
  bool done_ = false;
};

}  // namespace dcslam
