// Synthetic descriptors for the bag-of-words tests (include only from
// *_test.cc).
#pragma once

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "slam_frontend/features/orb_descriptor.h"

namespace dcslam {

inline OrbDescriptor RandomDescriptor(std::mt19937_64* rng) {
  return {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
}

// Flips `n` distinct random bits.
inline OrbDescriptor FlipBits(OrbDescriptor d, int n, std::mt19937_64* rng) {
  std::vector<int> bits(256);
  for (int i = 0; i < 256; ++i) bits[i] = i;
  for (int i = 0; i < n; ++i) {
    std::swap(bits[i], bits[i + (*rng)() % (256 - i)]);
    d[bits[i] >> 6] ^= uint64_t{1} << (bits[i] & 63);
  }
  return d;
}

// k random top centres, each with k sub-centres that differ from it in
// `sub_flips` bits (so siblings are ~2 * sub_flips apart and ~128 from the
// sub-centres of other top centres): the k^2 leaves of a k-ary depth-2 tree.
inline std::vector<OrbDescriptor> TwoLevelCentres(int k, int sub_flips,
                                                  std::mt19937_64* rng) {
  std::vector<OrbDescriptor> centres;
  for (int a = 0; a < k; ++a) {
    const OrbDescriptor top = RandomDescriptor(rng);
    for (int b = 0; b < k; ++b)
      centres.push_back(FlipBits(top, sub_flips, rng));
  }
  return centres;
}

// Training images: each holds `per_image` samples of random centres with up
// to `noise` flipped bits.
inline std::vector<std::vector<OrbDescriptor>> SampleImages(
    const std::vector<OrbDescriptor>& centres, int num_images, int per_image,
    int noise, std::mt19937_64* rng) {
  std::vector<std::vector<OrbDescriptor>> images(num_images);
  for (auto& image : images) {
    for (int i = 0; i < per_image; ++i) {
      const OrbDescriptor& c = centres[(*rng)() % centres.size()];
      image.push_back(FlipBits(c, (*rng)() % (noise + 1), rng));
    }
  }
  return images;
}

}  // namespace dcslam
