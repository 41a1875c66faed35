// A 256-bit binary ORB descriptor and its Hamming distance, shared by
// feature extraction, matching and the bag-of-words vocabulary.
#pragma once

#include <array>
#include <cstdint>

namespace dcslam {

using OrbDescriptor = std::array<uint64_t, 4>;

inline int HammingDistance(const OrbDescriptor& a, const OrbDescriptor& b) {
  return __builtin_popcountll(a[0] ^ b[0]) + __builtin_popcountll(a[1] ^ b[1]) +
         __builtin_popcountll(a[2] ^ b[2]) + __builtin_popcountll(a[3] ^ b[3]);
}

// Bit i of the descriptor (0..255), bit i % 64 of word i / 64.
inline bool DescriptorBit(const OrbDescriptor& d, int i) {
  return (d[i >> 6] >> (i & 63)) & 1u;
}

}  // namespace dcslam
