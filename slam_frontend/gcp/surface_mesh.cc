#include "slam_frontend/gcp/surface_mesh.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/math.h"

namespace dcslam {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr size_t kMaxVertices = 16 * 1000 * 1000;

struct Plane {
  Eigen::Vector3d centroid;
  Eigen::Matrix3d axes;         // Columns: major, minor, normal.
  Eigen::Vector3d eigenvalues;  // Descending.
};

Plane FitPlane(const std::vector<Eigen::Vector3d>& points) {
  Plane plane;
  plane.centroid.setZero();
  for (const Eigen::Vector3d& p : points) plane.centroid += p;
  plane.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d d = p - plane.centroid;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  // Eigen sorts ascending.
  for (int k = 0; k < 3; ++k) {
    plane.axes.col(k) = eig.eigenvectors().col(2 - k);
    plane.eigenvalues[k] = eig.eigenvalues()[2 - k] / points.size();
  }
  return plane;
}

// PCA plane, refitted once without the points far from it (trees, posts).
Plane FitBasePlane(const std::vector<Eigen::Vector3d>& points) {
  Plane plane = FitPlane(points);
  std::vector<double> dist(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    dist[k] = std::abs((points[k] - plane.centroid).dot(plane.axes.col(2)));
  }
  const double bound = std::max(4.4478 * Median(dist), 1e-12);
  std::vector<Eigen::Vector3d> inliers;
  for (size_t k = 0; k < points.size(); ++k) {
    if (dist[k] <= bound) inliers.push_back(points[k]);
  }
  if (inliers.size() >= 10) plane = FitPlane(inliers);
  return plane;
}

// Rows: the plane's major axis, the minor one and the normal on the
// cameras' side (up).
Eigen::Matrix3d GridFromWorldRotation(
    const Plane& plane, const std::vector<Eigen::Vector3d>& view_centers) {
  Eigen::Vector3d up = plane.axes.col(2);
  Eigen::Vector3d mean_view = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& c : view_centers) mean_view += c;
  mean_view /= static_cast<double>(view_centers.size());
  if ((mean_view - plane.centroid).dot(up) < 0.0) up = -up;
  const Eigen::Vector3d x_axis = plane.axes.col(0);
  Eigen::Matrix3d rotation;
  rotation.row(0) = x_axis.transpose();
  rotation.row(1) = up.cross(x_axis).transpose();
  rotation.row(2) = up.transpose();
  return rotation;
}

// Robust local plane z = a + b x + c y around (0, 0) with spatial weights
// (tricube in the distance) and Tukey weights on the residuals.
double RobustLocalHeight(const std::vector<Eigen::Vector3d>& local,
                         double radius, double min_scale) {
  std::vector<double> spatial(local.size()), z(local.size());
  for (size_t k = 0; k < local.size(); ++k) {
    const double u = std::min(1.0, local[k].head<2>().norm() / radius);
    const double t = 1.0 - u * u * u;
    spatial[k] = t * t * t + 1e-3;
    z[k] = local[k].z();
  }
  Eigen::Vector3d abc(Median(z), 0.0, 0.0);
  std::vector<double> residual(local.size());
  for (int iteration = 0; iteration < 5; ++iteration) {
    for (size_t k = 0; k < local.size(); ++k) {
      residual[k] =
          local[k].z() - abc[0] - abc[1] * local[k].x() - abc[2] * local[k].y();
    }
    std::vector<double> abs_res(residual.size());
    for (size_t k = 0; k < residual.size(); ++k) {
      abs_res[k] = std::abs(residual[k]);
    }
    const double scale = std::max(1.4826 * Median(abs_res), min_scale);
    const double tukey_c = 4.685 * scale;
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double weight_sum = 0.0, weighted_z = 0.0;
    for (size_t k = 0; k < local.size(); ++k) {
      const double r = residual[k] / tukey_c;
      if (std::abs(r) >= 1.0) continue;
      const double w = spatial[k] * (1.0 - r * r) * (1.0 - r * r);
      const Eigen::Vector3d row(1.0, local[k].x(), local[k].y());
      a += w * row * row.transpose();
      b += w * local[k].z() * row;
      weight_sum += w;
      weighted_z += w * local[k].z();
    }
    if (weight_sum <= 0.0) break;
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
    if (lu.rank() == 3 &&
        std::abs(lu.determinant()) > 1e-12 * std::pow(a.trace(), 3)) {
      abc = lu.solve(b);
    } else {  // Collinear support: a level fit.
      abc = Eigen::Vector3d(weighted_z / weight_sum, 0.0, 0.0);
    }
  }
  return abc[0];
}

// A cell size giving about points_per_cell points per cell over the occupied
// part of the footprint's bounding box.
double AutomaticCellSize(const std::vector<Eigen::Vector3d>& grid_points,
                         const Eigen::Vector2d& lo,
                         const Eigen::Vector2d& extent,
                         const SurfaceMeshOptions& options) {
  const double n = static_cast<double>(grid_points.size());
  const double c0 = std::sqrt(extent.prod() / n * options.points_per_cell);
  const int nx = static_cast<int>(std::ceil(extent.x() / c0)) + 1;
  const int ny = static_cast<int>(std::ceil(extent.y() / c0)) + 1;
  std::vector<char> occupied(static_cast<size_t>(nx) * ny, 0);
  for (const Eigen::Vector3d& p : grid_points) {
    const int i = static_cast<int>(std::floor((p.x() - lo.x()) / c0));
    const int j = static_cast<int>(std::floor((p.y() - lo.y()) / c0));
    if (i >= 0 && j >= 0 && i < nx && j < ny) occupied[j * nx + i] = 1;
  }
  const double area = std::count(occupied.begin(), occupied.end(), 1) * c0 * c0;
  return std::clamp(std::sqrt(area / n * options.points_per_cell),
                    options.min_cell_size, options.max_cell_size);
}

// Möller-Trumbore; returns t or NaN.
double IntersectTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                         const MeshTriangle& tri) {
  const Eigen::Vector3d e1 = tri.b - tri.a, e2 = tri.c - tri.a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return kNaN;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - tri.a;
  const double u = s.dot(p) * inv;
  constexpr double kEps = 1e-9;
  if (u < -kEps || u > 1.0 + kEps) return kNaN;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < -kEps || u + v > 1.0 + kEps) return kNaN;
  return e2.dot(q) * inv;
}

}  // namespace

void SurfaceMeshOptions::Check() const {
  DCSLAM_CHECK(cell_size >= 0.0, "Mesh.cell_size must be >= 0 (0: automatic)");
  DCSLAM_CHECK(points_per_cell > 0.0, "Mesh.points_per_cell must be > 0");
  DCSLAM_CHECK(min_cell_size > 0.0 && max_cell_size >= min_cell_size,
               "Mesh.min_cell_size must be > 0 and <= Mesh.max_cell_size");
  DCSLAM_CHECK(support_radius_cells >= 0.5 && support_radius_cells <= 10.0,
               "Mesh.support_radius_cells must be in [0.5, 10]");
  DCSLAM_CHECK(min_support_points >= 3, "Mesh.min_support_points must be >= 3");
  DCSLAM_CHECK(max_hole_fill_cells >= 0 && max_hole_fill_cells <= 100,
               "Mesh.max_hole_fill_cells must be in [0, 100]");
}

SurfaceMesh SurfaceMesh::Fit(const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& view_centers,
                             const SurfaceMeshOptions& options) {
  options.Check();
  const size_t min_points = 3 * static_cast<size_t>(options.min_support_points);
  DCSLAM_CHECK(points.size() >= min_points, "cannot fit a surface mesh to "
                                                << points.size()
                                                << " points (needs at least "
                                                << min_points << ")");
  DCSLAM_CHECK(!view_centers.empty(), "cannot orient a mesh without views");
  const Plane plane = FitBasePlane(points);
  DCSLAM_CHECK(plane.eigenvalues[1] > 1e-6 * plane.eigenvalues[0] &&
                   plane.eigenvalues[1] > 0.0,
               "the map's points are collinear; they do not span a surface");
  const Eigen::Matrix3d grid_from_world_rot =
      GridFromWorldRotation(plane, view_centers);

  // Grid coordinates; the extent ignores the outermost 0.1% of points.
  std::vector<Eigen::Vector3d> grid_points(points.size());
  std::vector<double> xs(points.size()), ys(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    grid_points[k] = grid_from_world_rot * (points[k] - plane.centroid);
    xs[k] = grid_points[k].x();
    ys[k] = grid_points[k].y();
  }
  const Eigen::Vector2d lo(Quantile(xs, 0.001), Quantile(ys, 0.001));
  const Eigen::Vector2d hi(Quantile(xs, 0.999), Quantile(ys, 0.999));
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1e-12);

  SurfaceMesh mesh;
  mesh.num_input_points_ = points.size();
  const double cell = options.cell_size > 0.0
                          ? options.cell_size
                          : AutomaticCellSize(grid_points, lo, extent, options);
  mesh.cell_size_ = cell;
  // Vertices from lo - c/2 to at least hi + c/2.
  const double cols = std::ceil(extent.x() / cell) + 2;
  const double rows = std::ceil(extent.y() / cell) + 2;
  DCSLAM_CHECK(cols * rows <= kMaxVertices, "a mesh with cell size "
                                                << cell << " would have "
                                                << cols << " x " << rows
                                                << " vertices; use a larger "
                                                   "Mesh.cell_size");
  mesh.cols_ = static_cast<int>(cols);
  mesh.rows_ = static_cast<int>(rows);
  // The grid's origin is vertex (0, 0), half a cell outside the extent.
  const Eigen::Vector2d origin = lo - Eigen::Vector2d::Constant(0.5 * cell);
  mesh.grid_from_world_.rotation = Eigen::Quaterniond(grid_from_world_rot);
  mesh.grid_from_world_.translation =
      -grid_from_world_rot * plane.centroid -
      Eigen::Vector3d(origin.x(), origin.y(), 0.0);

  mesh.FitHeights(grid_points, origin, options);
  mesh.FillHoles(options.max_hole_fill_cells);
  DCSLAM_CHECK(mesh.NumTriangles() > 0,
               "no mesh triangle has support; the points are too sparse for "
               "Mesh.cell_size "
                   << cell);
  return mesh;
}

void SurfaceMesh::FitHeights(const std::vector<Eigen::Vector3d>& grid_points,
                             const Eigen::Vector2d& origin,
                             const SurfaceMeshOptions& options) {
  const double cell = cell_size_;
  // Bucket the points by cell (cell (i, j) spans vertices i..i+1, j..j+1).
  const int cell_cols = cols_ - 1, cell_rows = rows_ - 1;
  std::vector<std::vector<Eigen::Vector3d>> buckets(
      static_cast<size_t>(cell_cols) * cell_rows);
  for (Eigen::Vector3d p : grid_points) {
    p.head<2>() -= origin;
    const int i = static_cast<int>(std::floor(p.x() / cell));
    const int j = static_cast<int>(std::floor(p.y() / cell));
    if (i >= 0 && j >= 0 && i < cell_cols && j < cell_rows) {
      buckets[j * cell_cols + i].push_back(p);
    }
  }

  const double radius = options.support_radius_cells * cell;
  const int reach = static_cast<int>(std::ceil(options.support_radius_cells));
  heights_.assign(static_cast<size_t>(cols_) * rows_, kNaN);
  std::vector<Eigen::Vector3d> local;
  for (int j = 0; j < rows_; ++j) {
    for (int i = 0; i < cols_; ++i) {
      local.clear();
      const Eigen::Vector2d at(i * cell, j * cell);
      for (int cj = std::max(0, j - reach); cj < std::min(cell_rows, j + reach);
           ++cj) {
        for (int ci = std::max(0, i - reach);
             ci < std::min(cell_cols, i + reach); ++ci) {
          for (const Eigen::Vector3d& p : buckets[cj * cell_cols + ci]) {
            const Eigen::Vector2d d = p.head<2>() - at;
            if (d.norm() < radius) local.emplace_back(d.x(), d.y(), p.z());
          }
        }
      }
      if (static_cast<int>(local.size()) < options.min_support_points) {
        continue;
      }
      heights_[j * cols_ + i] = RobustLocalHeight(local, radius, 0.02 * cell);
      ++num_supported_;
    }
  }
}

void SurfaceMesh::FillHoles(int max_hole_fill_cells) {
  // Fill small holes, one ring per pass, from the vertices known before it.
  for (int pass = 0; pass < max_hole_fill_cells; ++pass) {
    std::vector<double> next = heights_;
    for (int j = 0; j < rows_; ++j) {
      for (int i = 0; i < cols_; ++i) {
        if (Valid(i, j)) continue;
        double sum = 0.0;
        int n = 0;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            if (Valid(i + di, j + dj)) {
              sum += heights_[(j + dj) * cols_ + i + di];
              ++n;
            }
          }
        }
        if (n >= 2) {
          next[j * cols_ + i] = sum / n;
          ++num_filled_;
        }
      }
    }
    heights_.swap(next);
  }
}

bool SurfaceMesh::Valid(int i, int j) const {
  return i >= 0 && j >= 0 && i < cols_ && j < rows_ &&
         !std::isnan(heights_[j * cols_ + i]);
}

Eigen::Vector3d SurfaceMesh::GridVertex(int i, int j) const {
  return Eigen::Vector3d(i * cell_size_, j * cell_size_,
                         heights_[j * cols_ + i]);
}

int SurfaceMesh::CellTriangles(int i, int j, MeshTriangle out[2]) const {
  const bool v00 = Valid(i, j), v10 = Valid(i + 1, j);
  const bool v01 = Valid(i, j + 1), v11 = Valid(i + 1, j + 1);
  const int count = v00 + v10 + v01 + v11;
  if (count < 3) return 0;
  if (count == 4) {
    out[0] = {GridVertex(i, j), GridVertex(i + 1, j), GridVertex(i + 1, j + 1)};
    out[1] = {GridVertex(i, j), GridVertex(i + 1, j + 1), GridVertex(i, j + 1)};
    return 2;
  }
  // Three corners, kept counter-clockwise.
  std::vector<Eigen::Vector3d> corners;
  if (v00) corners.push_back(GridVertex(i, j));
  if (v10) corners.push_back(GridVertex(i + 1, j));
  if (v11) corners.push_back(GridVertex(i + 1, j + 1));
  if (v01) corners.push_back(GridVertex(i, j + 1));
  out[0] = {corners[0], corners[1], corners[2]};
  return 1;
}

size_t SurfaceMesh::NumTriangles() const {
  size_t n = 0;
  MeshTriangle tris[2];
  for (int j = 0; j + 1 < rows_; ++j) {
    for (int i = 0; i + 1 < cols_; ++i) n += CellTriangles(i, j, tris);
  }
  return n;
}

Eigen::Vector3d SurfaceMesh::Up() const {
  return grid_from_world_.rotation.inverse() * Eigen::Vector3d::UnitZ();
}

std::optional<Eigen::Vector3d> SurfaceMesh::IntersectRay(
    const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
  const Eigen::Vector3d o = grid_from_world_ * origin;
  const Eigen::Vector3d d = grid_from_world_.rotation * direction;
  // The ray's footprint inside the grid rectangle: [t0, t1].
  const Eigen::Vector2d size((cols_ - 1) * cell_size_,
                             (rows_ - 1) * cell_size_);
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 2; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < 0.0 || o[a] > size[a]) return std::nullopt;
      continue;
    }
    double ta = (0.0 - o[a]) / d[a], tb = (size[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1)) return std::nullopt;
  // 2D DDA over the cells the footprint crosses, in order of t.
  const Eigen::Vector3d start = o + t0 * d;
  int i = std::clamp(static_cast<int>(start.x() / cell_size_), 0, cols_ - 2);
  int j = std::clamp(static_cast<int>(start.y() / cell_size_), 0, rows_ - 2);
  const int step_i = d.x() > 0 ? 1 : -1, step_j = d.y() > 0 ? 1 : -1;
  const double inf = std::numeric_limits<double>::infinity();
  auto next_t = [&](int a, int index, int step) {
    if (std::abs(d[a]) < 1e-15) return inf;
    const double boundary = (index + (step > 0 ? 1 : 0)) * cell_size_;
    return (boundary - o[a]) / d[a];
  };
  double tx = next_t(0, i, step_i), ty = next_t(1, j, step_j);
  const double dtx =
      std::abs(d.x()) < 1e-15 ? inf : cell_size_ / std::abs(d.x());
  const double dty =
      std::abs(d.y()) < 1e-15 ? inf : cell_size_ / std::abs(d.y());
  MeshTriangle tris[2];
  while (true) {
    double best = inf;
    const int n = CellTriangles(i, j, tris);
    for (int k = 0; k < n; ++k) {
      const double t = IntersectTriangle(o, d, tris[k]);
      if (t > 0.0 && t < best) best = t;
    }
    if (best < inf) {
      return grid_from_world_.Inverse() * (o + best * d);
    }
    if (!(std::min(tx, ty) < t1)) return std::nullopt;
    if (tx < ty) {
      i += step_i;
      tx += dtx;
    } else {
      j += step_j;
      ty += dty;
    }
    if (i < 0 || j < 0 || i > cols_ - 2 || j > rows_ - 2) return std::nullopt;
  }
}

std::optional<double> SurfaceMesh::HeightAt(const Eigen::Vector3d& x) const {
  const Eigen::Vector3d g = grid_from_world_ * x;
  const int i = static_cast<int>(std::floor(g.x() / cell_size_));
  const int j = static_cast<int>(std::floor(g.y() / cell_size_));
  if (i < 0 || j < 0 || i > cols_ - 2 || j > rows_ - 2) return std::nullopt;
  MeshTriangle tris[2];
  const int n = CellTriangles(i, j, tris);
  for (int k = 0; k < n; ++k) {
    // A vertical ray from far above, in grid coordinates.
    const Eigen::Vector3d o(g.x(), g.y(), tris[k].a.z() + 1.0);
    const double t = IntersectTriangle(o, -Eigen::Vector3d::UnitZ(), tris[k]);
    if (!std::isnan(t)) return o.z() - t;
  }
  return std::nullopt;
}

void SurfaceMesh::Triangulate(std::vector<Eigen::Vector3d>* vertices,
                              std::vector<Eigen::Vector3i>* faces) const {
  vertices->clear();
  faces->clear();
  std::vector<int> index(heights_.size(), -1);
  const Rigid3d world_from_grid = grid_from_world_.Inverse();
  for (int j = 0; j < rows_; ++j) {
    for (int i = 0; i < cols_; ++i) {
      if (!Valid(i, j)) continue;
      index[j * cols_ + i] = static_cast<int>(vertices->size());
      vertices->push_back(world_from_grid * GridVertex(i, j));
    }
  }
  auto id = [&](int i, int j) { return index[j * cols_ + i]; };
  for (int j = 0; j + 1 < rows_; ++j) {
    for (int i = 0; i + 1 < cols_; ++i) {
      std::vector<int> c;
      for (const auto& [di, dj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
        if (Valid(i + di, j + dj)) c.push_back(id(i + di, j + dj));
      }
      if (c.size() == 4) {
        faces->emplace_back(c[0], c[1], c[2]);
        faces->emplace_back(c[0], c[2], c[3]);
      } else if (c.size() == 3) {
        faces->emplace_back(c[0], c[1], c[2]);
      }
    }
  }
}

Json SurfaceMesh::Summary() const {
  Json j = Json::Object();
  j["cell_size"] = cell_size_;
  j["grid_vertices"] = Json::ArrayOf(std::vector<int>{cols_, rows_});
  j["num_input_points"] = static_cast<int64_t>(num_input_points_);
  j["num_supported_vertices"] = static_cast<int64_t>(num_supported_);
  j["num_filled_vertices"] = static_cast<int64_t>(num_filled_);
  j["num_triangles"] = static_cast<int64_t>(NumTriangles());
  const Eigen::Vector3d up = Up();
  j["up"] = Vector3Json(up);
  return j;
}

}  // namespace dcslam
