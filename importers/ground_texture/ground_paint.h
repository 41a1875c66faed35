// Internal painting toolkit of the ground textures: a world-mapped float
// canvas with analytic anti-aliased sprites, seeded hashing, B-spline value
// noise, and sprite cells. Everything a canvas shows is a function of world
// position and seeds only, so tiles painted in any order and on any thread
// agree at their borders.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace dcslam {
namespace ground_internal {

using Rgb = cv::Vec3f;  // linear R, G, B

inline uint64_t Mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
inline uint64_t Hash(uint64_t seed, int64_t a, int64_t b = 0) {
  return Mix64(seed ^ Mix64(static_cast<uint64_t>(a) ^
                            Mix64(static_cast<uint64_t>(b) + 0x51ed27ULL)));
}
// Uniform in [-1, 1).
inline float HashSigned(uint64_t h) {
  return static_cast<float>(h >> 40) * (2.0f / 16777216.0f) - 1.0f;
}

// splitmix64 stream: cheap to seed per sprite cell.
class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    return Mix64(state_);
  }
  double Uniform() { return (Next() >> 11) * (1.0 / 9007199254740992.0); }
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  // log-uniform in [a, b]: many small, few large.
  double LogUniform(double a, double b) {
    return a * std::exp(std::log(b / a) * Uniform());
  }
  bool Chance(double p) { return Uniform() < p; }
  int Int(int n) { return static_cast<int>(Uniform() * n); }
  double Normal() {  // Irwin-Hall approximation, plenty for jitter
    double s = 0;
    for (int k = 0; k < 4; ++k) s += Uniform();
    return (s - 2.0) * 1.7320508;
  }
  int Poisson(double mean) {
    const double limit = std::exp(-mean);
    int k = 0;
    for (double p = Uniform(); p > limit && k < 1000; p *= Uniform()) ++k;
    return k;
  }
  double Angle() { return Uniform(0.0, 2.0 * M_PI); }

 private:
  uint64_t state_;
};

// Effective period (in cells) of a lattice of nominal `cell_mm` wrapped at
// `period_mm` (0 = not periodic); *cell_mm becomes period / cells.
int PeriodCells(double period_mm, double* cell_mm);
inline int64_t WrapIndex(int64_t k, int period) {
  if (period <= 0) return k;
  const int64_t r = k % period;
  return r < 0 ? r + period : r;
}

// A CV_32FC3 tile of texels; texel (i, j) covers world
// [x0 + i t, x0 + (i+1) t) x [y0 + j t, ...) in mm (t = texel size).
class Canvas {
 public:
  Canvas(cv::Mat* rgb, double x0_mm, double y0_mm, double texel_mm,
         int64_t global_i0, int64_t global_j0)
      : rgb_(rgb),
        x0_(x0_mm),
        y0_(y0_mm),
        texel_(texel_mm),
        gi0_(global_i0),
        gj0_(global_j0) {}

  int width() const { return rgb_->cols; }
  int height() const { return rgb_->rows; }
  double texel_mm() const { return texel_; }
  double x0_mm() const { return x0_; }
  double y0_mm() const { return y0_; }
  double x1_mm() const { return x0_ + width() * texel_; }
  double y1_mm() const { return y0_ + height() * texel_; }
  double X(int i) const { return x0_ + (i + 0.5) * texel_; }  // texel centre
  double Y(int j) const { return y0_ + (j + 0.5) * texel_; }
  int64_t GlobalI(int i) const { return gi0_ + i; }
  int64_t GlobalJ(int j) const { return gj0_ + j; }
  // True if a disc (mm) may touch the canvas.
  bool Touches(const Eigen::Vector2d& center, double radius_mm) const {
    return center.x() + radius_mm >= x0_ && center.x() - radius_mm <= x1_mm() &&
           center.y() + radius_mm >= y0_ && center.y() - radius_mm <= y1_mm();
  }
  Rgb* Row(int j) { return rgb_->ptr<Rgb>(j); }
  Rgb& At(int i, int j) { return rgb_->ptr<Rgb>(j)[i]; }

  // Tapered polyline (points in mm, half widths in mm). fn(pixel, coverage,
  // t along [0, 1], s across [-1, 1], i, j) for every touched texel; the
  // coverage is the exact box-filtered cross-section, widened to
  // `softness_px` for soft shadows. Overlaps of segments count once.
  template <typename Fn>
  void Stroke(const Eigen::Vector2d* points, const float* half_widths, int n,
              float softness_px, Fn fn);

  // Filled wobbly ellipse: semi-axes a, b (mm) rotated by `angle`, radius
  // modulated by 1 + h2 cos(2(phi - p2)) + h3 cos(3(phi - p3)).
  // fn(pixel, coverage, x, y, i, j) with (x, y) the position in the shape's
  // frame scaled so that the outline is at radius 1.
  struct BlobShape {
    Eigen::Vector2d center;
    double a = 1, b = 1, angle = 0;
    float h2 = 0, p2 = 0, h3 = 0, p3 = 0;
  };
  template <typename Fn>
  void Blob(const BlobShape& shape, float softness_px, Fn fn);

 private:
  // Clipped pixel box of a world box; false if empty.
  bool PixelBox(double xmin, double ymin, double xmax, double ymax, int* i0,
                int* j0, int* i1, int* j1) const {
    *i0 = std::max(0, static_cast<int>(std::floor((xmin - x0_) / texel_)));
    *j0 = std::max(0, static_cast<int>(std::floor((ymin - y0_) / texel_)));
    *i1 = std::min(width(), static_cast<int>(std::ceil((xmax - x0_) / texel_)));
    *j1 =
        std::min(height(), static_cast<int>(std::ceil((ymax - y0_) / texel_)));
    return *i0 < *i1 && *j0 < *j1;
  }

  cv::Mat* rgb_;
  double x0_, y0_, texel_;
  int64_t gi0_, gj0_;
  std::vector<float> scratch_;
};

// Adds amplitude * value noise (cubic B-spline over a hashed lattice of
// `cell_mm`, scaled to unit standard deviation) at the texel centres of
// `canvas` to `out` (width * height floats, row-major).
void AddNoise(const Canvas& canvas, double cell_mm, double period_mm,
              uint64_t seed, float amplitude, float* out);
// The same on any texel grid: w x h texels from (x0, y0) (mm).
void AddNoiseGrid(double x0_mm, double y0_mm, double texel_mm, int w, int h,
                  double cell_mm, double period_mm, uint64_t seed,
                  float amplitude, float* out);

// Baked micro-relief: a height field (noise octaves, heights in mm) lit by
// a sun from the upper left at 45 degrees; out[k] = brightness factor of
// texel k (1 on flat ground). Gives mud and soil their lumpy look below
// the renderer's heightfield resolution.
struct ReliefOctave {
  double cell_mm;
  float amplitude_mm;
};
void ReliefShade(const Canvas& canvas, const ReliefOctave* octaves, int n,
                 double period_mm, uint64_t seed, float strength, float* out);
// The same noise at one world point.
float NoiseAt(double x_mm, double y_mm, double cell_mm, double period_mm,
              uint64_t seed);

// Noise octaves sampled on a world-aligned lattice (`step_mm`, a whole
// number of mm) covering a canvas plus `margin_mm`, for cheap bilinear
// look-ups per sprite (fields with cells >= 10 steps). Lattice points are
// whole millimetres, so every canvas computes the same values there.
class NoiseGrid {
 public:
  NoiseGrid(const Canvas& canvas, double margin_mm, int step_mm);
  void Add(double cell_mm, double period_mm, uint64_t seed, float amplitude) {
    AddNoiseGrid(x0_ - 0.5 * step_, y0_ - 0.5 * step_, step_, w_, h_, cell_mm,
                 period_mm, seed, amplitude, values_.data());
  }
  // Bilinear, clamped to the lattice.
  float At(double x_mm, double y_mm) const;

 private:
  double x0_, y0_, step_;
  int w_, h_;
  std::vector<float> values_;
};

// Cells of a jittered-grid Voronoi diagram (periodic with period_mm; 0 =
// unique) around a canvas: per point, the distance to the nearest cell
// border and a hash of the cell (mud cracks, plates).
class VoronoiCells {
 public:
  VoronoiCells(const Canvas& canvas, double cell_mm, double period_mm,
               uint64_t seed);
  // (x, y) within the canvas (mm).
  void At(double x_mm, double y_mm, float* border_mm, uint64_t* cell_id) const;

 private:
  double cell_;
  int64_t kx0_ = 0, ky0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<Eigen::Vector2d> points_;
  std::vector<uint64_t> ids_;
};

// Sprite cells: sprites of a cell are drawn from Rng(seed, cell) relative to
// the cell origin and may reach `reach_mm` beyond it. Cells are visited in
// world row-major order, so overlapping sprites stack identically in every
// tile.
struct SpriteField {
  SpriteField(double cell_mm, double period_mm, double reach_mm, uint64_t seed)
      : cell(cell_mm), reach(reach_mm), seed(seed) {
    period_cells = PeriodCells(period_mm, &cell);
  }
  double cell;
  double reach;
  uint64_t seed;
  int period_cells = 0;
};
template <typename Fn>  // fn(Rng&, cell_x0_mm, cell_y0_mm)
void ForEachCell(const SpriteField& field, const Canvas& canvas, Fn fn) {
  const auto lo = [&](double v) {
    return static_cast<int64_t>(std::floor((v - field.reach) / field.cell));
  };
  const auto hi = [&](double v) {
    return static_cast<int64_t>(std::floor((v + field.reach) / field.cell));
  };
  for (int64_t cy = lo(canvas.y0_mm()); cy <= hi(canvas.y1_mm()); ++cy) {
    for (int64_t cx = lo(canvas.x0_mm()); cx <= hi(canvas.x1_mm()); ++cx) {
      Rng rng(Hash(field.seed, WrapIndex(cx, field.period_cells),
                   WrapIndex(cy, field.period_cells)));
      fn(rng, cx * field.cell, cy * field.cell);
    }
  }
}

inline void Over(Rgb& pixel, const Rgb& color, float alpha) {
  pixel += (color - pixel) * alpha;
}
inline void Darken(Rgb& pixel, float amount) { pixel *= 1.0f - amount; }
inline Rgb Lerp(const Rgb& a, const Rgb& b, float t) { return a + (b - a) * t; }
inline float Smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// ---------------------------------------------------------------------------

template <typename Fn>
void Canvas::Stroke(const Eigen::Vector2d* points, const float* half_widths,
                    int n, float softness_px, Fn fn) {
  constexpr int kMaxPoints = 16;
  n = std::min(n, kMaxPoints);
  if (n < 2) return;
  double xmin = 1e300, ymin = 1e300, xmax = -1e300, ymax = -1e300;
  float rmax = 0;
  for (int k = 0; k < n; ++k) {
    xmin = std::min(xmin, points[k].x());
    xmax = std::max(xmax, points[k].x());
    ymin = std::min(ymin, points[k].y());
    ymax = std::max(ymax, points[k].y());
    rmax = std::max(rmax, half_widths[k]);
  }
  const double pad = rmax + softness_px * texel_;
  int bi0, bj0, bi1, bj1;
  if (!PixelBox(xmin - pad, ymin - pad, xmax + pad, ymax + pad, &bi0, &bj0,
                &bi1, &bj1)) {
    return;
  }
  // Points in pixel units; arc length for t.
  Eigen::Vector2f p[kMaxPoints];
  float r[kMaxPoints], cum[kMaxPoints];
  for (int k = 0; k < n; ++k) {
    p[k] = Eigen::Vector2f((points[k].x() - x0_) / texel_,
                           (points[k].y() - y0_) / texel_);
    r[k] = half_widths[k] / texel_;
    cum[k] = k == 0 ? 0.0f : cum[k - 1] + (p[k] - p[k - 1]).norm();
  }
  const float total = std::max(cum[n - 1], 1e-6f);
  const int bw = bi1 - bi0, bh = bj1 - bj0;
  scratch_.assign(static_cast<size_t>(bw) * bh * 4, 0.0f);
  for (size_t q = 0; q < scratch_.size(); q += 4) {
    scratch_[q] = std::numeric_limits<float>::max();
  }
  const float half_soft = 0.5f * softness_px;
  for (int k = 0; k + 1 < n; ++k) {
    const Eigen::Vector2f a = p[k], v = p[k + 1] - p[k];
    const float len2 = std::max(v.squaredNorm(), 1e-12f);
    const float len = std::sqrt(len2), inv_len2 = 1.0f / len2;
    const float rs = std::max(r[k], r[k + 1]) + half_soft + 1.0f;
    const int i0 =
        std::max(bi0, static_cast<int>(std::min(a.x(), a.x() + v.x()) - rs));
    const int i1 = std::min(
        bi1, static_cast<int>(std::max(a.x(), a.x() + v.x()) + rs) + 1);
    const int j0 =
        std::max(bj0, static_cast<int>(std::min(a.y(), a.y() + v.y()) - rs));
    const int j1 = std::min(
        bj1, static_cast<int>(std::max(a.y(), a.y() + v.y()) + rs) + 1);
    const float ux = v.x() / len, uy = v.y() / len;
    for (int j = j0; j < j1; ++j) {
      float* row = &scratch_[(static_cast<size_t>(j - bj0) * bw) * 4];
      const float qy = j + 0.5f - a.y();
      // Columns within rs of the segment's line (tight for diagonals).
      int ja = i0, jb = i1;
      if (std::abs(uy) > 1e-3f) {
        float lo = (ux * qy - rs) / uy, hi = (ux * qy + rs) / uy;
        if (lo > hi) std::swap(lo, hi);
        ja = std::max(i0, static_cast<int>(std::floor(a.x() + lo - 0.5f)));
        jb = std::min(i1, static_cast<int>(std::ceil(a.x() + hi - 0.5f)) + 1);
      }
      for (int i = ja; i < jb; ++i) {
        const float qx = i + 0.5f - a.x();
        const float t =
            std::clamp((qx * v.x() + qy * v.y()) * inv_len2, 0.0f, 1.0f);
        const float dx = qx - t * v.x(), dy = qy - t * v.y();
        const float d = std::sqrt(dx * dx + dy * dy);
        const float rr = r[k] + t * (r[k + 1] - r[k]);
        float* cell = row + (i - bi0) * 4;
        if (d - rr < cell[0]) {
          const float cross = (v.x() * qy - v.y() * qx) / len;
          cell[0] = d - rr;
          cell[1] = rr;
          cell[2] = (cum[k] + t * len) / total;
          cell[3] = std::clamp(cross / std::max(rr, 1e-3f), -1.0f, 1.0f);
        }
      }
    }
  }
  for (int j = bj0; j < bj1; ++j) {
    const float* row = &scratch_[(static_cast<size_t>(j - bj0) * bw) * 4];
    Rgb* pixels = Row(j);
    for (int i = bi0; i < bi1; ++i) {
      const float* cell = row + (i - bi0) * 4;
      const float hs = std::max(half_soft, 0.5f);
      if (cell[0] >= hs) continue;
      const float rr = cell[1], d = cell[0] + rr;
      const float cov =
          (std::min(rr, d + hs) - std::max(-rr, d - hs)) / (2 * hs);
      if (cov <= 0.0f) continue;
      fn(pixels[i], std::min(cov, 1.0f), cell[2], cell[3], i, j);
    }
  }
}

template <typename Fn>
void Canvas::Blob(const BlobShape& s, float softness_px, Fn fn) {
  const double reach =
      std::max(s.a, s.b) * (1.0 + std::abs(s.h2) + std::abs(s.h3)) +
      softness_px * texel_;
  int i0, j0, i1, j1;
  if (!PixelBox(s.center.x() - reach, s.center.y() - reach,
                s.center.x() + reach, s.center.y() + reach, &i0, &j0, &i1,
                &j1)) {
    return;
  }
  const float ca = std::cos(s.angle), sa = std::sin(s.angle);
  const float cx = (s.center.x() - x0_) / texel_,
              cy = (s.center.y() - y0_) / texel_;
  const float a = s.a / texel_, b = s.b / texel_;
  const float c2 = std::cos(2 * s.p2), s2 = std::sin(2 * s.p2);
  const float c3 = std::cos(3 * s.p3), s3 = std::sin(3 * s.p3);
  const float soft = std::max(softness_px, 1.0f);
  for (int j = j0; j < j1; ++j) {
    Rgb* pixels = Row(j);
    const float dy = j + 0.5f - cy;
    for (int i = i0; i < i1; ++i) {
      const float dx = i + 0.5f - cx;
      const float nx = (ca * dx + sa * dy) / a, ny = (-sa * dx + ca * dy) / b;
      const float rho = std::sqrt(nx * nx + ny * ny) + 1e-9f;
      const float cp = nx / rho, sp = ny / rho;
      const float cos2 = cp * cp - sp * sp, sin2 = 2 * cp * sp;
      const float cos3 = cp * cos2 - sp * sin2, sin3 = sp * cos2 + cp * sin2;
      const float m = 1.0f + s.h2 * (cos2 * c2 + sin2 * s2) +
                      s.h3 * (cos3 * c3 + sin3 * s3);
      const float radius = m * std::sqrt(a * a * cp * cp + b * b * sp * sp);
      const float sd = (rho / m - 1.0f) * radius;
      const float cov = std::clamp(0.5f - sd / soft, 0.0f, 1.0f);
      if (cov <= 0.0f) continue;
      fn(pixels[i], cov, nx / m, ny / m, i, j);
    }
  }
}

}  // namespace ground_internal
}  // namespace dcslam
