#include "importers/ground_texture/ground_paint.h"

namespace dcslam {
namespace ground_internal {
namespace {

// 1 / standard deviation of a cubic B-spline over uniform [-1, 1] values
// (variance (1/3) * 0.4794^2, the mean squared weight sum of the spline).
constexpr float kNoiseScale = 3.613f;

inline void BSplineWeights(float f, float* w) {
  const float f2 = f * f, f3 = f2 * f;
  const float g = 1.0f - f;
  w[0] = g * g * g * (1.0f / 6.0f);
  w[1] = (3.0f * f3 - 6.0f * f2 + 4.0f) * (1.0f / 6.0f);
  w[2] = (-3.0f * f3 + 3.0f * f2 + 3.0f * f + 1.0f) * (1.0f / 6.0f);
  w[3] = f3 * (1.0f / 6.0f);
}

struct AxisSamples {
  std::vector<int64_t> k;  // lattice index of the sample's cell
  std::vector<float> w;    // 4 weights per sample
  int64_t kmin = 0, kmax = 0;
};

AxisSamples MakeAxis(double origin_mm, double texel_mm, int n, double cell_mm) {
  AxisSamples axis;
  axis.k.resize(n);
  axis.w.resize(static_cast<size_t>(n) * 4);
  for (int i = 0; i < n; ++i) {
    const double x = (origin_mm + (i + 0.5) * texel_mm) / cell_mm;
    const double k = std::floor(x);
    axis.k[i] = static_cast<int64_t>(k);
    BSplineWeights(static_cast<float>(x - k), &axis.w[i * 4]);
  }
  axis.kmin = axis.k.front() - 1;
  axis.kmax = axis.k.back() + 2;
  return axis;
}

}  // namespace

int PeriodCells(double period_mm, double* cell_mm) {
  if (period_mm <= 0.0) return 0;
  const int cells =
      std::max(1, static_cast<int>(std::lround(period_mm / *cell_mm)));
  *cell_mm = period_mm / cells;
  return cells;
}

void AddNoise(const Canvas& canvas, double cell_mm, double period_mm,
              uint64_t seed, float amplitude, float* out) {
  AddNoiseGrid(canvas.x0_mm(), canvas.y0_mm(), canvas.texel_mm(),
               canvas.width(), canvas.height(), cell_mm, period_mm, seed,
               amplitude, out);
}

void ReliefShade(const Canvas& canvas, const ReliefOctave* octaves, int n,
                 double period_mm, uint64_t seed, float strength, float* out) {
  // Heights on the canvas plus a one-texel margin for central differences.
  const int w = canvas.width(), h = canvas.height();
  const int we = w + 2, he = h + 2;
  const double t = canvas.texel_mm();
  std::vector<float> height(static_cast<size_t>(we) * he, 0.0f);
  for (int k = 0; k < n; ++k) {
    if (octaves[k].cell_mm < 2.0 * t) continue;  // would only alias
    AddNoiseGrid(canvas.x0_mm() - t, canvas.y0_mm() - t, t, we, he,
                 octaves[k].cell_mm, period_mm, seed + k,
                 octaves[k].amplitude_mm, height.data());
  }
  // Light towards the upper left (-x, +y), 45 degrees up.
  const float lx = -0.566f, ly = 0.824f;
  const float scale = strength / (2.0f * static_cast<float>(t));
  for (int j = 0; j < h; ++j) {
    const float* r0 = &height[static_cast<size_t>(j) * we];
    const float* r1 = r0 + we;
    const float* r2 = r1 + we;
    float* o = out + static_cast<size_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      const float hx = r1[i + 2] - r1[i], hy = r2[i + 1] - r0[i + 1];
      const float s = 1.0f - scale * (hx * lx + hy * ly);
      o[i] = std::clamp(s, 0.35f, 1.8f);
    }
  }
}

void AddNoiseGrid(double x0_mm, double y0_mm, double texel_mm, int w, int h,
                  double cell_mm, double period_mm, uint64_t seed,
                  float amplitude, float* out) {
  const int period = PeriodCells(period_mm, &cell_mm);
  const AxisSamples ax = MakeAxis(x0_mm, texel_mm, w, cell_mm);
  const AxisSamples ay = MakeAxis(y0_mm, texel_mm, h, cell_mm);
  const int nk = static_cast<int>(ax.kmax - ax.kmin + 1);
  const int nl = static_cast<int>(ay.kmax - ay.kmin + 1);
  // Horizontal pass per lattice row, then the vertical combination.
  std::vector<float> lattice(nk);
  std::vector<float> rows(static_cast<size_t>(nl) * w);
  for (int l = 0; l < nl; ++l) {
    const int64_t gl = WrapIndex(ay.kmin + l, period);
    for (int k = 0; k < nk; ++k) {
      lattice[k] = HashSigned(Hash(seed, WrapIndex(ax.kmin + k, period), gl));
    }
    float* row = &rows[static_cast<size_t>(l) * w];
    for (int i = 0; i < w; ++i) {
      const float* wx = &ax.w[i * 4];
      const float* v = &lattice[ax.k[i] - 1 - ax.kmin];
      row[i] = wx[0] * v[0] + wx[1] * v[1] + wx[2] * v[2] + wx[3] * v[3];
    }
  }
  const float scale = amplitude * kNoiseScale;
  for (int j = 0; j < h; ++j) {
    const float* wy = &ay.w[j * 4];
    const int l0 = static_cast<int>(ay.k[j] - 1 - ay.kmin);
    const float* r0 = &rows[static_cast<size_t>(l0) * w];
    const float* r1 = r0 + w;
    const float* r2 = r1 + w;
    const float* r3 = r2 + w;
    float* o = out + static_cast<size_t>(j) * w;
    const float w0 = wy[0] * scale, w1 = wy[1] * scale, w2 = wy[2] * scale,
                w3 = wy[3] * scale;
    for (int i = 0; i < w; ++i) {
      o[i] += w0 * r0[i] + w1 * r1[i] + w2 * r2[i] + w3 * r3[i];
    }
  }
}

float NoiseAt(double x_mm, double y_mm, double cell_mm, double period_mm,
              uint64_t seed) {
  const int period = PeriodCells(period_mm, &cell_mm);
  const double x = x_mm / cell_mm, y = y_mm / cell_mm;
  const double kx = std::floor(x), ky = std::floor(y);
  float wx[4], wy[4];
  BSplineWeights(static_cast<float>(x - kx), wx);
  BSplineWeights(static_cast<float>(y - ky), wy);
  float sum = 0.0f;
  for (int b = 0; b < 4; ++b) {
    const int64_t l = WrapIndex(static_cast<int64_t>(ky) - 1 + b, period);
    float row = 0.0f;
    for (int a = 0; a < 4; ++a) {
      const int64_t k = WrapIndex(static_cast<int64_t>(kx) - 1 + a, period);
      row += wx[a] * HashSigned(Hash(seed, k, l));
    }
    sum += wy[b] * row;
  }
  return sum * kNoiseScale;
}

NoiseGrid::NoiseGrid(const Canvas& canvas, double margin_mm, int step_mm)
    : step_(std::max(1, step_mm)) {
  x0_ = std::floor((canvas.x0_mm() - margin_mm) / step_) * step_;
  y0_ = std::floor((canvas.y0_mm() - margin_mm) / step_) * step_;
  w_ = static_cast<int>(std::ceil((canvas.x1_mm() + margin_mm - x0_) / step_)) +
       1;
  h_ = static_cast<int>(std::ceil((canvas.y1_mm() + margin_mm - y0_) / step_)) +
       1;
  values_.assign(static_cast<size_t>(w_) * h_, 0.0f);
}

float NoiseGrid::At(double x_mm, double y_mm) const {
  const double gx = std::clamp((x_mm - x0_) / step_, 0.0, w_ - 1.001);
  const double gy = std::clamp((y_mm - y0_) / step_, 0.0, h_ - 1.001);
  const int i = static_cast<int>(gx), j = static_cast<int>(gy);
  const float ax = static_cast<float>(gx - i), ay = static_cast<float>(gy - j);
  const float* r0 = &values_[static_cast<size_t>(j) * w_ + i];
  const float* r1 = r0 + w_;
  return (1 - ay) * ((1 - ax) * r0[0] + ax * r0[1]) +
         ay * ((1 - ax) * r1[0] + ax * r1[1]);
}

VoronoiCells::VoronoiCells(const Canvas& canvas, double cell_mm,
                           double period_mm, uint64_t seed)
    : cell_(cell_mm) {
  const int period = PeriodCells(period_mm, &cell_);
  kx0_ = static_cast<int64_t>(std::floor(canvas.x0_mm() / cell_)) - 2;
  ky0_ = static_cast<int64_t>(std::floor(canvas.y0_mm() / cell_)) - 2;
  nx_ = static_cast<int>(std::floor(canvas.x1_mm() / cell_) - kx0_) + 3;
  ny_ = static_cast<int>(std::floor(canvas.y1_mm() / cell_) - ky0_) + 3;
  points_.resize(static_cast<size_t>(nx_) * ny_);
  ids_.resize(points_.size());
  for (int b = 0; b < ny_; ++b) {
    for (int a = 0; a < nx_; ++a) {
      const int64_t kx = kx0_ + a, ky = ky0_ + b;
      const uint64_t h =
          Hash(seed, WrapIndex(kx, period), WrapIndex(ky, period));
      // Jitter within [0.1, 0.9] of the cell: the 3 x 3 neighbourhood
      // always holds the nearest points.
      const double jx = 0.5 + 0.4 * HashSigned(h);
      const double jy = 0.5 + 0.4 * HashSigned(Mix64(h));
      const size_t q = static_cast<size_t>(b) * nx_ + a;
      points_[q] = Eigen::Vector2d((kx + jx) * cell_, (ky + jy) * cell_);
      ids_[q] = Mix64(h + 1);
    }
  }
}

void VoronoiCells::At(double x_mm, double y_mm, float* border_mm,
                      uint64_t* cell_id) const {
  const int a0 = std::clamp(
      static_cast<int>(std::floor(x_mm / cell_) - kx0_) - 1, 0, nx_ - 3);
  const int b0 = std::clamp(
      static_cast<int>(std::floor(y_mm / cell_) - ky0_) - 1, 0, ny_ - 3);
  const Eigen::Vector2d x(x_mm, y_mm);
  size_t best = 0;
  double d1 = 1e300;
  for (int b = b0; b < b0 + 3; ++b) {
    for (int a = a0; a < a0 + 3; ++a) {
      const size_t q = static_cast<size_t>(b) * nx_ + a;
      const double d = (points_[q] - x).squaredNorm();
      if (d < d1) {
        d1 = d;
        best = q;
      }
    }
  }
  // Distance to the nearest bisector between `best` and a neighbour.
  double border = 1e300;
  const Eigen::Vector2d& p = points_[best];
  for (int b = b0; b < b0 + 3; ++b) {
    for (int a = a0; a < a0 + 3; ++a) {
      const size_t q = static_cast<size_t>(b) * nx_ + a;
      if (q == best) continue;
      const double d2 = (points_[q] - x).squaredNorm();
      border = std::min(border, (d2 - d1) / (2.0 * (points_[q] - p).norm()));
    }
  }
  *border_mm = static_cast<float>(border);
  *cell_id = ids_[best];
}

}  // namespace ground_internal
}  // namespace dcslam
