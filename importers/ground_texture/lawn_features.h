// Mid-scale lawn features (1-20 cm) that the forward camera tracks on:
// clover patches, broad-leaved weeds, daisies, bare spots, worm casts,
// clipping clumps, fallen leaves, seed heads, dead tillers and shadowed
// gaps between tufts. Features are collected per canvas from
// periodic sprite cells first, so that the grass painter can thin its
// blades over them (weeds and bare soil push grass aside), then drawn
// between the blade layers.
#pragma once

#include <vector>

#include "importers/ground_texture/ground_paint.h"

namespace dcslam {
namespace ground_internal {

enum class LawnFeatureKind {
  kBare,        // dry soil showing through (under all blades)
  kRosette,     // plantain/dandelion, flat under the upper blades
  kDaisy,       // small rosette of spoon-shaped leaves (not in flower)
  kClover,      // white clover patch
  kCast,        // worm cast: a heap of soil pellets
  kClipping,    // clump of dried mowing clippings (on top)
  kLeaf,        // fallen tree leaf (on top)
  kSeedHead,    // pale panicle of annual meadow-grass (on top)
  kDeadTiller,  // a few straw-coloured dead blades from one point
  kGap,         // open, shadowed gap between tufts (under the top blades)
};

struct LawnFeature {
  LawnFeatureKind kind;
  Eigen::Vector2d center;  // mm
  double radius_mm;
  uint64_t seed;  // detail stream
};

// Features whose extent may touch the canvas grown by margin_mm, in a fixed
// order (kinds, then world cell order).
std::vector<LawnFeature> CollectLawnFeatures(uint64_t seed, double period_mm,
                                             const Canvas& canvas,
                                             double margin_mm);

// Fraction of blades of `layer` (0 deep .. 3 top) that a feature removes at
// `at` (0 = none, 1 = all).
float LawnBladeSuppression(const std::vector<LawnFeature>& features,
                           const Eigen::Vector2d& at, int layer);

// Drawing stages (between the blade layers): 0 before layer 0, 1 after
// layer 1, 2 after layer 2, 3 after the top layer.
void DrawLawnFeatures(const std::vector<LawnFeature>& features, int stage,
                      Canvas* canvas);

}  // namespace ground_internal
}  // namespace dcslam
