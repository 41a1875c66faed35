#include "importers/simulator/scene.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "colmap_ext/util/check.h"
#include "importers/simulator/procedural.h"
#include "slam_frontend/gcp/apriltag_detector.h"

namespace dcslam {
namespace {

constexpr float kPaperWhite = 0.80f;
constexpr float kInkBlack = 0.04f;

double DegToRad(double deg) { return deg * M_PI / 180.0; }

// The paper's layout: corners of the patch, of a nested square at half
// size, and the centre.
std::vector<Eigen::Vector2d> TagLayout(int num_tags, double half_x,
                                       double half_y) {
  std::vector<Eigen::Vector2d> corners = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  std::vector<Eigen::Vector2d> layout;
  if (num_tags == 9 || num_tags == 5) {
    for (const auto& c : corners)
      layout.emplace_back(c.x() * half_x, c.y() * half_y);
  }
  if (num_tags == 9) {
    for (const auto& c : corners) {
      layout.emplace_back(0.5 * c.x() * half_x, 0.5 * c.y() * half_y);
    }
  }
  if (num_tags >= 1) layout.emplace_back(0.0, 0.0);
  return layout;
}

// Integral of a unit box [a, b] over cells [k, k+1): weight for cell k.
double Overlap(double a, double b, int k) {
  return std::max(0.0,
                  std::min(b, k + 1.0) - std::max(a, static_cast<double>(k)));
}

}  // namespace

void TagOptions::Check() const {
  DCSLAM_CHECK(num_tags == 0 || num_tags == 1 || num_tags == 5 || num_tags == 9,
               "Tags.num_tags must be 0, 1, 5 or 9, got " << num_tags);
  DCSLAM_CHECK(tag_size_m >= 0.02 && tag_size_m <= 1.0,
               "Tags.tag_size_m must be in [0.02, 1], got " << tag_size_m);
  DCSLAM_CHECK(first_id >= 0, "Tags.first_id must be >= 0");
  DCSLAM_CHECK(gcp_sigma_m >= 0.0 && gcp_sigma_m < 1.0,
               "Tags.gcp_sigma_m must be in [0, 1), got " << gcp_sigma_m);
}

void LightingOptions::Check() const {
  DCSLAM_CHECK(sun_elevation_deg > 5.0 && sun_elevation_deg <= 90.0,
               "Lighting.sun_elevation_deg must be in (5, 90], got "
                   << sun_elevation_deg);
  DCSLAM_CHECK(sun_irradiance >= 0.0 && sky_irradiance >= 0.0 &&
                   sun_irradiance + sky_irradiance > 0.0,
               "Lighting irradiances must be >= 0 and not both 0");
  DCSLAM_CHECK(haze_distance_m > 1.0, "Lighting.haze_distance_m must be > 1");
}

void SceneOptions::Check() const {
  DCSLAM_CHECK(
      scene == "lawn" || scene == "marsh" || scene == "random",
      "Scene.scene must be lawn, marsh or random, got '" << scene << "'");
  DCSLAM_CHECK(patch_size_x_m >= 0.5 && patch_size_x_m <= 50.0 &&
                   patch_size_y_m >= 0.5 && patch_size_y_m <= 50.0,
               "Scene.patch_size_x_m/patch_size_y_m must be in [0.5, 50]");
  terrain.Check();
  ground.Check();
  objects.Check();
  tags.Check();
  lighting.Check();
  DCSLAM_CHECK(
      tags.num_tags == 0 || tags.tag_size_m * 3.0 <
                                0.5 * std::min(patch_size_x_m, patch_size_y_m),
      "Tags.tag_size_m " << tags.tag_size_m << " is too large for the patch");
}

void ApplySceneDefaults(const std::string& scene, SceneOptions* options) {
  options->scene = scene;
  options->ground = GroundTextureOptions::ForScene(GroundSceneFromName(scene));
  TerrainOptions& t = options->terrain;
  if (scene == "lawn") {
    t.relief_m = 0.03;
    t.relief_wavelength_m = 3.0;
    t.bump_m = 0.008;
    t.bump_wavelength_m = 0.35;
  } else if (scene == "marsh") {
    t.relief_m = 0.08;
    t.relief_wavelength_m = 2.5;
    t.bump_m = 0.05;
    t.bump_wavelength_m = 0.7;
  } else {
    t.relief_m = 0.05;
    t.relief_wavelength_m = 2.0;
    t.bump_m = 0.01;
    t.bump_wavelength_m = 0.5;
  }
}

std::unique_ptr<Scene> Scene::Create(
    const SceneOptions& options, uint64_t seed,
    const std::function<void(double)>& progress) {
  options.Check();
  std::unique_ptr<Scene> scene(new Scene());
  scene->options_ = options;
  scene->seed_ = seed;
  const double half_x = 0.5 * options.patch_size_x_m;
  const double half_y = 0.5 * options.patch_size_y_m;

  // Tags first: the terrain is flattened under them.
  const TagOptions& to = options.tags;
  const AprilTagFamilyInfo family = GetFamilyInfo(to.family);
  scene->tag_total_width_ = family.total_width;
  scene->tag_cell_m_ = to.tag_size_m / family.width_at_border;
  const auto bitmap_corners = AprilTagCornersInBitmap(to.family);
  std::mt19937_64 rng(HashCombine(seed, 0x7a95));
  std::uniform_real_distribution<double> yaw(-M_PI, M_PI);
  std::vector<FlatSpot> spots;
  const double printed_half = 0.5 * family.total_width * scene->tag_cell_m_;
  for (const Eigen::Vector2d& xy : TagLayout(to.num_tags, half_x, half_y)) {
    TagPlacement tag;
    tag.id = to.first_id + static_cast<int>(scene->tags_.size());
    DCSLAM_CHECK(
        tag.id < family.num_codes,
        "Tags.first_id + num_tags exceeds the " << to.family << " family size");
    tag.yaw_rad = yaw(rng);
    tag.center = Eigen::Vector3d(xy.x(), xy.y(), 0.0);
    scene->tags_.push_back(tag);
    scene->tag_bitmaps_.push_back(AprilTagBitmap(to.family, tag.id));
    spots.push_back({xy, std::sqrt(2.0) * printed_half + 0.01, 0.08});
  }
  scene->terrain_ = std::make_unique<Terrain>(options.terrain, seed, spots);
  if (progress) progress(0.1);
  for (TagPlacement& tag : scene->tags_) {
    tag.center.z() = scene->terrain_->Height(tag.center.x(), tag.center.y());
    const double c = std::cos(tag.yaw_rad), s = std::sin(tag.yaw_rad);
    const double w2 = 0.5 * family.total_width;
    for (int k = 0; k < 4; ++k) {
      // Bitmap columns run along the tag's x, rows along its -y, so the
      // print reads unmirrored from above.
      const double u = (bitmap_corners[k].x() - w2) * scene->tag_cell_m_;
      const double v = -(bitmap_corners[k].y() - w2) * scene->tag_cell_m_;
      tag.corners[k] =
          tag.center + Eigen::Vector3d(c * u - s * v, s * u + c * v, 0.0);
    }
  }

  GroundTextureOptions ground = options.ground;
  ground.seed = HashCombine(seed, 0x6a0d);
  scene->ground_ = std::make_unique<GroundTexture>(
      GroundTexture::Create(ground, [&](double f) {
        if (progress) progress(0.1 + 0.85 * f);
      }));
  scene->shapes_ =
      PlaceObjects(options.objects, seed, half_x, half_y, *scene->terrain_);
  const LightingOptions& light = options.lighting;
  const double el = DegToRad(light.sun_elevation_deg);
  const double az = DegToRad(light.sun_azimuth_deg);
  scene->sun_dir_ = Eigen::Vector3d(std::cos(el) * std::cos(az),
                                    std::cos(el) * std::sin(az), std::sin(el));
  // Metering: the ground to mid-grey, but highlights protected so white
  // tag paper never clips (clipping would shrink the tags' black squares).
  const double paper = kPaperWhite * (light.sun_irradiance * std::sin(el) +
                                      light.sky_irradiance);
  scene->auto_exposure_ =
      std::min(0.18 / std::max(scene->MeanGroundRadiance(), 1e-3),
               scene->tags_.empty() ? 1e9 : 0.92 / paper);
  if (progress) progress(1.0);
  return scene;
}

bool Scene::TagAlbedo(const Eigen::Vector3d& p, double footprint,
                      float* coverage, float* mean) const {
  const double w = tag_total_width_;
  const double f = std::max(footprint / tag_cell_m_, 1e-3);
  for (size_t k = 0; k < tags_.size(); ++k) {
    const TagPlacement& tag = tags_[k];
    const double dx = p.x() - tag.center.x(), dy = p.y() - tag.center.y();
    const double reach = 0.75 * w * tag_cell_m_ + footprint;
    if (std::abs(dx) > reach || std::abs(dy) > reach) continue;
    const double c = std::cos(tag.yaw_rad), s = std::sin(tag.yaw_rad);
    const double col = (c * dx + s * dy) / tag_cell_m_ + 0.5 * w;
    const double row = -(-s * dx + c * dy) / tag_cell_m_ + 0.5 * w;
    const double a0 = col - 0.5 * f, a1 = col + 0.5 * f;
    const double b0 = row - 0.5 * f, b1 = row + 0.5 * f;
    if (a1 <= 0.0 || b1 <= 0.0 || a0 >= w || b0 >= w) continue;
    // Exact box filter over the cells: sharp, alias-free tag edges.
    const cv::Mat& bitmap = tag_bitmaps_[k];
    const int i0 = std::max(0, static_cast<int>(std::floor(a0)));
    const int i1 = std::min(tag_total_width_ - 1, static_cast<int>(a1));
    const int j0 = std::max(0, static_cast<int>(std::floor(b0)));
    const int j1 = std::min(tag_total_width_ - 1, static_cast<int>(b1));
    double sum = 0.0, covered = 0.0;
    for (int j = j0; j <= j1; ++j) {
      const double wy = Overlap(b0, b1, j);
      for (int i = i0; i <= i1; ++i) {
        const double wxy = wy * Overlap(a0, a1, i);
        sum += wxy * (bitmap.at<uint8_t>(j, i) > 127 ? kPaperWhite : kInkBlack);
        covered += wxy;
      }
    }
    if (covered <= 0.0) continue;
    *coverage = static_cast<float>(covered / (f * f));
    *mean = static_cast<float>(sum / covered);
    return true;
  }
  return false;
}

Eigen::Vector3f Scene::GroundAlbedo(const Eigen::Vector3d& p,
                                    const Eigen::Vector3d& dir,
                                    const Eigen::Vector3d& normal,
                                    double footprint, bool with_tags) const {
  // The footprint stretches along the ray's horizontal direction at
  // grazing incidence; the texture filters anisotropically along it.
  const double cos_incidence = std::max(std::abs(dir.dot(normal)), 0.08);
  Eigen::Vector2d major(dir.x(), dir.y());
  const double major_norm = major.norm();
  major = major_norm > 1e-9 ? Eigen::Vector2d(major / major_norm)
                            : Eigen::Vector2d::UnitX();
  Eigen::Vector3f albedo = ground_->Albedo(p.x(), p.y(), footprint, major,
                                           footprint / cos_incidence);
  float coverage = 0.0f, mean = 0.0f;
  if (with_tags && !tags_.empty() &&
      TagAlbedo(p, footprint / std::sqrt(cos_incidence), &coverage, &mean)) {
    albedo =
        (1.0f - coverage) * albedo + Eigen::Vector3f::Constant(coverage * mean);
  }
  return albedo;
}

double Scene::MeanGroundRadiance() const {
  const LightingOptions& light = options_.lighting;
  double sum = 0.0;
  int n = 0;
  for (double fy = -0.5; fy <= 0.5; fy += 0.05) {
    for (double fx = -0.5; fx <= 0.5; fx += 0.05) {
      const double x = fx * options_.patch_size_x_m;
      const double y = fy * options_.patch_size_y_m;
      const Eigen::Vector3d n_up = terrain_->Normal(x, y);
      const Eigen::Vector3f a = ground_->Albedo(x, y, 0.01);
      const double irradiance =
          light.sun_irradiance * std::max(n_up.dot(sun_dir_), 0.0) +
          light.sky_irradiance * (0.5 + 0.5 * n_up.z());
      sum += (0.2126 * a.x() + 0.7152 * a.y() + 0.0722 * a.z()) * irradiance;
      ++n;
    }
  }
  return sum / n;
}

Eigen::Vector3f Scene::SkyRadiance(const Eigen::Vector3d& dir) const {
  const double up = std::max(dir.z(), 0.0);
  const Eigen::Vector3f horizon(0.80f, 0.84f, 0.90f);
  const Eigen::Vector3f zenith(0.30f, 0.45f, 0.80f);
  const float k = static_cast<float>(std::sqrt(up));
  Eigen::Vector3f sky = (1.0f - k) * horizon + k * zenith;
  // Clouds on a plane 1 km up: low-contrast structure, faded at the horizon.
  if (up > 0.02) {
    const double x = dir.x() / dir.z() * 1000.0, y = dir.y() / dir.z() * 1000.0;
    const double n = FilteredFbm3(seed_ + 91, x, y, 0.0, 900.0, 4, 1.0);
    const float cover = static_cast<float>(
        std::clamp((n + 0.1) * 2.5, 0.0, 1.0) * std::min(1.0, up * 8.0));
    sky = (1.0f - cover) * sky + cover * Eigen::Vector3f(0.92f, 0.92f, 0.94f);
  }
  const double sun = std::max(dir.dot(sun_dir_), 0.0);
  sky += Eigen::Vector3f(1.0f, 0.95f, 0.85f) *
         static_cast<float>(0.5 * std::pow(sun, 48.0));
  return 1.25f * sky;
}

TraceResult Scene::Trace(const Eigen::Vector3d& origin,
                         const Eigen::Vector3d& dir, double pixel_angle,
                         const std::vector<int>& candidates,
                         bool with_tags) const {
  const LightingOptions& light = options_.lighting;
  ShapeHit shape_hit;
  shape_hit.t = 1e30;
  int hit_shape = -1;
  for (const int index : candidates) {
    if (IntersectShape(shapes_[index], origin, dir, &shape_hit)) {
      hit_shape = index;
    }
  }
  TraceResult result;
  double t_ground = 0.0;
  const bool ground_hit =
      terrain_->Intersect(origin, dir, std::min(shape_hit.t, 1e6), &t_ground);
  Eigen::Vector3f albedo, color;
  if (ground_hit) {
    result.depth_t = t_ground;
    const Eigen::Vector3d p = origin + t_ground * dir;
    const Eigen::Vector3d n = terrain_->Normal(p.x(), p.y());
    albedo = GroundAlbedo(p, dir, n, t_ground * pixel_angle, with_tags);
    const double irradiance =
        light.sun_irradiance * std::max(n.dot(sun_dir_), 0.0) +
        light.sky_irradiance * (0.5 + 0.5 * n.z());
    color = albedo * static_cast<float>(irradiance);
  } else if (hit_shape >= 0) {
    result.depth_t = shape_hit.t;
    const Shape& shape = shapes_[hit_shape];
    const Eigen::Vector3d p = origin + shape_hit.t * dir;
    albedo = ShapeAlbedo(shape, p, shape_hit.t * pixel_angle);
    // Foliage scatters light around the terminator (wrap lighting).
    const double wrap = shape.surface == SurfaceKind::kFoliage ? 0.5 : 0.0;
    const double irradiance =
        light.sun_irradiance *
            std::max((shape_hit.normal.dot(sun_dir_) + wrap) / (1.0 + wrap),
                     0.0) +
        light.sky_irradiance * (0.5 + 0.5 * shape_hit.normal.z());
    color = albedo * static_cast<float>(irradiance);
  } else {
    result.radiance = SkyRadiance(dir);
    return result;
  }
  // Aerial perspective towards the horizon colour.
  const float haze = static_cast<float>(
      1.0 - std::exp(-result.depth_t / light.haze_distance_m));
  result.radiance = (1.0f - haze) * color +
                    haze * Eigen::Vector3f(0.80f, 0.84f, 0.90f) * 1.1f;
  return result;
}

}  // namespace dcslam
