// Options, landmark projection and the searches into a tracked Frame.
#include "slam_frontend/matching/matcher.h"

#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/match_util.h"
#include "slam_frontend/matching/matcher_internal.h"

namespace dcslam {

using matching_internal::CheckCamera;
using matching_internal::HasLandmark;
using matching_internal::LandmarkSet;
using matching_internal::Level;
using matching_internal::Projector;

void MatcherOptions::Check() const {
  DCSLAM_CHECK(th_high >= 0 && th_high <= 256,
               "MatcherOptions: th_high must be in [0, 256], got " << th_high);
  DCSLAM_CHECK(th_low >= 0 && th_low <= 256,
               "MatcherOptions: th_low must be in [0, 256], got " << th_low);
  DCSLAM_CHECK(histogram_bins >= 3 && histogram_bins <= 360,
               "MatcherOptions: histogram_bins must be in [3, 360], got "
                   << histogram_bins);
  DCSLAM_CHECK(triangulation_nn_ratio > 0.f && triangulation_nn_ratio <= 1.f,
               "MatcherOptions: triangulation_nn_ratio must be in (0, 1], got "
                   << triangulation_nn_ratio);
}

namespace matching_internal {

void CheckCamera(const SlamCamera& camera, const char* where) {
  DCSLAM_CHECK(camera.num_levels() > 0 &&
                   camera.inv_sigma2.size() == camera.scales.size(),
               where << ": SlamCamera needs scales and inv_sigma2 of equal, "
                        "non-zero size (got "
                     << camera.scales.size() << " and "
                     << camera.inv_sigma2.size() << ")");
  DCSLAM_CHECK(camera.pinhole.fx > 0 && camera.pinhole.fy > 0,
               where << ": SlamCamera has a non-positive focal length");
}

bool Projector::Project(const std::shared_ptr<Landmark>& landmark,
                        double min_view_cos,
                        ProjectedLandmark* projected) const {
  projected->landmark = landmark;
  if (!HasLandmark(landmark)) return false;
  const Eigen::Vector3d point_cam = ToCam(landmark->position);
  if (!(point_cam.z() > 0.0)) return false;
  projected->uv = camera_.Project(point_cam);
  if (!camera_.IsInImage(projected->uv.x(), projected->uv.y())) return false;
  const Eigen::Vector3d ray = landmark->position - center_;
  const double distance = ray.norm();
  if (distance < 0.8 * landmark->min_distance ||
      distance > 1.2 * landmark->max_distance) {
    return false;
  }
  const double normal_norm = landmark->normal.norm();
  if (!(normal_norm > 0.0)) return false;
  projected->view_cos = ray.dot(landmark->normal) / (distance * normal_norm);
  if (projected->view_cos < min_view_cos) return false;
  projected->predicted_level =
      camera_.PredictLevel(distance, landmark->max_distance);
  projected->u_right =
      camera_.IsStereo()
          ? projected->uv.x() - camera_.fx_baseline() / point_cam.z()
          : -1.0;
  return true;
}

}  // namespace matching_internal

namespace {

// Sizes a frame's match slots if the tracker has not done so yet.
void PrepareSlots(SlamFrame* frame) {
  if (frame->landmarks.size() != frame->size()) {
    frame->landmarks.resize(frame->size());
  }
  if (frame->outlier.size() != frame->size()) {
    frame->outlier.resize(frame->size(), 0);
  }
}

void CheckFrame(const SlamFrame* frame, const char* where) {
  DCSLAM_CHECK(frame != nullptr && frame->features != nullptr &&
                   frame->camera != nullptr,
               where << ": frame needs features and a camera");
  CheckCamera(*frame->camera, where);
}

// A slot a projection search may (re)fill: empty, bad, or a temporary
// landmark without observations, and not already filled by this search.
bool IsFreeSlot(const std::shared_ptr<Landmark>& landmark, char assigned) {
  if (assigned) return false;
  return !HasLandmark(landmark) || landmark->num_observations() == 0;
}

}  // namespace

bool ProjectLandmark(const SlamCamera& camera, const Rigid3d& cam_from_world,
                     const std::shared_ptr<Landmark>& landmark,
                     double min_view_cos, ProjectedLandmark* projected) {
  DCSLAM_CHECK(projected != nullptr, "ProjectLandmark: null output");
  return Projector(camera, cam_from_world)
      .Project(landmark, min_view_cos, projected);
}

Matcher::Matcher(const MatcherOptions& options) : options_(options) {
  options_.Check();
}

int Matcher::SearchByProjection(const SlamFrame& last, float radius_factor,
                                SlamFrame* current) const {
  constexpr const char* kWhere = "SearchByProjection(last frame)";
  CheckFrame(current, kWhere);
  DCSLAM_CHECK(last.features != nullptr && last.landmarks.size() == last.size(),
               kWhere << ": last frame needs features and one landmark slot "
                         "per feature");
  DCSLAM_CHECK(radius_factor > 0.f,
               kWhere << ": radius_factor must be > 0, got " << radius_factor);
  PrepareSlots(current);
  const SlamCamera& camera = *current->camera;
  const FrameFeatures& features = *current->features;
  const FrameFeatures& last_features = *last.features;
  const Projector projector(camera, current->cam_from_world);

  // Moving towards the scene makes points bigger (higher octaves) and vice
  // versa; only stereo knows the scale of the motion.
  const bool stereo = camera.IsStereo();
  const double forward_z = (last.cam_from_world * projector.center()).z();
  const bool forward = stereo && forward_z > camera.pinhole.baseline_m;
  const bool backward = stereo && -forward_z > camera.pinhole.baseline_m;

  const LandmarkSet present(current->landmarks);
  std::vector<char> assigned(current->size(), 0);
  RotationHistogram histogram(options_.histogram_bins);
  int num_matches = 0;
  for (size_t i = 0; i < last.size(); ++i) {
    const std::shared_ptr<Landmark>& landmark = last.landmarks[i];
    if (!HasLandmark(landmark)) continue;
    if (i < last.outlier.size() && last.outlier[i]) continue;
    if (present.Contains(landmark.get())) continue;
    const Eigen::Vector3d point_cam = projector.ToCam(landmark->position);
    if (!(point_cam.z() > 0.0)) continue;
    const Eigen::Vector2d uv = camera.Project(point_cam);
    if (!camera.IsInImage(uv.x(), uv.y())) continue;

    const int last_level = Level(camera, last_features, i);
    const double radius = radius_factor * camera.scales[last_level];
    int min_level = last_level - 1;
    int max_level = last_level + 1;
    if (forward) {
      min_level = last_level;
      max_level = -1;
    } else if (backward) {
      min_level = 0;
      max_level = last_level;
    }
    const double u_right = uv.x() - camera.fx_baseline() / point_cam.z();
    BestTwo best;
    for (const uint32_t j : features.FeaturesInArea(uv.x(), uv.y(), radius,
                                                    min_level, max_level)) {
      if (!IsFreeSlot(current->landmarks[j], assigned[j])) continue;
      if (stereo && features.HasStereo(j) &&
          std::abs(u_right - features.u_right[j]) > radius) {
        continue;
      }
      best.Add(HammingDistance(landmark->descriptor, features.descriptors[j]),
               j);
    }
    if (!best.Found() || best.dist1 > options_.th_high) continue;
    const uint32_t j = best.index1;
    current->landmarks[j] = landmark;
    current->outlier[j] = 0;
    assigned[j] = 1;
    ++num_matches;
    histogram.Add(
        last_features.keypoints[i].angle_deg - features.keypoints[j].angle_deg,
        j);
  }
  if (options_.check_orientation) {
    for (const uint32_t j : histogram.Rejected()) {
      current->landmarks[j] = nullptr;
      --num_matches;
    }
  }
  return num_matches;
}

int Matcher::SearchByProjection(
    const std::vector<ProjectedLandmark>& candidates, float th, float nn_ratio,
    SlamFrame* frame) const {
  constexpr const char* kWhere = "SearchByProjection(local map)";
  CheckFrame(frame, kWhere);
  DCSLAM_CHECK(th > 0.f, kWhere << ": th must be > 0, got " << th);
  DCSLAM_CHECK(nn_ratio > 0.f && nn_ratio <= 1.f,
               kWhere << ": nn_ratio must be in (0, 1], got " << nn_ratio);
  PrepareSlots(frame);
  const SlamCamera& camera = *frame->camera;
  const FrameFeatures& features = *frame->features;
  const LandmarkSet present(frame->landmarks);
  std::vector<char> assigned(frame->size(), 0);
  int num_matches = 0;
  for (const ProjectedLandmark& candidate : candidates) {
    const std::shared_ptr<Landmark>& landmark = candidate.landmark;
    if (!HasLandmark(landmark) || present.Contains(landmark.get())) continue;
    const int level = candidate.predicted_level;
    DCSLAM_CHECK(level >= 0 && level < camera.num_levels(),
                 kWhere << ": predicted level " << level << " out of range");
    // Oblique views change the appearance more: search wider.
    const double radius =
        th * (candidate.view_cos > 0.998 ? 2.5 : 4.0) * camera.scales[level];
    BestTwo best;
    for (const uint32_t j : features.FeaturesInArea(
             candidate.uv.x(), candidate.uv.y(), radius, level - 1, level)) {
      if (!IsFreeSlot(frame->landmarks[j], assigned[j])) continue;
      if (candidate.u_right >= 0.0 && features.HasStereo(j) &&
          std::abs(candidate.u_right - features.u_right[j]) > radius) {
        continue;
      }
      best.Add(HammingDistance(landmark->descriptor, features.descriptors[j]),
               j, features.octave(j));
    }
    if (!best.Found() || best.dist1 > options_.th_high) continue;
    // Repetitive texture: a close runner-up at the same scale is ambiguous.
    if (best.level1 == best.level2 &&
        best.dist1 > nn_ratio * static_cast<float>(best.dist2)) {
      continue;
    }
    frame->landmarks[best.index1] = landmark;
    frame->outlier[best.index1] = 0;
    assigned[best.index1] = 1;
    ++num_matches;
  }
  return num_matches;
}

int Matcher::SearchByBow(const Keyframe& keyframe, float nn_ratio,
                         SlamFrame* frame) const {
  constexpr const char* kWhere = "SearchByBow(frame)";
  CheckFrame(frame, kWhere);
  DCSLAM_CHECK(nn_ratio > 0.f && nn_ratio <= 1.f,
               kWhere << ": nn_ratio must be in (0, 1], got " << nn_ratio);
  const FrameFeatures& kf_features = keyframe.features();
  const FrameFeatures& features = *frame->features;
  DCSLAM_CHECK(kf_features.has_bow && features.has_bow,
               kWhere << ": keyframe " << keyframe.id() << " and frame "
                      << frame->index << " both need their BoW vectors");
  PrepareSlots(frame);
  const LandmarkSet present(frame->landmarks);
  std::vector<char> assigned(frame->size(), 0);
  RotationHistogram histogram(options_.histogram_bins);
  int num_matches = 0;
  ForEachCommonNode(
      kf_features.feature_vector.entries, features.feature_vector.entries,
      [&](const std::vector<uint32_t>& kf_indices,
          const std::vector<uint32_t>& indices) {
        for (const uint32_t i : kf_indices) {
          DCSLAM_CHECK(i < keyframe.size(),
                       kWhere << ": keyframe feature vector index " << i
                              << " out of range");
          const std::shared_ptr<Landmark>& landmark = keyframe.landmark(i);
          if (!HasLandmark(landmark) || present.Contains(landmark.get())) {
            continue;
          }
          BestTwo best;
          for (const uint32_t j : indices) {
            DCSLAM_CHECK(j < frame->size(), kWhere << ": frame feature vector "
                                                      "index "
                                                   << j << " out of range");
            if (assigned[j] || HasLandmark(frame->landmarks[j])) continue;
            best.Add(HammingDistance(kf_features.descriptors[i],
                                     features.descriptors[j]),
                     j);
          }
          if (!best.Found() || best.dist1 > options_.th_low ||
              !best.PassesRatio(nn_ratio)) {
            continue;
          }
          const uint32_t j = best.index1;
          frame->landmarks[j] = landmark;
          frame->outlier[j] = 0;
          assigned[j] = 1;
          ++num_matches;
          histogram.Add(kf_features.keypoints[i].angle_deg -
                            features.keypoints[j].angle_deg,
                        j);
        }
      });
  if (options_.check_orientation) {
    for (const uint32_t j : histogram.Rejected()) {
      frame->landmarks[j] = nullptr;
      --num_matches;
    }
  }
  return num_matches;
}

}  // namespace dcslam
