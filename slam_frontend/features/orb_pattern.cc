#include "slam_frontend/features/orb_pattern.h"

#include <cmath>
#include <set>
#include <tuple>

namespace dcslam {
namespace {

constexpr uint64_t kDefaultPatternSeed = 0x0DC51A4B21EFull;

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1) with 53 random bits (exact in double).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  // Irwin-Hall: the sum of 12 uniforms minus 6 has mean 0, variance 1 and
  // support [-6, 6]; plenty Gaussian for a sampling pattern.
  double Normal() {
    double sum = 0.0;
    for (int i = 0; i < 12; ++i) sum += Uniform();
    return sum - 6.0;
  }

 private:
  uint64_t state_;
};

struct Point {
  int x, y;
};

Point DrawPoint(SplitMix64* rng) {
  constexpr double kSigma = 31.0 / 5.0;
  constexpr int kR2 = kOrbPatternRadius * kOrbPatternRadius;
  while (true) {
    const int x = static_cast<int>(std::lround(kSigma * rng->Normal()));
    const int y = static_cast<int>(std::lround(kSigma * rng->Normal()));
    if (x * x + y * y <= kR2) return {x, y};
  }
}

}  // namespace

OrbPattern GenerateOrbPattern(uint64_t seed) {
  SplitMix64 rng(seed);
  OrbPattern pattern;
  std::set<std::tuple<int, int, int, int>> used;  // Unordered pairs.
  for (OrbPointPair& pair : pattern) {
    while (true) {
      const Point a = DrawPoint(&rng);
      const Point b = DrawPoint(&rng);
      const int dx = a.x - b.x, dy = a.y - b.y;
      if (dx * dx + dy * dy < 4) continue;
      const auto key = std::tie(a.x, a.y) < std::tie(b.x, b.y)
                           ? std::make_tuple(a.x, a.y, b.x, b.y)
                           : std::make_tuple(b.x, b.y, a.x, a.y);
      if (!used.insert(key).second) continue;
      pair = {static_cast<int8_t>(a.x), static_cast<int8_t>(a.y),
              static_cast<int8_t>(b.x), static_cast<int8_t>(b.y)};
      break;
    }
  }
  return pattern;
}

const OrbPattern& DefaultOrbPattern() {
  static const OrbPattern pattern = GenerateOrbPattern(kDefaultPatternSeed);
  return pattern;
}

}  // namespace dcslam
