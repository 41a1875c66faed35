#include "importers/simulator/terrain.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "colmap_ext/util/check.h"
#include "importers/simulator/procedural.h"

namespace dcslam {
namespace {

double SmoothStep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Three octaves of value noise scaled to a unit standard deviation (about).
double Octaves(uint64_t seed, double x, double y, double wavelength) {
  double sum = 0.0, amplitude = 1.0, frequency = 1.0 / wavelength;
  for (int o = 0; o < 3; ++o) {
    sum += amplitude * ValueNoise2(seed + 17 * o, x * frequency, y * frequency);
    amplitude *= 0.45;
    frequency *= 2.1;
  }
  return 1.6 * sum;
}

}  // namespace

void TerrainOptions::Check() const {
  DCSLAM_CHECK(relief_m >= 0.0 && relief_m <= 1.0,
               "Terrain.relief_m must be in [0, 1], got " << relief_m);
  DCSLAM_CHECK(bump_m >= 0.0 && bump_m <= 0.5,
               "Terrain.bump_m must be in [0, 0.5], got " << bump_m);
  DCSLAM_CHECK(far_hills_m >= 0.0 && far_hills_m <= 10.0,
               "Terrain.far_hills_m must be in [0, 10], got " << far_hills_m);
  DCSLAM_CHECK(relief_wavelength_m > 0.1 && bump_wavelength_m > 0.02 &&
                   far_hills_wavelength_m > 1.0,
               "Terrain wavelengths are too short");
  DCSLAM_CHECK(
      near_spacing_m > 0.0 && near_spacing_m <= 0.1,
      "Terrain.near_spacing_m must be in (0, 0.1], got " << near_spacing_m);
  DCSLAM_CHECK(near_extent_m > 1.0 && near_extent_m / near_spacing_m < 8000,
               "Terrain.near_extent_m out of range: " << near_extent_m);
  DCSLAM_CHECK(far_extent_m > near_extent_m && far_spacing_m > 0.0 &&
                   far_extent_m / far_spacing_m < 8000,
               "Terrain.far_extent_m/far_spacing_m out of range");
}

Terrain::Terrain(const TerrainOptions& options, uint64_t seed,
                 const std::vector<FlatSpot>& flat_spots)
    : options_(options), seed_(seed) {
  options_.Check();
  near_.spacing = options_.near_spacing_m;
  near_.inv_spacing = 1.0 / near_.spacing;
  near_.size =
      static_cast<int>(std::ceil(options_.near_extent_m / near_.spacing)) + 1;
  near_.origin = -0.5 * (near_.size - 1) * near_.spacing;
  far_.spacing = options_.far_spacing_m;
  far_.inv_spacing = 1.0 / far_.spacing;
  far_.size =
      static_cast<int>(std::ceil(options_.far_extent_m / far_.spacing)) + 1;
  far_.origin = -0.5 * (far_.size - 1) * far_.spacing;
  FillGrid(&far_, false, {});
  FillGrid(&near_, true, flat_spots);
  near_.BuildBlocks();
  far_.BuildBlocks();
  min_height_ = 1e9;
  max_height_ = -1e9;
  for (const Grid* g : {&near_, &far_}) {
    for (const float h : g->height) {
      min_height_ = std::min<double>(min_height_, h);
      max_height_ = std::max<double>(max_height_, h);
    }
    for (const float m : g->levels[0].max_slope) {
      max_slope_ = std::max<double>(max_slope_, m);
    }
  }
  min_height_ -= 1e-4;
  max_height_ += 1e-4;
}

double Terrain::AnalyticHeight(double x, double y, bool near) const {
  const double r = std::hypot(x, y);
  double h = options_.relief_m *
             Octaves(seed_ + 1, x, y, options_.relief_wavelength_m);
  h += options_.far_hills_m * SmoothStep(8.0, 35.0, r) *
       Octaves(seed_ + 2, x, y, options_.far_hills_wavelength_m);
  if (near) {
    // Fine bumps fade out before the fine grid ends, so the coarse grid
    // continues the surface without a step.
    const double half = 0.5 * options_.near_extent_m;
    const double window = 1.0 - SmoothStep(half - 1.5, half - 0.2,
                                           std::max(std::abs(x), std::abs(y)));
    h += window * options_.bump_m *
         Octaves(seed_ + 3, x, y, options_.bump_wavelength_m);
  }
  return h;
}

void Terrain::FillGrid(Grid* grid, bool near,
                       const std::vector<FlatSpot>& spots) {
  const int n = grid->size;
  grid->height.assign(static_cast<size_t>(n) * n, 0.0f);
  std::vector<double> spot_heights;
  for (const FlatSpot& s : spots) {
    spot_heights.push_back(AnalyticHeight(s.center.x(), s.center.y(), near));
  }
  auto fill_rows = [&](int row_begin, int row_end) {
    for (int j = row_begin; j < row_end; ++j) {
      const double y = grid->origin + j * grid->spacing;
      for (int i = 0; i < n; ++i) {
        const double x = grid->origin + i * grid->spacing;
        double h = AnalyticHeight(x, y, near);
        for (size_t k = 0; k < spots.size(); ++k) {
          const double d = (Eigen::Vector2d(x, y) - spots[k].center).norm();
          const double w =
              1.0 - SmoothStep(spots[k].radius_m,
                               spots[k].radius_m + spots[k].blend_m, d);
          h += w * (spot_heights[k] - h);
        }
        grid->height[static_cast<size_t>(j) * n + i] = static_cast<float>(h);
      }
    }
  };
  std::thread helper(fill_rows, 0, n / 2);
  fill_rows(n / 2, n);
  helper.join();
  // Central-difference gradients, interpolated at render time so shading
  // is smooth across cells.
  grid->grad_x.assign(grid->height.size(), 0.0f);
  grid->grad_y.assign(grid->height.size(), 0.0f);
  const double inv = 1.0 / (2.0 * grid->spacing);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, n - 1);
      const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, n - 1);
      const size_t at = static_cast<size_t>(j) * n + i;
      grid->grad_x[at] =
          static_cast<float>((grid->height[static_cast<size_t>(j) * n + i1] -
                              grid->height[static_cast<size_t>(j) * n + i0]) *
                             inv * 2.0 / (i1 - i0));
      grid->grad_y[at] =
          static_cast<float>((grid->height[static_cast<size_t>(j1) * n + i] -
                              grid->height[static_cast<size_t>(j0) * n + i]) *
                             inv * 2.0 / (j1 - j0));
    }
  }
}

float Terrain::Grid::Sample(const std::vector<float>& values, double x,
                            double y) const {
  const double gx = std::clamp((x - origin) * inv_spacing, 0.0, size - 1.0001);
  const double gy = std::clamp((y - origin) * inv_spacing, 0.0, size - 1.0001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float u = static_cast<float>(gx - i), v = static_cast<float>(gy - j);
  const float* row0 = values.data() + static_cast<size_t>(j) * size + i;
  const float* row1 = row0 + size;
  const float a = row0[0] + (row0[1] - row0[0]) * u;
  const float b = row1[0] + (row1[1] - row1[0]) * u;
  return a + (b - a) * v;
}

double Terrain::Grid::HeightAndSlope(double x, double y, double* gx,
                                     double* gy) const {
  const double fx = std::clamp((x - origin) * inv_spacing, 0.0, size - 1.0001);
  const double fy = std::clamp((y - origin) * inv_spacing, 0.0, size - 1.0001);
  const int i = static_cast<int>(fx), j = static_cast<int>(fy);
  const double u = fx - i, v = fy - j;
  const float* r0 = height.data() + static_cast<size_t>(j) * size + i;
  const float* r1 = r0 + size;
  const double a = r0[0] + (r0[1] - r0[0]) * u;
  const double b = r1[0] + (r1[1] - r1[0]) * u;
  *gx = ((r0[1] - r0[0]) * (1 - v) + (r1[1] - r1[0]) * v) * inv_spacing;
  *gy = (b - a) * inv_spacing;
  return a + (b - a) * v;
}

const Terrain::Grid& Terrain::GridAt(double x, double y) const {
  const double half = -near_.origin - near_.spacing;
  return (std::abs(x) < half && std::abs(y) < half) ? near_ : far_;
}

double Terrain::Height(double x, double y) const {
  const Grid& g = GridAt(x, y);
  return g.Sample(g.height, x, y);
}

Eigen::Vector3d Terrain::Normal(double x, double y) const {
  const Grid& g = GridAt(x, y);
  return Eigen::Vector3d(-g.Sample(g.grad_x, x, y), -g.Sample(g.grad_y, x, y),
                         1.0)
      .normalized();
}

void Terrain::Grid::BuildBlocks() {
  const int cells[2] = {16, 128};
  for (int l = 0; l < 2; ++l) {
    BlockLevel& level = levels[l];
    level.cells = cells[l];
    level.count = (size - 1 + level.cells - 1) / level.cells;
    level.size_m = level.cells * spacing;
    level.inv_size = 1.0 / level.size_m;
    level.max_height.assign(static_cast<size_t>(level.count) * level.count,
                            -1e9f);
    level.max_slope.assign(level.max_height.size(), 0.0f);
  }
  // Each cell (i, j) spans nodes i..i+1, j..j+1. A bilinear cell's gradient
  // components are bounded by its edge slopes, hence sqrt(2) * max edge.
  for (int j = 0; j + 1 < size; ++j) {
    for (int i = 0; i + 1 < size; ++i) {
      const float* r0 = &height[static_cast<size_t>(j) * size + i];
      const float* r1 = r0 + size;
      const float top =
          std::max(std::max(r0[0], r0[1]), std::max(r1[0], r1[1])) + 1e-5f;
      const float edge =
          std::max(std::max(std::abs(r0[1] - r0[0]), std::abs(r1[1] - r1[0])),
                   std::max(std::abs(r1[0] - r0[0]), std::abs(r1[1] - r0[1])));
      const float slope =
          static_cast<float>(std::sqrt(2.0) * edge / spacing) + 1e-4f;
      for (BlockLevel& level : levels) {
        const size_t b = static_cast<size_t>(j / level.cells) * level.count +
                         i / level.cells;
        level.max_height[b] = std::max(level.max_height[b], top);
        level.max_slope[b] = std::max(level.max_slope[b], slope);
      }
    }
  }
  max_height = *std::max_element(levels[1].max_height.begin(),
                                 levels[1].max_height.end());
}

double Terrain::RefineCrossing(const Grid& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& dir, double s0, double f0,
                               double s1, double f1, double tolerance) const {
  // Illinois regula falsi on [s0 (above), s1 (below)]; returns a point at
  // most `tolerance` above the surface.
  for (int iter = 0; iter < 60; ++iter) {
    const double s = s1 - f1 * (s1 - s0) / (f1 - f0);
    const Eigen::Vector3d p = origin + s * dir;
    const double f = p.z() - g.Sample(g.height, p.x(), p.y());
    if (f >= 0.0 && f < tolerance) return s;
    if (f >= 0.0) {
      s0 = s;
      f0 = f;
      f1 *= 0.5;
    } else {
      s1 = s;
      f1 = f;
      f0 *= 0.5;
    }
  }
  return s0;
}

bool Terrain::Intersect(const Eigen::Vector3d& origin,
                        const Eigen::Vector3d& dir, double t_max, double* t,
                        double tolerance_m) const {
  // Lipschitz stepping per block: within a block the clearance above the
  // ground shrinks at most at rate (-dir.z + slope * |dir_xy|), so a step of
  // clearance / rate that stays inside the block never crosses the surface.
  // Blocks whose highest point lies below the ray are skipped whole.
  const double horizontal = std::sqrt(dir.x() * dir.x() + dir.y() * dir.y());
  double s = 0.0;
  if (origin.z() > max_height_) {
    if (dir.z() >= 0.0) return false;
    s = (origin.z() - max_height_) / -dir.z();
  }
  const double half_far = 0.5 * options_.far_extent_m;
  const double inv_dx = dir.x() != 0.0 ? 1.0 / dir.x() : 0.0;
  const double inv_dy = dir.y() != 0.0 ? 1.0 / dir.y() : 0.0;
  for (int iter = 0; iter < 2000 && s <= t_max; ++iter) {
    const Eigen::Vector3d p = origin + s * dir;
    if (std::abs(p.x()) > half_far || std::abs(p.y()) > half_far) return false;
    if (p.z() > max_height_ && dir.z() >= 0.0) return false;
    const Grid& g = GridAt(p.x(), p.y());
    // Above the whole fine grid: jump to its top in one step (the segment
    // stays inside the grid's square if both ends do).
    if (&g == &near_ && dir.z() < 0.0 && p.z() > near_.max_height) {
      const double jump = (origin.z() - near_.max_height) / -dir.z();
      const Eigen::Vector3d q = origin + jump * dir;
      if (jump > s && &GridAt(q.x(), q.y()) == &near_) {
        s = jump + 1e-9;
        continue;
      }
    }
    // Coarse block, then fine block: skip it if the ray stays above its top
    // until it leaves (exits are computed with a hair added, to move on).
    bool skipped = false;
    size_t b = 0;
    double exit = 0.0;
    for (int l = 1; l >= 0 && !skipped; --l) {
      const BlockLevel& level = g.levels[l];
      const int bx =
          std::clamp(static_cast<int>((p.x() - g.origin) * level.inv_size), 0,
                     level.count - 1);
      const int by =
          std::clamp(static_cast<int>((p.y() - g.origin) * level.inv_size), 0,
                     level.count - 1);
      const double x0 = g.origin + bx * level.size_m;
      const double y0 = g.origin + by * level.size_m;
      const double ex = dir.x() > 0 ? (x0 + level.size_m - origin.x()) * inv_dx
                        : dir.x() < 0 ? (x0 - origin.x()) * inv_dx
                                      : 1e30;
      const double ey = dir.y() > 0 ? (y0 + level.size_m - origin.y()) * inv_dy
                        : dir.y() < 0 ? (y0 - origin.y()) * inv_dy
                                      : 1e30;
      exit = std::max(std::min(ex, ey), s) + 1e-7 * (1.0 + s);
      b = static_cast<size_t>(by) * level.count + bx;
      const double top = level.max_height[b];
      if (p.z() > top && p.z() + (exit - s) * dir.z() > top) {
        s = exit;
        skipped = true;
      }
    }
    if (skipped) continue;
    double gx = 0.0, gy = 0.0;
    const double clearance = p.z() - g.HeightAndSlope(p.x(), p.y(), &gx, &gy);
    // The tolerance grows with distance: far away a millimetre is sub-pixel.
    const double tolerance = tolerance_m * (1.0 + 2.0 * s);
    if (clearance < tolerance) {
      *t = s;
      return true;
    }
    const double rate = -dir.z() + g.levels[0].max_slope[b] * horizontal;
    const double safe = rate <= 1e-12 ? 1e30 : clearance / rate;
    // Close to the surface, a Newton step on the local tangent plane beats
    // the (slow at grazing angles) safe step; a crossing is bracketed.
    const double approach = gx * dir.x() + gy * dir.y() - dir.z();
    if (clearance < 0.05 && approach > 1e-9 && clearance / approach > safe &&
        s + clearance / approach < exit) {
      const double s_newton = s + clearance / approach;
      const Eigen::Vector3d q = origin + s_newton * dir;
      const double f_newton = q.z() - g.Sample(g.height, q.x(), q.y());
      if (f_newton >= 0.0) {
        s = s_newton;
        continue;
      }
      *t = RefineCrossing(g, origin, dir, s, clearance, s_newton, f_newton,
                          tolerance);
      return true;
    }
    s = std::min(s + safe, exit);
  }
  return false;
}

}  // namespace dcslam
