// Features, matches and two-view geometries: the blob tables, in COLMAP
// 3.8's layouts and pair orientation rules.
#include <sqlite3.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/database_sql.h"

namespace dcslam {
namespace {

using internal::Statement;

std::string PairText(image_t id1, image_t id2) {
  return "pair (" + std::to_string(id1) + ", " + std::to_string(id2) + ")";
}

// COLMAP 3.8's NormalizeQuaternion: a zero quaternion becomes identity-like.
Eigen::Vector4d NormalizeQuaternion38(const Eigen::Vector4d& q) {
  const double norm = q.norm();
  return norm == 0 ? Eigen::Vector4d(1, q(1), q(2), q(3)) : q / norm;
}

// Columns 0..8: rows, cols, data, config, F, E, H, qvec, tvec.
TwoViewGeometry ReadGeometryRow(const Statement& stmt, int first) {
  TwoViewGeometry geometry;
  geometry.matches =
      internal::ReadDynamicMatrix<FeatureMatchesBlob>(stmt, first);
  geometry.config = static_cast<int>(stmt.Int64(first + 3));
  geometry.F = internal::ReadFixedMatrix<Eigen::Matrix3d>(stmt, first + 4);
  geometry.E = internal::ReadFixedMatrix<Eigen::Matrix3d>(stmt, first + 5);
  geometry.H = internal::ReadFixedMatrix<Eigen::Matrix3d>(stmt, first + 6);
  geometry.qvec = internal::ReadFixedMatrix<Eigen::Vector4d>(stmt, first + 7);
  geometry.tvec = internal::ReadFixedMatrix<Eigen::Vector3d>(stmt, first + 8);
  return geometry;
}

}  // namespace

TwoViewGeometry TwoViewGeometry::Inverse() const {
  TwoViewGeometry inverse = *this;
  inverse.F.transposeInPlace();
  inverse.E.transposeInPlace();
  if (!H.isZero(0)) inverse.H = H.inverse();
  // 3.8 conjugates without normalizing, then rotates with the normalized
  // conjugate (so an unset zero qvec stays zero and tvec becomes -tvec).
  inverse.qvec = Eigen::Vector4d(qvec(0), -qvec(1), -qvec(2), -qvec(3));
  const Eigen::Vector4d q = NormalizeQuaternion38(inverse.qvec);
  inverse.tvec = -(Eigen::Quaterniond(q(0), q(1), q(2), q(3)) * tvec);
  inverse.matches.col(0).swap(inverse.matches.col(1));
  return inverse;
}

// ---------------------------------------------------------------------------
// Features.

void Database::WriteKeypoints(image_t image_id,
                              const FeatureKeypointsBlob& keypoints) {
  const std::string what =
      "writing keypoints of image " + std::to_string(image_id);
  if (keypoints.cols() != 2 && keypoints.cols() != 4 && keypoints.cols() != 6) {
    Fail("keypoints must have 2, 4 or 6 columns, not " +
             std::to_string(keypoints.cols()),
         what);
  }
  auto stmt = Prepare(
      "INSERT INTO keypoints(image_id, rows, cols, data) VALUES(?, ?, ?, ?)",
      what);
  stmt.BindInt64(1, image_id);
  internal::BindDynamicMatrix(&stmt, 2, keypoints);
  stmt.Run();
}

FeatureKeypointsBlob Database::ReadKeypoints(image_t image_id) const {
  auto stmt =
      Prepare("SELECT rows, cols, data FROM keypoints WHERE image_id = ?",
              "reading keypoints of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) return FeatureKeypointsBlob(0, 0);
  return internal::ReadDynamicMatrix<FeatureKeypointsBlob>(stmt, 0);
}

bool Database::ExistsKeypoints(image_t image_id) const {
  return QueryExists(
      "SELECT 1 FROM keypoints WHERE image_id = ?", image_id,
      "looking up keypoints of image " + std::to_string(image_id));
}

void Database::DeleteKeypoints(image_t image_id) {
  auto stmt =
      Prepare("DELETE FROM keypoints WHERE image_id = ?",
              "deleting keypoints of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  stmt.Run();
}

void Database::DeleteDescriptors(image_t image_id) {
  auto stmt =
      Prepare("DELETE FROM descriptors WHERE image_id = ?",
              "deleting descriptors of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  stmt.Run();
}

size_t Database::NumKeypoints() const {
  return QueryCount("SELECT IFNULL(SUM(rows), 0) FROM keypoints",
                    "counting keypoints");
}

void Database::WriteDescriptors(image_t image_id,
                                const FeatureDescriptorsBlob& descriptors) {
  auto stmt = Prepare(
      "INSERT INTO descriptors(image_id, rows, cols, data) VALUES(?, ?, ?, ?)",
      "writing descriptors of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  internal::BindDynamicMatrix(&stmt, 2, descriptors);
  stmt.Run();
}

FeatureDescriptorsBlob Database::ReadDescriptors(image_t image_id) const {
  auto stmt =
      Prepare("SELECT rows, cols, data FROM descriptors WHERE image_id = ?",
              "reading descriptors of image " + std::to_string(image_id));
  stmt.BindInt64(1, image_id);
  if (!stmt.Step()) return FeatureDescriptorsBlob(0, 0);
  return internal::ReadDynamicMatrix<FeatureDescriptorsBlob>(stmt, 0);
}

bool Database::ExistsDescriptors(image_t image_id) const {
  return QueryExists(
      "SELECT 1 FROM descriptors WHERE image_id = ?", image_id,
      "looking up descriptors of image " + std::to_string(image_id));
}

size_t Database::NumDescriptors() const {
  return QueryCount("SELECT IFNULL(SUM(rows), 0) FROM descriptors",
                    "counting descriptors");
}

// ---------------------------------------------------------------------------
// Matches.

void Database::WriteMatches(image_t image_id1, image_t image_id2,
                            const FeatureMatchesBlob& matches) {
  auto stmt = Prepare(
      "INSERT INTO matches(pair_id, rows, cols, data) VALUES(?, ?, ?, ?)",
      "writing matches of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  if (SwapImagePair(image_id1, image_id2)) {
    FeatureMatchesBlob swapped(matches.rows(), 2);
    swapped.col(0) = matches.col(1);
    swapped.col(1) = matches.col(0);
    internal::BindDynamicMatrix(&stmt, 2, swapped);
    stmt.Run();  // `swapped` must outlive the step (bound statically).
  } else {
    internal::BindDynamicMatrix(&stmt, 2, matches);
    stmt.Run();
  }
}

FeatureMatchesBlob Database::ReadMatches(image_t image_id1,
                                         image_t image_id2) const {
  auto stmt = Prepare("SELECT rows, cols, data FROM matches WHERE pair_id = ?",
                      "reading matches of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  if (!stmt.Step()) return FeatureMatchesBlob(0, 2);
  FeatureMatchesBlob matches =
      internal::ReadDynamicMatrix<FeatureMatchesBlob>(stmt, 0);
  if (SwapImagePair(image_id1, image_id2)) {
    matches.col(0).swap(matches.col(1));
  }
  return matches;
}

std::vector<std::pair<image_pair_t, FeatureMatchesBlob>>
Database::ReadAllMatches() const {
  auto stmt =
      Prepare("SELECT pair_id, rows, cols, data FROM matches ORDER BY pair_id",
              "reading all matches");
  std::vector<std::pair<image_pair_t, FeatureMatchesBlob>> all;
  while (stmt.Step()) {
    all.emplace_back(static_cast<image_pair_t>(stmt.Int64(0)),
                     internal::ReadDynamicMatrix<FeatureMatchesBlob>(stmt, 1));
  }
  return all;
}

bool Database::ExistsMatches(image_t image_id1, image_t image_id2) const {
  return QueryExists("SELECT 1 FROM matches WHERE pair_id = ?",
                     ImagePairToPairId(image_id1, image_id2),
                     "looking up matches of " + PairText(image_id1, image_id2));
}

size_t Database::NumMatchedPairs() const { return NumRows("matches"); }

void Database::DeleteMatches(image_t image_id1, image_t image_id2) {
  auto stmt = Prepare("DELETE FROM matches WHERE pair_id = ?",
                      "deleting matches of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  stmt.Run();
}

void Database::ClearMatches() {
  Prepare("DELETE FROM matches", "clearing matches").Run();
}

// ---------------------------------------------------------------------------
// Two-view geometries.

void Database::WriteTwoViewGeometry(image_t image_id1, image_t image_id2,
                                    const TwoViewGeometry& geometry) {
  auto stmt = Prepare(
      "INSERT INTO two_view_geometries(pair_id, rows, cols, data, config, F, "
      "E, H, qvec, tvec) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
      "writing the two-view geometry of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  // Stored for (smaller, larger) id; `inverse` must outlive the step.
  TwoViewGeometry inverse;
  const TwoViewGeometry* stored = &geometry;
  if (SwapImagePair(image_id1, image_id2)) {
    inverse = geometry.Inverse();
    stored = &inverse;
  }
  internal::BindDynamicMatrix(&stmt, 2, stored->matches);
  stmt.BindInt64(5, stored->config);
  if (stored->matches.rows() > 0) {
    internal::BindFixedMatrix(&stmt, 6, stored->F);
    internal::BindFixedMatrix(&stmt, 7, stored->E);
    internal::BindFixedMatrix(&stmt, 8, stored->H);
    internal::BindFixedMatrix(&stmt, 9, stored->qvec);
    internal::BindFixedMatrix(&stmt, 10, stored->tvec);
  } else {
    // 3.8 stores no geometry for a pair without inliers.
    for (int col = 6; col <= 10; ++col) stmt.BindNull(col);
  }
  stmt.Run();
}

TwoViewGeometry Database::ReadTwoViewGeometry(image_t image_id1,
                                              image_t image_id2) const {
  auto stmt = Prepare(
      "SELECT rows, cols, data, config, F, E, H, qvec, tvec FROM "
      "two_view_geometries WHERE pair_id = ?",
      "reading the two-view geometry of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  if (!stmt.Step()) {
    TwoViewGeometry none;
    none.matches.resize(0, 2);
    return none;
  }
  const TwoViewGeometry geometry = ReadGeometryRow(stmt, 0);
  return SwapImagePair(image_id1, image_id2) ? geometry.Inverse() : geometry;
}

std::vector<std::pair<image_pair_t, TwoViewGeometry>>
Database::ReadAllTwoViewGeometries() const {
  auto stmt = Prepare(
      "SELECT pair_id, rows, cols, data, config, F, E, H, qvec, tvec FROM "
      "two_view_geometries ORDER BY pair_id",
      "reading all two-view geometries");
  std::vector<std::pair<image_pair_t, TwoViewGeometry>> all;
  while (stmt.Step()) {
    all.emplace_back(static_cast<image_pair_t>(stmt.Int64(0)),
                     ReadGeometryRow(stmt, 1));
  }
  return all;
}

bool Database::ExistsTwoViewGeometry(image_t image_id1,
                                     image_t image_id2) const {
  return QueryExists(
      "SELECT 1 FROM two_view_geometries WHERE pair_id = ?",
      ImagePairToPairId(image_id1, image_id2),
      "looking up the two-view geometry of " + PairText(image_id1, image_id2));
}

size_t Database::NumVerifiedPairs() const {
  return NumRows("two_view_geometries");
}

void Database::DeleteTwoViewGeometry(image_t image_id1, image_t image_id2) {
  auto stmt = Prepare(
      "DELETE FROM two_view_geometries WHERE pair_id = ?",
      "deleting the two-view geometry of " + PairText(image_id1, image_id2));
  stmt.BindInt64(1, ImagePairToPairId(image_id1, image_id2));
  stmt.Run();
}

void Database::ClearTwoViewGeometries() {
  Prepare("DELETE FROM two_view_geometries", "clearing two-view geometries")
      .Run();
}

}  // namespace dcslam
