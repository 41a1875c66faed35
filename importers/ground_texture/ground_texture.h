// Procedural ground albedo of the survey simulator: mown lawn (one
// periodic tile, so distant places alias as on real lawns), salt marsh
// (unique mud with a periodic Spartina pattern) and a non-repetitive
// "random" control (soil, pebbles, leaves, twigs).
//
// World frame: x, y in metres on the ground plane, z up; the surveyed patch
// is centred at the origin. Albedo is linear R, G, B in [0, 1]; the renderer
// does shading, exposure, gamma and noise. Sampling is const and
// thread-safe.
//
// Layout per scene (defaults from GroundTextureOptions::ForScene):
// - lawn: one tile of tile_size_m (0.5 m) at texel_size_m (0.5 mm), repeated
//   everywhere; near_extent_m and the far tile are unused.
// - marsh, random: a unique texture of near_extent_m (8 m) squared at
//   texel_size_m (1 mm) centred at the origin; outside it a periodic far
//   tile (far_tile_size_m at far_texel_size_m: 3.6 m / 4 m at ~4 mm, seen
//   only by the forward camera), blended over blend_band_m (0.5 m) inside
//   the near square's border. Near and far use different seeds, so far
//   features never match near ones. In the marsh the
//   vegetation repeats with period tile_size_m (0.6 m) while the mud does not.
// - all: brightness and hue vary slowly (wavelengths 1-4 m) with peak
//   amplitude `variation`; the pattern repeats only every 128 m.
//
// Mid-scale structure (1-30 cm, what the forward localization camera
// resolves at 3-15 mm per pixel, where blades and grains average out):
// - lawn, inside the tile (so it repeats and still aliases): tufts and
//   shadowed hollows, dense clumps, ~130 small open gaps, dry and yellowed
//   spots, darker and lighter grass, clover patches, plantain/dandelion and
//   daisy rosettes, bare soil, worm casts, clippings, seed heads, dead
//   tillers, a few leaves. No flowers: a bright item repeating every
//   0.5 m would show the grid. The 0.5 m tile stays: the documentation
//   footprint (1.2 x 0.7 m to 1.6 x 0.9 m) holds 2.4-3.2 x 1.4-1.8 periods,
//   which SfM must alias on; a 1 m tile would hold less than one period
//   across and cost 4x the texels (2048^2 at 0.49 mm, ~3 s).
// - marsh: desiccation cracks on drier mud, dark and pale blotches, dense
//   crab burrows, periwinkles, glasswort clumps, shell hash.
// - random: moss cushions, large stones, bark chips.
// At the simulator's tag-limited exposure (ground at sRGB 65-85), 640 x 360
// orthographic views give > 2000 ORB keypoints (FAST 20) at 5 mm/px and
// > 1200 at 10 mm/px in every scene (the lawn had 176 and 0).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "importers/ground_texture/mip_texture.h"

namespace dcslam {

enum class GroundScene { kLawn, kMarsh, kRandom };

// "lawn" | "marsh" | "random"; anything else throws dcslam::Error listing
// the valid names.
GroundScene GroundSceneFromName(const std::string& name);
std::string GroundSceneName(GroundScene scene);

struct GroundTextureOptions {
  GroundScene scene = GroundScene::kLawn;
  uint64_t seed = 1;
  // Texel of the lawn tile, or of the unique near texture (marsh, random).
  // Periodic tiles (lawn, far) round their texel count to a power of two
  // (0.5 m / 0.5 mm -> 1024 texels of 0.49 mm) so the sampler wraps with a
  // mask; the period itself is kept exactly.
  double texel_size_m = 0.0005;
  // lawn: period of the tile; marsh: period of the vegetation pattern;
  // random: unused.
  double tile_size_m = 0.5;
  // marsh, random: side of the square with unique texture (walked patch
  // plus margin).
  double near_extent_m = 8.0;
  // marsh, random: periodic texture beyond near_extent_m (marsh: rounded
  // to a whole number of vegetation periods).
  double far_tile_size_m = 4.0;
  double far_texel_size_m = 0.004;
  double blend_band_m = 0.5;
  // Peak relative amplitude of the slow brightness/hue modulation.
  double variation = 0.05;
  int num_threads = 2;  // generation only; the result does not depend on it

  // Defaults: lawn 0.5 mm texels, 0.5 m tile, variation 0.05; marsh 1 mm,
  // 0.6 m vegetation period, far 3.6 m at 4 mm, variation 0.06; random
  // 1 mm, far 4 m at 4 mm, variation 0.06; near extent 8 m (a 6 m patch
  // plus 1 m margin), blend band 0.5 m, 2 threads.
  static GroundTextureOptions ForScene(GroundScene scene);
  void Check() const;
  // Bytes the textures will take (to refuse absurd sizes before building).
  size_t EstimatedBytes() const;
};

class GroundTexture {
 public:
  // Generates the textures, on 2 threads: ~0.8 s for the lawn, ~8 s
  // (marsh) and ~3.5 s (random) for an 8 m near square at 1 mm, 350 MB.
  // `progress(fraction)` is called serialized, from the generator
  // threads. Deterministic for options.seed, whatever num_threads.
  static GroundTexture Create(
      const GroundTextureOptions& options,
      const std::function<void(double fraction)>& progress = {});

  // Albedo at world (x, y) for a pixel whose ground footprint is
  // `footprint_m` across and `major_footprint_m` along `major_dir_xy` (any
  // length; a major footprint <= footprint_m means isotropic).
  Eigen::Vector3f Albedo(double x_m, double y_m, double footprint_m,
                         const Eigen::Vector2d& major_dir_xy,
                         double major_footprint_m) const;
  Eigen::Vector3f Albedo(double x_m, double y_m, double footprint_m) const {
    return Albedo(x_m, y_m, footprint_m, Eigen::Vector2d::UnitX(), 0.0);
  }

  const GroundTextureOptions& options() const { return options_; }
  // Exact repeat period of the lawn tile / marsh vegetation (m); 0 for
  // random.
  double tile_period_m() const { return tile_period_m_; }
  double far_period_m() const { return far_period_m_; }
  size_t MemoryBytes() const;
  double generation_seconds() const { return generation_seconds_; }

 private:
  GroundTexture() = default;
  Eigen::Vector3f Modulation(double x_m, double y_m) const;

  GroundTextureOptions options_;
  MipTexture tile_;  // lawn
  MipTexture near_;  // marsh, random (kClamp)
  MipTexture far_;   // marsh, random (kRepeat)
  double tile_period_m_ = 0.0;
  double tile_texel_m_ = 1.0;
  double near_texel_m_ = 1.0;
  double far_period_m_ = 0.0;
  double far_texel_m_ = 1.0;
  // Slow modulation: brightness and hue on a periodic grid, bilinear.
  std::vector<float> modulation_;  // 2 floats per node
  int modulation_size_ = 0;
  double modulation_cell_m_ = 1.0;
  double generation_seconds_ = 0.0;
};

// Orthographic top-down view of [center - size/2, center + size/2] with
// +y up (north at the top), one Albedo call per pixel (footprint =
// m_per_px). Linear R,G,B CV_32FC3.
cv::Mat RenderGroundAlbedo(const GroundTexture& ground,
                           const Eigen::Vector2d& center_m, int width_px,
                           int height_px, double m_per_px);
// Linear R,G,B -> 8-bit sRGB BGR (for imwrite/ORB): times `exposure`, or
// with the mean luminance brought to 0.2 if exposure <= 0.
cv::Mat AlbedoToSrgb8(const cv::Mat& albedo, double exposure = 0.0);
// RenderGroundAlbedo + AlbedoToSrgb8 + imwrite (throws on failure).
void WriteGroundPreviewPng(const std::string& path, const GroundTexture& ground,
                           const Eigen::Vector2d& center_m, int width_px,
                           int height_px, double m_per_px,
                           double exposure = 0.0);

}  // namespace dcslam
