// The ground: a heightfield with relief, sampled on a fine grid over the
// surveyed area and a coarse grid out to the horizon. Tags lie on flattened
// spots so their corners are exactly coplanar and their true centres known.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dcslam {

struct TerrainOptions {
  // Gentle undulation over metres (std of height, metres).
  double relief_m = 0.04;
  double relief_wavelength_m = 3.0;
  // Small-scale bumps (marsh hummocks, tussocks).
  double bump_m = 0.005;
  double bump_wavelength_m = 0.5;
  // Rolling hills far from the patch, for the forward camera's horizon.
  double far_hills_m = 0.6;
  double far_hills_wavelength_m = 30.0;
  // Fine grid: square side centred at the origin, and spacing.
  double near_extent_m = 10.0;
  double near_spacing_m = 0.02;
  // Coarse grid beyond it.
  double far_extent_m = 160.0;
  double far_spacing_m = 0.25;

  void Check() const;
};

// A disc flattened to the height of its centre (tags lie on these).
struct FlatSpot {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius_m = 0.1;
  double blend_m = 0.05;
};

class Terrain {
 public:
  Terrain(const TerrainOptions& options, uint64_t seed,
          const std::vector<FlatSpot>& flat_spots);

  double Height(double x, double y) const;
  // Unit normal (z up) from the smooth gradient grid.
  Eigen::Vector3d Normal(double x, double y) const;

  // First intersection of origin + t * dir (dir unit) with t in (0, t_max].
  // The returned point lies within `tolerance_m` above the surface.
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                 double t_max, double* t, double tolerance_m = 1e-4) const;

  double min_height() const { return min_height_; }
  double max_height() const { return max_height_; }
  double max_slope() const { return max_slope_; }
  double far_extent() const { return options_.far_extent_m; }

 private:
  // Square blocks of cells bound height and slope locally (two levels: 16
  // and 128 cells), so rays skip empty space and step with the local slope.
  struct BlockLevel {
    int cells = 16;  // Per block side.
    int count = 0;   // Blocks per grid side.
    double size_m = 1.0, inv_size = 1.0;
    std::vector<float> max_height, max_slope;
  };
  struct Grid {
    double origin = 0.0;  // Both axes start at -extent/2.
    double spacing = 1.0, inv_spacing = 1.0;
    int size = 0;
    std::vector<float> height, grad_x, grad_y;
    BlockLevel levels[2];
    double max_height = 0.0;
    float Sample(const std::vector<float>& values, double x, double y) const;
    // Height and its exact bilinear gradient (for Newton steps).
    double HeightAndSlope(double x, double y, double* gx, double* gy) const;
    void BuildBlocks();
  };
  double AnalyticHeight(double x, double y, bool near) const;
  void FillGrid(Grid* grid, bool near, const std::vector<FlatSpot>& spots);
  const Grid& GridAt(double x, double y) const;
  double RefineCrossing(const Grid& g, const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& dir, double s0, double f0,
                        double s1, double f1, double tolerance) const;

  TerrainOptions options_;
  uint64_t seed_;
  Grid near_, far_;
  double min_height_ = 0.0, max_height_ = 0.0, max_slope_ = 0.0;
};

}  // namespace dcslam
