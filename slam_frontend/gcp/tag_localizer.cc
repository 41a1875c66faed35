#include "slam_frontend/gcp/tag_localizer.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/math.h"

namespace dcslam {
namespace {

bool NearBorder(const AprilTagDetection& d, const Camera& camera,
                double margin) {
  for (const Eigen::Vector2d& c : d.corners) {
    if (c.x() < margin || c.y() < margin ||
        c.x() > static_cast<double>(camera.width) - margin ||
        c.y() > static_cast<double>(camera.height) - margin) {
      return true;
    }
  }
  return false;
}

// World ray through pixel xy (COLMAP convention) of `image`.
Eigen::Vector3d RayDirection(const Image& image, const Camera& camera,
                             const Eigen::Vector2d& xy) {
  const Eigen::Vector2d n = camera.CamFromImg(xy);
  return (image.cam_from_world.rotation.inverse() *
          Eigen::Vector3d(n.x(), n.y(), 1.0))
      .normalized();
}

// One view's back-projection; false if the centre ray misses the mesh.
bool BackProject(const Image& image, const Camera& camera,
                 const AprilTagDetection& d, const SurfaceMesh& mesh,
                 TagView* view) {
  const Eigen::Vector3d origin = image.ProjectionCenter();
  view->origin = origin;
  view->rays[0] = RayDirection(image, camera, d.center);
  for (int k = 0; k < 4; ++k) {
    view->rays[k + 1] = RayDirection(image, camera, d.corners[k]);
  }
  const auto center = mesh.IntersectRay(origin, view->rays[0]);
  if (!center) return false;
  view->image_id = image.image_id;
  view->center = *center;
  view->range = (*center - origin).norm();
  view->corners_on_mesh = true;
  for (int k = 0; k < 4; ++k) {
    const auto corner = mesh.IntersectRay(origin, view->rays[k + 1]);
    view->corners_on_mesh = view->corners_on_mesh && corner.has_value();
    if (corner) view->corners[k] = *corner;
  }
  return true;
}

// Marks inliers around the coordinate-wise median; returns their count.
int MarkInliers(const TagLocalizerOptions& options,
                std::vector<TagView>* views) {
  Eigen::Vector3d median;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c;
    for (const TagView& v : *views) c.push_back(v.center[a]);
    median[a] = Median(c);
  }
  std::vector<double> dist;
  for (const TagView& v : *views) dist.push_back((v.center - median).norm());
  const double bound =
      std::max(options.outlier_mad_factor * 1.4826 * Median(dist),
               options.min_outlier_distance);
  int n = 0;
  for (size_t k = 0; k < views->size(); ++k) {
    (*views)[k].inlier = dist[k] <= bound;
    n += (*views)[k].inlier;
  }
  return n;
}

// Mean of the inlier views' mesh hits (centre; corners of the views whose
// four corners all hit) and their spread.
void AverageMeshHits(TagEstimate* tag) {
  int num_corner_views = 0;
  std::array<Eigen::Vector3d, 4> corner_sum;
  corner_sum.fill(Eigen::Vector3d::Zero());
  for (const TagView& v : tag->views) {
    if (!v.inlier) continue;
    tag->mesh_center += v.center / tag->num_inliers;
    if (v.corners_on_mesh) {
      for (int k = 0; k < 4; ++k) corner_sum[k] += v.corners[k];
      ++num_corner_views;
    }
  }
  double sum_sq = 0.0;
  for (const TagView& v : tag->views) {
    if (!v.inlier) continue;
    const double d = (v.center - tag->mesh_center).norm();
    sum_sq += d * d;
    tag->spread_max = std::max(tag->spread_max, d);
  }
  tag->spread_rms = std::sqrt(sum_sq / tag->num_inliers);
  tag->has_corners = num_corner_views > 0;
  for (int k = 0; k < 4 && tag->has_corners; ++k) {
    tag->corners[k] = corner_sum[k] / num_corner_views;
  }
}

// Least-squares intersection of the inlier views' ray `k` (0: centre,
// 1-4: corners).
bool TriangulateRay(const TagEstimate& tag, int k, double min_eigenvalue,
                    Eigen::Vector3d* point) {
  std::vector<Eigen::Vector3d> origins, directions;
  for (const TagView& v : tag.views) {
    if (!v.inlier) continue;
    origins.push_back(v.origin);
    directions.push_back(v.rays[k]);
  }
  return IntersectRays(origins, directions, min_eigenvalue, point);
}

void Summarize(const TagLocalizerOptions& options, TagEstimate* tag) {
  tag->num_inliers = MarkInliers(options, &tag->views);
  tag->usable = tag->num_inliers >= options.min_views;
  AverageMeshHits(tag);
  // Two rays at angle a give a smallest eigenvalue of sin^2(a / 2).
  const double half = 0.5 * options.min_triangulation_angle_deg * M_PI / 180;
  const double min_eigenvalue = std::sin(half) * std::sin(half);
  tag->triangulated =
      TriangulateRay(*tag, 0, min_eigenvalue, &tag->triangulated_center);
  tag->source = "mesh";
  tag->center = tag->mesh_center;
  if (tag->triangulated) {
    tag->mesh_minus_triangulated =
        (tag->mesh_center - tag->triangulated_center).norm();
    if (options.position_source == "triangulation") {
      tag->source = "triangulation";
      tag->center = tag->triangulated_center;
      std::array<Eigen::Vector3d, 4> corners;
      bool all = true;
      for (int k = 0; k < 4; ++k) {
        all = all && TriangulateRay(*tag, k + 1, min_eigenvalue, &corners[k]);
      }
      if (all) {
        tag->corners = corners;
        tag->has_corners = true;
      }
    }
  }
  for (int k = 0; k < 4 && tag->has_corners; ++k) {
    tag->side_length +=
        0.25 * (tag->corners[(k + 1) % 4] - tag->corners[k]).norm();
  }
}

}  // namespace

void TagLocalizerOptions::Check() const {
  // >= 1 keeps at least half of the views (the bound is then >= the median
  // distance), so a tag always has inliers.
  DCSLAM_CHECK(outlier_mad_factor >= 1.0,
               "GcpEvaluator.outlier_mad_factor must be >= 1");
  DCSLAM_CHECK(min_outlier_distance >= 0.0,
               "GcpEvaluator.min_outlier_distance must be >= 0");
  DCSLAM_CHECK(min_views >= 1, "GcpEvaluator.min_views must be >= 1");
  DCSLAM_CHECK(position_source == "mesh" || position_source == "triangulation",
               "GcpEvaluator.position_source must be mesh or triangulation, "
               "not '"
                   << position_source << "'");
  DCSLAM_CHECK(min_triangulation_angle_deg > 0.0,
               "GcpEvaluator.min_triangulation_angle_deg must be > 0");
  DCSLAM_CHECK(min_border_distance_px >= 0.0,
               "GcpEvaluator.min_border_distance_px must be >= 0");
}

bool IntersectRays(const std::vector<Eigen::Vector3d>& origins,
                   const std::vector<Eigen::Vector3d>& directions,
                   double min_eigenvalue, Eigen::Vector3d* point) {
  if (origins.size() < 2 || origins.size() != directions.size()) return false;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < origins.size(); ++k) {
    const Eigen::Vector3d d = directions[k].normalized();
    const Eigen::Matrix3d p = Eigen::Matrix3d::Identity() - d * d.transpose();
    a += p;
    b += p * origins[k];
  }
  a /= static_cast<double>(origins.size());
  b /= static_cast<double>(origins.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(a);
  if (eig.eigenvalues()[0] < min_eigenvalue) return false;
  *point = a.ldlt().solve(b);
  return true;
}

std::vector<TagEstimate> LocalizeTags(
    const Reconstruction& model,
    const std::map<image_t, std::vector<AprilTagDetection>>& detections,
    const SurfaceMesh& mesh, const TagLocalizerOptions& options) {
  options.Check();
  std::map<int, TagEstimate> tags;
  for (const auto& [image_id, image_detections] : detections) {
    const auto image = model.images.find(image_id);
    if (image == model.images.end()) continue;
    const Camera& camera = model.cameras.at(image->second.camera_id);
    for (const AprilTagDetection& d : image_detections) {
      TagEstimate& tag = tags[d.id];
      tag.tag_id = d.id;
      ++tag.num_detections;
      TagView view;
      if (NearBorder(d, camera, options.min_border_distance_px) ||
          !BackProject(image->second, camera, d, mesh, &view)) {
        ++tag.num_skipped;
        continue;
      }
      tag.views.push_back(view);
    }
  }
  std::vector<TagEstimate> result;
  for (auto& [id, tag] : tags) {
    if (!tag.views.empty()) Summarize(options, &tag);
    result.push_back(std::move(tag));
  }
  return result;
}

Json TagEstimate::ToJson() const {
  Json j = Json::Object();
  j["tag_id"] = tag_id;
  j["num_detections"] = num_detections;
  j["num_skipped"] = num_skipped;
  j["num_views"] = static_cast<int64_t>(views.size());
  j["num_inliers"] = num_inliers;
  j["usable"] = usable;
  if (views.empty()) return j;
  j["center"] = Vector3Json(center);
  j["source"] = source;
  j["mesh_center"] = Vector3Json(mesh_center);
  j["spread_rms_m"] = spread_rms;
  j["spread_max_m"] = spread_max;
  if (has_corners) j["side_length_m"] = side_length;
  if (triangulated) {
    j["triangulated_center"] = Vector3Json(triangulated_center);
    j["mesh_minus_triangulated_m"] = mesh_minus_triangulated;
  }
  return j;
}

}  // namespace dcslam
