// Seeded hashing and band-limited value noise for the survey simulator.
// Everything is a pure function of (seed, coordinates), so rendering is
// deterministic whatever the thread count or the order of pixels.
#pragma once

#include <cmath>
#include <cstdint>

namespace dcslam {

// SplitMix64 finalizer: a strong 64-bit mix, cheap enough per pixel.
inline uint64_t MixBits(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline uint64_t HashCombine(uint64_t seed, uint64_t value) {
  return MixBits(seed ^ (value + 0x9e3779b97f4a7c15ULL + (seed << 6)));
}

// Uniform in [0, 1).
inline double HashToUnit(uint64_t h) {
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// Lattice value in [-1, 1] for integer coordinates.
inline double LatticeValue(uint64_t seed, int64_t ix, int64_t iy,
                           int64_t iz = 0) {
  const uint64_t h =
      HashCombine(HashCombine(HashCombine(seed, static_cast<uint64_t>(ix)),
                              static_cast<uint64_t>(iy)),
                  static_cast<uint64_t>(iz));
  return 2.0 * HashToUnit(h) - 1.0;
}

// Quintic fade: C2-continuous, so shading from noise gradients is smooth.
inline double Fade(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

// 2D value noise in [-1, 1] with unit lattice spacing.
double ValueNoise2(uint64_t seed, double x, double y);

// 3D value noise in [-1, 1] with unit lattice spacing.
double ValueNoise3(uint64_t seed, double x, double y, double z);

// Fractal sum of 3D value noise whose finest octaves are faded out where
// their wavelength falls below `footprint` (the pixel's size on the
// surface): a cheap band limit that keeps far surfaces from shimmering.
// Returns roughly [-1, 1].
double FilteredFbm3(uint64_t seed, double x, double y, double z,
                    double base_wavelength, int octaves, double footprint);

// Smooth 1D noise in [-1, 1] of time, for exposure drift and wobble.
double SmoothNoise1(uint64_t seed, double t);

}  // namespace dcslam
