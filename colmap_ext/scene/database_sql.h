// Internal to dcslam_database: a scoped use of one cached prepared statement.
// It resets the statement on destruction, so an exception never leaves a
// statement half-stepped, and its errors name the file and the operation.
#pragma once

#include <sqlite3.h>

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <string>

#include "colmap_ext/scene/database.h"

namespace dcslam {
namespace internal {

class Statement {
 public:
  Statement(const Database& database, sqlite3_stmt* stmt, std::string what);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void BindInt64(int index, int64_t value);
  void BindDouble(int index, double value);  // NaN binds NULL.
  void BindNull(int index);
  void BindText(int index, const std::string& value);  // Copied.
  // Not copied: the data must stay alive until the last Step(). 0 -> NULL.
  void BindBlob(int index, const void* data, size_t num_bytes);
  void BindBlobCopy(int index, const void* data, size_t num_bytes);

  bool Step();  // True while a row is available.
  void Run();   // Steps a statement that returns no rows.

  bool IsNull(int col) const;
  int64_t Int64(int col) const;
  double Double(int col) const;  // NULL reads NaN.
  std::string Text(int col) const;
  // Copies a blob of exactly `num_bytes` (an empty or NULL blob gives false).
  bool ReadBlob(int col, void* out, size_t num_bytes) const;
  size_t BlobBytes(int col) const;
  const void* BlobData(int col) const;

  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  void Check(int rc) const;

  const Database& database_;
  sqlite3_stmt* stmt_;
  std::string what_;
};

// Binds rows, cols, data at first, first+1, first+2 (COLMAP's layout).
template <typename MatrixType>
void BindDynamicMatrix(Statement* stmt, int first, const MatrixType& matrix) {
  static_assert(MatrixType::IsRowMajor || MatrixType::ColsAtCompileTime == 1,
                "blobs are row-major");
  stmt->BindInt64(first, matrix.rows());
  stmt->BindInt64(first + 1, matrix.cols());
  stmt->BindBlob(first + 2, matrix.data(),
                 matrix.size() * sizeof(typename MatrixType::Scalar));
}

// Reads rows, cols, data at first, first+1, first+2, checking the size.
template <typename MatrixType>
MatrixType ReadDynamicMatrix(const Statement& stmt, int first) {
  const int64_t rows = stmt.Int64(first);
  const int64_t cols = stmt.Int64(first + 1);
  if (rows < 0 || cols < 0 ||
      (MatrixType::ColsAtCompileTime != Eigen::Dynamic &&
       cols != MatrixType::ColsAtCompileTime)) {
    stmt.Fail("corrupt blob shape " + std::to_string(rows) + "x" +
              std::to_string(cols));
  }
  MatrixType matrix(rows, cols);
  const size_t expected = matrix.size() * sizeof(typename MatrixType::Scalar);
  const void* data = stmt.BlobData(first + 2);
  const size_t bytes = stmt.BlobBytes(first + 2);
  if (bytes != expected) {
    stmt.Fail("corrupt blob: " + std::to_string(bytes) + " bytes for " +
              std::to_string(rows) + "x" + std::to_string(cols));
  }
  if (bytes > 0) std::memcpy(matrix.data(), data, bytes);
  return matrix;
}

// Fixed-size float64 blob, row-major. NULL or empty reads as zero, which is
// how COLMAP 3.8 reads its "unset" values.
template <typename MatrixType>
MatrixType ReadFixedMatrix(const Statement& stmt, int col) {
  Eigen::Matrix<
      double, MatrixType::RowsAtCompileTime, MatrixType::ColsAtCompileTime,
      MatrixType::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
      row_major;
  if (stmt.BlobBytes(col) == 0) return MatrixType::Zero();
  if (!stmt.ReadBlob(col, row_major.data(),
                     sizeof(double) * row_major.size())) {
    stmt.Fail("corrupt blob in column " + std::to_string(col) + ": " +
              std::to_string(stmt.BlobBytes(col)) + " bytes, expected " +
              std::to_string(sizeof(double) * row_major.size()));
  }
  return row_major;
}

template <typename MatrixType>
void BindFixedMatrix(Statement* stmt, int col, const MatrixType& matrix) {
  Eigen::Matrix<
      double, MatrixType::RowsAtCompileTime, MatrixType::ColsAtCompileTime,
      MatrixType::ColsAtCompileTime == 1 ? Eigen::ColMajor : Eigen::RowMajor>
      row_major = matrix;
  stmt->BindBlobCopy(col, row_major.data(), sizeof(double) * row_major.size());
}

}  // namespace internal
}  // namespace dcslam
