#include "importers/ground_texture/mip_texture.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include "colmap_ext/util/check.h"
#include "importers/ground_texture/mip_kernels.h"

namespace dcslam {
namespace {

using mip_detail::AccResult;
using mip_detail::AccZero;
using mip_detail::FastLog2;
using mip_detail::LevelPair;
using mip_detail::PickLevels;
using mip_detail::Tap;
using mip_detail::WrapCoord;

constexpr int kMaxTaps = 4;

bool IsPow2(int n) { return n > 0 && (n & (n - 1)) == 0; }

// Per-axis weights of the area box filter from n to m texels.
struct BoxTap {
  int index;
  float weight;
};
std::vector<std::vector<BoxTap>> BoxWeights(int n, int m) {
  std::vector<std::vector<BoxTap>> taps(m);
  const double s = static_cast<double>(n) / m;
  for (int k = 0; k < m; ++k) {
    const double a = k * s, b = (k + 1) * s;
    for (int i = static_cast<int>(a); i < n && i < b; ++i) {
      const double w = std::min<double>(b, i + 1) - std::max<double>(a, i);
      if (w > 1e-9) taps[k].push_back({i, static_cast<float>(w / s)});
    }
  }
  return taps;
}

// Runs fn(begin, end) over [0, n) split into num_threads contiguous chunks.
template <typename Fn>
void ParallelRanges(int n, int num_threads, Fn fn) {
  num_threads = std::clamp(num_threads, 1, std::max(1, n));
  if (num_threads == 1) {
    fn(0, n);
    return;
  }
  // Exceptions (e.g. dcslam::Error from a renderer) reach the caller.
  std::vector<std::exception_ptr> errors(num_threads);
  std::vector<std::thread> threads;
  for (int t = 0; t < num_threads; ++t) {
    const int begin =
        static_cast<int>(static_cast<int64_t>(n) * t / num_threads);
    const int end =
        static_cast<int>(static_cast<int64_t>(n) * (t + 1) / num_threads);
    threads.emplace_back([&fn, &errors, t, begin, end] {
      try {
        fn(begin, end);
      } catch (...) {
        errors[t] = std::current_exception();
      }
    });
  }
  for (auto& thread : threads) thread.join();
  for (const auto& error : errors) {
    if (error) std::rethrow_exception(error);
  }
}

}  // namespace

uint8_t EncodeAlbedo(float albedo) {
  const float a = albedo > 0.0f ? (albedo < 1.0f ? albedo : 1.0f) : 0.0f;
  return static_cast<uint8_t>(std::lround(255.0f * std::sqrt(a)));
}

MipTexture MipTexture::FromImage(const cv::Mat& image, TextureWrap wrap) {
  DCSLAM_CHECK(!image.empty(), "MipTexture::FromImage: empty image");
  DCSLAM_CHECK(image.type() == CV_8UC3 || image.type() == CV_32FC3,
               "MipTexture::FromImage: need CV_8UC3 or CV_32FC3, got type "
                   << image.type());
  cv::Mat rgb;
  image.convertTo(rgb, CV_32FC3, image.type() == CV_8UC3 ? 1.0 / 255.0 : 1.0);
  return FromTiles(
      rgb.cols, rgb.rows, wrap, 512, 1,
      [&rgb](const cv::Rect& rect, cv::Mat* out) { rgb(rect).copyTo(*out); });
}

MipTexture MipTexture::FromTiles(int width, int height, TextureWrap wrap,
                                 int tile_size, int num_threads,
                                 const TileRenderer& render,
                                 const std::function<void(double)>& progress) {
  DCSLAM_CHECK(width > 0 && height > 0 && width <= 65536 && height <= 65536,
               "MipTexture: bad size " << width << "x" << height);
  DCSLAM_CHECK(tile_size > 0, "MipTexture: bad tile size " << tile_size);
  MipTexture texture;
  texture.wrap_ = wrap;
  texture.inv_width_ = 1.0 / width;
  texture.inv_height_ = 1.0 / height;
  Level level0;
  level0.width = width;
  level0.height = height;
  level0.texels.assign(static_cast<size_t>(width) * height * 4, 0);

  const int tiles_x = (width + tile_size - 1) / tile_size;
  const int tiles_y = (height + tile_size - 1) / tile_size;
  const int num_tiles = tiles_x * tiles_y;
  std::atomic<int> next{0};
  std::mutex progress_mutex;
  int done = 0;
  auto worker = [&](int, int) {
    cv::Mat rgb;
    for (int t = next++; t < num_tiles; t = next++) {
      const int x0 = (t % tiles_x) * tile_size, y0 = (t / tiles_x) * tile_size;
      const cv::Rect rect(x0, y0, std::min(tile_size, width - x0),
                          std::min(tile_size, height - y0));
      rgb.create(rect.size(), CV_32FC3);
      render(rect, &rgb);
      DCSLAM_CHECK(rgb.type() == CV_32FC3 && rgb.size() == rect.size(),
                   "MipTexture: tile renderer returned a wrong image");
      for (int y = 0; y < rect.height; ++y) {
        const float* src = rgb.ptr<float>(y);
        uint8_t* dst =
            &level0.texels[(static_cast<size_t>(y0 + y) * width + x0) * 4];
        for (int i = 0; i < rect.width; ++i) {
          for (int c = 0; c < 3; ++c)
            dst[4 * i + c] = EncodeAlbedo(src[3 * i + c]);
        }
      }
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        progress(0.9 * (++done) / num_tiles);
      }
    }
  };
  ParallelRanges(num_threads, num_threads, worker);
  texture.levels_.push_back(std::move(level0));
  texture.BuildPyramid(num_threads);
  if (progress) progress(1.0);
  return texture;
}

MipTexture::Level MipTexture::Downsample(const Level& src, int num_threads) {
  Level dst;
  dst.width = std::max(1, src.width / 2);
  dst.height = std::max(1, src.height / 2);
  dst.texels.assign(static_cast<size_t>(dst.width) * dst.height * 4, 0);
  const auto wx = BoxWeights(src.width, dst.width);
  const auto wy = BoxWeights(src.height, dst.height);
  ParallelRanges(dst.height, num_threads, [&](int begin, int end) {
    std::vector<float> row(static_cast<size_t>(src.width) * 3);
    std::vector<float> acc(static_cast<size_t>(dst.width) * 3);
    for (int j = begin; j < end; ++j) {
      std::fill(acc.begin(), acc.end(), 0.0f);
      for (const BoxTap& ty : wy[j]) {
        const uint8_t* s =
            &src.texels[static_cast<size_t>(ty.index) * src.width * 4];
        for (int i = 0; i < src.width; ++i) {
          for (int c = 0; c < 3; ++c)
            row[3 * i + c] = DecodeAlbedo(s[4 * i + c]);
        }
        for (int i = 0; i < dst.width; ++i) {
          for (const BoxTap& tx : wx[i]) {
            const float w = tx.weight * ty.weight;
            for (int c = 0; c < 3; ++c)
              acc[i * 3 + c] += w * row[tx.index * 3 + c];
          }
        }
      }
      uint8_t* d = &dst.texels[static_cast<size_t>(j) * dst.width * 4];
      for (int i = 0; i < dst.width; ++i) {
        for (int c = 0; c < 3; ++c) d[4 * i + c] = EncodeAlbedo(acc[3 * i + c]);
      }
    }
  });
  return dst;
}

void MipTexture::BuildPyramid(int num_threads) {
  const bool pow2 = IsPow2(levels_[0].width) && IsPow2(levels_[0].height);
  mode_ = wrap_ == TextureWrap::kClamp ? mip_detail::kClampMode
          : pow2                       ? mip_detail::kPow2Mode
                                       : mip_detail::kGeneralMode;
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    levels_.push_back(Downsample(levels_.back(), num_threads));
  }
  for (Level& level : levels_) {
    level.scale_x = static_cast<double>(level.width) / levels_[0].width;
    level.scale_y = static_cast<double>(level.height) / levels_[0].height;
    const int size[2] = {level.width, level.height};
    const double scale[2] = {level.scale_x, level.scale_y};
    for (int k = 0; k < 2; ++k) {
      level.fscale[k] = static_cast<float>(scale[k]);
      level.fsize[k] = static_cast<float>(size[k]);
      level.finv[k] = 1.0f / size[k];
      level.fmax[k] = static_cast<float>(size[k] - 1);
      level.imax[k] = size[k] - 1;
    }
  }
}

Eigen::Vector3f MipTexture::Sample(double u, double v,
                                   double footprint_texels) const {
  if (levels_.empty()) return Eigen::Vector3f::Zero();
  const float lod =
      footprint_texels > 1.0
          ? FastLog2(static_cast<float>(std::min(footprint_texels, 1e30)))
          : 0.0f;
  return SampleTaps(u, v, lod, 1, 0.0, 0.0);
}

Eigen::Vector3f MipTexture::SampleAniso(double u, double v, double minor_texels,
                                        const Eigen::Vector2d& major_dir,
                                        double major_texels) const {
  const double norm = major_dir.norm();
  const double minor = std::max(minor_texels, 0.0);
  if (!(norm > 1e-12) || !(major_texels > minor) || !(major_texels < 1e12)) {
    return Sample(u, v, std::max(minor, major_texels > 0 ? major_texels : 0));
  }
  // Taps only help where a tap's own footprint (major / n) is above a texel.
  const double ratio = major_texels / std::max(minor, 1.0);
  const int n =
      ratio <= 1.0 ? 1 : std::min(kMaxTaps, static_cast<int>(ratio - 1e-6) + 1);
  if (n == 1) return Sample(u, v, major_texels);
  if (levels_.empty()) return Eigen::Vector3f::Zero();
  const double tap_footprint = std::max(minor, major_texels / n);
  const float lod =
      tap_footprint > 1.0
          ? FastLog2(static_cast<float>(std::min(tap_footprint, 1e30)))
          : 0.0f;
  const double step = major_texels / n;
  return SampleTaps(u, v, lod, n, major_dir.x() / norm * step,
                    major_dir.y() / norm * step);
}

Eigen::Vector3f MipTexture::SampleTaps(double u, double v, float lod, int n,
                                       double dx, double dy) const {
  // Wrap the centre only: taps lie within a footprint of it and the
  // kernels wrap per level.
  if (wrap_ == TextureWrap::kRepeat) {
    u = WrapCoord(u, levels_[0].width, inv_width_);
    v = WrapCoord(v, levels_[0].height, inv_height_);
  }
  const LevelPair pair = PickLevels(levels_.data(), num_levels(), lod);
  const float fu = static_cast<float>(u), fv = static_cast<float>(v);
  mip_detail::Acc acc = AccZero();
  if (n == 1) {
    switch (mode_) {
      case mip_detail::kClampMode:
        Tap<mip_detail::kClampMode>(pair, fu, fv, 1.0f, &acc);
        break;
      case mip_detail::kPow2Mode:
        Tap<mip_detail::kPow2Mode>(pair, fu, fv, 1.0f, &acc);
        break;
      default:
        Tap<mip_detail::kGeneralMode>(pair, fu, fv, 1.0f, &acc);
        break;
    }
    return AccResult(acc);
  }
  float tu[4], tv[4];
  for (int k = 0; k < 4; ++k) {
    const float offset = std::min(k, n - 1) + 0.5f - 0.5f * n;
    tu[k] = fu + offset * static_cast<float>(dx);
    tv[k] = fv + offset * static_cast<float>(dy);
  }
  const float weight = 1.0f / n;
  switch (mode_) {
    case mip_detail::kClampMode:
      mip_detail::Taps4<mip_detail::kClampMode>(pair, tu, tv, n, weight, &acc);
      break;
    case mip_detail::kPow2Mode:
      mip_detail::Taps4<mip_detail::kPow2Mode>(pair, tu, tv, n, weight, &acc);
      break;
    default:
      mip_detail::Taps4<mip_detail::kGeneralMode>(pair, tu, tv, n, weight,
                                                  &acc);
      break;
  }
  return AccResult(acc);
}

Eigen::Vector3f MipTexture::SampleLevel(int level, double u, double v) const {
  DCSLAM_CHECK(level >= 0 && level < num_levels(),
               "MipTexture::SampleLevel: no level " << level);
  return SampleTaps(u, v, static_cast<float>(level), 1, 0.0, 0.0);
}

Eigen::Vector3f MipTexture::Texel(int level, int i, int j) const {
  const Level& l = levels_.at(level);
  DCSLAM_CHECK(i >= 0 && i < l.width && j >= 0 && j < l.height,
               "MipTexture::Texel: (" << i << ", " << j << ") out of range");
  const uint8_t* t = &l.texels[(static_cast<size_t>(j) * l.width + i) * 4];
  return Eigen::Vector3f(DecodeAlbedo(t[0]), DecodeAlbedo(t[1]),
                         DecodeAlbedo(t[2]));
}

cv::Mat MipTexture::LevelImage(int level) const {
  const Level& l = levels_.at(level);
  cv::Mat image(l.height, l.width, CV_32FC3);
  for (int j = 0; j < l.height; ++j) {
    float* dst = image.ptr<float>(j);
    const uint8_t* src = &l.texels[static_cast<size_t>(j) * l.width * 4];
    for (int i = 0; i < l.width; ++i) {
      for (int c = 0; c < 3; ++c) dst[3 * i + c] = DecodeAlbedo(src[4 * i + c]);
    }
  }
  return image;
}

size_t MipTexture::MemoryBytes() const {
  size_t bytes = sizeof(*this);
  for (const Level& level : levels_) bytes += level.texels.capacity();
  return bytes;
}

}  // namespace dcslam
