#include "importers/simulator/procedural.h"

#include <algorithm>

namespace dcslam {

double ValueNoise2(uint64_t seed, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const double u = Fade(x - fx), v = Fade(y - fy);
  const double a = LatticeValue(seed, ix, iy);
  const double b = LatticeValue(seed, ix + 1, iy);
  const double c = LatticeValue(seed, ix, iy + 1);
  const double d = LatticeValue(seed, ix + 1, iy + 1);
  return (a + (b - a) * u) + ((c + (d - c) * u) - (a + (b - a) * u)) * v;
}

double ValueNoise3(uint64_t seed, double x, double y, double z) {
  const double fx = std::floor(x), fy = std::floor(y), fz = std::floor(z);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy),
                iz = static_cast<int64_t>(fz);
  const double u = Fade(x - fx), v = Fade(y - fy), w = Fade(z - fz);
  double plane[2];
  for (int k = 0; k < 2; ++k) {
    const double a = LatticeValue(seed, ix, iy, iz + k);
    const double b = LatticeValue(seed, ix + 1, iy, iz + k);
    const double c = LatticeValue(seed, ix, iy + 1, iz + k);
    const double d = LatticeValue(seed, ix + 1, iy + 1, iz + k);
    const double ab = a + (b - a) * u;
    plane[k] = ab + ((c + (d - c) * u) - ab) * v;
  }
  return plane[0] + (plane[1] - plane[0]) * w;
}

double FilteredFbm3(uint64_t seed, double x, double y, double z,
                    double base_wavelength, int octaves, double footprint) {
  double sum = 0.0, norm = 0.0, amplitude = 1.0;
  double frequency = 1.0 / base_wavelength;
  for (int o = 0; o < octaves; ++o) {
    const double wavelength = 1.0 / frequency;
    // Full weight above 4 footprints, none below 2 (Nyquist with margin).
    const double weight =
        std::clamp((wavelength / footprint - 2.0) / 2.0, 0.0, 1.0);
    if (weight <= 0.0) break;
    sum += weight * amplitude *
           ValueNoise3(seed + o, x * frequency, y * frequency, z * frequency);
    norm += amplitude;
    amplitude *= 0.55;
    frequency *= 2.03;  // Not 2: avoids lattice alignment between octaves.
  }
  return norm > 0.0 ? sum / norm : 0.0;
}

double SmoothNoise1(uint64_t seed, double t) {
  const double f = std::floor(t);
  const int64_t i = static_cast<int64_t>(f);
  const double a = LatticeValue(seed, i, 0), b = LatticeValue(seed, i + 1, 0);
  return a + (b - a) * Fade(t - f);
}

}  // namespace dcslam
