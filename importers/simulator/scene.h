// A simulated survey site: terrain, ground texture, AprilTag markers,
// objects and sky, traced ray by ray. Radiance is linear RGB before
// exposure; the renderer turns it into sensor images.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "importers/ground_texture/ground_texture.h"
#include "importers/simulator/objects.h"
#include "importers/simulator/terrain.h"

namespace dcslam {

struct TagOptions {
  // 9 = the paper's layout (4 patch corners, 4 of a nested square at half
  // size, 1 centre); 5 = corners and centre; 1 = centre; 0 = none.
  int num_tags = 9;
  // Side of the black border square, libapriltag's size convention.
  double tag_size_m = 0.16;
  std::string family = "tag36h11";
  int first_id = 0;
  // Survey noise added to the true centres in gcp.csv (total station).
  double gcp_sigma_m = 0.003;

  void Check() const;
};

struct LightingOptions {
  double sun_elevation_deg = 50.0;
  double sun_azimuth_deg = 35.0;
  double sun_irradiance = 1.0;
  double sky_irradiance = 0.35;
  double haze_distance_m = 250.0;

  void Check() const;
};

struct SceneOptions {
  std::string scene = "lawn";  // lawn | marsh | random
  double patch_size_x_m = 6.0;
  double patch_size_y_m = 6.0;
  TerrainOptions terrain;
  GroundTextureOptions ground;
  ObjectOptions objects;
  TagOptions tags;
  LightingOptions lighting;

  void Check() const;
};

// Scene-dependent defaults (relief, texture) for `scene`, keeping the rest.
void ApplySceneDefaults(const std::string& scene, SceneOptions* options);

struct TagPlacement {
  int id = 0;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double yaw_rad = 0.0;
  // World positions of the detection corners 0..3 (libapriltag's order).
  std::array<Eigen::Vector3d, 4> corners;
};

struct TraceResult {
  Eigen::Vector3f radiance = Eigen::Vector3f::Zero();
  double depth_t = -1.0;  // Ray parameter of the hit; < 0 for sky.
};

class Scene {
 public:
  static std::unique_ptr<Scene> Create(
      const SceneOptions& options, uint64_t seed,
      const std::function<void(double)>& progress = {});

  // `candidates` lists the shapes that may intersect this ray (culled per
  // image tile); `pixel_angle` is the pixel's angular size (radians).
  TraceResult Trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                    double pixel_angle, const std::vector<int>& candidates,
                    bool with_tags = true) const;

  // Radiance of the patch's ground seen from above (mean over the patch at
  // 1 cm footprint): what an auto-exposed camera maps to mid-grey.
  double MeanGroundRadiance() const;
  // Scale that maps MeanGroundRadiance() to 18% grey, unless white tag
  // paper would then clip (cached).
  double auto_exposure() const { return auto_exposure_; }

  const SceneOptions& options() const { return options_; }
  const Terrain& terrain() const { return *terrain_; }
  const GroundTexture& ground() const { return *ground_; }
  const std::vector<Shape>& shapes() const { return shapes_; }
  const std::vector<TagPlacement>& tags() const { return tags_; }

 private:
  Scene() = default;
  Eigen::Vector3f SkyRadiance(const Eigen::Vector3d& dir) const;
  Eigen::Vector3f GroundAlbedo(const Eigen::Vector3d& point,
                               const Eigen::Vector3d& dir,
                               const Eigen::Vector3d& normal, double footprint,
                               bool with_tags) const;
  // Fraction of the pixel footprint on a tag print and its mean albedo.
  bool TagAlbedo(const Eigen::Vector3d& point, double footprint,
                 float* coverage, float* mean) const;

  SceneOptions options_;
  uint64_t seed_ = 0;
  std::unique_ptr<Terrain> terrain_;
  std::unique_ptr<GroundTexture> ground_;
  std::vector<Shape> shapes_;
  std::vector<TagPlacement> tags_;
  std::vector<cv::Mat> tag_bitmaps_;  // CV_8UC1 per tag.
  int tag_total_width_ = 10;
  double tag_cell_m_ = 0.02;
  Eigen::Vector3d sun_dir_ = Eigen::Vector3d::UnitZ();
  double auto_exposure_ = 1.0;
};

}  // namespace dcslam
