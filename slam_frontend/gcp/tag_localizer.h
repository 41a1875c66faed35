// 3D positions of AprilTags from their detections in posed images: each
// view's centre and corners are back-projected onto the surface mesh
// (camera pose + inverse camera model, as in the paper), then the views are
// averaged with outlier rejection. A least-squares ray intersection of the
// same views is computed alongside, as a mesh-independent cross-check.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "slam_frontend/gcp/apriltag_detector.h"
#include "slam_frontend/gcp/surface_mesh.h"

namespace dcslam {

struct TagLocalizerOptions {
  // A view is an outlier when its centre lies farther from the views'
  // median than max(outlier_mad_factor * 1.4826 * MAD, min_outlier_distance).
  double outlier_mad_factor = 3.0;
  double min_outlier_distance = 0.005;  // Model units (metres).
  // Tags with fewer inlier views are reported but not compared.
  int min_views = 2;
  // The reported position: "mesh", the mean of the views' mesh hits (the
  // paper's method), or "triangulation", the least-squares intersection of
  // the inlier views' rays (centre and each corner), which needs no
  // surface; tags that cannot be triangulated (one view, too little
  // parallax) fall back to the mesh. Views are always back-projected onto
  // the mesh to reject outliers. Triangulation is the default: on the
  // small marsh surveys, whose relief the mesh smooths, the Helmert RMS
  // against the true tag centres fell from 2.8 / 1.9 mm to 0.7 / 1.2 mm
  // and the tag sides from 0.159-0.170 m to 0.160 m (docs/gcp.md).
  std::string position_source = "triangulation";
  // Rays spanning less parallax than this do not triangulate.
  double min_triangulation_angle_deg = 2.0;
  // Detections with a corner closer than this to the image border are
  // skipped (a clipped tag's corners are unreliable).
  double min_border_distance_px = 3.0;
  void Check() const;
};

struct TagView {
  image_t image_id = kInvalidImageId;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> corners;
  bool corners_on_mesh = false;  // All four corners hit the mesh.
  // Camera centre and unit ray directions (world) of the centre and corners.
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 5> rays;
  double range = 0.0;  // Camera centre to tag centre.
  bool inlier = false;
};

struct TagEstimate {
  int tag_id = -1;
  int num_detections = 0;  // In images of the model.
  int num_skipped = 0;     // At the image border or missing the mesh.
  std::vector<TagView> views;
  int num_inliers = 0;
  bool usable = false;  // num_inliers >= min_views.
  // From options.position_source: "mesh" or "triangulation".
  std::string source;
  // The reported position (mesh or triangulation, see source).
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 4> corners;
  bool has_corners = false;
  // Inlier view centres around `center`: RMS and largest distance.
  double spread_rms = 0.0;
  double spread_max = 0.0;
  // Mean side of the averaged corner square (a local scale check).
  double side_length = 0.0;
  // Mean of the inlier views' mesh hits, and the least-squares
  // intersection of their centre rays (false with < 2 views or too little
  // parallax); their distance is a check on the mesh.
  Eigen::Vector3d mesh_center = Eigen::Vector3d::Zero();
  bool triangulated = false;
  Eigen::Vector3d triangulated_center = Eigen::Vector3d::Zero();
  double mesh_minus_triangulated = 0.0;

  Json ToJson() const;
};

// detections: image id -> that image's detections (COLMAP pixels). Tags are
// returned sorted by id; images missing from `model` are ignored.
std::vector<TagEstimate> LocalizeTags(
    const Reconstruction& model,
    const std::map<image_t, std::vector<AprilTagDetection>>& detections,
    const SurfaceMesh& mesh, const TagLocalizerOptions& options);

// The point closest (least squares) to the rays origin_k + t d_k; false if
// fewer than 2 rays or they are nearly parallel (smallest eigenvalue of the
// normal matrix below min_eigenvalue).
bool IntersectRays(const std::vector<Eigen::Vector3d>& origins,
                   const std::vector<Eigen::Vector3d>& directions,
                   double min_eigenvalue, Eigen::Vector3d* point);

}  // namespace dcslam
