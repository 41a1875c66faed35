// Mown lawn seen from above: a dark thatch under-layer, four layers of
// blades from deep (dark, shadowed) to top (bright), sparse dead blades;
// at mid scale (1-30 cm) tufts and shadowed hollows, dense clumps, dry and
// yellow patches, darker and lighter grass, and the features of
// lawn_features.h (clover, weeds, daisies, bare soil, worm casts,
// clippings, leaves). Everything repeats with the tile.
#include <array>

#include "importers/ground_texture/ground_painters.h"
#include "importers/ground_texture/ground_sprites.h"
#include "importers/ground_texture/lawn_features.h"

namespace dcslam {
namespace ground_internal {
namespace {

constexpr int kLayers = 4;
constexpr double kBladeCellMm = 25.0;
constexpr double kMaxBladeMm = 25.0;
// Blades per cell and layer (about 3.5 x cover in total) and brightness.
constexpr std::array<double, kLayers> kBladesPerCell = {64, 55, 48, 40};
constexpr std::array<float, kLayers> kLayerShade = {0.38f, 0.58f, 0.8f, 1.0f};
// How strongly the sward density thins or thickens each layer: hollows
// show the dark deep layers. Thinned layers draw up to kMaxDensity x their
// mean count and keep blades with probability density / kMaxDensity.
constexpr std::array<float, kLayers> kDensityWeight = {0.0f, 0.4f, 0.85f, 1.0f};
constexpr float kMaxDensity = 1.6f;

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

// Mid-scale state of the sward at a point; every field repeats with the
// tile. These carry the 1-30 cm structure the forward camera tracks on.
struct Sward {
  float density;  // upper-layer blades relative to the mean (hollows ~0)
  float gap;      // 1 in the open, shadowed gaps between tufts
  float dry;      // 0 green .. 1 dry, straw-coloured
  float tone;     // grass species/vigour: < 0 dark bluish, > 0 yellow-green
};

class SwardFields {
 public:
  SwardFields(const PaintSpec& spec, const Canvas& canvas, double margin_mm)
      : density_(canvas, margin_mm, 2),
        gap_(canvas, margin_mm, 2),
        dry_(canvas, margin_mm, 2),
        tone_(canvas, margin_mm, 2) {
    const double p = spec.period_mm;
    // Tufts, clumps and thin areas; compact gaps (1-3 cm, ~10 % of the
    // ground) where the sward is open down to the shaded thatch.
    density_.Add(20.0, p, spec.seed + 21, 0.45f);
    density_.Add(45.0, p, spec.seed + 22, 0.4f);
    density_.Add(120.0, p, spec.seed + 23, 0.1f);
    gap_.Add(13.0, p, spec.seed + 28, 1.0f);
    dry_.Add(30.0, p, spec.seed + 24, 0.8f);
    dry_.Add(70.0, p, spec.seed + 25, 0.3f);
    tone_.Add(35.0, p, spec.seed + 26, 0.6f);
    tone_.Add(90.0, p, spec.seed + 27, 0.2f);
  }
  Sward At(const Eigen::Vector2d& at) const {
    const double x = at.x(), y = at.y();
    return {std::max(0.0f, 1.0f + density_.At(x, y)),
            Smoothstep(-1.05f, -1.4f, gap_.At(x, y)),
            Smoothstep(0.9f, 1.5f, dry_.At(x, y)),
            std::clamp(tone_.At(x, y), -1.5f, 1.5f)};
  }

 private:
  NoiseGrid density_, gap_, dry_, tone_;
};

const Rgb kYellowed(0.11f, 0.13f, 0.035f);  // drought-stressed green

Blade GrassBlade(Rng& rng, const Eigen::Vector2d& base, int layer,
                 const Sward& sward) {
  Blade blade;
  blade.base = base;
  blade.angle = rng.Angle();
  blade.length = 4.0 + (kMaxBladeMm - 4.0) * std::pow(rng.Uniform(), 1.7);
  blade.width = rng.Uniform(0.8, 2.0);
  blade.bend = 0.35 * rng.Normal();
  blade.profile = rng.Chance(0.35) ? 1 : 0;
  // Dry patches: more dead blades (mostly near the top) and yellowed ones.
  const double dead =
      (layer == 0 ? 0.10 : 0.035) + 0.25 * sward.dry * (0.4 + 0.2 * layer);
  Rgb color;
  if (rng.Chance(dead)) {
    color = Jitter(rng, rng.Chance(0.6) ? kStraw : kDry, 0.15, 0.08);
    blade.midrib = 0.12f;
  } else {
    color = Jitter(rng, kGreens[rng.Int(4)], 0.13, 0.06);
    const float t = sward.tone;
    color = t > 0 ? Lerp(color, kGreens[2], 0.4f * t)
                  : Lerp(color, kGreens[3] * 0.8f, -0.4f * t);
    color *= 1.0f + 0.25f * t;
    color = Lerp(color, kYellowed, 0.6f * sward.dry);
    blade.midrib = static_cast<float>(rng.Uniform(0.05, 0.25));
  }
  // Blades low in a hollow are shaded by the tufts around it; those of a
  // dense clump stand up into the light (mean about 1).
  const float open = sward.density * (1.0f - sward.gap);
  const float light = 0.62f + 0.52f * Smoothstep(0.0f, 1.1f, open) +
                      0.1f * std::max(0.0f, sward.density - 1.0f);
  const float shade = kLayerShade[layer] * light;
  blade.color = color * shade;
  // Cut tips dry out: a pale straw end; pointed tips stay green.
  blade.tip_color = blade.profile == 1 ? Lerp(blade.color, kStraw * shade, 0.6f)
                                       : blade.color * 1.1f;
  blade.base_shade = 0.55f;
  blade.side_light = static_cast<float>(rng.Uniform(-0.15, 0.15));
  return blade;
}

struct BladePass {
  Canvas* canvas;
  const SwardFields* fields;
  const std::vector<LawnFeature>* features;
  int layer;
  Eigen::Vector2d shadow;
  float soft;
  double reach;
};

// Draws the blade unless the sward density (keep) or a feature (pushed)
// removes it; keep, pushed and seed are drawn by the caller whether or not
// the blade is drawn, so that tiles agree.
void MaybeDrawBlade(const BladePass& pass, const Eigen::Vector2d& base,
                    float keep, float pushed, uint64_t seed) {
  if (!pass.canvas->Touches(base, pass.reach)) return;
  const Sward sward = pass.fields->At(base);
  const float weight = kDensityWeight[pass.layer];
  if (weight > 0.0f &&
      keep * kMaxDensity >=
          (1.0f + weight * (sward.density - 1.0f)) * (1.0f - sward.gap)) {
    return;
  }
  if (!pass.features->empty() &&
      pushed < LawnBladeSuppression(*pass.features, base, pass.layer)) {
    return;
  }
  Rng rng(seed);
  DrawBlade(pass.canvas, GrassBlade(rng, base, pass.layer, sward), pass.shadow,
            0.4f, pass.soft);
}

void DrawLayer(const PaintSpec& spec, const BladePass& pass) {
  const int layer = pass.layer;
  const SpriteField blades(kBladeCellMm, spec.period_mm, pass.reach,
                           Hash(spec.seed, 100 + layer));
  const double mean = kBladesPerCell[layer] *
                      (kDensityWeight[layer] > 0.0f ? kMaxDensity : 1.0);
  ForEachCell(blades, *pass.canvas, [&](Rng& rng, double x0, double y0) {
    const int n = rng.Poisson(mean);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d base{x0 + rng.Uniform(0, blades.cell),
                                 y0 + rng.Uniform(0, blades.cell)};
      const float keep = static_cast<float>(rng.Uniform());
      const float pushed = static_cast<float>(rng.Uniform());
      MaybeDrawBlade(pass, base, keep, pushed, rng.Next());
    }
  });
}

}  // namespace

void PaintLawn(const PaintSpec& spec, Canvas* canvas) {
  PaintUnderLayer(spec, canvas);
  // Blade bases lie within reach + one cell of the canvas.
  const double reach = kMaxBladeMm + 5.0;
  const double margin = reach + kBladeCellMm + 5.0;
  const SwardFields fields(spec, *canvas, margin);
  const std::vector<LawnFeature> features =
      CollectLawnFeatures(spec.seed, spec.period_mm, *canvas, margin);
  DrawLawnFeatures(features, 0, canvas);
  BladePass pass{canvas,
                 &fields,
                 &features,
                 0,
                 Eigen::Vector2d::Zero(),
                 static_cast<float>(std::max(1.5, 1.2 / canvas->texel_mm())),
                 reach};
  for (int layer = 0; layer < kLayers; ++layer) {
    pass.layer = layer;
    pass.shadow = kShadowDir * (0.5 + 0.25 * layer);
    DrawLayer(spec, pass);
    if (layer >= 1) DrawLawnFeatures(features, layer, canvas);
  }
}

}  // namespace ground_internal
}  // namespace dcslam
