#include "importers/ground_texture/lawn_features.h"

#include <array>

#include "importers/ground_texture/ground_sprites.h"

namespace dcslam {
namespace ground_internal {
namespace {

const Eigen::Vector2d kShadowDir(0.55, -0.8);  // sun from the upper left
const Rgb kSoil(0.105f, 0.082f, 0.058f);       // dry, crumbly
const Rgb kMoistSoil(0.060f, 0.048f, 0.036f);
const Rgb kStraw(0.30f, 0.24f, 0.11f);

struct KindSpec {
  LawnFeatureKind kind;
  double cell_mm;
  double chance;  // per cell
  double rmin_mm, rmax_mm;
};
// Per 0.5 m tile about: 1 bare spot, 2 weeds, 1 daisy, 4 clover patches
// (most small), 3 worm casts, 3 clipping clumps, 0.4 leaves, 20 seed heads,
// 20 dead tillers and 130 gaps. Many small items rather than a few salient
// ones: anything that stands out (a white flower) visibly repeats with the
// tile in the forward camera.
constexpr std::array<KindSpec, 10> kKinds = {{
    {LawnFeatureKind::kBare, 250.0, 0.25, 10.0, 25.0},
    {LawnFeatureKind::kRosette, 250.0, 0.45, 15.0, 40.0},
    {LawnFeatureKind::kDaisy, 170.0, 0.12, 9.0, 16.0},
    {LawnFeatureKind::kClover, 170.0, 0.45, 12.0, 60.0},
    {LawnFeatureKind::kCast, 125.0, 0.2, 6.0, 13.0},
    {LawnFeatureKind::kClipping, 170.0, 0.3, 10.0, 25.0},
    {LawnFeatureKind::kLeaf, 250.0, 0.1, 16.0, 30.0},
    {LawnFeatureKind::kSeedHead, 60.0, 0.35, 8.0, 20.0},
    {LawnFeatureKind::kDeadTiller, 60.0, 0.3, 6.0, 16.0},
    {LawnFeatureKind::kGap, 40.0, 0.75, 5.0, 15.0},
}};
// Everything a feature draws lies within this distance of its centre.
double Reach(double radius_mm) { return 1.5 * radius_mm + 15.0; }

// Gaussian scatter, clamped to `max_mm` so that features stay in reach.
Eigen::Vector2d Scatter(Rng& rng, double sigma_mm, double max_mm) {
  // Braces: initializers are evaluated in order (deterministic streams).
  Eigen::Vector2d d = sigma_mm * Eigen::Vector2d{rng.Normal(), rng.Normal()};
  const double n = d.norm();
  if (n > max_mm) d *= max_mm / n;
  return d;
}

// Blades removed per layer (0 deep .. 3 top) inside a feature.
std::array<float, 4> Suppression(LawnFeatureKind kind) {
  switch (kind) {
    case LawnFeatureKind::kBare:
      return {0.9f, 0.9f, 0.85f, 0.8f};
    case LawnFeatureKind::kRosette:
      return {0.0f, 0.3f, 0.9f, 0.75f};
    case LawnFeatureKind::kDaisy:
      return {0.0f, 0.3f, 0.8f, 0.6f};
    case LawnFeatureKind::kClover:
      return {0.0f, 0.0f, 0.3f, 0.6f};
    case LawnFeatureKind::kCast:
      return {0.0f, 0.0f, 0.5f, 0.7f};
    case LawnFeatureKind::kGap:
      return {0.0f, 0.0f, 0.5f, 0.9f};
    default:
      return {0.0f, 0.0f, 0.0f, 0.0f};
  }
}

// Trifoliate clover leaf: three obovate leaflets with a pale chevron.
void DrawCloverLeaf(Canvas* canvas, Rng& rng, const Eigen::Vector2d& center,
                    const Rgb& patch_color) {
  const double size = rng.Uniform(5.0, 9.0);
  const double rot = rng.Angle();
  const Rgb color = Jitter(rng, patch_color, 0.1, 0.04);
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

// Broad-leaved rosette: greater plantain (broad), ribwort (narrow) or
// dandelion (toothed), flat on the ground with a dark crown.
void DrawRosette(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                 double radius) {
  const int type = rng.Int(3);
  const int leaves = 5 + rng.Int(6);
  const double ratio = type == 0   ? rng.Uniform(0.4, 0.55)
                       : type == 1 ? rng.Uniform(0.14, 0.2)
                                   : rng.Uniform(0.22, 0.3);
  const Rgb base = type == 1   ? Rgb(0.040f, 0.085f, 0.030f)
                   : type == 0 ? Rgb(0.055f, 0.110f, 0.032f)
                               : Rgb(0.050f, 0.100f, 0.035f);
  const Rgb color = Jitter(rng, base, 0.1, 0.05);
  const double rot = rng.Angle();
  for (int k = 0; k < leaves; ++k) {
    Blade leaf;
    leaf.base = at;
    leaf.angle = rot + k * 2.0 * M_PI / leaves + 0.3 * rng.Normal();
    leaf.length = radius * rng.Uniform(0.6, 1.0);
    leaf.width = leaf.length * ratio * rng.Uniform(0.85, 1.15);
    leaf.bend = 0.2 * rng.Normal();
    leaf.profile = 2;
    leaf.color = Jitter(rng, color, 0.06, 0.03);
    leaf.tip_color = type == 2 ? leaf.color * 0.85f : leaf.color;
    leaf.base_shade = 0.7f;
    leaf.midrib = type == 1 ? 0.15f : 0.4f;
    leaf.veins = type == 2 ? 0.3f : 0.14f;  // dandelion: deep teeth
    leaf.side_light = static_cast<float>(rng.Uniform(-0.15, 0.15));
    DrawBlade(c, leaf, kShadowDir * 1.2, 0.45f, 3.0f);
  }
  Canvas::BlobShape crown{at, 0.08 * radius + 1.5, 0.07 * radius + 1.2,
                          rng.Angle()};
  c->Blob(crown, 2.0f, [](Rgb& px, float cov, float, float, int, int) {
    Darken(px, 0.5f * cov);
  });
}

void DrawDaisyLeaves(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                     double radius) {
  const int leaves = 5 + rng.Int(5);
  const Rgb color = Jitter(rng, Rgb(0.035f, 0.080f, 0.028f), 0.1, 0.04);
  const double rot = rng.Angle();
  for (int k = 0; k < leaves; ++k) {
    Blade leaf;
    leaf.base = at;
    leaf.angle = rot + k * 2.0 * M_PI / leaves + 0.35 * rng.Normal();
    leaf.length = radius * rng.Uniform(0.7, 1.0);
    leaf.width = leaf.length * rng.Uniform(0.45, 0.6);
    leaf.profile = 3;
    leaf.color = color;
    leaf.tip_color = color;
    leaf.base_shade = 0.75f;
    leaf.midrib = 0.2f;
    DrawBlade(c, leaf, kShadowDir * 0.8, 0.4f, 2.5f);
  }
}

// Bare soil: an irregular patch of dry crumbly soil.
void DrawBare(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double radius) {
  const Rgb soil = Jitter(rng, kSoil, 0.12, 0.05);
  const uint64_t grain_seed = rng.Next();
  Canvas::BlobShape patch{at,
                          radius,
                          radius * rng.Uniform(0.6, 0.9),
                          rng.Angle(),
                          static_cast<float>(rng.Uniform(0.05, 0.2)),
                          static_cast<float>(rng.Angle()),
                          static_cast<float>(rng.Uniform(0.05, 0.15)),
                          static_cast<float>(rng.Angle())};
  c->Blob(patch, 6.0f, [&](Rgb& px, float cov, float, float, int i, int j) {
    const float g =
        HashSigned(Hash(grain_seed, c->GlobalI(i), c->GlobalJ(j))) * 0.18f;
    Over(px, soil * (1.0f + g), 0.9f * cov);
  });
  const int crumbs = static_cast<int>(radius * radius * 0.05);
  for (int k = 0; k < crumbs; ++k) {
    const double a = rng.Angle(), d = radius * std::sqrt(rng.Uniform()) * 0.8;
    const double r = rng.Uniform(0.6, 2.0);
    const float tone = static_cast<float>(rng.Uniform(0.55, 1.4));
    Canvas::BlobShape crumb{at + d * Eigen::Vector2d(std::cos(a), std::sin(a)),
                            r, r * rng.Uniform(0.6, 1.0), rng.Angle()};
    c->Blob(crumb, 1.0f, [&](Rgb& px, float cov, float x, float y, int, int) {
      Over(px, soil * (tone * (1.0f + 0.3f * (y - x))), cov);
    });
  }
}

// Worm cast: a heap of moist soil pellets with a shadow.
void DrawCast(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double radius) {
  const Rgb soil =
      Lerp(kMoistSoil, kSoil, static_cast<float>(rng.Uniform(0.2, 0.9)));
  Canvas::BlobShape shadow{at + 0.3 * radius * kShadowDir, radius * 1.1, radius,
                           rng.Angle()};
  c->Blob(shadow, 5.0f, [](Rgb& px, float cov, float, float, int, int) {
    Darken(px, 0.5f * cov);
  });
  const int pellets = 10 + rng.Int(16);
  for (int k = 0; k < pellets; ++k) {
    const double a = rng.Angle(), d = radius * std::sqrt(rng.Uniform()) * 0.75;
    const double r = radius * rng.Uniform(0.15, 0.3);
    const float tone = static_cast<float>(rng.Uniform(0.8, 1.25));
    Canvas::BlobShape pellet{at + d * Eigen::Vector2d(std::cos(a), std::sin(a)),
                             r, r * rng.Uniform(0.6, 1.0), rng.Angle()};
    c->Blob(pellet, 1.0f, [&](Rgb& px, float cov, float x, float y, int, int) {
      const float rho2 = std::min(1.0f, x * x + y * y);
      const float shade =
          (0.7f + 0.3f * std::sqrt(1.0f - rho2)) * (1.0f + 0.35f * (y - x));
      Over(px, soil * (tone * shade), cov);
    });
  }
}

// Clump of dried mowing clippings lying on top of the sward.
void DrawClippings(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                   double radius) {
  const int n = 20 + static_cast<int>(radius * rng.Uniform(1.0, 2.5));
  const float green = static_cast<float>(rng.Uniform(0.0, 0.6));
  for (int k = 0; k < n; ++k) {
    Blade bit;
    bit.base = at + Scatter(rng, 0.45 * radius, radius);
    bit.angle = rng.Angle();
    bit.length = rng.Uniform(3.0, 12.0);
    bit.width = rng.Uniform(0.7, 1.5);
    bit.bend = 0.3 * rng.Normal();
    bit.profile = 1;
    bit.color = Jitter(
        rng, Lerp(kStraw, Rgb(0.10f, 0.13f, 0.04f), green * rng.Uniform()),
        0.15, 0.05);
    bit.tip_color = bit.color;
    bit.base_shade = 0.9f;
    bit.midrib = 0.1f;
    DrawBlade(c, bit, kShadowDir * 0.7, 0.35f, 2.0f);
  }
}

void DrawFallenLeaf(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                    double radius) {
  // Browns: a bright leaf repeating with the tile would show the grid.
  static constexpr std::array<float, 12> kColors = {
      0.15f, 0.085f, 0.045f, 0.11f, 0.07f, 0.04f,
      0.13f, 0.09f,  0.05f,  0.09f, 0.06f, 0.035f};
  const int k = rng.Int(4);
  Blade leaf;
  leaf.angle = rng.Angle();
  leaf.base =
      at - radius * Eigen::Vector2d(std::cos(leaf.angle), std::sin(leaf.angle));
  leaf.length = 2.0 * radius;
  leaf.width = leaf.length * rng.Uniform(0.35, 0.55);
  leaf.bend = 0.5 * rng.Normal();  // curled
  leaf.profile = 2;
  leaf.color =
      Jitter(rng, Rgb(kColors[3 * k], kColors[3 * k + 1], kColors[3 * k + 2]),
             0.15, 0.08);
  leaf.tip_color = leaf.color * 0.8f;
  leaf.base_shade = 0.85f;
  leaf.midrib = 0.35f;
  leaf.side_light = static_cast<float>(rng.Uniform(-0.2, 0.2));
  leaf.veins = 0.2f;
  DrawBlade(c, leaf, kShadowDir * 2.0, 0.45f, 4.0f);
  Blade petiole = leaf;
  petiole.angle += M_PI;
  petiole.length = leaf.length * 0.2;
  petiole.width = 1.0;
  petiole.profile = 1;
  petiole.veins = 0.0f;
  DrawBlade(c, petiole, kShadowDir * 1.0, 0.3f, 2.0f);
}

// Annual meadow-grass seed head: a small pale panicle of spikelets.
void DrawSeedHead(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                  double radius) {
  const double axis = rng.Angle();
  const Eigen::Vector2d dir(std::cos(axis), std::sin(axis));
  const Eigen::Vector2d side(-dir.y(), dir.x());
  const Rgb color = Jitter(rng, Rgb(0.22f, 0.24f, 0.13f), 0.12, 0.05);
  const Rgb purple(0.16f, 0.11f, 0.11f);
  const int n = 10 + rng.Int(14);
  for (int k = 0; k < n; ++k) {
    const double t = rng.Uniform();
    Blade spikelet;
    spikelet.base = at + (t - 0.5) * radius * dir +
                    rng.Uniform(-0.5, 0.5) * (1.0 - t) * radius * side;
    spikelet.angle = axis + 0.7 * rng.Normal();
    spikelet.length = rng.Uniform(3.0, 5.0);
    spikelet.width = rng.Uniform(1.2, 1.8);
    spikelet.profile = 2;
    spikelet.color =
        Lerp(color, purple, static_cast<float>(0.3 * rng.Uniform()));
    spikelet.tip_color = spikelet.color;
    spikelet.base_shade = 0.85f;
    spikelet.midrib = 0.15f;
    DrawBlade(c, spikelet, kShadowDir * 0.7, 0.35f, 1.5f);
  }
}

// Dead tiller: a few straw-coloured blades from one point.
void DrawDeadTiller(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                    double radius) {
  const int n = 3 + rng.Int(6);
  const Rgb color = rng.Chance(0.6) ? kStraw : Rgb(0.15f, 0.115f, 0.05f);
  for (int k = 0; k < n; ++k) {
    Blade blade;
    blade.base = at;
    blade.angle = rng.Angle();
    blade.length = radius * rng.Uniform(0.6, 1.0);
    blade.width = rng.Uniform(1.0, 2.0);
    blade.bend = 0.3 * rng.Normal();
    blade.profile = rng.Chance(0.5) ? 1 : 0;
    blade.color = Jitter(rng, color, 0.15, 0.06);
    blade.tip_color = blade.color * 1.1f;
    blade.base_shade = 0.7f;
    blade.midrib = 0.12f;
    DrawBlade(c, blade, kShadowDir * 1.0, 0.4f, 2.0f);
  }
}

// Gap between tufts: the lower blades and thatch in shadow.
void DrawGap(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double radius) {
  Canvas::BlobShape gap{at,
                        radius,
                        radius * rng.Uniform(0.5, 0.9),
                        rng.Angle(),
                        static_cast<float>(rng.Uniform(0.05, 0.25)),
                        static_cast<float>(rng.Angle()),
                        static_cast<float>(rng.Uniform(0.05, 0.15)),
                        static_cast<float>(rng.Angle())};
  const float depth = static_cast<float>(rng.Uniform(0.65, 0.85));
  const float soft = static_cast<float>(std::max(2.0, 2.5 / c->texel_mm()));
  c->Blob(gap, soft, [&](Rgb& px, float cov, float x, float y, int, int) {
    const float rho2 = std::min(1.0f, x * x + y * y);
    Darken(px, depth * cov * (1.0f - 0.4f * rho2));
  });
}

// White clover patch: leaves denser towards the centre.
void DrawClover(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double radius) {
  const Rgb color = Jitter(rng, Rgb(0.032f, 0.085f, 0.036f), 0.08, 0.03);
  const int n = std::clamp(static_cast<int>(radius * radius / 70.0), 3, 150);
  for (int k = 0; k < n; ++k) {
    DrawCloverLeaf(c, rng, at + Scatter(rng, 0.5 * radius, radius), color);
  }
}

}  // namespace

std::vector<LawnFeature> CollectLawnFeatures(uint64_t seed, double period_mm,
                                             const Canvas& canvas,
                                             double margin_mm) {
  std::vector<LawnFeature> out;
  for (size_t t = 0; t < kKinds.size(); ++t) {
    const KindSpec& kind = kKinds[t];
    const SpriteField field(kind.cell_mm, period_mm,
                            Reach(kind.rmax_mm) + margin_mm,
                            Hash(seed, 500 + static_cast<int>(t)));
    ForEachCell(field, canvas, [&](Rng& rng, double x0, double y0) {
      if (!rng.Chance(kind.chance)) return;
      LawnFeature f;
      f.kind = kind.kind;
      f.center = Eigen::Vector2d{x0 + rng.Uniform(0, field.cell),
                                 y0 + rng.Uniform(0, field.cell)};
      f.radius_mm = rng.LogUniform(kind.rmin_mm, kind.rmax_mm);
      f.seed = rng.Next();
      if (canvas.Touches(f.center, Reach(f.radius_mm) + margin_mm)) {
        out.push_back(f);
      }
    });
  }
  return out;
}

float LawnBladeSuppression(const std::vector<LawnFeature>& features,
                           const Eigen::Vector2d& at, int layer) {
  float keep = 1.0f;
  for (const LawnFeature& f : features) {
    const double r = f.radius_mm;
    const double d2 = (at - f.center).squaredNorm();
    if (d2 >= r * r) continue;
    const float s = Suppression(f.kind)[layer];
    if (s <= 0.0f) continue;
    const float d = static_cast<float>(std::sqrt(d2) / r);
    keep *= 1.0f - s * Smoothstep(1.0f, 0.6f, d);
  }
  return 1.0f - keep;
}

void DrawLawnFeatures(const std::vector<LawnFeature>& features, int stage,
                      Canvas* canvas) {
  for (const LawnFeature& f : features) {
    if (!canvas->Touches(f.center, Reach(f.radius_mm))) continue;
    Rng rng(f.seed);
    switch (f.kind) {
      case LawnFeatureKind::kBare:
        if (stage == 0) DrawBare(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kRosette:
        if (stage == 1) DrawRosette(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kDaisy:
        if (stage == 1) DrawDaisyLeaves(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kClover:
        if (stage == 2) DrawClover(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kCast:
        if (stage == 2) DrawCast(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kClipping:
        if (stage == 3) DrawClippings(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kLeaf:
        if (stage == 3) DrawFallenLeaf(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kSeedHead:
        if (stage == 3) DrawSeedHead(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kDeadTiller:
        if (stage == 2) DrawDeadTiller(canvas, rng, f.center, f.radius_mm);
        break;
      case LawnFeatureKind::kGap:
        if (stage == 2) DrawGap(canvas, rng, f.center, f.radius_mm);
        break;
    }
  }
}

}  // namespace ground_internal
}  // namespace dcslam
