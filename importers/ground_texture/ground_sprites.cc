#include "importers/ground_texture/ground_sprites.h"

namespace dcslam {
namespace ground_internal {

int BladeOutline(const Blade& blade, Eigen::Vector2d* points, float* half,
                 int n) {
  const double step = blade.length / (n - 1);
  const double w = 0.5 * blade.width;
  Eigen::Vector2d p = blade.base;
  for (int k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / (n - 1);
    points[k] = p;
    const double dir = blade.angle + blade.bend * (t + 0.5 / (n - 1));
    p += step * Eigen::Vector2d(std::cos(dir), std::sin(dir));
    double profile;
    switch (blade.profile) {
      case 0:  // grass: slightly narrower sheath, long taper to a point
        profile = (0.8 + 0.2 * std::min(1.0, t / 0.15)) *
                  std::pow(std::max(0.0, 1.0 - t), 0.55);
        break;
      case 1:  // cut grass: blunt end
        profile = (0.8 + 0.2 * std::min(1.0, t / 0.15)) * (1.0 - 0.3 * t);
        break;
      case 2:  // leaf: lens
        profile = std::pow(std::sin(M_PI * std::pow(t, 0.85)), 0.75);
        break;
      default:  // obovate leaflet
        profile = 0.15 + 0.85 * std::sqrt(std::max(
                                    0.0, std::sin(M_PI * std::pow(t, 1.7))));
        if (t >= 1.0) profile = 0.3;
        break;
    }
    half[k] = static_cast<float>(w * profile);
  }
  return n;
}

void DrawBlade(Canvas* canvas, const Blade& blade,
               const Eigen::Vector2d& shadow_offset_mm, float shadow_strength,
               float shadow_soft_px) {
  constexpr int kPoints = 7;
  const double reach = blade.length + blade.width + shadow_offset_mm.norm() +
                       shadow_soft_px * canvas->texel_mm();
  if (!canvas->Touches(blade.base, reach)) return;
  Eigen::Vector2d points[kPoints];
  float half[kPoints];
  BladeOutline(blade, points, half, kPoints);
  if (shadow_strength > 0.0f) {
    Eigen::Vector2d shadow[kPoints];
    float shadow_half[kPoints];
    for (int k = 0; k < kPoints; ++k) {
      shadow[k] = points[k] + shadow_offset_mm;
      shadow_half[k] = half[k] + 0.25f * static_cast<float>(blade.width);
    }
    canvas->Stroke(shadow, shadow_half, kPoints, shadow_soft_px,
                   [&](Rgb& pixel, float cov, float, float, int, int) {
                     Darken(pixel, shadow_strength * cov);
                   });
  }
  const Blade& b = blade;
  canvas->Stroke(points, half, kPoints, 1.0f,
                 [&b](Rgb& pixel, float cov, float t, float s, int, int) {
                   float shade = b.base_shade + (1.0f - b.base_shade) *
                                                    std::min(1.0f, 2.0f * t);
                   const float bell = std::max(0.0f, 1.0f - 3.5f * s * s);
                   shade *= 1.0f + b.midrib * bell * bell + b.side_light * s -
                            0.15f * s * s * s * s;
                   if (b.veins > 0.0f) {
                     const float phase = 9.0f * t - 2.5f * std::abs(s);
                     const float v = std::cos(6.2831853f * phase);
                     shade *=
                         1.0f - b.veins * std::max(0.0f, v * v * v * v * v);
                   }
                   Rgb color = b.color;
                   if (t > 0.85f) {
                     color = Lerp(b.color, b.tip_color, (t - 0.85f) / 0.15f);
                   }
                   Over(pixel, color * shade, cov);
                 });
}

Rgb Jitter(Rng& rng, const Rgb& color, double brightness_sigma,
           double hue_sigma) {
  const float gain =
      static_cast<float>(std::exp(brightness_sigma * rng.Normal()));
  const float hue = static_cast<float>(hue_sigma * rng.Normal());
  return Rgb(color[0] * gain * (1.0f + hue), color[1] * gain,
             color[2] * gain * std::max(0.0f, 1.0f - 1.5f * hue));
}

}  // namespace ground_internal
}  // namespace dcslam
