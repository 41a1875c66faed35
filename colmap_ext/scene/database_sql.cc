#include "colmap_ext/scene/database_sql.h"

#include <cmath>
#include <limits>

namespace dcslam {
namespace internal {

Statement::Statement(const Database& database, sqlite3_stmt* stmt,
                     std::string what)
    : database_(database), stmt_(stmt), what_(std::move(what)) {
  // A cached statement is single-use at a time; nesting the same query
  // (e.g. ReadImage inside a ReadAllImages loop) would corrupt both.
  if (sqlite3_stmt_busy(stmt_)) {
    database_.Fail("statement already in use by an enclosing query", what_);
  }
}

Statement::~Statement() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

void Statement::Check(int rc) const {
  if (rc != SQLITE_OK && rc != SQLITE_ROW && rc != SQLITE_DONE) {
    database_.Fail(sqlite3_errmsg(database_.db_), what_);
  }
}

void Statement::Fail(const std::string& problem) const {
  database_.Fail(problem, what_);
}

void Statement::BindInt64(int index, int64_t value) {
  Check(sqlite3_bind_int64(stmt_, index, value));
}

void Statement::BindDouble(int index, double value) {
  if (std::isnan(value)) {
    BindNull(index);
  } else {
    Check(sqlite3_bind_double(stmt_, index, value));
  }
}

void Statement::BindNull(int index) { Check(sqlite3_bind_null(stmt_, index)); }

void Statement::BindText(int index, const std::string& value) {
  Check(sqlite3_bind_text(stmt_, index, value.data(),
                          static_cast<int>(value.size()), SQLITE_TRANSIENT));
}

void Statement::BindBlob(int index, const void* data, size_t num_bytes) {
  if (num_bytes == 0) {
    // COLMAP 3.8 binds an empty matrix's null data pointer, i.e. NULL.
    BindNull(index);
    return;
  }
  if (num_bytes > static_cast<size_t>(std::numeric_limits<int>::max())) {
    Fail("blob of " + std::to_string(num_bytes) + " bytes is too large");
  }
  Check(sqlite3_bind_blob(stmt_, index, data, static_cast<int>(num_bytes),
                          SQLITE_STATIC));
}

void Statement::BindBlobCopy(int index, const void* data, size_t num_bytes) {
  Check(sqlite3_bind_blob(stmt_, index, data, static_cast<int>(num_bytes),
                          SQLITE_TRANSIENT));
}

bool Statement::Step() {
  const int rc = sqlite3_step(stmt_);
  Check(rc);
  return rc == SQLITE_ROW;
}

void Statement::Run() {
  while (Step()) {
  }
}

bool Statement::IsNull(int col) const {
  return sqlite3_column_type(stmt_, col) == SQLITE_NULL;
}

int64_t Statement::Int64(int col) const {
  return sqlite3_column_int64(stmt_, col);
}

double Statement::Double(int col) const {
  return IsNull(col) ? std::numeric_limits<double>::quiet_NaN()
                     : sqlite3_column_double(stmt_, col);
}

std::string Statement::Text(int col) const {
  const unsigned char* text = sqlite3_column_text(stmt_, col);
  const int bytes = sqlite3_column_bytes(stmt_, col);
  return text == nullptr ? std::string()
                         : std::string(reinterpret_cast<const char*>(text),
                                       static_cast<size_t>(bytes));
}

const void* Statement::BlobData(int col) const {
  return sqlite3_column_blob(stmt_, col);
}

size_t Statement::BlobBytes(int col) const {
  // Per the SQLite docs, call sqlite3_column_blob before _bytes.
  sqlite3_column_blob(stmt_, col);
  return static_cast<size_t>(sqlite3_column_bytes(stmt_, col));
}

bool Statement::ReadBlob(int col, void* out, size_t num_bytes) const {
  const void* data = sqlite3_column_blob(stmt_, col);
  const size_t bytes = static_cast<size_t>(sqlite3_column_bytes(stmt_, col));
  if (data == nullptr || bytes != num_bytes || bytes == 0) return false;
  std::memcpy(out, data, bytes);
  return true;
}

}  // namespace internal
}  // namespace dcslam
