// The steered-BRIEF sampling pattern of our ORB descriptor: 256 point pairs
// inside the 31 x 31 patch, drawn once from a fixed seed (not OpenCV's
// learned bit_pattern_31 table).
#pragma once

#include <array>
#include <cstdint>

namespace dcslam {

// Offsets from the keypoint in its (unrotated) patch frame, level pixels.
struct OrbPointPair {
  int8_t x1, y1, x2, y2;
};

using OrbPattern = std::array<OrbPointPair, 256>;

// Every pattern point lies in the disc of this radius, so any rotation keeps
// the samples within +-15 px of the keypoint.
constexpr int kOrbPatternRadius = 15;

// BRIEF's G II sampling: both points of a pair i.i.d. isotropic Gaussian with
// sigma^2 = 31^2 / 25, rejected outside the disc; pairs shorter than 2 px
// (low variance after the 2-px blur) and repeated pairs are redrawn. Pure
// function of `seed`, bit-identical on every platform (integer RNG and
// Irwin-Hall normals, no transcendental functions).
OrbPattern GenerateOrbPattern(uint64_t seed);

// The pattern every OrbExtractor uses (generated once, immutable).
const OrbPattern& DefaultOrbPattern();

}  // namespace dcslam
