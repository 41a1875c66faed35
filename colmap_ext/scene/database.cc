#include "colmap_ext/scene/database.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include "colmap_ext/scene/database_sql.h"
#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

using internal::Statement;

// The CREATE statements of COLMAP 3.8 (src/base/database.cc), character for
// character: SQLite stores the text, and `.schema` must match the binary's.
constexpr const char* kColmapSchema[] = {
    "CREATE TABLE IF NOT EXISTS cameras"
    "   (camera_id            INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    model                INTEGER                             NOT NULL,"
    "    width                INTEGER                             NOT NULL,"
    "    height               INTEGER                             NOT NULL,"
    "    params               BLOB,"
    "    prior_focal_length   INTEGER                             NOT NULL);",
    "CREATE TABLE IF NOT EXISTS images"
    "   (image_id   INTEGER  PRIMARY KEY AUTOINCREMENT  NOT NULL,"
    "    name       TEXT                                NOT NULL UNIQUE,"
    "    camera_id  INTEGER                             NOT NULL,"
    "    prior_qw   REAL,"
    "    prior_qx   REAL,"
    "    prior_qy   REAL,"
    "    prior_qz   REAL,"
    "    prior_tx   REAL,"
    "    prior_ty   REAL,"
    "    prior_tz   REAL,"
    "CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),"
    "FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));"
    "CREATE UNIQUE INDEX IF NOT EXISTS index_name ON images(name);",
    "CREATE TABLE IF NOT EXISTS keypoints"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);",
    "CREATE TABLE IF NOT EXISTS descriptors"
    "   (image_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows      INTEGER               NOT NULL,"
    "    cols      INTEGER               NOT NULL,"
    "    data      BLOB,"
    "FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);",
    "CREATE TABLE IF NOT EXISTS matches"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB);",
    "CREATE TABLE IF NOT EXISTS two_view_geometries"
    "   (pair_id  INTEGER  PRIMARY KEY  NOT NULL,"
    "    rows     INTEGER               NOT NULL,"
    "    cols     INTEGER               NOT NULL,"
    "    data     BLOB,"
    "    config   INTEGER               NOT NULL,"
    "    F        BLOB,"
    "    E        BLOB,"
    "    H        BLOB,"
    "    qvec     BLOB,"
    "    tvec     BLOB);",
};

// Columns our statements use; a file lacking any is not one we can serve.
struct RequiredTable {
  const char* name;
  std::vector<const char*> columns;
};
const std::vector<RequiredTable>& ColmapTables() {
  static const std::vector<RequiredTable> kTables = {
      {"cameras",
       {"camera_id", "model", "width", "height", "params",
        "prior_focal_length"}},
      {"images",
       {"image_id", "name", "camera_id", "prior_qw", "prior_qx", "prior_qy",
        "prior_qz", "prior_tx", "prior_ty", "prior_tz"}},
      {"keypoints", {"image_id", "rows", "cols", "data"}},
      {"descriptors", {"image_id", "rows", "cols", "data"}},
      {"matches", {"pair_id", "rows", "cols", "data"}},
      {"two_view_geometries",
       {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec",
        "tvec"}},
  };
  return kTables;
}

bool FileExists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0;
}

// COLMAP 3.8 aborts on a params blob of the wrong length, so never write one.
std::string CameraParamsProblem(const Camera& camera) {
  if (camera.VerifyParams()) return "";
  return "camera has " + std::to_string(camera.params.size()) +
         " parameters, which camera model " +
         std::to_string(static_cast<int>(camera.model_id)) + " does not take";
}

Camera ReadCameraRow(const Statement& stmt) {
  Camera camera;
  camera.camera_id = static_cast<camera_t>(stmt.Int64(0));
  camera.model_id = static_cast<CameraModelId>(stmt.Int64(1));
  camera.width = static_cast<uint64_t>(stmt.Int64(2));
  camera.height = static_cast<uint64_t>(stmt.Int64(3));
  const size_t bytes = stmt.BlobBytes(4);
  if (bytes % sizeof(double) != 0) {
    stmt.Fail("corrupt params blob of camera " +
              std::to_string(camera.camera_id));
  }
  camera.params.resize(bytes / sizeof(double));
  if (bytes > 0) stmt.ReadBlob(4, camera.params.data(), bytes);
  camera.has_prior_focal_length = stmt.Int64(5) != 0;
  return camera;
}

DatabaseImage ReadImageRow(const Statement& stmt) {
  DatabaseImage image;
  image.image_id = static_cast<image_t>(stmt.Int64(0));
  image.name = stmt.Text(1);
  image.camera_id = static_cast<camera_t>(stmt.Int64(2));
  for (int i = 0; i < 4; ++i) image.prior_qvec(i) = stmt.Double(3 + i);
  for (int i = 0; i < 3; ++i) image.prior_tvec(i) = stmt.Double(7 + i);
  return image;
}

constexpr char kImageColumns[] =
    "image_id, name, camera_id, prior_qw, prior_qx, prior_qy, prior_qz, "
    "prior_tx, prior_ty, prior_tz";

}  // namespace

// ---------------------------------------------------------------------------
// Connection, schema, statements.

Database::Database(const std::string& path, OpenMode mode)
    : path_(path), read_only_(mode == OpenMode::kReadOnly) {
  try {
    OpenConnection();
    InitializeOrValidate();
  } catch (...) {
    Close();
    throw;
  }
}

Database::~Database() { Close(); }

Database::Database(Database&& other) noexcept { *this = std::move(other); }

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    Close();
    path_ = std::move(other.path_);
    read_only_ = other.read_only_;
    has_dcslam_tables_ = other.has_dcslam_tables_;
    db_ = other.db_;
    statements_ = std::move(other.statements_);
    other.db_ = nullptr;
    other.statements_.clear();
  }
  return *this;
}

void Database::Close() {
  FinalizeStatements();
  if (db_ != nullptr) {
    // An open transaction here is one nobody committed: roll it back.
    if (!sqlite3_get_autocommit(db_)) {
      sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
    }
    sqlite3_close_v2(db_);
    db_ = nullptr;
  }
}

void Database::FinalizeStatements() {
  for (auto& [sql, stmt] : statements_) sqlite3_finalize(stmt);
  statements_.clear();
}

void Database::Fail(const std::string& problem, const std::string& what) const {
  DCSLAM_THROW(path_ << ": " << problem << " (" << what << ")");
}

void Database::OpenConnection() {
  const bool exists = FileExists(path_);
  if (read_only_ && !exists) {
    Fail("no such file", "opening the database read-only");
  }
  // Never create a file over an existing one, so a foreign file stays as is.
  const int flags =
      read_only_ ? SQLITE_OPEN_READONLY
                 : (SQLITE_OPEN_READWRITE | (exists ? 0 : SQLITE_OPEN_CREATE));
  const int rc = sqlite3_open_v2(path_.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message =
        db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    Fail(message, "opening the database");
  }
  sqlite3_extended_result_codes(db_, 1);
  // Another process (COLMAP, a viewer) may hold the lock briefly.
  sqlite3_busy_timeout(db_, 10000);
  // Connection settings only; nothing is written to the file yet.
  Exec("PRAGMA foreign_keys=ON", "enabling foreign keys");
}

bool Database::HasUserTables() const {
  // The first read of the file; a non-SQLite file fails here.
  sqlite3_stmt* stmt = nullptr;
  int rc = sqlite3_prepare_v2(
      db_,
      "SELECT COUNT(*) FROM sqlite_master WHERE type='table' AND name NOT "
      "LIKE 'sqlite_%'",
      -1, &stmt, nullptr);
  if (rc == SQLITE_OK) rc = sqlite3_step(stmt);
  const int64_t count = rc == SQLITE_ROW ? sqlite3_column_int64(stmt, 0) : 0;
  const std::string message = sqlite3_errmsg(db_);
  sqlite3_finalize(stmt);
  if ((rc & 0xff) == SQLITE_NOTADB) {
    Fail("not a COLMAP database: the file is not an SQLite database",
         "opening the database");
  }
  if (rc != SQLITE_ROW) Fail(message, "reading the schema");
  return count > 0;
}

void Database::InitializeOrValidate() {
  const bool empty = !HasUserTables();
  if (empty && read_only_) {
    Fail("not a COLMAP database: it has no tables", "opening read-only");
  }
  // COLMAP also requests auto_vacuum=1, but only after WAL has fixed the
  // header, so its files have auto_vacuum=0; ours match.
  if (!empty) ValidateColmapSchema();
  has_dcslam_tables_ = ExistsTable("dcslam_metadata");
  if (has_dcslam_tables_) CheckDcslamVersion();
  if (read_only_) return;

  // WAL: a killed writer leaves the last committed state; readers (e.g. a
  // running COLMAP) are not blocked. NORMAL is durable against process
  // death, which is what matters here.
  Exec("PRAGMA journal_mode=WAL", "enabling WAL");
  Exec("PRAGMA synchronous=NORMAL", "setting synchronous mode");
  Exec("PRAGMA temp_store=MEMORY", "setting temp_store");
  DatabaseTransaction transaction(this);
  if (empty) CreateColmapTables();
  // COLMAP stamps its version on every read-write open; do the same so 3.8
  // and newer versions migrate the file consistently.
  Exec("PRAGMA user_version=" + std::to_string(kColmapUserVersion),
       "setting user_version");
  CreateDcslamTables();
  transaction.Commit();
  has_dcslam_tables_ = true;
}

void Database::CreateColmapTables() {
  for (const char* sql : kColmapSchema) {
    Exec(sql, "creating the COLMAP tables");
  }
}

void Database::ValidateColmapSchema() const {
  const std::string what = "opening the database";
  for (const RequiredTable& table : ColmapTables()) {
    if (!ExistsTable(table.name)) {
      Fail(std::string("not a COLMAP database: table '") + table.name +
               "' is missing",
           what);
    }
  }
  const bool newer = ExistsTable("pose_priors") || ExistsTable("rigs");
  for (const RequiredTable& table : ColmapTables()) {
    for (const char* column : table.columns) {
      auto stmt = Prepare(
          "SELECT 1 FROM pragma_table_info(?) WHERE name = ? COLLATE NOCASE",
          "reading the schema");
      stmt.BindText(1, table.name);
      stmt.BindText(2, column);
      if (!stmt.Step()) {
        Fail(std::string("not a COLMAP 3.8 database: column '") + table.name +
                 "." + column + "' is missing" +
                 (newer ? "; the file was written by COLMAP >= 3.10" : ""),
             what);
      }
    }
  }
}

internal::Statement Database::Prepare(const std::string& sql,
                                      std::string what) const {
  if (db_ == nullptr) Fail("database is closed", what);
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
      const std::string message = sqlite3_errmsg(db_);
      sqlite3_finalize(stmt);
      Fail(message, what);
    }
    it = statements_.emplace(sql, stmt).first;
  }
  return internal::Statement(*this, it->second, std::move(what));
}

void Database::Exec(const std::string& sql, const std::string& what) const {
  if (db_ == nullptr) Fail("database is closed", what);
  char* error = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    const std::string message = error != nullptr ? error : sqlite3_errmsg(db_);
    sqlite3_free(error);
    Fail(message, what);
  }
}

size_t Database::QueryCount(const std::string& sql,
                            const std::string& what) const {
  auto stmt = Prepare(sql, what);
  return stmt.Step() ? static_cast<size_t>(stmt.Int64(0)) : 0;
}

bool Database::QueryExists(const std::string& sql, int64_t id,
                           const std::string& what) const {
  auto stmt = Prepare(sql, what);
  stmt.BindInt64(1, id);
  return stmt.Step();
}

bool Database::ExistsTable(const std::string& table) const {
  auto stmt =
      Prepare("SELECT 1 FROM sqlite_master WHERE type='table' AND name = ?",
              "looking up table " + table);
  stmt.BindText(1, table);
  return stmt.Step();
}

size_t Database::NumRows(const std::string& table) const {
  if (!ExistsTable(table)) Fail("no such table", "counting rows of " + table);
  // The name is an existing table, so quoting it is safe.
  return QueryCount("SELECT COUNT(*) FROM \"" + table + "\"",
                    "counting rows of " + table);
}

// ---------------------------------------------------------------------------
// Transactions.

void Database::BeginTransaction() {
  // IMMEDIATE takes the write lock now, so a later write cannot hit BUSY.
  Exec(read_only_ ? "BEGIN" : "BEGIN IMMEDIATE", "beginning a transaction");
}

void Database::EndTransaction() { Exec("COMMIT", "committing a transaction"); }

void Database::RollbackTransaction() {
  Exec("ROLLBACK", "rolling back a transaction");
}

bool Database::InTransaction() const {
  return db_ != nullptr && !sqlite3_get_autocommit(db_);
}

DatabaseTransaction::DatabaseTransaction(Database* database)
    : database_(database), outermost_(!database->InTransaction()) {
  if (outermost_) {
    database_->BeginTransaction();
  } else {
    database_->Exec("SAVEPOINT dcslam_transaction", "opening a savepoint");
  }
}

void DatabaseTransaction::Commit() {
  if (done_) return;
  done_ = true;
  if (outermost_) {
    database_->EndTransaction();
  } else {
    database_->Exec("RELEASE dcslam_transaction", "releasing a savepoint");
  }
}

DatabaseTransaction::~DatabaseTransaction() {
  if (done_ || database_->db_ == nullptr) return;
  // Errors are ignored: a failed rollback leaves SQLite's own recovery.
  sqlite3_exec(database_->db_,
               outermost_ ? "ROLLBACK"
                          : "ROLLBACK TO dcslam_transaction; "
                            "RELEASE dcslam_transaction",
               nullptr, nullptr, nullptr);
}

// ---------------------------------------------------------------------------
// Cameras.

camera_t Database::WriteCamera(const Camera& camera, bool use_camera_id) {
  const std::string what =
      "writing camera" +
      (use_camera_id ? " " + std::to_string(camera.camera_id) : "");
  const std::string problem = CameraParamsProblem(camera);
  if (!problem.empty()) Fail(problem, what);
  auto stmt = Prepare(
      "INSERT INTO cameras(camera_id, model, width, height, params, "
      "prior_focal_length) VALUES(?, ?, ?, ?, ?, ?)",
      what);
  if (use_camera_id) {
    stmt.BindInt64(1, camera.camera_id);
  } else {
    stmt.BindNull(1);
  }
  stmt.BindInt64(2, static_cast<int64_t>(camera.model_id));
  stmt.BindInt64(3, static_cast<int64_t>(camera.width));
  stmt.BindInt64(4, static_cast<int64_t>(camera.height));
  stmt.BindBlob(5, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt64(6, camera.has_prior_focal_length ? 1 : 0);
  stmt.Run();
  return static_cast<camera_t>(sqlite3_last_insert_rowid(db_));
}

void Database::UpdateCamera(const Camera& camera) {
  auto stmt = Prepare(
      "UPDATE cameras SET model=?, width=?, height=?, params=?, "
      "prior_focal_length=? WHERE camera_id=?",
      "updating camera " + std::to_string(camera.camera_id));
  const std::string problem = CameraParamsProblem(camera);
  if (!problem.empty()) stmt.Fail(problem);
  stmt.BindInt64(1, static_cast<int64_t>(camera.model_id));
  stmt.BindInt64(2, static_cast<int64_t>(camera.width));
  stmt.BindInt64(3, static_cast<int64_t>(camera.height));
  stmt.BindBlob(4, camera.params.data(), camera.params.size() * sizeof(double));
  stmt.BindInt64(5, camera.has_prior_focal_length ? 1 : 0);
  stmt.BindInt64(6, camera.camera_id);
  stmt.Run();
  if (sqlite3_changes(db_) == 0) stmt.Fail("no such camera");
}

Camera Database::ReadCamera(camera_t camera_id) const {
  auto stmt = Prepare("SELECT * FROM cameras WHERE camera_id = ?",
                      "reading camera " + std::to_string(camera_id));
  stmt.BindInt64(1, camera_id);
  if (!stmt.Step()) stmt.Fail("no such camera");
  return ReadCameraRow(stmt);
}

std::vector<Camera> Database::ReadAllCameras() const {
  auto stmt = Prepare("SELECT * FROM cameras ORDER BY camera_id",
                      "reading all cameras");
  std::vector<Camera> cameras;
  while (stmt.Step()) cameras.push_back(ReadCameraRow(stmt));
  return cameras;
}

bool Database::ExistsCamera(camera_t camera_id) const {
  return QueryExists("SELECT 1 FROM cameras WHERE camera_id = ?", camera_id,
                     "looking up camera " + std::to_string(camera_id));
}

size_t Database::NumCameras() const { return NumRows("cameras"); }

// ---------------------------------------------------------------------------
// Images.

image_t Database::WriteImage(const DatabaseImage& image, bool use_image_id) {
  auto stmt = Prepare(std::string("INSERT INTO images(") + kImageColumns +
                          ") VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                      "writing image '" + image.name + "'");
  if (use_image_id) {
    stmt.BindInt64(1, image.image_id);
  } else {
    stmt.BindNull(1);
  }
  stmt.BindText(2, image.name);
  stmt.BindInt64(3, image.camera_id);
  for (int i = 0; i < 4; ++i) stmt.BindDouble(4 + i, image.prior_qvec(i));
  for (int i = 0; i < 3; ++i) stmt.BindDouble(8 + i, image.prior_tvec(i));
  stmt.Run();
  return static_cast<image_t>(sqlite3_last_insert_rowid(db_));
}

void Database::DeleteImage(image_t image_id) {
  const std::string what = "deleting image " + std::to_string(image_id);
  // Pair rows have no foreign key (pair_id = kMaxNumImages * id1 + id2).
  for (const char* table : {"matches", "two_view_geometries"}) {
    auto stmt = Prepare(std::string("DELETE FROM ") + table +
                            " WHERE pair_id / ?1 = ?2 OR pair_id % ?1 = ?2",
                        what);
    stmt.BindInt64(1, static_cast<int64_t>(kMaxNumImages));
    stmt.BindInt64(2, image_id);
    stmt.Run();
  }
  // keypoints, descriptors and dcslam_* rows cascade (foreign_keys=ON).
  auto stmt = Prepare("DELETE FROM images WHERE image_id = ?", what);
  stmt.BindInt64(1, image_id);
  stmt.Run();
}

void Database::UpdateImage(const DatabaseImage& image) {
  auto stmt = Prepare(
      "UPDATE images SET name=?, camera_id=?, prior_qw=?, prior_qx=?, "
      "prior_qy=?, prior_qz=?, prior_tx=?, prior_ty=?, prior_tz=? WHERE "
      "image_id=?",
      "updating image " + std::to_string(image.image_id));
  stmt.BindText(1, image.name);
  stmt.BindInt64(2, image.camera_id);
  for (int i = 0; i < 4; ++i) stmt.BindDouble(3 + i, image.prior_qvec(i));
  for (int i = 0; i < 3; ++i) stmt.BindDouble(7 + i, image.prior_tvec(i));
  stmt.BindInt64(10, image.image_id);
  stmt.Run();
  if (sqlite3_changes(db_) == 0) stmt.Fail("no such image");
}

DatabaseImage Database::ReadImage(image_t image_id) const {
  auto stmt = Prepare(std::string("SELECT ") + kImageColumns +
                          " FROM images WHERE image_id = ?",
                      "reading image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) stmt.Fail("no such image");
  return ReadImageRow(stmt);
}

DatabaseImage Database::ReadImageWithName(const std::string& name) const {
  auto stmt = Prepare(
      std::string("SELECT ") + kImageColumns + " FROM images WHERE name = ?",
      "reading image '" + name + "'");
  stmt.BindText(1, name);
  if (!stmt.Step()) stmt.Fail("no such image");
  return ReadImageRow(stmt);
}

std::vector<DatabaseImage> Database::ReadAllImages() const {
  auto stmt = Prepare(
      std::string("SELECT ") + kImageColumns + " FROM images ORDER BY image_id",
      "reading all images");
  std::vector<DatabaseImage> images;
  while (stmt.Step()) images.push_back(ReadImageRow(stmt));
  return images;
}

bool Database::ExistsImage(image_t image_id) const {
  return QueryExists("SELECT 1 FROM images WHERE image_id = ?", image_id,
                     "looking up image " + std::to_string(image_id));
}

bool Database::ExistsImageWithName(const std::string& name) const {
  auto stmt = Prepare("SELECT 1 FROM images WHERE name = ?",
                      "looking up image '" + name + "'");
  stmt.BindText(1, name);
  return stmt.Step();
}

size_t Database::NumImages() const { return NumRows("images"); }

}  // namespace dcslam
