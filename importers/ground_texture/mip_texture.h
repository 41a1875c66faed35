// A mip-mapped linear RGB texture for ground albedo, sampled per pixel by
// the survey renderer from several threads (all sampling is const).
//
// Conventions:
// - Channels are R, G, B in that order (NOT OpenCV's BGR), linear albedo in
//   [0, 1]. FromImage takes CV_32FC3 as linear values and CV_8UC3 as
//   linear value * 255.
// - Coordinates are in level-0 texel units: texel (i, j) covers
//   [i, i+1) x [j, j+1), its centre is (i + 0.5, j + 0.5); i is the column
//   (image x), j the row (image y). Every level spans the same extent, so a
//   texel of level l with size w_l covers w_0 / w_l level-0 texels.
// - Storage: uint8 R, G, B plus a pad byte (one 32-bit load per texel),
//   encoded as round(255 * sqrt(albedo)) ("gamma 2"). 8 bits keep the
//   8 m x 8 m, 1 mm unique ground texture at 341 MB with its pyramid
//   (float would need 1.4 GB, over the simulator's memory budget); the sqrt
//   encoding puts more codes into the dark range where grass and mud live
//   (step 0.0014 at albedo 0.03 instead of 0.0039 for linear 8 bit) and
//   decodes with one integer multiply. Filtering (pyramid and
//   interpolation) is done on the decoded linear values.
// - The pyramid is an exact area-weighted box filter: level l+1 has
//   max(1, floor(w_l / 2)) texels per axis and each of its texels averages
//   the level-l area [k w_l / w_{l+1}, (k+1) w_l / w_{l+1}) (2x2 texels for
//   even sizes, fractional weights over up to 4 texels for odd sizes), so
//   levels stay aligned and a kRepeat texture stays periodic with the same
//   period at every level; kRepeat wraps bilinear neighbours across the
//   border at every level, kClamp clamps them to the edge.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

namespace dcslam {

enum class TextureWrap { kRepeat, kClamp };

namespace mip_detail {
struct Level {
  int width = 0;
  int height = 0;
  double scale_x = 1.0;  // level texels per level-0 texel
  double scale_y = 1.0;
  // (x, y) pairs for the SIMD kernels: scale, size, 1 / size, size - 1.
  float fscale[2] = {1, 1};
  float fsize[2] = {1, 1};
  float finv[2] = {1, 1};
  float fmax[2] = {0, 0};
  int32_t imax[2] = {0, 0};
  // Row-major, 4 bytes per texel (R, G, B, 0) so that a texel is one
  // aligned 32-bit load on the per-pixel path.
  std::vector<uint8_t> texels;
};
}  // namespace mip_detail

class MipTexture {
 public:
  // Fills `rgb` (CV_32FC3, rect.size(), linear R,G,B) with the texels of
  // `rect` (level-0 columns/rows). Called concurrently for disjoint rects.
  using TileRenderer = std::function<void(const cv::Rect& rect, cv::Mat* rgb)>;

  MipTexture() = default;

  // `image`: CV_8UC3 or CV_32FC3 in R,G,B order (see above). Throws
  // dcslam::Error on an empty image or another type.
  static MipTexture FromImage(const cv::Mat& image, TextureWrap wrap);

  // Builds level 0 tile by tile with `num_threads` threads (tiles are
  // tile_size x tile_size texels), then the pyramid. The result does not
  // depend on the thread count as long as `render` depends only on its rect.
  // `progress(fraction)` is called serialized, from the worker threads.
  static MipTexture FromTiles(int width, int height, TextureWrap wrap,
                              int tile_size, int num_threads,
                              const TileRenderer& render,
                              const std::function<void(double)>& progress = {});

  // Trilinear sample; the level is log2(footprint_texels) (footprint = the
  // pixel's size on the texture in level-0 texels; <= 1 means level 0).
  Eigen::Vector3f Sample(double u, double v, double footprint_texels) const;

  // Anisotropic sample of an elliptical footprint: `minor_texels` across,
  // `major_texels` along `major_dir` (any length, normalized here). Takes
  // n = min(4, ceil(major / max(minor, 1))) trilinear taps spread evenly
  // along the major axis, each at the level of max(minor, major / n); n = 1
  // (ratio <= 1) is exactly Sample(u, v, max(minor, major)). Ratios above 4
  // blur along the major axis rather than alias.
  Eigen::Vector3f SampleAniso(double u, double v, double minor_texels,
                              const Eigen::Vector2d& major_dir,
                              double major_texels) const;

  // Bilinear sample of one level, coordinates in level-0 texel units.
  Eigen::Vector3f SampleLevel(int level, double u, double v) const;
  // Decoded texel (i, j) of `level` (no wrapping; must be in range).
  Eigen::Vector3f Texel(int level, int i, int j) const;
  // A level as CV_32FC3 linear R,G,B (tests and previews).
  cv::Mat LevelImage(int level) const;

  bool empty() const { return levels_.empty(); }
  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int num_levels() const { return static_cast<int>(levels_.size()); }
  int level_width(int level) const { return levels_.at(level).width; }
  int level_height(int level) const { return levels_.at(level).height; }
  TextureWrap wrap() const { return wrap_; }
  size_t MemoryBytes() const;

 private:
  using Level = mip_detail::Level;
  static Level Downsample(const Level& src, int num_threads);
  // n taps at lod, offsets (k + 0.5 - n / 2) * (dx, dy).
  Eigen::Vector3f SampleTaps(double u, double v, float lod, int n, double dx,
                             double dy) const;
  void BuildPyramid(int num_threads);

  TextureWrap wrap_ = TextureWrap::kRepeat;
  int mode_ = 0;  // mip_detail::WrapMode
  std::vector<Level> levels_;
  double inv_width_ = 1.0;  // 1 / level-0 width, for wrapping
  double inv_height_ = 1.0;
};

// round(255 * sqrt(clamp(albedo, 0, 1))) and its inverse.
uint8_t EncodeAlbedo(float albedo);
inline float DecodeAlbedo(uint8_t code) {
  const float c = code;
  return c * c * (1.0f / 65025.0f);
}

}  // namespace dcslam
