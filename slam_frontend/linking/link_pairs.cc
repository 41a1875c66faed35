#include "slam_frontend/linking/link_pairs.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/solvers/two_view.h"
#include "slam_frontend/solvers/two_view_models.h"
#include "slam_frontend/solvers/two_view_rows.h"

namespace dcslam {
namespace {

constexpr int kRefineIterations = 30;

TwoViewCamera PinholeOf(const Camera& camera) {
  return {camera.FocalLengthX(), camera.FocalLengthY(),
          camera.PrincipalPointX(), camera.PrincipalPointY()};
}

Eigen::Matrix3d KOf(const TwoViewCamera& c) {
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return K;
}

// The keypoint through the camera model into its ideal pinhole image.
Eigen::Vector2d UndistortedPixel(const Camera& camera,
                                 const TwoViewCamera& pinhole,
                                 const Eigen::Vector2d& xy) {
  const Eigen::Vector2d n = camera.CamFromImg(xy);
  return {pinhole.fx * n.x() + pinhole.cx, pinhole.fy * n.y() + pinhole.cy};
}

std::vector<int> WithinSampson(const RelativeGeometry& geometry,
                               const std::vector<Eigen::Vector2d>& points1,
                               const std::vector<Eigen::Vector2d>& points2,
                               double max_error_px) {
  std::vector<int> indices;
  for (size_t i = 0; i < points1.size(); ++i) {
    if (SampsonErrorSquared(geometry.F, points1[i], points2[i]) <
        max_error_px * max_error_px) {
      indices.push_back(static_cast<int>(i));
    }
  }
  return indices;
}

double MedianSampsonPx(const RelativeGeometry& geometry,
                       const std::vector<Eigen::Vector2d>& points1,
                       const std::vector<Eigen::Vector2d>& points2) {
  std::vector<double> errors;
  for (size_t i = 0; i < points1.size(); ++i) {
    errors.push_back(SampsonErrorSquared(geometry.F, points1[i], points2[i]));
  }
  if (errors.empty()) return 0;
  std::nth_element(errors.begin(), errors.begin() + errors.size() / 2,
                   errors.end());
  return std::sqrt(errors[errors.size() / 2]);
}

// Sampson refinements of cam2_from_cam1 on the matches within shrinking
// gates: first wide enough for the groups' offset (three times the median
// error of the initial pose), then twice and once the final bound.
RelativeGeometry RefinedGeometry(const TwoViewCamera& c1,
                                 const TwoViewCamera& c2,
                                 const std::vector<Eigen::Vector2d>& points1,
                                 const std::vector<Eigen::Vector2d>& points2,
                                 const RelativeGeometry& initial,
                                 const LinkPairOptions& options) {
  RelativeGeometry current = initial;
  const double bound = options.max_epipolar_error_px;
  const double gates[] = {
      std::max(options.refine_gate_px,
               3.0 * MedianSampsonPx(initial, points1, points2)),
      2.0 * bound, bound};
  for (const double gate : gates) {
    const std::vector<int> indices =
        WithinSampson(current, points1, points2, gate);
    if (static_cast<int>(indices.size()) < options.min_pair_inliers) break;
    const Rigid3d refined =
        RefineRelativePose(KOf(c1), KOf(c2), points1, points2, indices,
                           current.cam2_from_cam1, kRefineIterations);
    if (!refined.translation.allFinite() ||
        !refined.rotation.coeffs().allFinite()) {
      break;
    }
    current =
        GeometryFromPoses(c1, c2, Rigid3d(), refined, points1, points2, bound);
  }
  return current;
}

std::set<image_t> DocumentationImages(const Database& database) {
  std::set<sensor_t> sensors;
  for (const DatabaseSensor& sensor : database.ReadAllSensors()) {
    if (sensor.role == kRoleDocumentation) sensors.insert(sensor.sensor_id);
  }
  DCSLAM_CHECK(!sensors.empty(), database.path()
                                     << ": no documentation sensor in "
                                        "dcslam_sensors; cannot tell which "
                                        "images the linker may pair");
  std::set<image_t> ids;
  for (const DatabaseImageTime& time : database.ReadAllImageTimes()) {
    if (sensors.count(time.sensor_id)) ids.insert(time.image_id);
  }
  return ids;
}

// Feature pairs (smaller image id first) of every cross-group image pair,
// one-to-one.
std::map<std::pair<image_t, image_t>, LinkFeaturePairs> SharedPairs(
    const Reconstruction& model,
    const std::map<image_t, int64_t>& group_of_image) {
  std::map<std::pair<image_t, image_t>, LinkFeaturePairs> shared;
  for (const auto& [id, point] : model.points3D) {
    for (size_t a = 0; a < point.track.size(); ++a) {
      for (size_t b = a + 1; b < point.track.size(); ++b) {
        TrackElement e1 = point.track[a], e2 = point.track[b];
        if (e1.image_id == e2.image_id ||
            group_of_image.at(e1.image_id) == group_of_image.at(e2.image_id)) {
          continue;
        }
        if (e1.image_id > e2.image_id) std::swap(e1, e2);
        shared[{e1.image_id, e2.image_id}].push_back(
            {e1.point2D_idx, e2.point2D_idx});
      }
    }
  }
  for (auto& [key, matches] : shared) {
    std::sort(matches.begin(), matches.end());
    std::set<point2D_t> used1, used2;
    LinkFeaturePairs unique;
    for (const auto& m : matches) {
      if (used1.insert(m.first).second && used2.insert(m.second).second) {
        unique.push_back(m);
      }
    }
    matches = std::move(unique);
  }
  return shared;
}

void CheckPairImage(const Database& database, const Image& image,
                    const std::set<image_t>& documentation) {
  DCSLAM_CHECK(database.ExistsImage(image.image_id),
               database.path() << ": model image " << image.image_id << " ("
                               << image.name << ") is not in the database");
  const std::string name = database.ReadImage(image.image_id).name;
  DCSLAM_CHECK(name == image.name,
               database.path() << ": image " << image.image_id << " is '"
                               << name << "' in the database but '"
                               << image.name << "' in the model");
  DCSLAM_CHECK(documentation.count(image.image_id),
               database.path()
                   << ": image " << image.image_id << " (" << image.name
                   << ") is not a documentation image");
  const Eigen::Index rows = database.ReadKeypoints(image.image_id).rows();
  DCSLAM_CHECK(static_cast<size_t>(rows) == image.points2D.size(),
               database.path()
                   << ": image " << image.image_id << " (" << image.name
                   << ") has " << rows << " keypoints but the model "
                   << image.points2D.size() << " points2D");
}

}  // namespace

void LinkPairOptions::Check() const {
  DCSLAM_CHECK(min_pair_matches >= 1,
               "min_pair_matches must be >= 1, got " << min_pair_matches);
  DCSLAM_CHECK(
      std::isfinite(max_epipolar_error_px) && max_epipolar_error_px > 0,
      "max_epipolar_error_px must be > 0, got " << max_epipolar_error_px);
  DCSLAM_CHECK(min_pair_inliers >= 5,
               "min_pair_inliers must be >= 5, got " << min_pair_inliers);
  DCSLAM_CHECK(
      std::isfinite(max_refine_rotation_deg) && max_refine_rotation_deg >= 0,
      "max_refine_rotation_deg must be >= 0, got " << max_refine_rotation_deg);
  DCSLAM_CHECK(
      std::isfinite(refine_gate_px) && refine_gate_px >= max_epipolar_error_px,
      "refine_gate_px must be >= max_epipolar_error_px, got "
          << refine_gate_px);
}

Json LinkPairCounts::ToJson() const {
  Json json = Json::Object();
  json["num_pairs"] = num_pairs;
  json["num_written"] = num_written;
  json["num_calibrated"] = num_calibrated;
  json["num_degenerate"] = num_degenerate;
  json["num_skipped_existing"] = num_skipped_existing;
  json["num_replaced"] = num_replaced;
  json["time_s"] = time_s;
  return json;
}

TwoViewGeometry LinkPairGeometry(const Camera& camera1, const Image& image1,
                                 const Camera& camera2, const Image& image2,
                                 const LinkFeaturePairs& matches,
                                 const LinkPairOptions& options) {
  const Rigid3d& pose1 = image1.cam_from_world;
  const Rigid3d& pose2 = image2.cam_from_world;
  if (!((pose2 * pose1.Inverse()).translation.norm() > 1e-9)) {
    return DegenerateGeometryRow();
  }
  const TwoViewCamera c1 = PinholeOf(camera1), c2 = PinholeOf(camera2);
  std::vector<Eigen::Vector2d> points1, points2;
  for (const auto& [f1, f2] : matches) {
    DCSLAM_CHECK(f1 < image1.points2D.size() && f2 < image2.points2D.size(),
                 "link pair " << image1.image_id << "-" << image2.image_id
                              << ": match (" << f1 << ", " << f2
                              << ") is out of range");
    points1.push_back(UndistortedPixel(camera1, c1, image1.points2D[f1].xy));
    points2.push_back(UndistortedPixel(camera2, c2, image2.points2D[f2].xy));
  }
  RelativeGeometry relative = GeometryFromPoses(
      c1, c2, pose1, pose2, points1, points2, options.max_epipolar_error_px);
  if (options.refine_relative_pose &&
      relative.num_inliers < static_cast<int>(matches.size())) {
    const RelativeGeometry refined =
        RefinedGeometry(c1, c2, points1, points2, relative, options);
    const double change_deg =
        RotationAngleDeg(refined.cam2_from_cam1.rotation *
                         relative.cam2_from_cam1.rotation.conjugate());
    if (refined.num_inliers > relative.num_inliers &&
        change_deg <= options.max_refine_rotation_deg) {
      relative = refined;
    }
  }
  return CalibratedGeometryRow(relative, matches, options.min_pair_inliers);
}

LinkPairCounts WriteLinkPairs(const Reconstruction& model,
                              const std::map<image_t, int64_t>& group_of_image,
                              const LinkPairOptions& options,
                              Database* database) {
  const Timer timer;
  options.Check();
  DCSLAM_CHECK(database != nullptr, "WriteLinkPairs: no database");
  for (const auto& [id, image] : model.images) {
    DCSLAM_CHECK(group_of_image.count(id), "WriteLinkPairs: image "
                                               << id << " (" << image.name
                                               << ") has no group");
  }
  LinkPairCounts counts;
  std::map<std::pair<image_t, image_t>, LinkFeaturePairs> shared =
      SharedPairs(model, group_of_image);
  std::set<image_t> involved;
  for (auto it = shared.begin(); it != shared.end();) {
    if (static_cast<int>(it->second.size()) < options.min_pair_matches) {
      it = shared.erase(it);
      continue;
    }
    involved.insert(it->first.first);
    involved.insert(it->first.second);
    ++it;
  }
  counts.num_pairs = static_cast<int64_t>(shared.size());
  const std::set<image_t> documentation = DocumentationImages(*database);
  for (image_t id : involved) {
    CheckPairImage(*database, model.images.at(id), documentation);
  }

  DatabaseTransaction transaction(database);
  for (const auto& [key, matches] : shared) {
    const auto [id1, id2] = key;
    const bool exists = database->ExistsMatches(id1, id2) ||
                        database->ExistsTwoViewGeometry(id1, id2);
    if (exists && !options.overwrite_existing) {
      ++counts.num_skipped_existing;
      continue;
    }
    if (exists) {
      database->DeleteMatches(id1, id2);
      database->DeleteTwoViewGeometry(id1, id2);
      ++counts.num_replaced;
    }
    const Image& image1 = model.images.at(id1);
    const Image& image2 = model.images.at(id2);
    FeatureMatchesBlob blob(matches.size(), 2);
    for (size_t i = 0; i < matches.size(); ++i) {
      blob(i, 0) = matches[i].first;
      blob(i, 1) = matches[i].second;
    }
    database->WriteMatches(id1, id2, blob);
    const TwoViewGeometry geometry = LinkPairGeometry(
        model.cameras.at(image1.camera_id), image1,
        model.cameras.at(image2.camera_id), image2, matches, options);
    database->WriteTwoViewGeometry(id1, id2, geometry);
    ++counts.num_written;
    if (geometry.config == TwoViewGeometry::kCalibrated) {
      ++counts.num_calibrated;
    } else {
      ++counts.num_degenerate;
    }
  }
  transaction.Commit();
  counts.time_s = timer.ElapsedSeconds();
  return counts;
}

}  // namespace dcslam
