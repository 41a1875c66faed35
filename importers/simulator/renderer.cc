#include "importers/simulator/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "colmap_ext/util/check.h"
#include "importers/simulator/procedural.h"

namespace dcslam {
namespace {

constexpr int kTile = 16;

// Objects whose bounding sphere meets the cone of rays of each image tile.
std::vector<std::vector<int>> CullShapes(const Scene& scene,
                                         const CameraRays& rays,
                                         const Rigid3d& cam_from_world,
                                         double blur_margin_m) {
  const Rigid3d world_from_cam = cam_from_world.Inverse();
  const Eigen::Vector3d origin = world_from_cam.translation;
  const int tiles_x = (rays.width() + kTile - 1) / kTile;
  const int tiles_y = (rays.height() + kTile - 1) / kTile;
  std::vector<std::vector<int>> lists(static_cast<size_t>(tiles_x) * tiles_y);
  const auto& shapes = scene.shapes();
  for (int ty = 0; ty < tiles_y; ++ty) {
    for (int tx = 0; tx < tiles_x; ++tx) {
      const int c0 = tx * kTile, r0 = ty * kTile;
      const int c1 = std::min(c0 + kTile, rays.width()) - 1;
      const int r1 = std::min(r0 + kTile, rays.height()) - 1;
      const Eigen::Vector3d corners[4] = {
          rays.PixelRay(c0, r0), rays.PixelRay(c1, r0), rays.PixelRay(c0, r1),
          rays.PixelRay(c1, r1)};
      Eigen::Vector3d axis =
          (corners[0] + corners[1] + corners[2] + corners[3]).normalized();
      double cos_half = 1.0;
      for (const auto& c : corners) cos_half = std::min(cos_half, axis.dot(c));
      // Half a pixel beyond the corners, plus supersampling reach.
      const double half = std::acos(std::clamp(cos_half, -1.0, 1.0)) +
                          2.0 * rays.PixelAngle((c0 + c1) / 2, (r0 + r1) / 2);
      axis = world_from_cam.rotation * axis;
      auto& list = lists[static_cast<size_t>(ty) * tiles_x + tx];
      for (size_t i = 0; i < shapes.size(); ++i) {
        const Eigen::Vector3d v = shapes[i].bound_center - origin;
        const double dist = v.norm();
        const double r = shapes[i].bound_radius + blur_margin_m;
        if (dist <= r) {
          list.push_back(static_cast<int>(i));
          continue;
        }
        const double angle =
            std::acos(std::clamp(axis.dot(v) / dist, -1.0, 1.0));
        if (angle - std::asin(r / dist) <= half) {
          list.push_back(static_cast<int>(i));
        }
      }
    }
  }
  return lists;
}

// Approximately N(0, 1) from one hash: sum of four 16-bit uniforms.
float HashGaussian(uint64_t h) {
  float s = 0.0f;
  for (int k = 0; k < 4; ++k) {
    s += static_cast<float>((h >> (16 * k)) & 0xffff) * (1.0f / 65535.0f);
  }
  return (s - 2.0f) * 1.7320508f;
}

// sRGB encoding of linear [0, 1] through a table (pow per pixel is slow).
class SrgbTable {
 public:
  SrgbTable() {
    for (int i = 0; i <= kSize; ++i) {
      const double l = static_cast<double>(i) / kSize;
      const double s =
          l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1.0 / 2.4) - 0.055;
      table_[i] = static_cast<uint8_t>(std::lround(255.0 * s));
    }
  }
  uint8_t operator()(float linear) const {
    const float x = std::clamp(linear, 0.0f, 1.0f) * kSize;
    return table_[static_cast<int>(x + 0.5f)];
  }

 private:
  static constexpr int kSize = 16384;
  std::array<uint8_t, kSize + 1> table_;
};

}  // namespace

void RenderOptions::Check() const {
  DCSLAM_CHECK(supersampling >= 1 && supersampling <= 4,
               "Render.supersampling must be in [1, 4], got " << supersampling);
  DCSLAM_CHECK(exposure > 0.0, "Render.exposure must be > 0");
  DCSLAM_CHECK(vignetting >= 0.0 && vignetting < 1.0,
               "Render.vignetting must be in [0, 1)");
  DCSLAM_CHECK(optical_blur_px >= 0.0 && optical_blur_px <= 10.0,
               "Render.optical_blur_px must be in [0, 10]");
  DCSLAM_CHECK(full_well_e > 0.0 && read_noise_e >= 0.0,
               "Render.full_well_e must be > 0 and read_noise_e >= 0");
  DCSLAM_CHECK(motion_blur_samples >= 1 && motion_blur_samples <= 32,
               "Render.motion_blur_samples must be in [1, 32]");
  DCSLAM_CHECK(exposure_time_s >= 0.0 && exposure_time_s <= 0.1,
               "Render.exposure_time_s must be in [0, 0.1]");
}

CameraRays::CameraRays(const Camera& camera)
    : width_(static_cast<int>(camera.width)),
      height_(static_cast<int>(camera.height)) {
  DCSLAM_CHECK(width_ > 0 && height_ > 0, "CameraRays: empty camera");
  dirs_.resize(3 * static_cast<size_t>(width_) * height_);
  angles_.resize(static_cast<size_t>(width_) * height_);
  // Rays at pixel centres (COLMAP: pixel (c, r) is centred at c+0.5, r+0.5);
  // undistortion is iterative, so rows are split over two threads.
  auto fill_rows = [&](int r_begin, int r_end) {
    for (int r = r_begin; r < r_end; ++r) {
      for (int c = 0; c < width_; ++c) {
        const Eigen::Vector2d n =
            camera.CamFromImg(Eigen::Vector2d(c + 0.5, r + 0.5));
        const Eigen::Vector3d d =
            Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
        float* out = &dirs_[3 * (static_cast<size_t>(r) * width_ + c)];
        out[0] = static_cast<float>(d.x());
        out[1] = static_cast<float>(d.y());
        out[2] = static_cast<float>(d.z());
      }
    }
  };
  std::thread helper(fill_rows, 0, height_ / 2);
  fill_rows(height_ / 2, height_);
  helper.join();
  // Angular size from neighbouring centres (one-sided at the borders).
  for (int r = 0; r < height_; ++r) {
    for (int c = 0; c < width_; ++c) {
      const int c0 = std::max(c - 1, 0), c1 = std::min(c + 1, width_ - 1);
      const int r0 = std::max(r - 1, 0), r1 = std::min(r + 1, height_ - 1);
      const double ax = (PixelRay(c1, r) - PixelRay(c0, r)).norm() / (c1 - c0);
      const double ay = (PixelRay(c, r1) - PixelRay(c, r0)).norm() / (r1 - r0);
      angles_[static_cast<size_t>(r) * width_ + c] =
          static_cast<float>(std::sqrt(ax * ay));
    }
  }
}

Eigen::Vector3d CameraRays::Ray(double x, double y) const {
  // Bilinear between pixel centres; exact enough for sub-pixel offsets.
  const double gx = std::clamp(x - 0.5, 0.0, width_ - 1.0001);
  const double gy = std::clamp(y - 0.5, 0.0, height_ - 1.0001);
  const int c = static_cast<int>(gx), r = static_cast<int>(gy);
  const double u = gx - c, v = gy - r;
  const int c1 = std::min(c + 1, width_ - 1), r1 = std::min(r + 1, height_ - 1);
  const Eigen::Vector3d d =
      (1 - v) * ((1 - u) * PixelRay(c, r) + u * PixelRay(c1, r)) +
      v * ((1 - u) * PixelRay(c, r1) + u * PixelRay(c1, r1));
  return d.normalized();
}

RenderedImage RenderImage(const Scene& scene, const CameraRays& rays,
                          const std::vector<Rigid3d>& cam_from_world,
                          const RenderOptions& options, double gain,
                          uint64_t noise_seed) {
  options.Check();
  DCSLAM_CHECK(!cam_from_world.empty(), "RenderImage: no pose");
  const int w = rays.width(), h = rays.height();
  const int n = options.supersampling;
  const size_t mid = cam_from_world.size() / 2;
  cv::Mat radiance(h, w, CV_32FC3, cv::Scalar(0, 0, 0));
  RenderedImage out;
  if (options.write_depth) out.depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(0));
  const double path = (cam_from_world.front().Inverse().translation -
                       cam_from_world.back().Inverse().translation)
                          .norm();
  const float weight = 1.0f / static_cast<float>(n * n * cam_from_world.size());
  for (size_t s = 0; s < cam_from_world.size(); ++s) {
    const Rigid3d world_from_cam = cam_from_world[s].Inverse();
    const Eigen::Matrix3d rot = world_from_cam.rotation.toRotationMatrix();
    const Eigen::Vector3d origin = world_from_cam.translation;
    const auto culled = CullShapes(scene, rays, cam_from_world[s], path);
    const int tiles_x = (w + kTile - 1) / kTile;
    for (int r = 0; r < h; ++r) {
      cv::Vec3f* row = radiance.ptr<cv::Vec3f>(r);
      for (int c = 0; c < w; ++c) {
        const auto& candidates =
            culled[static_cast<size_t>(r / kTile) * tiles_x + c / kTile];
        const double angle = rays.PixelAngle(c, r) / n;
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const Eigen::Vector3d d =
                n == 1 ? rays.PixelRay(c, r)
                       : rays.Ray(c + (sx + 0.5) / n, r + (sy + 0.5) / n);
            const TraceResult t =
                scene.Trace(origin, rot * d, angle, candidates);
            sum += t.radiance;
            if (s == mid && sx == 0 && sy == 0 && options.write_depth &&
                t.depth_t > 0.0) {
              out.depth.at<float>(r, c) = static_cast<float>(t.depth_t * d.z());
            }
          }
        }
        row[c] += cv::Vec3f(sum.x(), sum.y(), sum.z()) * weight;
      }
    }
  }
  // Lens: vignetting (cos^4-like fall-off) and PSF.
  const double cx = 0.5 * w, cy = 0.5 * h, r_max2 = cx * cx + cy * cy;
  const float scale =
      static_cast<float>(options.exposure * gain * scene.auto_exposure());
  for (int r = 0; r < h; ++r) {
    cv::Vec3f* row = radiance.ptr<cv::Vec3f>(r);
    for (int c = 0; c < w; ++c) {
      const double q =
          ((c + 0.5 - cx) * (c + 0.5 - cx) + (r + 0.5 - cy) * (r + 0.5 - cy)) /
          r_max2;
      row[c] *= scale * static_cast<float>(1.0 - options.vignetting * q * q);
    }
  }
  if (options.optical_blur_px > 0.0) {
    cv::GaussianBlur(radiance, radiance, cv::Size(0, 0),
                     options.optical_blur_px, 0, cv::BORDER_REFLECT);
  }
  // Sensor: shot and read noise on electrons, then sRGB tone and 8 bits.
  const float full = static_cast<float>(options.full_well_e);
  const float read = static_cast<float>(options.read_noise_e);
  auto sense = [&](float linear, uint64_t h) {
    const float e = std::max(linear, 0.0f) * full;
    const float sigma = std::sqrt(e + read * read);
    return (e + sigma * HashGaussian(h)) / full;
  };
  const SrgbTable to_srgb;
  out.image = cv::Mat(h, w, options.grayscale ? CV_8UC1 : CV_8UC3);
  for (int r = 0; r < h; ++r) {
    const cv::Vec3f* row = radiance.ptr<cv::Vec3f>(r);
    for (int c = 0; c < w; ++c) {
      const uint64_t ph =
          HashCombine(noise_seed, static_cast<uint64_t>(r) * w + c);
      const cv::Vec3f& v = row[c];  // R, G, B.
      if (options.grayscale) {
        const float y = 0.2126f * v[0] + 0.7152f * v[1] + 0.0722f * v[2];
        out.image.at<uint8_t>(r, c) = to_srgb(sense(y, ph));
      } else {
        cv::Vec3b& px = out.image.at<cv::Vec3b>(r, c);
        for (int k = 0; k < 3; ++k) {
          px[2 - k] = to_srgb(sense(v[k], MixBits(ph + k)));
        }
      }
    }
  }
  return out;
}

}  // namespace dcslam
