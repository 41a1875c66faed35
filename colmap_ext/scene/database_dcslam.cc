// DC-SLAM's own tables inside the COLMAP database. COLMAP ignores unknown
// tables, so 3.8 still opens, cleans, merges and maps the file. Every foreign
// key to a COLMAP table cascades (or nulls) on delete, because COLMAP runs
// with foreign_keys=ON: otherwise `colmap database_cleaner` would fail on
// our rows.
#include <sqlite3.h>

#include <cstdlib>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/database_sql.h"

namespace dcslam {
namespace {

using internal::Statement;

constexpr const char* kDcslamSchema[] = {
    // Facts about the file itself: dcslam_schema_version, creator.
    "CREATE TABLE IF NOT EXISTS dcslam_metadata ("
    " key    TEXT  PRIMARY KEY  NOT NULL,"
    " value  TEXT  NOT NULL);",

    // One row per physical camera of the rig. sensor_from_body is 7 float64
    // (qw, qx, qy, qz, tx, ty, tz) with body = cam0; NULL while unknown.
    // time_offset_ns added to this sensor's timestamps gives localization
    // time. camera_id is the COLMAP intrinsics row, if any.
    "CREATE TABLE IF NOT EXISTS dcslam_sensors ("
    " sensor_id         INTEGER  PRIMARY KEY  NOT NULL,"
    " name              TEXT     NOT NULL UNIQUE,"
    " role              TEXT     NOT NULL,"
    " camera_id         INTEGER"
    "   REFERENCES cameras(camera_id) ON DELETE SET NULL,"
    " sensor_from_body  BLOB"
    "   CHECK(sensor_from_body IS NULL OR length(sensor_from_body) = 56),"
    " time_offset_ns    INTEGER  NOT NULL DEFAULT 0);",

    // Each image's timestamp on its own sensor's clock.
    "CREATE TABLE IF NOT EXISTS dcslam_image_times ("
    " image_id      INTEGER  PRIMARY KEY  NOT NULL"
    "   REFERENCES images(image_id) ON DELETE CASCADE,"
    " sensor_id     INTEGER  NOT NULL REFERENCES dcslam_sensors(sensor_id),"
    " timestamp_ns  INTEGER  NOT NULL);"
    "CREATE INDEX IF NOT EXISTS dcslam_image_times_by_time"
    " ON dcslam_image_times(sensor_id, timestamp_ns);",

    // Named trajectories (e.g. "slam", "ground_truth"): world_from_cam per
    // localization timestamp; status is a TrackingStatus.
    "CREATE TABLE IF NOT EXISTS dcslam_trajectories ("
    " trajectory    TEXT     NOT NULL,"
    " timestamp_ns  INTEGER  NOT NULL,"
    " qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,"
    " tx REAL NOT NULL, ty REAL NOT NULL, tz REAL NOT NULL,"
    " submap_id     INTEGER  NOT NULL DEFAULT 0,"
    " status        INTEGER  NOT NULL DEFAULT 0,"
    " PRIMARY KEY(trajectory, timestamp_ns)) WITHOUT ROWID;",

    // Which SLAM fragment (tracking segment) each image belongs to.
    "CREATE TABLE IF NOT EXISTS dcslam_fragments ("
    " image_id     INTEGER  PRIMARY KEY  NOT NULL"
    "   REFERENCES images(image_id) ON DELETE CASCADE,"
    " fragment_id  INTEGER  NOT NULL,"
    " is_keyframe  INTEGER  NOT NULL CHECK(is_keyframe IN (0, 1)));"
    "CREATE INDEX IF NOT EXISTS dcslam_fragments_by_fragment"
    " ON dcslam_fragments(fragment_id);",

    // SLAM landmark tracks: keypoint point2D_idx of image_id observes
    // landmark_id. A keypoint observes at most one landmark.
    "CREATE TABLE IF NOT EXISTS dcslam_landmark_tracks ("
    " landmark_id  INTEGER  NOT NULL,"
    " image_id     INTEGER  NOT NULL"
    "   REFERENCES images(image_id) ON DELETE CASCADE,"
    " point2D_idx  INTEGER  NOT NULL,"
    " PRIMARY KEY(image_id, point2D_idx)) WITHOUT ROWID;"
    "CREATE INDEX IF NOT EXISTS dcslam_landmark_tracks_by_landmark"
    " ON dcslam_landmark_tracks(landmark_id);",
};

constexpr char kSchemaVersionKey[] = "dcslam_schema_version";

DatabaseSensor ReadSensorRow(const Statement& stmt) {
  DatabaseSensor sensor;
  sensor.sensor_id = static_cast<sensor_t>(stmt.Int64(0));
  sensor.name = stmt.Text(1);
  sensor.role = stmt.Text(2);
  sensor.camera_id =
      stmt.IsNull(3) ? kInvalidCameraId : static_cast<camera_t>(stmt.Int64(3));
  double pose[7];
  if (stmt.ReadBlob(4, pose, sizeof(pose))) {
    sensor.qvec = Eigen::Vector4d(pose[0], pose[1], pose[2], pose[3]);
    sensor.tvec = Eigen::Vector3d(pose[4], pose[5], pose[6]);
  } else if (!stmt.IsNull(4)) {
    stmt.Fail("corrupt sensor_from_body of sensor " + sensor.name);
  }
  sensor.time_offset_ns = stmt.Int64(5);
  return sensor;
}

constexpr char kSelectSensors[] =
    "SELECT sensor_id, name, role, camera_id, sensor_from_body, "
    "time_offset_ns FROM dcslam_sensors";

}  // namespace

void Database::CreateDcslamTables() {
  for (const char* sql : kDcslamSchema) Exec(sql, "creating dcslam tables");
  // OR IGNORE: the first writer is the creator; versions are checked on open.
  const std::pair<std::string, std::string> defaults[] = {
      {kSchemaVersionKey, std::to_string(kDcslamSchemaVersion)},
      {"creator", "DC-SLAM"}};
  for (const auto& [key, value] : defaults) {
    auto stmt = Prepare(
        "INSERT OR IGNORE INTO dcslam_metadata(key, value) VALUES(?, ?)",
        "writing dcslam metadata");
    stmt.BindText(1, key);
    stmt.BindText(2, value);
    stmt.Run();
  }
}

void Database::CheckDcslamVersion() const {
  const std::optional<std::string> version = ReadMetadata(kSchemaVersionKey);
  if (version && std::atoi(version->c_str()) > kDcslamSchemaVersion) {
    Fail("dcslam schema version " + *version + " is newer than supported " +
             std::to_string(kDcslamSchemaVersion),
         "opening the database");
  }
}

void Database::WriteSensor(const DatabaseSensor& sensor) {
  auto stmt = Prepare(
      "INSERT INTO dcslam_sensors(sensor_id, name, role, camera_id, "
      "sensor_from_body, time_offset_ns) VALUES(?, ?, ?, ?, ?, ?) "
      "ON CONFLICT(sensor_id) DO UPDATE SET name=excluded.name, "
      "role=excluded.role, camera_id=excluded.camera_id, "
      "sensor_from_body=excluded.sensor_from_body, "
      "time_offset_ns=excluded.time_offset_ns",
      "writing sensor '" + sensor.name + "'");
  stmt.BindInt64(1, sensor.sensor_id);
  stmt.BindText(2, sensor.name);
  stmt.BindText(3, sensor.role);
  if (sensor.camera_id == kInvalidCameraId) {
    stmt.BindNull(4);
  } else {
    stmt.BindInt64(4, sensor.camera_id);
  }
  const double pose[7] = {sensor.qvec(0), sensor.qvec(1), sensor.qvec(2),
                          sensor.qvec(3), sensor.tvec(0), sensor.tvec(1),
                          sensor.tvec(2)};
  if (sensor.qvec.hasNaN() || sensor.tvec.hasNaN()) {
    stmt.BindNull(5);
  } else {
    stmt.BindBlobCopy(5, pose, sizeof(pose));
  }
  stmt.BindInt64(6, sensor.time_offset_ns);
  stmt.Run();
}

std::vector<DatabaseSensor> Database::ReadAllSensors() const {
  std::vector<DatabaseSensor> sensors;
  if (!has_dcslam_tables_) return sensors;
  auto stmt = Prepare(std::string(kSelectSensors) + " ORDER BY sensor_id",
                      "reading sensors");
  while (stmt.Step()) sensors.push_back(ReadSensorRow(stmt));
  return sensors;
}

std::optional<DatabaseSensor> Database::ReadSensorWithName(
    const std::string& name) const {
  if (!has_dcslam_tables_) return std::nullopt;
  auto stmt = Prepare(std::string(kSelectSensors) + " WHERE name = ?",
                      "reading sensor '" + name + "'");
  stmt.BindText(1, name);
  if (!stmt.Step()) return std::nullopt;
  return ReadSensorRow(stmt);
}

void Database::WriteImageTimes(const std::vector<DatabaseImageTime>& times) {
  DatabaseTransaction transaction(this);
  for (const DatabaseImageTime& time : times) {
    auto stmt = Prepare(
        "INSERT INTO dcslam_image_times(image_id, sensor_id, timestamp_ns) "
        "VALUES(?, ?, ?) ON CONFLICT(image_id) DO UPDATE SET "
        "sensor_id=excluded.sensor_id, timestamp_ns=excluded.timestamp_ns",
        "writing the timestamp of image " + std::to_string(time.image_id));
    stmt.BindInt64(1, time.image_id);
    stmt.BindInt64(2, time.sensor_id);
    stmt.BindInt64(3, time.timestamp_ns);
    stmt.Run();
  }
  transaction.Commit();
}

std::optional<DatabaseImageTime> Database::ReadImageTime(
    image_t image_id) const {
  if (!has_dcslam_tables_) return std::nullopt;
  auto stmt = Prepare(
      "SELECT sensor_id, timestamp_ns FROM dcslam_image_times WHERE "
      "image_id = ?",
      "reading the timestamp of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) return std::nullopt;
  return DatabaseImageTime{image_id, static_cast<sensor_t>(stmt.Int64(0)),
                           stmt.Int64(1)};
}

std::vector<DatabaseImageTime> Database::ReadAllImageTimes() const {
  std::vector<DatabaseImageTime> times;
  if (!has_dcslam_tables_) return times;
  auto stmt = Prepare(
      "SELECT image_id, sensor_id, timestamp_ns FROM dcslam_image_times "
      "ORDER BY sensor_id, timestamp_ns, image_id",
      "reading image timestamps");
  while (stmt.Step()) {
    times.push_back({static_cast<image_t>(stmt.Int64(0)),
                     static_cast<sensor_t>(stmt.Int64(1)), stmt.Int64(2)});
  }
  return times;
}

void Database::WriteTrajectory(
    const std::string& name, const std::vector<DatabaseTrajectoryPose>& poses) {
  DatabaseTransaction transaction(this);
  DeleteTrajectory(name);
  for (const DatabaseTrajectoryPose& pose : poses) {
    auto stmt = Prepare(
        "INSERT INTO dcslam_trajectories(trajectory, timestamp_ns, qw, qx, "
        "qy, qz, tx, ty, tz, submap_id, status) "
        "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        "writing trajectory '" + name + "' at " +
            std::to_string(pose.timestamp_ns) + " ns");
    stmt.BindText(1, name);
    stmt.BindInt64(2, pose.timestamp_ns);
    for (int i = 0; i < 4; ++i) stmt.BindDouble(3 + i, pose.qvec(i));
    for (int i = 0; i < 3; ++i) stmt.BindDouble(7 + i, pose.tvec(i));
    stmt.BindInt64(10, pose.submap_id);
    stmt.BindInt64(11, static_cast<int64_t>(pose.status));
    stmt.Run();
  }
  transaction.Commit();
}

std::vector<DatabaseTrajectoryPose> Database::ReadTrajectory(
    const std::string& name) const {
  std::vector<DatabaseTrajectoryPose> poses;
  if (!has_dcslam_tables_) return poses;
  auto stmt = Prepare(
      "SELECT timestamp_ns, qw, qx, qy, qz, tx, ty, tz, submap_id, status "
      "FROM dcslam_trajectories WHERE trajectory = ? ORDER BY timestamp_ns",
      "reading trajectory '" + name + "'");
  stmt.BindText(1, name);
  while (stmt.Step()) {
    DatabaseTrajectoryPose pose;
    pose.timestamp_ns = stmt.Int64(0);
    for (int i = 0; i < 4; ++i) pose.qvec(i) = stmt.Double(1 + i);
    for (int i = 0; i < 3; ++i) pose.tvec(i) = stmt.Double(5 + i);
    pose.submap_id = stmt.Int64(8);
    pose.status = static_cast<TrackingStatus>(stmt.Int64(9));
    poses.push_back(pose);
  }
  return poses;
}

std::vector<std::string> Database::ReadTrajectoryNames() const {
  std::vector<std::string> names;
  if (!has_dcslam_tables_) return names;
  auto stmt = Prepare(
      "SELECT DISTINCT trajectory FROM dcslam_trajectories ORDER BY "
      "trajectory",
      "reading trajectory names");
  while (stmt.Step()) names.push_back(stmt.Text(0));
  return names;
}

void Database::DeleteTrajectory(const std::string& name) {
  auto stmt = Prepare("DELETE FROM dcslam_trajectories WHERE trajectory = ?",
                      "deleting trajectory '" + name + "'");
  stmt.BindText(1, name);
  stmt.Run();
}

void Database::WriteFragments(const std::vector<DatabaseFragment>& fragments) {
  DatabaseTransaction transaction(this);
  for (const DatabaseFragment& fragment : fragments) {
    auto stmt = Prepare(
        "INSERT INTO dcslam_fragments(image_id, fragment_id, is_keyframe) "
        "VALUES(?, ?, ?) ON CONFLICT(image_id) DO UPDATE SET "
        "fragment_id=excluded.fragment_id, is_keyframe=excluded.is_keyframe",
        "writing the fragment of image " + std::to_string(fragment.image_id));
    stmt.BindInt64(1, fragment.image_id);
    stmt.BindInt64(2, fragment.fragment_id);
    stmt.BindInt64(3, fragment.is_keyframe ? 1 : 0);
    stmt.Run();
  }
  transaction.Commit();
}

std::vector<DatabaseFragment> Database::ReadAllFragments() const {
  std::vector<DatabaseFragment> fragments;
  if (!has_dcslam_tables_) return fragments;
  auto stmt = Prepare(
      "SELECT image_id, fragment_id, is_keyframe FROM dcslam_fragments "
      "ORDER BY image_id",
      "reading fragments");
  while (stmt.Step()) {
    fragments.push_back({static_cast<image_t>(stmt.Int64(0)), stmt.Int64(1),
                         stmt.Int64(2) != 0});
  }
  return fragments;
}

void Database::WriteLandmarkTracks(
    const std::vector<DatabaseTrackElement>& elements) {
  DatabaseTransaction transaction(this);
  for (const DatabaseTrackElement& element : elements) {
    auto stmt = Prepare(
        "INSERT INTO dcslam_landmark_tracks(landmark_id, image_id, "
        "point2D_idx) VALUES(?, ?, ?) ON CONFLICT(image_id, point2D_idx) DO "
        "UPDATE SET landmark_id=excluded.landmark_id",
        "writing the track of landmark " + std::to_string(element.landmark_id));
    // SQLite integers are signed; ids above 2^63 round-trip bit-exactly.
    stmt.BindInt64(1, static_cast<int64_t>(element.landmark_id));
    stmt.BindInt64(2, element.image_id);
    stmt.BindInt64(3, element.point2D_idx);
    stmt.Run();
  }
  transaction.Commit();
}

std::vector<DatabaseTrackElement> Database::ReadAllLandmarkTracks() const {
  std::vector<DatabaseTrackElement> elements;
  if (!has_dcslam_tables_) return elements;
  auto stmt = Prepare(
      "SELECT landmark_id, image_id, point2D_idx FROM dcslam_landmark_tracks "
      "ORDER BY landmark_id, image_id, point2D_idx",
      "reading landmark tracks");
  while (stmt.Step()) {
    elements.push_back({static_cast<uint64_t>(stmt.Int64(0)),
                        static_cast<image_t>(stmt.Int64(1)),
                        static_cast<point2D_t>(stmt.Int64(2))});
  }
  return elements;
}

void Database::ClearLandmarkTracks() {
  Prepare("DELETE FROM dcslam_landmark_tracks", "clearing landmark tracks")
      .Run();
}

void Database::WriteMetadata(const std::string& key, const std::string& value) {
  auto stmt = Prepare(
      "INSERT INTO dcslam_metadata(key, value) VALUES(?, ?) ON CONFLICT(key) "
      "DO UPDATE SET value=excluded.value",
      "writing metadata '" + key + "'");
  stmt.BindText(1, key);
  stmt.BindText(2, value);
  stmt.Run();
}

std::optional<std::string> Database::ReadMetadata(
    const std::string& key) const {
  if (!has_dcslam_tables_) return std::nullopt;
  auto stmt = Prepare("SELECT value FROM dcslam_metadata WHERE key = ?",
                      "reading metadata '" + key + "'");
  stmt.BindText(1, key);
  if (!stmt.Step()) return std::nullopt;
  return stmt.Text(0);
}

std::map<std::string, std::string> Database::ReadAllMetadata() const {
  std::map<std::string, std::string> metadata;
  if (!has_dcslam_tables_) return metadata;
  auto stmt =
      Prepare("SELECT key, value FROM dcslam_metadata", "reading metadata");
  while (stmt.Step()) metadata[stmt.Text(0)] = stmt.Text(1);
  return metadata;
}

}  // namespace dcslam
