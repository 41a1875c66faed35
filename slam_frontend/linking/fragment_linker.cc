#include "slam_frontend/linking/fragment_linker.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/linking/link_matching.h"
#include "slam_frontend/linking/link_merge.h"
#include "slam_frontend/linking/point_grid.h"

namespace dcslam {
namespace {

using link_internal::CameraView;
using link_internal::Correspondence;
using link_internal::LinkImage;
using link_internal::LinkLandmark;

constexpr size_t kDescriptorBytes = sizeof(OrbDescriptor);
// Keypoint rows must reproduce the model's points2D this closely (px).
constexpr double kKeypointTolerancePx = 1e-2;

void CheckImageInputs(const Image& image,
                      const std::map<image_t, int64_t>& group_of_image,
                      const std::map<image_t, LinkImageFeatures>& features) {
  const std::string what =
      "image " + std::to_string(image.image_id) + " (" + image.name + ")";
  DCSLAM_CHECK(group_of_image.count(image.image_id),
               "fragment linker: " << what << " has no group");
  DCSLAM_CHECK(image.cam_from_world.translation.allFinite() &&
                   image.cam_from_world.rotation.coeffs().allFinite(),
               "fragment linker: " << what << " has a non-finite pose");
  const auto it = features.find(image.image_id);
  DCSLAM_CHECK(it != features.end(),
               "fragment linker: features missing for " << what);
  const FeatureKeypointsBlob& keypoints = it->second.keypoints;
  const FeatureDescriptorsBlob& descriptors = it->second.descriptors;
  DCSLAM_CHECK(static_cast<size_t>(keypoints.rows()) == image.points2D.size(),
               "fragment linker: " << what << " has " << image.points2D.size()
                                   << " points2D but " << keypoints.rows()
                                   << " keypoints");
  DCSLAM_CHECK(keypoints.rows() == 0 || keypoints.cols() >= 2,
               "fragment linker: " << what << " keypoints have "
                                   << keypoints.cols() << " columns");
  DCSLAM_CHECK(descriptors.rows() == keypoints.rows(),
               "fragment linker: " << what << " has " << keypoints.rows()
                                   << " keypoints but " << descriptors.rows()
                                   << " descriptors");
  DCSLAM_CHECK(descriptors.rows() == 0 ||
                   static_cast<size_t>(descriptors.cols()) == kDescriptorBytes,
               "fragment linker: " << what << " descriptors have "
                                   << descriptors.cols()
                                   << " bytes, expected 32 (ORB)");
  for (Eigen::Index i = 0; i < keypoints.rows(); ++i) {
    const Eigen::Vector2d kp(keypoints(i, 0), keypoints(i, 1));
    DCSLAM_CHECK((kp - image.points2D[i].xy).norm() <= kKeypointTolerancePx,
                 "fragment linker: " << what << " keypoint " << i << " at ("
                                     << kp.transpose() << ") but point2D at ("
                                     << image.points2D[i].xy.transpose()
                                     << "): features and model disagree");
  }
}

std::vector<OrbDescriptor> ToDescriptors(const FeatureDescriptorsBlob& blob) {
  std::vector<OrbDescriptor> out(blob.rows());
  for (Eigen::Index i = 0; i < blob.rows(); ++i) {
    std::memcpy(out[i].data(), blob.row(i).data(), kDescriptorBytes);
  }
  return out;
}

double Percentile(std::vector<double> values, double q) {
  const size_t k = static_cast<size_t>(q * (values.size() - 1) + 0.5);
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

// Depths (z in the camera) of the points an image observes.
std::vector<double> OwnDepths(const Image& image, const Reconstruction& model) {
  std::vector<double> depths;
  for (const Point2D& p : image.points2D) {
    if (!p.HasPoint3D()) continue;
    const double z =
        (image.cam_from_world * model.points3D.at(p.point3D_id).xyz).z();
    if (z > 0 && std::isfinite(z)) depths.push_back(z);
  }
  return depths;
}

void SetDepthRange(const std::vector<double>& depths, double fallback_min,
                   double fallback_max, double factor, LinkImage* image) {
  if (depths.empty()) {
    image->min_depth = fallback_min;
    image->max_depth = fallback_max;
    return;
  }
  image->min_depth = Percentile(depths, 0.05) / factor;
  image->max_depth = Percentile(depths, 0.95) * factor;
}

std::vector<LinkLandmark> MakeLandmarks(
    const Reconstruction& model,
    const std::map<image_t, int64_t>& group_of_image,
    const std::map<image_t, std::vector<OrbDescriptor>>& descriptors) {
  std::vector<LinkLandmark> landmarks;
  landmarks.reserve(model.points3D.size());
  for (const auto& [id, point] : model.points3D) {
    if (point.track.empty()) continue;
    LinkLandmark landmark;
    landmark.id = id;
    landmark.xyz = point.xyz;
    std::map<int64_t, int> count;
    std::vector<OrbDescriptor> track_descriptors;
    for (const TrackElement& el : point.track) {
      ++count[group_of_image.at(el.image_id)];
      track_descriptors.push_back(descriptors.at(el.image_id)[el.point2D_idx]);
    }
    int most = 0;
    for (const auto& [group, n] : count) {
      landmark.groups.push_back(group);
      most = std::max(most, n);
    }
    for (const TrackElement& el : point.track) {
      const int64_t group = group_of_image.at(el.image_id);
      if (count.at(group) == most) {
        landmark.frame_group = group;
        break;
      }
    }
    landmark.descriptor =
        link_internal::DistinctiveDescriptor(track_descriptors);
    landmarks.push_back(std::move(landmark));
  }
  return landmarks;
}

struct Prepared {
  std::map<camera_t, CameraView> views;
  std::vector<LinkImage> images;  // By image id.
  std::map<image_t, const LinkImage*> by_id;
  std::vector<LinkLandmark> landmarks;
};

void Prepare(const Reconstruction& model,
             const std::map<image_t, int64_t>& group_of_image,
             const std::map<image_t, LinkImageFeatures>& features,
             const FragmentLinkerOptions& options, Prepared* out) {
  for (const auto& [id, camera] : model.cameras) {
    out->views.emplace(id, link_internal::MakeCameraView(camera));
  }
  std::map<image_t, std::vector<OrbDescriptor>> descriptors;
  for (const auto& [id, image] : model.images) {
    descriptors[id] = ToDescriptors(features.at(id).descriptors);
  }
  out->landmarks = MakeLandmarks(model, group_of_image, descriptors);
  std::map<point3D_t, int> landmark_index;
  for (size_t i = 0; i < out->landmarks.size(); ++i) {
    landmark_index[out->landmarks[i].id] = static_cast<int>(i);
  }
  std::vector<double> scene_depths;
  std::vector<std::vector<double>> own_depths;
  out->images.resize(model.images.size());
  size_t k = 0;
  for (const auto& [id, image] : model.images) {
    LinkImage& link = out->images[k++];
    link.image = &image;
    link.view = &out->views.at(image.camera_id);
    link.group = group_of_image.at(id);
    link.descriptors = std::move(descriptors.at(id));
    std::vector<Eigen::Vector2f> points;
    for (const Point2D& p : image.points2D) {
      points.push_back(p.xy.cast<float>());
      link.landmark_of_keypoint.push_back(
          p.HasPoint3D() ? landmark_index.at(p.point3D_id) : -1);
    }
    const Camera& camera = *link.view->camera;
    link.grid = std::make_unique<KeypointGrid>(
        points, std::vector<int>(points.size(), 0),
        static_cast<int>(camera.width), static_cast<int>(camera.height));
    own_depths.push_back(OwnDepths(image, model));
    scene_depths.insert(scene_depths.end(), own_depths.back().begin(),
                        own_depths.back().end());
    out->by_id[id] = &link;
  }
  double scene_min = options.default_min_depth_m;
  double scene_max = options.default_max_depth_m;
  if (!scene_depths.empty()) {
    scene_min = Percentile(scene_depths, 0.05) / options.depth_range_factor;
    scene_max = Percentile(scene_depths, 0.95) * options.depth_range_factor;
  }
  for (size_t i = 0; i < out->images.size(); ++i) {
    SetDepthRange(own_depths[i], scene_min, scene_max,
                  options.depth_range_factor, &out->images[i]);
  }
}

using GroupPairKey = std::pair<int64_t, int64_t>;

GroupPairKey PairKey(int64_t a, int64_t b) {
  return {std::min(a, b), std::max(a, b)};
}

Eigen::Vector3d MedianPosition(const std::vector<LinkLandmark>& landmarks) {
  Eigen::Vector3d median = Eigen::Vector3d::Zero();
  if (landmarks.empty()) return median;
  std::vector<double> values(landmarks.size());
  for (int k = 0; k < 3; ++k) {
    for (size_t i = 0; i < landmarks.size(); ++i) {
      values[i] = landmarks[i].xyz[k];
    }
    std::nth_element(values.begin(), values.begin() + values.size() / 2,
                     values.end());
    median[k] = values[values.size() / 2];
  }
  return median;
}

// Matches every image against the landmarks of each other frame group it
// may see; fills the unit and pair statistics.
std::vector<Correspondence> MatchAll(
    const Prepared& prepared, const FragmentLinkerOptions& options,
    std::map<GroupPairKey, LinkGroupPair>* pairs, FragmentLinkResult* result) {
  // Origin at the median landmark, so a diverged landmark far away is left
  // out of the index instead of placing it.
  PointGrid grid(options.grid_cell_size_m, MedianPosition(prepared.landmarks));
  for (size_t i = 0; i < prepared.landmarks.size(); ++i) {
    if (grid.InRange(prepared.landmarks[i].xyz)) {
      grid.Insert(i, prepared.landmarks[i].xyz);
    } else {
      ++result->num_landmarks_not_indexed;
    }
  }
  std::vector<Correspondence> matches;
  for (const LinkImage& image : prepared.images) {
    const double pad =
        options.search_radius_px * image.max_depth / image.view->focal_px;
    Eigen::Vector3d lo, hi;
    link_internal::FrustumBox(image, pad, &lo, &hi);
    std::map<int64_t, std::vector<size_t>> by_group;
    for (uint64_t index : grid.QueryBox(lo, hi)) {
      const LinkLandmark& landmark = prepared.landmarks[index];
      if (landmark.HasGroup(image.group)) continue;
      by_group[landmark.frame_group].push_back(index);
    }
    for (const auto& [group, candidates] : by_group) {
      link_internal::UnitOutcome unit = link_internal::MatchUnit(
          image, group, candidates, prepared.landmarks, options);
      result->num_candidate_matches += unit.num_candidate_matches;
      if (!unit.tried) continue;
      ++result->num_units_tried;
      LinkGroupPair& pair = (*pairs)[PairKey(image.group, group)];
      pair.group1 = std::min(image.group, group);
      pair.group2 = std::max(image.group, group);
      if (unit.rejected_shift) ++result->num_units_rejected_shift;
      if (!unit.validated) continue;
      ++result->num_units_validated;
      ++pair.num_images;
      pair.num_matches += static_cast<int64_t>(unit.matches.size());
      matches.insert(matches.end(), unit.matches.begin(), unit.matches.end());
    }
  }
  return matches;
}

}  // namespace

void FragmentLinkerOptions::Check() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  DCSLAM_CHECK(positive(grid_cell_size_m),
               "grid_cell_size_m must be > 0, got " << grid_cell_size_m);
  DCSLAM_CHECK(std::isfinite(depth_range_factor) && depth_range_factor >= 1,
               "depth_range_factor must be >= 1, got " << depth_range_factor);
  DCSLAM_CHECK(positive(default_min_depth_m) &&
                   std::isfinite(default_max_depth_m) &&
                   default_max_depth_m > default_min_depth_m,
               "default depth range must satisfy 0 < min < max, got "
                   << default_min_depth_m << " .. " << default_max_depth_m);
  DCSLAM_CHECK(positive(search_radius_px),
               "search_radius_px must be > 0, got " << search_radius_px);
  DCSLAM_CHECK(max_descriptor_distance >= 0 && max_descriptor_distance <= 256,
               "max_descriptor_distance must be in [0, 256], got "
                   << max_descriptor_distance);
  DCSLAM_CHECK(lowe_ratio > 0 && lowe_ratio <= 1,
               "lowe_ratio must be in (0, 1], got " << lowe_ratio);
  DCSLAM_CHECK(positive(max_reprojection_error_px),
               "max_reprojection_error_px must be > 0, got "
                   << max_reprojection_error_px);
  DCSLAM_CHECK(min_pose_inliers >= 6,
               "min_pose_inliers must be >= 6, got " << min_pose_inliers);
  DCSLAM_CHECK(ransac_iterations >= 1,
               "ransac_iterations must be >= 1, got " << ransac_iterations);
  DCSLAM_CHECK(
      ransac_confidence > 0 && ransac_confidence < 1,
      "ransac_confidence must be in (0, 1), got " << ransac_confidence);
  DCSLAM_CHECK(positive(max_pose_shift_m),
               "max_pose_shift_m must be > 0, got " << max_pose_shift_m);
  DCSLAM_CHECK(
      positive(max_pose_rotation_deg),
      "max_pose_rotation_deg must be > 0, got " << max_pose_rotation_deg);
  DCSLAM_CHECK(
      std::isfinite(guided_search_radius_px) && guided_search_radius_px >= 0,
      "guided_search_radius_px must be >= 0, got " << guided_search_radius_px);
  DCSLAM_CHECK(min_link_matches >= 1,
               "min_link_matches must be >= 1, got " << min_link_matches);
  DCSLAM_CHECK(min_merge_votes >= 1,
               "min_merge_votes must be >= 1, got " << min_merge_votes);
  DCSLAM_CHECK(min_registration_matches >= 1,
               "min_registration_matches must be >= 1, got "
                   << min_registration_matches);
}

Json FragmentLinkResult::ToJson() const {
  Json json = Json::Object();
  json["num_images"] = num_images;
  json["num_groups"] = num_groups;
  json["num_points3D_before"] = num_points3D_before;
  json["num_points3D_after"] = num_points3D_after;
  json["num_observations_before"] = num_observations_before;
  json["num_observations_after"] = num_observations_after;
  json["num_units_tried"] = num_units_tried;
  json["num_units_validated"] = num_units_validated;
  json["num_units_rejected_shift"] = num_units_rejected_shift;
  json["num_candidate_matches"] = num_candidate_matches;
  json["num_landmarks_not_indexed"] = num_landmarks_not_indexed;
  json["num_validated_matches"] = num_validated_matches;
  json["num_pairs_considered"] = static_cast<int64_t>(group_pairs.size());
  json["num_pairs_linked"] = num_pairs_linked;
  Json pairs = Json::Array();
  for (const LinkGroupPair& pair : group_pairs) {
    Json entry = Json::Object();
    entry["group1"] = pair.group1;
    entry["group2"] = pair.group2;
    entry["num_images"] = pair.num_images;
    entry["num_matches"] = pair.num_matches;
    entry["linked"] = pair.linked;
    pairs.push_back(entry);
  }
  json["group_pairs"] = pairs;
  json["num_merge_votes"] = num_merge_votes;
  json["num_merges"] = num_merges;
  json["num_merges_refused"] = num_merges_refused;
  json["num_observations_added"] = num_observations_added;
  json["num_observations_dropped"] = num_observations_dropped;
  Json untracked = Json::Array(), registered = Json::Array();
  for (image_t id : untracked_images) untracked.push_back(Json(int64_t{id}));
  for (image_t id : registered_images) registered.push_back(Json(int64_t{id}));
  json["untracked_images"] = untracked;
  json["registered_images"] = registered;
  Json times = Json::Object();
  times["index_s"] = time_index_s;
  times["matching_s"] = time_matching_s;
  times["apply_s"] = time_apply_s;
  times["total_s"] = time_total_s;
  json["timings"] = times;
  return json;
}

FragmentLinkResult LinkFragments(
    const std::map<image_t, int64_t>& group_of_image,
    const std::map<image_t, LinkImageFeatures>& features,
    const FragmentLinkerOptions& options, Reconstruction* model) {
  const Timer total;
  options.Check();
  DCSLAM_CHECK(model != nullptr, "fragment linker: no model");
  model->Validate();
  std::set<int64_t> groups;
  for (const auto& [id, image] : model->images) {
    CheckImageInputs(image, group_of_image, features);
    groups.insert(group_of_image.at(id));
  }
  FragmentLinkResult result;
  result.num_images = static_cast<int64_t>(model->images.size());
  result.num_groups = static_cast<int64_t>(groups.size());
  result.num_points3D_before = static_cast<int64_t>(model->points3D.size());
  result.num_observations_before =
      static_cast<int64_t>(model->NumObservations());
  for (const auto& [id, image] : model->images) {
    if (image.NumPoints3D() == 0) result.untracked_images.push_back(id);
  }

  Timer timer;
  Prepared prepared;
  Prepare(*model, group_of_image, features, options, &prepared);
  result.time_index_s = timer.ElapsedSeconds();
  timer.Restart();
  std::map<GroupPairKey, LinkGroupPair> pairs;
  std::vector<Correspondence> matches =
      MatchAll(prepared, options, &pairs, &result);
  for (auto& [key, pair] : pairs) {
    pair.linked = pair.num_matches >= options.min_link_matches;
    result.num_pairs_linked += pair.linked ? 1 : 0;
    result.group_pairs.push_back(pair);
  }
  const auto unlinked = [&](const Correspondence& c) {
    const int64_t group = prepared.by_id.at(c.image_id)->group;
    return !pairs.at(PairKey(group, c.landmark_group)).linked;
  };
  matches.erase(std::remove_if(matches.begin(), matches.end(), unlinked),
                matches.end());
  result.num_validated_matches = static_cast<int64_t>(matches.size());
  result.time_matching_s = timer.ElapsedSeconds();

  timer.Restart();
  const link_internal::MergeStats stats = link_internal::ApplyCorrespondences(
      matches, prepared.landmarks, prepared.by_id, options, model);
  result.time_apply_s = timer.ElapsedSeconds();
  result.num_merge_votes = stats.votes;
  result.num_merges = stats.merges;
  result.num_merges_refused = stats.refused;
  result.num_observations_added = stats.added;
  result.num_observations_dropped = stats.dropped;
  result.num_points3D_after = static_cast<int64_t>(model->points3D.size());
  result.num_observations_after =
      static_cast<int64_t>(model->NumObservations());
  for (image_t id : result.untracked_images) {
    if (static_cast<int>(model->images.at(id).NumPoints3D()) >=
        options.min_registration_matches) {
      result.registered_images.push_back(id);
    }
  }
  model->Validate();
  result.time_total_s = total.ElapsedSeconds();
  return result;
}

std::map<image_t, LinkImageFeatures> ReadLinkFeatures(
    const Database& database, const std::vector<image_t>& image_ids) {
  std::map<image_t, LinkImageFeatures> features;
  for (image_t id : image_ids) {
    DCSLAM_CHECK(database.ExistsImage(id), database.path()
                                               << ": no image " << id);
    DCSLAM_CHECK(database.ExistsKeypoints(id) && database.ExistsDescriptors(id),
                 database.path()
                     << ": image " << id << " (" << database.ReadImage(id).name
                     << ") has no keypoints or descriptors");
    LinkImageFeatures& entry = features[id];
    entry.keypoints = database.ReadKeypoints(id);
    entry.descriptors = database.ReadDescriptors(id);
    DCSLAM_CHECK(entry.keypoints.rows() == entry.descriptors.rows(),
                 database.path() << ": image " << id << " has "
                                 << entry.keypoints.rows() << " keypoints but "
                                 << entry.descriptors.rows() << " descriptors");
  }
  return features;
}

}  // namespace dcslam
