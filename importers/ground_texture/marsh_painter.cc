// Salt marsh: unique grey-brown mud (fine grain, wet patches, diatom
// films, crab burrows with pellet rims, periwinkle shells, wrack) under
// Spartina tussocks whose stems and leaves repeat with the vegetation
// period while a unique clump mask decides which stems grow.
#include <array>

#include "importers/ground_texture/ground_painters.h"
#include "importers/ground_texture/ground_sprites.h"

namespace dcslam {
namespace ground_internal {
namespace {

const Eigen::Vector2d kShadowDir(0.55, -0.8);
const Rgb kMud(0.085f, 0.074f, 0.060f);
const Rgb kWetMud(0.040f, 0.038f, 0.035f);
const Rgb kAlgae(0.080f, 0.072f, 0.038f);
const Rgb kSilt(0.125f, 0.110f, 0.088f);

// Texel-scale grain in [-1, 1], a function of the texture texel only.
float Grain(uint64_t seed, const Canvas& c, int i, int j) {
  return HashSigned(Hash(seed, c.GlobalI(i), c.GlobalJ(j)));
}

// Brightness factor of cracked mud: plates of slightly different tone with
// lit, curled-up rims and dark cracks whose width grows with dryness;
// area-filtered so that sub-texel cracks (far tile) keep their mean.
float CrackShade(const VoronoiCells& plates, double x, double y, float dried,
                 float texel) {
  float border;
  uint64_t id;
  plates.At(x, y, &border, &id);
  const float half = 0.5f + 2.0f * dried;  // crack half width, mm
  const float filtered = std::max(half, 0.5f * texel);
  const float crack =
      std::clamp((filtered - border) / texel + 0.5f, 0.0f, 1.0f) *
      (half / filtered);
  const float rim =
      0.18f * Smoothstep(half + 2.5f, half, border) * (1.0f - crack);
  const float plate = 0.12f * HashSigned(id);
  return (1.0f + dried * (plate + rim)) * (1.0f - 0.8f * crack);
}

void PaintMud(const PaintSpec& spec, Canvas* c) {
  const int w = c->width(), h = c->height();
  const size_t n = static_cast<size_t>(w) * h;
  const double p = spec.period_mm;
  std::vector<float> bright(n, 0.0f), wet(n, 0.0f), algae(n, 0.0f),
      silt(n, 0.0f), dry(n, 0.0f);
  AddNoise(*c, 2000.0, p, spec.seed + 1, 0.08f, bright.data());
  AddNoise(*c, 500.0, p, spec.seed + 2, 0.07f, bright.data());
  AddNoise(*c, 60.0, p, spec.seed + 11, 0.07f, bright.data());
  AddNoise(*c, 25.0, p, spec.seed + 3, 0.08f, bright.data());
  AddNoise(*c, 12.0, p, spec.seed + 4, 0.07f, bright.data());
  AddNoise(*c, 1.6 * c->texel_mm(), p, spec.seed + 5, 0.05f, bright.data());
  AddNoise(*c, 900.0, p, spec.seed + 6, 0.8f, wet.data());
  AddNoise(*c, 220.0, p, spec.seed + 7, 0.45f, wet.data());
  AddNoise(*c, 60.0, p, spec.seed + 8, 0.2f, wet.data());
  AddNoise(*c, 160.0, p, spec.seed + 9, 1.0f, algae.data());
  AddNoise(*c, 350.0, p, spec.seed + 10, 1.0f, silt.data());
  // Dark anoxic spots and biofilm blotches with crisp edges (2-10 cm).
  std::vector<float> blotch(n, 0.0f);
  AddNoise(*c, 40.0, p, spec.seed + 15, 1.0f, blotch.data());
  AddNoise(*c, 15.0, p, spec.seed + 16, 0.35f, blotch.data());
  AddNoise(*c, 450.0, p, spec.seed + 12, 1.0f, dry.data());
  AddNoise(*c, 110.0, p, spec.seed + 13, 0.45f, dry.data());
  // Desiccation cracks on the higher, drier mud: plates of 2-8 cm.
  const VoronoiCells plates(*c, 55.0, p, spec.seed + 14);
  const float texel = static_cast<float>(c->texel_mm());
  std::vector<float> relief(n);
  const ReliefOctave octaves[] = {
      {2.5, 0.10f}, {7.0, 0.35f}, {25.0, 1.2f}, {90.0, 3.0f}};
  ReliefShade(*c, octaves, 4, p, spec.seed + 20, 3.0f, relief.data());
  for (int j = 0; j < h; ++j) {
    Rgb* row = c->Row(j);
    for (int i = 0; i < w; ++i) {
      const size_t k = static_cast<size_t>(j) * w + i;
      Rgb color = Lerp(kMud, kSilt, 0.6f * Smoothstep(0.4f, 1.4f, silt[k]));
      color = Lerp(color, kAlgae, 0.55f * Smoothstep(0.3f, 1.2f, algae[k]));
      color = Lerp(color, kWetMud, Smoothstep(0.35f, 0.75f, wet[k]));
      color = Lerp(color, kWetMud * 0.8f,
                   0.45f * Smoothstep(0.9f, 1.25f, blotch[k]));
      color = Lerp(color, kSilt, 0.35f * Smoothstep(-0.9f, -1.25f, blotch[k]));
      const float g = 0.05f * Grain(spec.seed, *c, i, j);
      // Wet mud is smoother and shinier: less relief contrast.
      const float r =
          1.0f + (relief[k] - 1.0f) *
                     (1.0f - 0.35f * Smoothstep(0.35f, 0.75f, wet[k]));
      float shade = std::max(0.3f, 1.0f + bright[k] + g) * r;
      const float dried = Smoothstep(0.0f, 0.6f, dry[k]) *
                          (1.0f - Smoothstep(0.15f, 0.4f, wet[k]));
      if (dried > 0.0f) {
        color = Lerp(color, kSilt, 0.35f * dried);
        shade *= CrackShade(plates, c->X(i), c->Y(j), dried, texel);
      }
      row[i] = color * shade;
    }
  }
}

// Fiddler-crab burrow: a ring of excavated pellets, a lighter rim and a
// dark hole.
void DrawBurrow(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  const double r = rng.LogUniform(3.0, 9.0);
  Canvas::BlobShape rim{at,
                        1.9 * r,
                        1.9 * r * rng.Uniform(0.8, 1.0),
                        rng.Angle(),
                        static_cast<float>(rng.Uniform(0, 0.1)),
                        static_cast<float>(rng.Angle())};
  c->Blob(rim, 3.0f, [](Rgb& px, float cov, float x, float y, int, int) {
    const float rho2 = x * x + y * y;
    px *= 1.0f + 0.28f * cov * (1.0f - 0.5f * rho2);
  });
  const int pellets = 6 + rng.Int(18);
  for (int k = 0; k < pellets; ++k) {
    const double a = rng.Angle(), d = r * rng.Uniform(1.3, 3.8);
    const double pr = rng.Uniform(0.8, 1.8);
    const Eigen::Vector2d q =
        at + d * Eigen::Vector2d(std::cos(a), std::sin(a));
    const float tone = static_cast<float>(rng.Uniform(1.15, 1.6));
    Canvas::BlobShape shadow{q + 0.5 * pr * kShadowDir, pr * 1.2, pr * 1.2};
    c->Blob(shadow, 2.0f, [](Rgb& px, float cov, float, float, int, int) {
      Darken(px, 0.35f * cov);
    });
    Canvas::BlobShape pellet{q, pr, pr * rng.Uniform(0.7, 1.0), rng.Angle()};
    c->Blob(pellet, 1.0f,
            [tone](Rgb& px, float cov, float x, float y, int, int) {
              const float shade = 1.0f + 0.25f * (-x + y) * 0.7f;
              Over(px, kSilt * (tone * 0.8f * shade), cov);
            });
  }
  Canvas::BlobShape hole{at,
                         r,
                         r * rng.Uniform(0.7, 0.95),
                         rng.Angle(),
                         static_cast<float>(rng.Uniform(0, 0.12)),
                         static_cast<float>(rng.Angle())};
  c->Blob(hole, 1.5f, [](Rgb& px, float cov, float x, float y, int, int) {
    const float rho2 = std::min(1.0f, x * x + y * y);
    Over(px, Rgb(0.010f, 0.009f, 0.008f) * (0.6f + 1.6f * rho2 * rho2), cov);
  });
}

// Marsh periwinkle: a whitish-grey cone with brown spiral dashes.
void DrawShell(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  const double len = rng.Uniform(6.0, 11.0);  // semi-axis, mm
  const double angle = rng.Angle();
  const Rgb color = Jitter(rng, Rgb(0.21f, 0.20f, 0.175f), 0.2, 0.06);
  const float dash_phase = static_cast<float>(rng.Uniform(0, 6.28));
  Canvas::BlobShape shadow{at + 1.5 * kShadowDir, len * 1.05, len * 0.7, angle};
  c->Blob(shadow, 4.0f, [](Rgb& px, float cov, float, float, int, int) {
    Darken(px, 0.5f * cov);
  });
  Canvas::BlobShape shell{
      at, len, len * rng.Uniform(0.55, 0.68), angle, 0.0f, 0.0f, 0.08f, 0.0f};
  c->Blob(shell, 1.0f, [&](Rgb& px, float cov, float x, float y, int, int) {
    const float rho2 = std::min(1.0f, x * x + y * y);
    float shade = 0.6f + 0.4f * std::sqrt(1.0f - rho2);
    shade *= 1.0f + 0.3f * std::max(0.0f, -0.5f * x + 0.6f * y);
    // Whorls across the long axis, dashed along them.
    const float whorl = std::cos(14.0f * x + 2.0f * y * y);
    const float dash = std::cos(9.0f * y + dash_phase);
    Rgb col = color;
    if (whorl > 0.55f && dash > 0.0f) col = Rgb(0.09f, 0.06f, 0.04f);
    if (x > 0.55f && std::abs(y) < 0.35f) col = Rgb(0.03f, 0.025f, 0.02f);
    Over(px, col * shade, cov);
  });
}

// A trackway of three-toed bird prints pressed into the mud.
void DrawTrack(Canvas* c, Rng& rng, const Eigen::Vector2d& start) {
  const double heading = rng.Angle(), toe = rng.Uniform(12.0, 22.0);
  const int prints = 3 + rng.Int(8);
  Eigen::Vector2d at = start;
  for (int k = 0; k < prints; ++k) {
    const double side = (k % 2 ? 1.0 : -1.0) * 0.35 * toe;
    const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
    const Eigen::Vector2d foot = at + side * Eigen::Vector2d(-dir.y(), dir.x());
    for (int t = 0; t < 4; ++t) {
      const double a =
          t < 3 ? heading + (t - 1) * 0.7 + 0.1 * rng.Normal() : heading + M_PI;
      const double len = t < 3 ? toe : 0.35 * toe;
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      const Eigen::Vector2d pts[3] = {foot, foot + 0.5 * len * d,
                                      foot + len * d};
      const float half[3] = {1.2f, 1.0f, 0.4f};
      // Lit far wall and shaded near wall of the groove.
      Eigen::Vector2d lit[3];
      for (int q = 0; q < 3; ++q) lit[q] = pts[q] + Eigen::Vector2d(0.5, -0.7);
      c->Stroke(lit, half, 3, 2.0f,
                [](Rgb& px, float cov, float, float, int, int) {
                  px *= 1.0f + 0.35f * cov;
                });
      c->Stroke(pts, half, 3, 1.5f,
                [](Rgb& px, float cov, float, float, int, int) {
                  Darken(px, 0.45f * cov);
                });
    }
    at += rng.Uniform(1.8, 2.4) * toe *
          Eigen::Vector2d(std::cos(heading), std::sin(heading));
  }
}

// Glasswort (Salicornia): a bushy clump of jointed succulent shoots, green
// to red, standing up from the mud; side branches fork off each shoot.
void DrawGlasswort(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                   double radius) {
  const Rgb green(0.070f, 0.160f, 0.040f), red(0.160f, 0.070f, 0.050f);
  const float redness = static_cast<float>(std::pow(rng.Uniform(), 2.0));
  const int shoots = 8 + static_cast<int>(0.02 * radius * radius);
  for (int k = 0; k < shoots; ++k) {
    Eigen::Vector2d d{rng.Normal(), rng.Normal()};
    d *= 0.4 * radius;
    if (d.norm() > radius) d *= radius / d.norm();
    Blade shoot;
    shoot.base = at + d;
    shoot.angle = rng.Angle();
    shoot.length = rng.Uniform(8.0, 22.0);
    shoot.width = rng.Uniform(3.0, 5.0);
    shoot.bend = 0.4 * rng.Normal();
    shoot.profile = 1;
    shoot.color = Jitter(
        rng,
        Lerp(green, red, redness + 0.3f * static_cast<float>(rng.Uniform())),
        0.12, 0.04);
    shoot.tip_color = Lerp(shoot.color, red, 0.4f);
    shoot.base_shade = 0.7f;
    shoot.midrib = 0.35f;
    shoot.side_light = 0.25f;
    shoot.veins = 0.3f;  // the joints
    DrawBlade(c, shoot, kShadowDir * 2.5, 0.5f, 4.0f);
    const Eigen::Vector2d dir(std::cos(shoot.angle), std::sin(shoot.angle));
    for (int b = rng.Int(3); b > 0; --b) {
      Blade branch = shoot;
      branch.base = shoot.base + rng.Uniform(0.3, 0.7) * shoot.length * dir;
      const double side = rng.Chance(0.5) ? 1.0 : -1.0;
      branch.angle += side * rng.Uniform(0.5, 1.0);
      branch.length *= rng.Uniform(0.3, 0.5);
      branch.width *= 0.8;
      DrawBlade(c, branch, kShadowDir * 2.0, 0.4f, 3.0f);
    }
  }
}

// Shell hash: broken cockle and periwinkle fragments washed together.
void DrawShellHash(Canvas* c, Rng& rng, const Eigen::Vector2d& at,
                   double radius) {
  const int n = static_cast<int>(radius * radius * rng.Uniform(0.02, 0.05));
  for (int k = 0; k < n; ++k) {
    Eigen::Vector2d d{rng.Normal(), rng.Normal()};
    d *= 0.45 * radius;
    if (d.norm() > radius) d *= radius / d.norm();
    const double r = rng.LogUniform(0.8, 3.5);
    const Rgb color = Jitter(
        rng,
        rng.Chance(0.7) ? Rgb(0.36f, 0.34f, 0.30f) : Rgb(0.16f, 0.13f, 0.11f),
        0.2, 0.06);
    Canvas::BlobShape shadow{at + d + 0.4 * r * kShadowDir, r, r * 0.8,
                             rng.Angle()};
    c->Blob(shadow, 2.0f, [](Rgb& px, float cov, float, float, int, int) {
      Darken(px, 0.35f * cov);
    });
    Canvas::BlobShape bit{at + d,
                          r,
                          r * rng.Uniform(0.4, 0.9),
                          rng.Angle(),
                          static_cast<float>(rng.Uniform(0.0, 0.3)),
                          static_cast<float>(rng.Angle())};
    c->Blob(bit, 1.0f, [&](Rgb& px, float cov, float x, float y, int, int) {
      Over(px, color * (0.85f + 0.25f * (y - x)), cov);
    });
  }
}

void DrawWrack(Canvas* c, Rng& rng, const Eigen::Vector2d& at) {
  Blade stem;
  stem.base = at;
  stem.angle = rng.Angle();
  stem.length = rng.Uniform(15.0, 70.0);
  stem.width = rng.Uniform(1.5, 4.5);
  stem.bend = 0.2 * rng.Normal();
  stem.profile = 1;
  stem.color = Jitter(
      rng,
      rng.Chance(0.6) ? Rgb(0.26f, 0.21f, 0.12f) : Rgb(0.11f, 0.09f, 0.065f),
      0.15, 0.05);
  stem.tip_color = stem.color * 0.8f;
  stem.base_shade = 0.9f;
  stem.midrib = 0.2f;
  DrawBlade(c, stem, kShadowDir * 1.2, 0.45f, 3.0f);
}

// Clump density of the Spartina at a world point (unique near, periodic
// far): ~50 % of the ground, soft-edged.
float ClumpDensity(const PaintSpec& spec, const Eigen::Vector2d& at) {
  const float n =
      NoiseAt(at.x(), at.y(), 700.0, spec.period_mm, spec.seed + 31) +
      0.5f * NoiseAt(at.x(), at.y(), 230.0, spec.period_mm, spec.seed + 32);
  return Smoothstep(-0.35f, 0.35f, n);
}

const std::array<Rgb, 5> kLeafColors = {
    Rgb(0.045f, 0.085f, 0.030f), Rgb(0.070f, 0.090f, 0.035f),
    Rgb(0.095f, 0.115f, 0.045f), Rgb(0.26f, 0.21f, 0.11f),
    Rgb(0.14f, 0.11f, 0.065f)};

void DrawTussock(Canvas* c, Rng& rng, const Eigen::Vector2d& at, double texel) {
  const int leaves = 3 + rng.Int(4);
  const int base_color = rng.Int(3);
  const double rot = rng.Angle();
  const float soft = static_cast<float>(std::max(2.0, 5.0 / texel));
  for (int k = 0; k < leaves; ++k) {
    Blade leaf;
    leaf.base = at;
    leaf.angle = rot + k * 2.0 * M_PI / leaves + 0.5 * rng.Normal();
    leaf.length = 30.0 + 170.0 * std::pow(rng.Uniform(), 1.5);
    leaf.width = rng.Uniform(2.5, 6.5);
    leaf.bend = 0.5 * rng.Normal();
    leaf.profile = 0;
    const bool dead = rng.Chance(leaf.length > 120 ? 0.45 : 0.2);
    const int color = dead ? 3 + rng.Int(2) : base_color;
    leaf.color = Jitter(rng, kLeafColors[color], 0.12, 0.05);
    leaf.tip_color =
        dead ? leaf.color * 0.85f : Lerp(leaf.color, kLeafColors[3], 0.5f);
    leaf.base_shade = 0.6f;
    leaf.midrib = static_cast<float>(rng.Uniform(0.1, 0.3));
    leaf.side_light = static_cast<float>(rng.Uniform(-0.2, 0.2));
    // Tall leaves throw long soft shadows onto the mud.
    DrawBlade(c, leaf, kShadowDir * rng.Uniform(4.0, 12.0), 0.5f, soft);
  }
  Canvas::BlobShape stem{at, rng.Uniform(1.2, 2.5), rng.Uniform(1.0, 2.0),
                         rng.Angle()};
  const Rgb stem_color = Jitter(rng, Rgb(0.05f, 0.06f, 0.03f), 0.2, 0.05);
  c->Blob(stem, 1.0f, [&](Rgb& px, float cov, float, float, int, int) {
    Over(px, stem_color, cov);
  });
}

}  // namespace

void PaintMarsh(const PaintSpec& spec, Canvas* c) {
  PaintMud(spec, c);
  const double p = spec.period_mm;
  const double texel = c->texel_mm();
  if (texel < 2.5) {  // sub-texel on the far tile
    const SpriteField grains(20.0, p, 3.0, Hash(spec.seed, 300));
    ForEachCell(grains, *c, [&](Rng& rng, double x0, double y0) {
      const int n = rng.Poisson(9.0);
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector2d q(x0 + rng.Uniform(0, 20),
                                y0 + rng.Uniform(0, 20));
        const double r = rng.Uniform(0.5, 1.3);
        const float tone = static_cast<float>(
            rng.Chance(0.5) ? rng.Uniform(1.2, 1.6) : rng.Uniform(0.5, 0.8));
        Canvas::BlobShape grain{q, r, r * rng.Uniform(0.6, 1.0), rng.Angle()};
        c->Blob(grain, 1.0f,
                [tone](Rgb& px, float cov, float, float, int, int) {
                  px *= 1.0f + (tone - 1.0f) * cov;
                });
      }
    });
  }
  const SpriteField burrows(120.0, p, 45.0, Hash(spec.seed, 301));
  ForEachCell(burrows, *c, [&](Rng& rng, double x0, double y0) {
    const Eigen::Vector2d center(x0 + 60.0, y0 + 60.0);
    const float density =
        0.5f + NoiseAt(center.x(), center.y(), 600.0, p, spec.seed + 40);
    // Fiddler crabs: up to ~250 burrows per square metre.
    const int n = rng.Poisson(std::max(0.0f, 2.0f * density));
    for (int k = 0; k < n; ++k) {
      DrawBurrow(c, rng, {x0 + rng.Uniform(0, 120), y0 + rng.Uniform(0, 120)});
    }
  });
  // Glasswort clumps and shell hash: sparse 3-15 cm items on the mud.
  const SpriteField glasswort(300.0, p, 130.0, Hash(spec.seed, 305));
  ForEachCell(glasswort, *c, [&](Rng& rng, double x0, double y0) {
    if (!rng.Chance(0.5)) return;
    const Eigen::Vector2d at{x0 + rng.Uniform(0, 300),
                             y0 + rng.Uniform(0, 300)};
    DrawGlasswort(c, rng, at, rng.LogUniform(15.0, 80.0));
  });
  const SpriteField hash(300.0, p, 80.0, Hash(spec.seed, 306));
  ForEachCell(hash, *c, [&](Rng& rng, double x0, double y0) {
    if (!rng.Chance(0.25)) return;
    const Eigen::Vector2d at{x0 + rng.Uniform(0, 300),
                             y0 + rng.Uniform(0, 300)};
    DrawShellHash(c, rng, at, rng.LogUniform(15.0, 60.0));
  });
  const SpriteField tracks(600.0, p, 560.0, Hash(spec.seed, 304));
  ForEachCell(tracks, *c, [&](Rng& rng, double x0, double y0) {
    if (rng.Chance(0.12)) {
      DrawTrack(c, rng, {x0 + rng.Uniform(0, 600), y0 + rng.Uniform(0, 600)});
    }
  });
  const SpriteField litter(150.0, p, 80.0, Hash(spec.seed, 302));
  ForEachCell(litter, *c, [&](Rng& rng, double x0, double y0) {
    const int shells = rng.Poisson(1.2);  // ~50 periwinkles per m^2
    for (int k = 0; k < shells; ++k) {
      DrawShell(c, rng, {x0 + rng.Uniform(0, 150), y0 + rng.Uniform(0, 150)});
    }
    const int n = rng.Poisson(0.6);
    for (int k = 0; k < n; ++k) {
      DrawWrack(c, rng, {x0 + rng.Uniform(0, 150), y0 + rng.Uniform(0, 150)});
    }
  });
  // Vegetation: the stem pattern repeats with veg_period_mm; which stems
  // grow depends on the unique clump density at the stem.
  const SpriteField stems(60.0, spec.veg_period_mm, 230.0,
                          Hash(spec.veg_seed, 303));
  ForEachCell(stems, *c, [&](Rng& rng, double x0, double y0) {
    const int n = rng.Poisson(2.6);
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d at(x0 + rng.Uniform(0, stems.cell),
                               y0 + rng.Uniform(0, stems.cell));
      const double rank = rng.Uniform(0.05, 0.95);
      const uint64_t stem_seed = rng.Next();
      if (ClumpDensity(spec, at) <= rank) continue;
      Rng stem_rng(stem_seed);
      DrawTussock(c, stem_rng, at, texel);
    }
  });
}

}  // namespace ground_internal
}  // namespace dcslam
