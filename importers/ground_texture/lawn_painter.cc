// Mown lawn seen from above: a dark thatch under-layer, four layers of
// blades from deep (dark, shadowed) to top (bright), sparse dead blades,
// clover and small weed rosettes.
#include <array>

#include "importers/ground_texture/ground_painters.h"
#include "importers/ground_texture/ground_sprites.h"

namespace dcslam {
namespace ground_internal {
namespace {

constexpr int kLayers = 4;
constexpr double kBladeCellMm = 25.0;
constexpr double kMaxBladeMm = 25.0;
// Blades per cell and layer (about 3.5 x cover in total) and brightness.
constexpr std::array<double, kLayers> kBladesPerCell = {64, 55, 48, 40};
constexpr std::array<float, kLayers> kLayerShade = {0.38f, 0.58f, 0.8f, 1.0f};
const Eigen::Vector2d kShadowDir(0.55, -0.8);  // sun from the upper left

// Linear albedos of live grass (deep, mid, yellow-green, bluish), straw,
// and brownish dry grass.
const std::array<Rgb, 4> kGreens = {
    Rgb(0.030f, 0.080f, 0.018f), Rgb(0.052f, 0.118f, 0.026f),
    Rgb(0.088f, 0.150f, 0.032f), Rgb(0.040f, 0.100f, 0.042f)};
const Rgb kStraw(0.30f, 0.24f, 0.11f);
const Rgb kDry(0.15f, 0.115f, 0.05f);

void PaintUnderLayer(const PaintSpec& spec, Canvas* canvas) {
  const int w = canvas->width(), h = canvas->height();
  std::vector<float> bright(static_cast<size_t>(w) * h, 0.0f);
  std::vector<float> hue(bright.size(), 0.0f);
  const double p = spec.period_mm;
  AddNoise(*canvas, 1.2, p, spec.seed + 11, 0.35f, bright.data());
  AddNoise(*canvas, 5.0, p, spec.seed + 12, 0.3f, bright.data());
  AddNoise(*canvas, 20.0, p, spec.seed + 13, 0.2f, bright.data());
  AddNoise(*canvas, 8.0, p, spec.seed + 14, 1.0f, hue.data());
  const Rgb soil(0.032f, 0.026f, 0.015f), moss(0.020f, 0.040f, 0.012f);
  for (int j = 0; j < h; ++j) {
    Rgb* row = canvas->Row(j);
    for (int i = 0; i < w; ++i) {
      const size_t k = static_cast<size_t>(j) * w + i;
      const Rgb base = Lerp(soil, moss, Smoothstep(-0.8f, 0.8f, hue[k]));
      row[i] = base * std::max(0.2f, 1.0f + bright[k]);
    }
  }
}

Blade GrassBlade(Rng& rng, const Eigen::Vector2d& base, int layer) {
  Blade blade;
  blade.base = base;
  blade.angle = rng.Angle();
  blade.length = 4.0 + (kMaxBladeMm - 4.0) * std::pow(rng.Uniform(), 1.7);
  blade.width = rng.Uniform(0.8, 2.0);
  blade.bend = 0.35 * rng.Normal();
  blade.profile = rng.Chance(0.35) ? 1 : 0;
  const double dead = layer == 0 ? 0.10 : 0.035;
  Rgb color;
  if (rng.Chance(dead)) {
    color = Jitter(rng, rng.Chance(0.6) ? kStraw : kDry, 0.15, 0.08);
    blade.midrib = 0.12f;
  } else {
    color = Jitter(rng, kGreens[rng.Int(4)], 0.13, 0.06);
    blade.midrib = static_cast<float>(rng.Uniform(0.05, 0.25));
  }
  blade.color = color * kLayerShade[layer];
  // Cut tips dry out: a pale straw end; pointed tips stay green.
  blade.tip_color = blade.profile == 1
                        ? Lerp(blade.color, kStraw * kLayerShade[layer], 0.6f)
                        : blade.color * 1.1f;
  blade.base_shade = 0.55f;
  blade.side_light = static_cast<float>(rng.Uniform(-0.15, 0.15));
  return blade;
}

// Trifoliate clover leaf: three obovate leaflets with a pale chevron.
void DrawClover(Canvas* canvas, Rng& rng, const Eigen::Vector2d& center) {
  const double size = rng.Uniform(5.0, 9.0);
  const double rot = rng.Angle();
  const Rgb color = Jitter(rng, Rgb(0.032f, 0.085f, 0.035f), 0.1, 0.04);
  for (int k = 0; k < 3; ++k) {
    Blade leaflet;
    leaflet.base = center;
    leaflet.angle = rot + k * 2.0 * M_PI / 3.0 + 0.15 * rng.Normal();
    leaflet.length = size * rng.Uniform(0.9, 1.1);
    leaflet.width = size * 1.1;
    leaflet.profile = 3;
    leaflet.color = color;
    leaflet.tip_color = color * 0.9f;
    leaflet.base_shade = 0.8f;
    leaflet.midrib = 0.25f;
    leaflet.side_light = 0.1f;
    DrawBlade(canvas, leaflet, kShadowDir * 0.8, 0.45f, 2.5f);
    // The pale chevron of white clover, half way out.
    Blade chevron = leaflet;
    chevron.length = size * 0.55;
    chevron.width = size * 0.75;
    chevron.color = color * 1.9f + Rgb(0.02f, 0.02f, 0.02f);
    chevron.tip_color = chevron.color;
    Eigen::Vector2d points[7];
    float half[7];
    BladeOutline(chevron, points, half, 7);
    for (float& hw : half)
      hw = std::max(0.0f, hw - 0.45f * static_cast<float>(size) * 0.5f);
    canvas->Stroke(points + 3, half + 3, 4, 1.0f,
                   [&](Rgb& pixel, float cov, float, float, int, int) {
                     Over(pixel, chevron.color, 0.5f * cov);
                   });
  }
}

// Small broad-leaved rosette (plantain/daisy-like).
void DrawRosette(Canvas* canvas, Rng& rng, const Eigen::Vector2d& center) {
  const int leaves = 4 + rng.Int(5);
  const double length = rng.Uniform(10.0, 22.0);
  const Rgb color = Jitter(rng, Rgb(0.040f, 0.090f, 0.025f), 0.12, 0.05);
  const double rot = rng.Angle();
  for (int k = 0; k < leaves; ++k) {
    Blade leaf;
    leaf.base = center;
    leaf.angle = rot + k * 2.0 * M_PI / leaves + 0.3 * rng.Normal();
    leaf.length = length * rng.Uniform(0.7, 1.1);
    leaf.width = leaf.length * rng.Uniform(0.3, 0.45);
    leaf.bend = 0.2 * rng.Normal();
    leaf.profile = 2;
    leaf.color = Jitter(rng, color, 0.06, 0.03);
    leaf.tip_color = leaf.color;
    leaf.base_shade = 0.75f;
    leaf.midrib = 0.35f;
    leaf.veins = 0.12f;
    DrawBlade(canvas, leaf, kShadowDir * 1.0, 0.45f, 3.0f);
  }
}

}  // namespace

void PaintLawn(const PaintSpec& spec, Canvas* canvas) {
  PaintUnderLayer(spec, canvas);
  const double p = spec.period_mm;
  const float soft =
      static_cast<float>(std::max(1.5, 1.2 / canvas->texel_mm()));
  for (int layer = 0; layer < kLayers; ++layer) {
    const SpriteField blades(kBladeCellMm, p, kMaxBladeMm + 5.0,
                             Hash(spec.seed, 100 + layer));
    const Eigen::Vector2d shadow = kShadowDir * (0.5 + 0.25 * layer);
    ForEachCell(blades, *canvas, [&](Rng& rng, double x0, double y0) {
      const int n = rng.Poisson(kBladesPerCell[layer]);
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d base(x0 + rng.Uniform(0, blades.cell),
                                   y0 + rng.Uniform(0, blades.cell));
        DrawBlade(canvas, GrassBlade(rng, base, layer), shadow, 0.4f, soft);
      }
    });
    if (layer == 2) {
      const SpriteField rosettes(120.0, p, 30.0, Hash(spec.seed, 201));
      ForEachCell(rosettes, *canvas, [&](Rng& rng, double x0, double y0) {
        if (!rng.Chance(0.05)) return;
        DrawRosette(canvas, rng,
                    {x0 + rng.Uniform(0, rosettes.cell),
                     y0 + rng.Uniform(0, rosettes.cell)});
      });
      const SpriteField clover(80.0, p, 55.0, Hash(spec.seed, 202));
      ForEachCell(clover, *canvas, [&](Rng& rng, double x0, double y0) {
        if (!rng.Chance(0.12)) return;
        const Eigen::Vector2d c(x0 + rng.Uniform(0, clover.cell),
                                y0 + rng.Uniform(0, clover.cell));
        const int n = 2 + rng.Int(6);
        for (int k = 0; k < n; ++k) {
          DrawClover(canvas, rng,
                     c + 12.0 * Eigen::Vector2d(rng.Normal(), rng.Normal()));
        }
      });
    }
  }
}

}  // namespace ground_internal
}  // namespace dcslam
