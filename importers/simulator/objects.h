// Objects around the surveyed patch (trees, bushes, posts), so the forward
// camera sees structure at many depths. Shapes are analytic (vertical
// cylinders and ellipsoids): exact intersections and depths, cheap to trace.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dcslam {

class Terrain;

struct ObjectOptions {
  int num_trees = 24;
  int num_bushes = 40;
  int num_posts = 12;
  // Nothing is placed closer than this to the patch edge (the walkers'
  // lead-in and turns happen there).
  double clearance_m = 1.2;
  double max_distance_m = 40.0;

  void Check() const;
};

enum class ShapeKind { kCylinder, kEllipsoid };
enum class SurfaceKind { kBark, kFoliage, kWood };

// One primitive; a tree is a trunk cylinder plus a canopy ellipsoid.
struct Shape {
  ShapeKind kind = ShapeKind::kCylinder;
  SurfaceKind surface = SurfaceKind::kWood;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // Cylinder: base centre.
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();   // Cylinder: (r, r, h).
  Eigen::Vector3f color = Eigen::Vector3f::Constant(0.3f);
  uint64_t seed = 0;
  // Bounding sphere, for culling.
  Eigen::Vector3d bound_center = Eigen::Vector3d::Zero();
  double bound_radius = 0.0;
};

struct ShapeHit {
  double t = 0.0;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
};

// Places objects outside the patch (half sizes), sitting on the terrain.
std::vector<Shape> PlaceObjects(const ObjectOptions& options, uint64_t seed,
                                double patch_half_x, double patch_half_y,
                                const Terrain& terrain);

// Nearest intersection with t in (t_min, *hit.t) (hit->t is the bound).
bool IntersectShape(const Shape& shape, const Eigen::Vector3d& origin,
                    const Eigen::Vector3d& dir, ShapeHit* hit);

// Linear albedo at a surface point; `footprint` = pixel size there (m).
Eigen::Vector3f ShapeAlbedo(const Shape& shape, const Eigen::Vector3d& point,
                            double footprint);

}  // namespace dcslam
