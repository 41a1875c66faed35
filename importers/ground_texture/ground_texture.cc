#include "importers/ground_texture/ground_texture.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "importers/ground_texture/ground_painters.h"
#include "importers/ground_texture/mip_kernels.h"

namespace dcslam {
namespace {

using ground_internal::Canvas;
using ground_internal::Hash;
using ground_internal::PaintSpec;

constexpr int kModulationSize = 1024;       // nodes per side (power of 2)
constexpr double kModulationCellM = 0.125;  // -> 128 m period
constexpr double kHueFactor = 0.6;          // hue swing relative to brightness

bool Finite(double v) { return std::isfinite(v); }

int TexelCount(double size_m, double texel_m) {
  return std::max(1, static_cast<int>(std::lround(size_m / texel_m)));
}

// Periodic tiles get the nearest power-of-two texel count: the sampler
// wraps those with a mask (about 30 % faster than a general modulo).
int Pow2TexelCount(double size_m, double texel_m) {
  return 1 << std::clamp(
             static_cast<int>(std::lround(std::log2(size_m / texel_m))), 4, 14);
}

double MarshFarPeriod(const GroundTextureOptions& o) {
  return o.tile_size_m *
         std::max(1.0, std::round(o.far_tile_size_m / o.tile_size_m));
}

// Band-limited periodic noise (wavelengths 1-4 m, amplitude ~ 1/k) by an
// inverse DFT; scaled so that +-1 is 2.5 standard deviations.
std::vector<float> ModulationField(uint64_t seed) {
  const int n = kModulationSize;
  const double period = n * kModulationCellM;
  cv::Mat spectrum(n, n, CV_32FC2, cv::Scalar(0, 0));
  for (int j = 0; j < n; ++j) {
    const int ky = j < n / 2 ? j : j - n;
    for (int i = 0; i < n; ++i) {
      const int kx = i < n / 2 ? i : i - n;
      const double k = std::hypot(kx, ky);
      const double wavelength = k > 0 ? period / k : 1e9;
      if (wavelength < 1.0 || wavelength > 4.0) continue;
      const double phase = 2.0 * M_PI * (Hash(seed, i, j) >> 11) * 0x1.0p-53;
      const float amp = static_cast<float>(1.0 / k);
      spectrum.at<cv::Vec2f>(j, i) =
          cv::Vec2f(amp * std::cos(phase), amp * std::sin(phase));
    }
  }
  cv::Mat field;
  cv::dft(spectrum, field, cv::DFT_INVERSE | cv::DFT_COMPLEX_OUTPUT);
  std::vector<float> out(static_cast<size_t>(n) * n);
  double sum2 = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const float v = field.at<cv::Vec2f>(j, i)[0];
      out[static_cast<size_t>(j) * n + i] = v;
      sum2 += v * v;
    }
  }
  const float scale = static_cast<float>(
      1.0 / (2.5 * std::sqrt(std::max(sum2 / out.size(), 1e-30))));
  for (float& v : out) v *= scale;
  return out;
}

}  // namespace

GroundScene GroundSceneFromName(const std::string& name) {
  if (name == "lawn") return GroundScene::kLawn;
  if (name == "marsh") return GroundScene::kMarsh;
  if (name == "random") return GroundScene::kRandom;
  DCSLAM_THROW("unknown ground scene '" << name
                                        << "' (valid: lawn, marsh, random)");
}

std::string GroundSceneName(GroundScene scene) {
  switch (scene) {
    case GroundScene::kLawn:
      return "lawn";
    case GroundScene::kMarsh:
      return "marsh";
    case GroundScene::kRandom:
      return "random";
  }
  DCSLAM_THROW("invalid GroundScene " << static_cast<int>(scene));
}

GroundTextureOptions GroundTextureOptions::ForScene(GroundScene scene) {
  GroundTextureOptions o;
  o.scene = scene;
  if (scene == GroundScene::kLawn) return o;
  o.texel_size_m = 0.001;
  o.near_extent_m = 8.0;
  o.far_texel_size_m = 0.004;
  o.variation = 0.06;
  o.tile_size_m = scene == GroundScene::kMarsh ? 0.6 : 0.5;
  o.far_tile_size_m = scene == GroundScene::kMarsh ? 3.6 : 4.0;
  return o;
}

size_t GroundTextureOptions::EstimatedBytes() const {
  const auto square = [](double size, double texel) {
    const double n = size / texel;
    return static_cast<size_t>(n * n * 3.0 * 4.0 / 3.0);
  };
  size_t bytes = static_cast<size_t>(kModulationSize) * kModulationSize * 2 * 4;
  if (scene == GroundScene::kLawn)
    return bytes + square(tile_size_m, texel_size_m);
  return bytes + square(near_extent_m, texel_size_m) +
         square(far_tile_size_m, far_texel_size_m);
}

void GroundTextureOptions::Check() const {
  GroundSceneName(scene);  // throws on an invalid enum value
  DCSLAM_CHECK(
      Finite(texel_size_m) && texel_size_m >= 1e-5 && texel_size_m <= 0.1,
      "ground texel_size_m must be in [1e-5, 0.1], got " << texel_size_m);
  DCSLAM_CHECK(Finite(variation) && variation >= 0.0 && variation <= 0.5,
               "ground variation must be in [0, 0.5], got " << variation);
  DCSLAM_CHECK(num_threads >= 1 && num_threads <= 256,
               "ground num_threads must be in [1, 256], got " << num_threads);
  if (scene != GroundScene::kRandom) {
    DCSLAM_CHECK(Finite(tile_size_m) && tile_size_m >= 16 * texel_size_m &&
                     tile_size_m / texel_size_m <= 16384,
                 "ground tile_size_m must span 16..16384 texels of "
                     << texel_size_m << " m, got " << tile_size_m);
  }
  if (scene != GroundScene::kLawn) {
    DCSLAM_CHECK(Finite(near_extent_m) && near_extent_m >= 16 * texel_size_m &&
                     near_extent_m / texel_size_m <= 32768,
                 "ground near_extent_m must span 16..32768 texels of "
                     << texel_size_m << " m, got " << near_extent_m);
    DCSLAM_CHECK(Finite(far_texel_size_m) && far_texel_size_m >= 1e-4 &&
                     far_texel_size_m <= 0.1,
                 "ground far_texel_size_m must be in [1e-4, 0.1], got "
                     << far_texel_size_m);
    DCSLAM_CHECK(Finite(far_tile_size_m) &&
                     far_tile_size_m >= 16 * far_texel_size_m &&
                     far_tile_size_m / far_texel_size_m <= 8192,
                 "ground far_tile_size_m must span 16..8192 texels of "
                     << far_texel_size_m << " m, got " << far_tile_size_m);
    DCSLAM_CHECK(Finite(blend_band_m) && blend_band_m >= 0.0 &&
                     blend_band_m < 0.5 * near_extent_m,
                 "ground blend_band_m must be in [0, near_extent_m / 2), got "
                     << blend_band_m);
  }
  DCSLAM_CHECK(EstimatedBytes() <= (size_t{3} << 30),
               "ground texture would need " << (EstimatedBytes() >> 20)
                                            << " MB (limit 3072 MB)");
}

GroundTexture GroundTexture::Create(
    const GroundTextureOptions& options,
    const std::function<void(double)>& progress) {
  options.Check();
  const Timer timer;
  GroundTexture g;
  g.options_ = options;
  const uint64_t seed = Hash(options.seed, static_cast<int>(options.scene) + 1);

  // Brightness and hue fields, interleaved.
  const std::vector<float> bright = ModulationField(Hash(seed, 1));
  const std::vector<float> hue = ModulationField(Hash(seed, 2));
  g.modulation_size_ = kModulationSize;
  g.modulation_cell_m_ = kModulationCellM;
  g.modulation_.resize(bright.size() * 2);
  for (size_t k = 0; k < bright.size(); ++k) {
    g.modulation_[2 * k] = bright[k];
    g.modulation_[2 * k + 1] = hue[k];
  }
  if (progress) progress(0.02);

  PaintSpec spec;
  spec.seed = Hash(seed, 3);
  spec.veg_seed = Hash(seed, 4);
  using Painter = void (*)(const PaintSpec&, Canvas*);
  const auto build = [&](const PaintSpec& s, Painter paint, int n,
                         double texel_m, double origin_m, TextureWrap wrap,
                         double p0, double p1) {
    const double texel_mm = 1000.0 * texel_m, origin_mm = 1000.0 * origin_m;
    std::function<void(double)> part;
    if (progress) part = [&](double f) { progress(p0 + (p1 - p0) * f); };
    return MipTexture::FromTiles(
        n, n, wrap, 256, options.num_threads,
        [&](const cv::Rect& rect, cv::Mat* rgb) {
          Canvas canvas(rgb, origin_mm + rect.x * texel_mm,
                        origin_mm + rect.y * texel_mm, texel_mm, rect.x,
                        rect.y);
          paint(s, &canvas);
        },
        part);
  };

  if (options.scene == GroundScene::kLawn) {
    const int n = Pow2TexelCount(options.tile_size_m, options.texel_size_m);
    g.tile_period_m_ = options.tile_size_m;
    g.tile_texel_m_ = options.tile_size_m / n;
    spec.period_mm = 1000.0 * g.tile_period_m_;
    g.tile_ = build(spec, ground_internal::PaintLawn, n, g.tile_texel_m_, 0.0,
                    TextureWrap::kRepeat, 0.02, 1.0);
  } else {
    const bool marsh = options.scene == GroundScene::kMarsh;
    const Painter paint =
        marsh ? ground_internal::PaintMarsh : ground_internal::PaintRandom;
    g.tile_period_m_ = marsh ? options.tile_size_m : 0.0;
    spec.veg_period_mm = 1000.0 * options.tile_size_m;
    const int n = TexelCount(options.near_extent_m, options.texel_size_m);
    g.near_texel_m_ = options.near_extent_m / n;
    g.near_ =
        build(spec, paint, n, g.near_texel_m_, -0.5 * options.near_extent_m,
              TextureWrap::kClamp, 0.02, 0.95);
    PaintSpec far = spec;
    far.seed = Hash(seed, 5);  // far content must not repeat the near one
    g.far_period_m_ = marsh ? MarshFarPeriod(options) : options.far_tile_size_m;
    far.period_mm = 1000.0 * g.far_period_m_;
    const int nf = Pow2TexelCount(g.far_period_m_, options.far_texel_size_m);
    g.far_texel_m_ = g.far_period_m_ / nf;
    g.far_ = build(far, paint, nf, g.far_texel_m_, 0.0, TextureWrap::kRepeat,
                   0.95, 1.0);
  }
  g.generation_seconds_ = timer.ElapsedSeconds();
  return g;
}

Eigen::Vector3f GroundTexture::Modulation(double x_m, double y_m) const {
  const int n = modulation_size_;
  double gx = x_m / modulation_cell_m_, gy = y_m / modulation_cell_m_;
  if (!(std::abs(gx) < 1e15 && std::abs(gy) < 1e15)) gx = gy = 0.0;
  const double fx = mip_detail::FloorFast(gx), fy = mip_detail::FloorFast(gy);
  const float ax = static_cast<float>(gx - fx),
              ay = static_cast<float>(gy - fy);
  const int64_t ix = static_cast<int64_t>(fx), iy = static_cast<int64_t>(fy);
  const int x0 = static_cast<int>(ix & (n - 1)),
            x1 = static_cast<int>((ix + 1) & (n - 1));
  const int y0 = static_cast<int>(iy & (n - 1)),
            y1 = static_cast<int>((iy + 1) & (n - 1));
  const float* m = modulation_.data();
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay),
              w01 = (1 - ax) * ay, w11 = ax * ay;
  const size_t k00 = 2 * (static_cast<size_t>(y0) * n + x0),
               k10 = 2 * (static_cast<size_t>(y0) * n + x1),
               k01 = 2 * (static_cast<size_t>(y1) * n + x0),
               k11 = 2 * (static_cast<size_t>(y1) * n + x1);
  const float b = w00 * m[k00] + w10 * m[k10] + w01 * m[k01] + w11 * m[k11];
  const float h =
      w00 * m[k00 + 1] + w10 * m[k10 + 1] + w01 * m[k01 + 1] + w11 * m[k11 + 1];
  const float v = static_cast<float>(options_.variation);
  return Eigen::Vector3f(1.0f + v * (b + kHueFactor * h), 1.0f + v * b,
                         1.0f + v * (b - kHueFactor * h));
}

Eigen::Vector3f GroundTexture::Albedo(double x_m, double y_m,
                                      double footprint_m,
                                      const Eigen::Vector2d& major_dir_xy,
                                      double major_footprint_m) const {
  const auto sample = [&](const MipTexture& tex, double texel_m,
                          double origin_m) {
    const double inv = 1.0 / texel_m;
    const double u = (x_m - origin_m) * inv, v = (y_m - origin_m) * inv;
    if (major_footprint_m > footprint_m) {
      return tex.SampleAniso(u, v, footprint_m * inv, major_dir_xy,
                             major_footprint_m * inv);
    }
    return tex.Sample(u, v, footprint_m * inv);
  };
  Eigen::Vector3f albedo;
  if (options_.scene == GroundScene::kLawn) {
    albedo = sample(tile_, tile_texel_m_, 0.0);
  } else {
    const double half = 0.5 * options_.near_extent_m;
    const double inner = half - options_.blend_band_m;
    const double d = std::max(std::abs(x_m), std::abs(y_m));
    if (d <= inner) {
      albedo = sample(near_, near_texel_m_, -half);
    } else if (!(d < half)) {
      albedo = sample(far_, far_texel_m_, 0.0);
    } else {
      const float t = static_cast<float>((d - inner) / options_.blend_band_m);
      const float w = t * t * (3.0f - 2.0f * t);
      albedo = (1.0f - w) * sample(near_, near_texel_m_, -half) +
               w * sample(far_, far_texel_m_, 0.0);
    }
  }
  albedo = albedo.cwiseProduct(Modulation(x_m, y_m));
  return albedo.cwiseMax(0.0f).cwiseMin(1.0f);
}

size_t GroundTexture::MemoryBytes() const {
  return sizeof(*this) + tile_.MemoryBytes() + near_.MemoryBytes() +
         far_.MemoryBytes() + modulation_.capacity() * sizeof(float);
}

cv::Mat RenderGroundAlbedo(const GroundTexture& ground,
                           const Eigen::Vector2d& center_m, int width_px,
                           int height_px, double m_per_px) {
  DCSLAM_CHECK(width_px > 0 && height_px > 0 && m_per_px > 0,
               "RenderGroundAlbedo: bad size " << width_px << "x" << height_px
                                               << " at " << m_per_px
                                               << " m/px");
  cv::Mat image(height_px, width_px, CV_32FC3);
  for (int r = 0; r < height_px; ++r) {
    const double y = center_m.y() + (0.5 * height_px - r - 0.5) * m_per_px;
    cv::Vec3f* row = image.ptr<cv::Vec3f>(r);
    for (int c = 0; c < width_px; ++c) {
      const double x = center_m.x() + (c + 0.5 - 0.5 * width_px) * m_per_px;
      const Eigen::Vector3f a = ground.Albedo(x, y, m_per_px);
      row[c] = cv::Vec3f(a.x(), a.y(), a.z());
    }
  }
  return image;
}

cv::Mat AlbedoToSrgb8(const cv::Mat& albedo, double exposure) {
  DCSLAM_CHECK(albedo.type() == CV_32FC3, "AlbedoToSrgb8: need CV_32FC3");
  if (!(exposure > 0)) {
    const cv::Scalar mean = cv::mean(albedo);
    const double lum = 0.2126 * mean[0] + 0.7152 * mean[1] + 0.0722 * mean[2];
    exposure = 0.2 / std::max(lum, 1e-6);
  }
  uint8_t lut[4096];
  for (int k = 0; k < 4096; ++k) {
    const double v = k / 4095.0;
    const double s =
        v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
    lut[k] = static_cast<uint8_t>(std::lround(255.0 * s));
  }
  cv::Mat out(albedo.size(), CV_8UC3);
  for (int r = 0; r < albedo.rows; ++r) {
    const cv::Vec3f* src = albedo.ptr<cv::Vec3f>(r);
    cv::Vec3b* dst = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < albedo.cols; ++c) {
      for (int k = 0; k < 3; ++k) {
        const double v = std::clamp(src[c][k] * exposure, 0.0, 1.0);
        dst[c][2 - k] = lut[static_cast<int>(v * 4095.0 + 0.5)];  // RGB -> BGR
      }
    }
  }
  return out;
}

void WriteGroundPreviewPng(const std::string& path, const GroundTexture& ground,
                           const Eigen::Vector2d& center_m, int width_px,
                           int height_px, double m_per_px, double exposure) {
  const cv::Mat image = AlbedoToSrgb8(
      RenderGroundAlbedo(ground, center_m, width_px, height_px, m_per_px),
      exposure);
  bool ok = false;
  try {
    ok = cv::imwrite(path, image);
  } catch (const cv::Exception& e) {
    DCSLAM_THROW("cannot write ground preview " << path << ": " << e.what());
  }
  DCSLAM_CHECK(ok, "cannot write ground preview " << path);
}

}  // namespace dcslam
