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

}  // namespace ground_internal
}  // namespace dcslam
