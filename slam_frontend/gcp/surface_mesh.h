// A 2.5D triangular surface mesh fitted to a sparse point cloud, for
// back-projecting image points onto the ground (the paper's GCP step).
//
// Ground surveys look down at a surface that is a height field over its
// dominant plane, so the mesh is a regular grid in that plane: each vertex
// height is a robust (Tukey IRLS, distance-weighted) local plane fit to the
// points around it, which ignores stray points and keeps slopes unbiased;
// small holes are filled from their neighbours, larger ones stay open. Two
// triangles per grid cell. The up direction is the plane normal on the side
// of the cameras.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/util/json.h"

namespace dcslam {

struct SurfaceMeshOptions {
  // Grid spacing in model units; 0 picks it from the point density so that
  // a cell holds about points_per_cell points.
  double cell_size = 0.0;
  double points_per_cell = 8.0;
  double min_cell_size = 0.002;
  double max_cell_size = 1.0;
  // A vertex height uses the points within this many cells of it.
  double support_radius_cells = 1.5;
  int min_support_points = 5;
  // Unsupported vertices are filled from supported neighbours up to this
  // many cells away; beyond, the mesh has a hole.
  int max_hole_fill_cells = 3;
  void Check() const;
};

struct MeshTriangle {
  Eigen::Vector3d a, b, c;
};

class SurfaceMesh {
 public:
  // Fits the mesh to `points` (world frame). `view_centers` (non-empty)
  // decide which side is up. Throws dcslam::Error if there are too few
  // points or they do not span a surface.
  static SurfaceMesh Fit(const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector3d>& view_centers,
                         const SurfaceMeshOptions& options);

  // The first intersection with t > 0 of origin + t * direction, in world
  // coordinates; nullopt if the ray misses the mesh.
  std::optional<Eigen::Vector3d> IntersectRay(
      const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const;

  // Vertices (world frame) and triangles (counter-clockwise seen from
  // above, so normals point up), for export.
  void Triangulate(std::vector<Eigen::Vector3d>* vertices,
                   std::vector<Eigen::Vector3i>* faces) const;

  // Height above the mesh's base plane of world point x's footprint, if the
  // footprint lies on a triangle (for tests and diagnostics).
  std::optional<double> HeightAt(const Eigen::Vector3d& x) const;

  double cell_size() const { return cell_size_; }
  int num_cols() const { return cols_; }
  int num_rows() const { return rows_; }
  // Up direction (unit, world frame).
  Eigen::Vector3d Up() const;
  size_t NumSupportedVertices() const { return num_supported_; }
  size_t NumFilledVertices() const { return num_filled_; }
  size_t NumTriangles() const;
  Json Summary() const;

 private:
  // Vertex (i, j) lies at grid coordinates (i * cell, j * cell, height).
  bool Valid(int i, int j) const;
  Eigen::Vector3d GridVertex(int i, int j) const;
  // Vertex heights from the points (grid coordinates, origin = vertex
  // (0, 0) in their xy), then small holes filled.
  void FitHeights(const std::vector<Eigen::Vector3d>& grid_points,
                  const Eigen::Vector2d& origin,
                  const SurfaceMeshOptions& options);
  void FillHoles(int max_hole_fill_cells);
  // Triangles of cell (i, j) in grid coordinates (0, 1 or 2).
  int CellTriangles(int i, int j, MeshTriangle out[2]) const;

  Rigid3d grid_from_world_;
  double cell_size_ = 0.0;
  int cols_ = 0;                 // Vertices along x.
  int rows_ = 0;                 // Vertices along y.
  std::vector<double> heights_;  // rows_ * cols_, NaN where unsupported.
  size_t num_supported_ = 0;
  size_t num_filled_ = 0;
  size_t num_input_points_ = 0;
};

}  // namespace dcslam
