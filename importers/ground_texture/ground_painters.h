// The scene painters: each fills a canvas (a tile of one of the textures)
// from world position and seeds alone.
#pragma once

#include <cstdint>

#include "importers/ground_texture/ground_paint.h"

namespace dcslam {
namespace ground_internal {

struct PaintSpec {
  uint64_t seed = 1;           // the texture's own content
  uint64_t veg_seed = 2;       // marsh vegetation, shared by near and far
  double period_mm = 0.0;      // periodic texture domain; 0 = unique
  double veg_period_mm = 600;  // marsh: period of the vegetation
};

void PaintLawn(const PaintSpec& spec, Canvas* canvas);
void PaintMarsh(const PaintSpec& spec, Canvas* canvas);
void PaintRandom(const PaintSpec& spec, Canvas* canvas);

}  // namespace ground_internal
}  // namespace dcslam
