// Sprites shared by the scene painters: grass-like blades and leaves with
// their cast shadows.
#pragma once

#include "importers/ground_texture/ground_paint.h"

namespace dcslam {
namespace ground_internal {

struct Blade {
  Eigen::Vector2d base;  // mm
  double angle = 0;      // direction base -> tip
  double length = 10;    // mm
  double width = 1;      // mm, widest
  double bend = 0;       // total change of direction (rad)
  // Width profile: 0 = grass (widest near the base, pointed tip), 1 = cut
  // grass (blunt), 2 = leaf (lens: narrow, wide in the middle, pointed),
  // 3 = obovate leaflet (narrow at the base, round and wide at the tip).
  int profile = 0;
  Rgb color{0.05f, 0.1f, 0.03f};
  Rgb tip_color{0.05f, 0.1f, 0.03f};  // blended in over the last 15 %
  float base_shade = 0.7f;  // brightness at the base relative to the middle
  float midrib = 0.1f;      // brighter (>0) or darker (<0) centre line
  float side_light = 0.1f;  // one half lighter than the other
  float veins = 0.0f;       // side-vein contrast (leaves)
};

// Centreline points and half widths of a blade (n points).
int BladeOutline(const Blade& blade, Eigen::Vector2d* points, float* half,
                 int n);

// Draws the blade's soft shadow (offset by shadow_offset_mm, darkening by
// shadow_strength), then the blade.
void DrawBlade(Canvas* canvas, const Blade& blade,
               const Eigen::Vector2d& shadow_offset_mm, float shadow_strength,
               float shadow_soft_px);

// Brightness jitter and a hue shift towards yellow (>0) or blue (<0).
Rgb Jitter(Rng& rng, const Rgb& color, double brightness_sigma,
           double hue_sigma);

}  // namespace ground_internal
}  // namespace dcslam
