// The non-repetitive control scene: brown soil with sand grains, gravel,
// pebbles of many rock types, fallen leaves and twigs (3-60 mm), all
// unique, so every local patch has its own descriptors.
#include <array>

#include "importers/ground_texture/ground_painters.h"
#include "importers/ground_texture/ground_sprites.h"

namespace dcslam {
namespace ground_internal {
namespace {

const Eigen::Vector2d kShadowDir(0.55, -0.8);
const Rgb kSoil(0.080f, 0.058f, 0.040f);
const Rgb kMoist(0.040f, 0.030f, 0.022f);
const Rgb kSand(0.140f, 0.115f, 0.085f);

struct Rock {
  Rgb color;
  float speckle;  // granular contrast
  float banding;  // layered contrast
};
const std::array<Rock, 9> kRocks = {{
    {Rgb(0.22f, 0.21f, 0.20f), 0.45f, 0.0f},     // granite
    {Rgb(0.060f, 0.060f, 0.065f), 0.15f, 0.0f},  // basalt
    {Rgb(0.30f, 0.22f, 0.14f), 0.12f, 0.25f},    // sandstone
    {Rgb(0.55f, 0.53f, 0.50f), 0.08f, 0.1f},     // quartz
    {Rgb(0.38f, 0.36f, 0.31f), 0.1f, 0.15f},     // limestone
    {Rgb(0.30f, 0.12f, 0.07f), 0.15f, 0.0f},     // brick
    {Rgb(0.16f, 0.11f, 0.07f), 0.1f, 0.3f},      // chert
    {Rgb(0.12f, 0.13f, 0.10f), 0.25f, 0.2f},     // greenstone
    {Rgb(0.42f, 0.30f, 0.20f), 0.2f, 0.0f},      // pink granite
}};

// Fallen leaves: mostly browns, some still yellow, orange, red or green.
const std::array<Rgb, 8> kLeafColors = {
    Rgb(0.07f, 0.10f, 0.035f),  Rgb(0.26f, 0.20f, 0.06f),
    Rgb(0.28f, 0.13f, 0.04f),   Rgb(0.15f, 0.085f, 0.045f),
    Rgb(0.07f, 0.042f, 0.025f), Rgb(0.19f, 0.07f, 0.04f),
    Rgb(0.11f, 0.07f, 0.04f),   Rgb(0.20f, 0.15f, 0.09f)};

void PaintSoil(const PaintSpec& spec, Canvas* c) {
  const int w = c->width(), h = c->height();
  const size_t n = static_cast<size_t>(w) * h;
  const double p = spec.period_mm;
  std::vector<float> bright(n, 0.0f), moist(n, 0.0f), sand(n, 0.0f);
  AddNoise(*c, 800.0, p, spec.seed + 1, 0.12f, bright.data());
  AddNoise(*c, 30.0, p, spec.seed + 2, 0.08f, bright.data());
  AddNoise(*c, 6.0, p, spec.seed + 3, 0.07f, bright.data());
  AddNoise(*c, 1.6 * c->texel_mm(), p, spec.seed + 4, 0.06f, bright.data());
  AddNoise(*c, 300.0, p, spec.seed + 5, 1.0f, moist.data());
  AddNoise(*c, 80.0, p, spec.seed + 6, 0.4f, moist.data());
  AddNoise(*c, 450.0, p, spec.seed + 7, 1.0f, sand.data());
  std::vector<float> relief(n);
  const ReliefOctave octaves[] = {
      {2.0, 0.12f}, {6.0, 0.45f}, {18.0, 1.3f}, {70.0, 3.0f}};
  ReliefShade(*c, octaves, 4, p, spec.seed + 20, 2.3f, relief.data());
  for (int j = 0; j < h; ++j) {
    Rgb* row = c->Row(j);
    for (int i = 0; i < w; ++i) {
      const size_t k = static_cast<size_t>(j) * w + i;
      Rgb color = Lerp(kSoil, kSand, 0.7f * Smoothstep(0.2f, 1.2f, sand[k]));
      color = Lerp(color, kMoist, 0.8f * Smoothstep(0.3f, 1.1f, moist[k]));
      const float g =
          0.06f * HashSigned(Hash(spec.seed, c->GlobalI(i), c->GlobalJ(j)));
      row[i] = color * (std::max(0.3f, 1.0f + bright[k] + g) * relief[k]);
    }
  }
}

// A stone of radius r (mm): contact shadow, then a shaded, textured dome.
void DrawStone(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double r) {
  const Rock& rock = kRocks[rng.Int(static_cast<int>(kRocks.size()))];
  // Dust and soil stains pull stones towards the soil colour.
  const Rgb color = Lerp(Jitter(rng, rock.color, 0.2, 0.08), kSoil,
                         static_cast<float>(rng.Uniform(0.1, 0.45)));
  const float band_amp =
      rock.banding * static_cast<float>(rng.Uniform(0.2, 1.0));
  const double aspect = rng.Uniform(0.55, 1.0), angle = rng.Angle();
  const float h2 = static_cast<float>(rng.Uniform(0.0, 0.15));
  const float h3 = static_cast<float>(rng.Uniform(0.0, 0.08));
  const float p2 = static_cast<float>(rng.Angle()),
              p3 = static_cast<float>(rng.Angle());
  const float band_angle = static_cast<float>(rng.Angle());
  const float band_freq = static_cast<float>(rng.Uniform(3.0, 8.0));
  const float band_phase = static_cast<float>(rng.Angle());
  const uint64_t speckle_seed = rng.Next();
  const float texel = static_cast<float>(c->texel_mm());
  Canvas::BlobShape shadow{at + 0.25 * r * kShadowDir,
                           r * 1.1,
                           r * aspect * 1.1,
                           angle,
                           h2,
                           p2,
                           h3,
                           p3};
  c->Blob(shadow, std::max(2.0f, static_cast<float>(0.3 * r) / texel),
          [](Rgb& px, float cov, float, float, int, int) {
            Darken(px, 0.55f * cov);
          });
  Canvas::BlobShape stone{at, r, r * aspect, angle, h2, p2, h3, p3};
  const float cb = std::cos(band_angle), sb = std::sin(band_angle);
  c->Blob(stone, 1.0f, [&](Rgb& px, float cov, float x, float y, int i, int j) {
    const float rho2 = std::min(1.0f, x * x + y * y);
    const float nz = std::sqrt(1.0f - rho2);
    // Baked ambient occlusion and a soft key from the upper left: stones
    // read as rounded even under the renderer's flat terrain shading.
    float shade =
        (0.65f + 0.35f * nz) *
        (0.8f + 0.35f * std::max(0.0f, -0.45f * x + 0.55f * y + 0.7f * nz));
    const float along = cb * x + sb * y, across = -sb * x + cb * y;
    shade *=
        1.0f + band_amp * std::sin(band_freq * along +
                                   1.5f * std::sin(2.5f * across) + band_phase);
    // Soil clinging to the lower rim.
    shade *=
        1.0f - 0.35f * Smoothstep(0.6f, 1.0f, rho2) * std::max(0.0f, x - y);
    const float h =
        HashSigned(Hash(speckle_seed, c->GlobalI(i), c->GlobalJ(j)));
    shade *= 1.0f + rock.speckle * h * std::abs(h);
    Over(px, color * shade, cov);
  });
}

void DrawLeaf(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  Blade leaf;
  leaf.base = at;
  leaf.angle = rng.Angle();
  leaf.length = rng.LogUniform(12.0, 45.0);
  leaf.width = leaf.length * rng.Uniform(0.3, 0.65);
  leaf.bend = 0.3 * rng.Normal();
  leaf.profile = 2;
  leaf.color =
      Jitter(rng, kLeafColors[rng.Int(static_cast<int>(kLeafColors.size()))],
             0.2, 0.1);
  leaf.tip_color = leaf.color * static_cast<float>(rng.Uniform(0.6, 1.1));
  leaf.base_shade = 0.85f;
  leaf.midrib = static_cast<float>(rng.Uniform(0.2, 0.5));
  leaf.side_light = static_cast<float>(rng.Uniform(-0.2, 0.2));
  leaf.veins = static_cast<float>(rng.Uniform(0.1, 0.3));
  DrawBlade(c, leaf, kShadowDir * 1.0, 0.4f, 3.0f);
  // Petiole.
  Blade petiole = leaf;
  petiole.angle += M_PI;
  petiole.length = leaf.length * 0.2;
  petiole.width = 1.0;
  petiole.profile = 1;
  petiole.veins = 0.0f;
  DrawBlade(c, petiole, kShadowDir * 0.6, 0.3f, 2.0f);
}

void DrawTwig(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  Blade twig;
  twig.base = at;
  twig.angle = rng.Angle();
  twig.length = rng.Uniform(20.0, 60.0);
  twig.width = rng.Uniform(1.5, 4.5);
  twig.bend = 0.4 * rng.Normal();
  twig.profile = 1;
  twig.color = Jitter(
      rng,
      rng.Chance(0.5) ? Rgb(0.10f, 0.065f, 0.04f) : Rgb(0.17f, 0.15f, 0.12f),
      0.2, 0.05);
  twig.tip_color = twig.color * 1.3f;
  twig.base_shade = 0.9f;
  twig.midrib = 0.35f;
  twig.side_light = 0.25f;
  const float soft = static_cast<float>(std::max(2.0, 2.0 / c->texel_mm()));
  DrawBlade(c, twig, kShadowDir * (0.6 * twig.width), 0.5f, soft);
  if (rng.Chance(0.5)) {
    Blade branch = twig;
    branch.base =
        at + twig.length * rng.Uniform(0.3, 0.7) *
                 Eigen::Vector2d(std::cos(twig.angle), std::sin(twig.angle));
    branch.angle =
        twig.angle + (rng.Chance(0.5) ? 1 : -1) * rng.Uniform(0.4, 0.9);
    branch.length = twig.length * rng.Uniform(0.2, 0.45);
    branch.width = twig.width * 0.6;
    DrawBlade(c, branch, kShadowDir * (0.6 * branch.width), 0.5f, soft);
  }
}

// Moss cushion: a dense, granular green mound with a shaded rim.
void DrawMoss(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double radius,
              double period_mm) {
  const Rgb color = Jitter(
      rng,
      rng.Chance(0.6) ? Rgb(0.05f, 0.09f, 0.025f) : Rgb(0.09f, 0.12f, 0.035f),
      0.15, 0.06);
  const uint64_t grain = rng.Next();
  Canvas::BlobShape shape{at,
                          radius,
                          radius * rng.Uniform(0.6, 0.95),
                          rng.Angle(),
                          static_cast<float>(rng.Uniform(0.05, 0.2)),
                          static_cast<float>(rng.Angle()),
                          static_cast<float>(rng.Uniform(0.05, 0.15)),
                          static_cast<float>(rng.Angle())};
  Canvas::BlobShape shadow = shape;
  shadow.center += 0.15 * radius * kShadowDir;
  c->Blob(shadow, 6.0f, [](Rgb& px, float cov, float, float, int, int) {
    Darken(px, 0.45f * cov);
  });
  // Bobbly surface: 2-6 mm lumps, light from the upper left.
  const double t = c->texel_mm();
  c->Blob(shape, 2.0f, [&](Rgb& px, float cov, float x, float y, int i, int j) {
    const float rho2 = std::min(1.0f, x * x + y * y);
    const double wx = c->X(i), wy = c->Y(j);
    const float lumps =
        NoiseAt(wx, wy, std::max(2.5, 2.0 * t), period_mm, grain) +
        0.6f * NoiseAt(wx, wy, 6.0, period_mm, grain + 1);
    const float h = HashSigned(Hash(grain, c->GlobalI(i), c->GlobalJ(j)));
    const float shade = (0.6f + 0.4f * std::sqrt(1.0f - rho2)) *
                        (1.0f + 0.12f * (y - x)) *
                        (1.0f + 0.22f * lumps + 0.15f * h);
    Over(px, color * std::max(0.2f, shade), cov);
  });
}

// Bark chip: a flat, fibrous, irregular piece with a dark edge.
void DrawBark(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  const double len = rng.Uniform(15.0, 35.0);
  const Rgb color = Jitter(
      rng,
      rng.Chance(0.5) ? Rgb(0.10f, 0.065f, 0.04f) : Rgb(0.16f, 0.12f, 0.085f),
      0.15, 0.05);
  const float freq = static_cast<float>(rng.Uniform(10.0, 18.0));
  const float phase = static_cast<float>(rng.Angle());
  Canvas::BlobShape shape{at,
                          len,
                          len * rng.Uniform(0.25, 0.5),
                          rng.Angle(),
                          static_cast<float>(rng.Uniform(0.05, 0.2)),
                          static_cast<float>(rng.Angle()),
                          static_cast<float>(rng.Uniform(0.05, 0.2)),
                          static_cast<float>(rng.Angle())};
  Canvas::BlobShape shadow = shape;
  shadow.center += 2.0 * kShadowDir;
  c->Blob(shadow, 4.0f, [](Rgb& px, float cov, float, float, int, int) {
    Darken(px, 0.5f * cov);
  });
  c->Blob(shape, 1.0f, [&](Rgb& px, float cov, float x, float y, int, int) {
    // Fibres along the long axis, darker towards the edge.
    const float fibre = std::sin(freq * y + 2.0f * std::sin(3.0f * x) + phase);
    const float shade = (1.0f + 0.2f * fibre * std::abs(fibre)) *
                        (1.0f - 0.35f * Smoothstep(0.6f, 1.0f, x * x + y * y));
    Over(px, color * shade, cov);
  });
}

}  // namespace

void PaintRandom(const PaintSpec& spec, Canvas* c) {
  PaintSoil(spec, c);
  const double p = spec.period_mm;
  if (c->texel_mm() < 2.5) {
    const SpriteField specks(20.0, p, 3.0, Hash(spec.seed, 400));
    ForEachCell(specks, *c, [&](Rng& rng, double x0, double y0) {
      const int n = rng.Poisson(6.0);
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d q(x0 + rng.Uniform(0, 20),
                                y0 + rng.Uniform(0, 20));
        const double r = rng.Uniform(0.5, 1.4);
        const Rgb color =
            Lerp(kSoil, Jitter(rng, kRocks[rng.Int(9)].color, 0.3, 0.1),
                 static_cast<float>(rng.Uniform(0.3, 0.8)));
        Canvas::BlobShape grain{q, r, r * rng.Uniform(0.6, 1.0), rng.Angle()};
        c->Blob(grain, 1.0f,
                [&](Rgb& px, float cov, float x, float y, int, int) {
                  Over(px, color * (1.0f + 0.3f * (y - x)), 0.8f * cov);
                });
      }
    });
  }
  const SpriteField leaves_low(100.0, p, 60.0, Hash(spec.seed, 401));
  ForEachCell(leaves_low, *c, [&](Rng& rng, double x0, double y0) {
    const int n = rng.Poisson(0.8);
    for (int k = 0; k < n; ++k) {
      DrawLeaf(c, rng, {x0 + rng.Uniform(0, 100), y0 + rng.Uniform(0, 100)});
    }
  });
  const SpriteField gravel(40.0, p, 12.0, Hash(spec.seed, 402));
  ForEachCell(gravel, *c, [&](Rng& rng, double x0, double y0) {
    const int n = rng.Poisson(4.0);
    for (int k = 0; k < n; ++k) {
      // Draws in a fixed order (argument evaluation order is unspecified).
      const Eigen::Vector2d at{x0 + rng.Uniform(0, 40), y0 + rng.Uniform(0, 40)};
      DrawStone(c, rng, at, rng.LogUniform(1.5, 4.0));
    }
  });
  const SpriteField pebbles(100.0, p, 45.0, Hash(spec.seed, 403));
  ForEachCell(pebbles, *c, [&](Rng& rng, double x0, double y0) {
    const int n = rng.Poisson(2.2);
    for (int k = 0; k < n; ++k) {
      // Draws in a fixed order (argument evaluation order is unspecified).
      const Eigen::Vector2d at{x0 + rng.Uniform(0, 100), y0 + rng.Uniform(0, 100)};
      DrawStone(c, rng, at, rng.LogUniform(4.0, 20.0));
    }
  });
  // Sparse larger items (3-20 cm): moss cushions, big stones, bark chips.
  const SpriteField large(400.0, p, 190.0, Hash(spec.seed, 405));
  ForEachCell(large, *c, [&](Rng& rng, double x0, double y0) {
    const auto at = [&] {
      return Eigen::Vector2d{x0 + rng.Uniform(0, 400),
                             y0 + rng.Uniform(0, 400)};
    };
    if (rng.Chance(0.35)) {
      const Eigen::Vector2d moss = at();
      DrawMoss(c, rng, moss, rng.LogUniform(20.0, 100.0), p);
    }
    if (rng.Chance(0.3)) {
      const Eigen::Vector2d stone = at();
      DrawStone(c, rng, stone, rng.LogUniform(20.0, 45.0));
    }
    const int bark = rng.Poisson(0.4);
    for (int k = 0; k < bark; ++k) DrawBark(c, rng, at());
  });
  const SpriteField top(100.0, p, 75.0, Hash(spec.seed, 404));
  ForEachCell(top, *c, [&](Rng& rng, double x0, double y0) {
    const int twigs = rng.Poisson(0.6), leaves = rng.Poisson(0.6);
    for (int k = 0; k < twigs; ++k) {
      DrawTwig(c, rng, {x0 + rng.Uniform(0, 100), y0 + rng.Uniform(0, 100)});
    }
    for (int k = 0; k < leaves; ++k) {
      DrawLeaf(c, rng, {x0 + rng.Uniform(0, 100), y0 + rng.Uniform(0, 100)});
    }
  });
}

}  // namespace ground_internal
}  // namespace dcslam
