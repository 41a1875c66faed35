// Keyframe-to-keyframe searches: loop BoW matching, triangulation pairs,
// landmark fusion and loop projection.
#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/matching/match_util.h"
#include "slam_frontend/matching/matcher.h"
#include "slam_frontend/matching/matcher_internal.h"

namespace dcslam {

using matching_internal::CheckCamera;
using matching_internal::HasLandmark;
using matching_internal::kChi2Epipolar;
using matching_internal::kChi2Mono;
using matching_internal::kChi2Stereo;
using matching_internal::kMinViewCos;
using matching_internal::LandmarkSet;
using matching_internal::Level;
using matching_internal::Projector;

namespace {

Eigen::Matrix3d Calibration(const SlamCamera& camera) {
  Eigen::Matrix3d K;
  K << camera.pinhole.fx, 0.0, camera.pinhole.cx, 0.0, camera.pinhole.fy,
      camera.pinhole.cy, 0.0, 0.0, 1.0;
  return K;
}

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

void CheckBow(const Keyframe& keyframe, const char* where) {
  DCSLAM_CHECK(keyframe.features().has_bow, where << ": keyframe "
                                                  << keyframe.id()
                                                  << " has no BoW vectors");
}

void CheckIndex(uint32_t index, size_t size, const char* where) {
  DCSLAM_CHECK(index < size, where << ": feature vector index " << index
                                   << " out of range (" << size
                                   << " features)");
}

// Best feature of `keyframe` around a projected landmark, levels [level - 1,
// level], by descriptor distance; `accept(j)` filters candidates.
template <typename Accept>
BestTwo SearchProjected(const Keyframe& keyframe,
                        const ProjectedLandmark& projected, float th,
                        Accept&& accept) {
  const SlamCamera& camera = keyframe.camera();
  const FrameFeatures& features = keyframe.features();
  const int level = projected.predicted_level;
  const double radius = th * camera.scales[level];
  BestTwo best;
  for (const uint32_t j : features.FeaturesInArea(
           projected.uv.x(), projected.uv.y(), radius, level - 1, level)) {
    if (!accept(j)) continue;
    best.Add(HammingDistance(projected.landmark->descriptor,
                             features.descriptors[j]),
             j);
  }
  return best;
}

}  // namespace

int Matcher::SearchByBow(
    const Keyframe& a, const Keyframe& b, float nn_ratio,
    std::vector<std::shared_ptr<Landmark>>* matches) const {
  constexpr const char* kWhere = "SearchByBow(keyframes)";
  DCSLAM_CHECK(matches != nullptr, kWhere << ": null output");
  DCSLAM_CHECK(nn_ratio > 0.f && nn_ratio <= 1.f,
               kWhere << ": nn_ratio must be in (0, 1], got " << nn_ratio);
  CheckBow(a, kWhere);
  CheckBow(b, kWhere);
  const FrameFeatures& features_a = a.features();
  const FrameFeatures& features_b = b.features();
  matches->assign(a.size(), nullptr);
  std::vector<char> used_b(b.size(), 0);
  RotationHistogram histogram(options_.histogram_bins);
  int num_matches = 0;
  ForEachCommonNode(
      features_a.feature_vector.entries, features_b.feature_vector.entries,
      [&](const std::vector<uint32_t>& indices_a,
          const std::vector<uint32_t>& indices_b) {
        for (const uint32_t i : indices_a) {
          CheckIndex(i, a.size(), kWhere);
          if (!HasLandmark(a.landmark(i))) continue;
          BestTwo best;
          for (const uint32_t j : indices_b) {
            CheckIndex(j, b.size(), kWhere);
            if (used_b[j] || !HasLandmark(b.landmark(j))) continue;
            best.Add(HammingDistance(features_a.descriptors[i],
                                     features_b.descriptors[j]),
                     j);
          }
          if (!best.Found() || best.dist1 > options_.th_low ||
              !best.PassesRatio(nn_ratio)) {
            continue;
          }
          (*matches)[i] = b.landmark(best.index1);
          used_b[best.index1] = 1;
          ++num_matches;
          histogram.Add(features_a.keypoints[i].angle_deg -
                            features_b.keypoints[best.index1].angle_deg,
                        i);
        }
      });
  if (options_.check_orientation) {
    for (const uint32_t i : histogram.Rejected()) {
      (*matches)[i] = nullptr;
      --num_matches;
    }
  }
  return num_matches;
}

int Matcher::SearchForTriangulation(
    const Keyframe& kf1, const Keyframe& kf2,
    std::vector<std::pair<uint32_t, uint32_t>>* matches) const {
  constexpr const char* kWhere = "SearchForTriangulation";
  DCSLAM_CHECK(matches != nullptr, kWhere << ": null output");
  CheckBow(kf1, kWhere);
  CheckBow(kf2, kWhere);
  const SlamCamera& camera1 = kf1.camera();
  const SlamCamera& camera2 = kf2.camera();
  CheckCamera(camera1, kWhere);
  CheckCamera(camera2, kWhere);
  const FrameFeatures& features1 = kf1.features();
  const FrameFeatures& features2 = kf2.features();

  // x2^T F21 x1 = 0 in undistorted pixels.
  const Rigid3d cam2_from_cam1 =
      kf2.cam_from_world * kf1.cam_from_world.Inverse();
  const Eigen::Matrix3d K2 = Calibration(camera2);
  const Eigen::Matrix3d F21 = K2.inverse().transpose() *
                              Skew(cam2_from_cam1.translation) *
                              cam2_from_cam1.rotation.toRotationMatrix() *
                              Calibration(camera1).inverse();
  // kf1's centre seen from kf2: monocular points close to it have no
  // parallax.
  const Eigen::Vector3d epipole = K2 * cam2_from_cam1.translation;
  const bool has_epipole = std::abs(epipole.z()) > 1e-12;
  const Eigen::Vector2d epipole_uv =
      has_epipole ? Eigen::Vector2d(epipole.head<2>() / epipole.z())
                  : Eigen::Vector2d::Zero();

  // Per kf2 feature, the kf1 feature claiming it (lowest distance wins).
  std::vector<int> owner(kf2.size(), -1);
  std::vector<int> owner_dist(kf2.size(), BestTwo::kNone);
  ForEachCommonNode(
      features1.feature_vector.entries, features2.feature_vector.entries,
      [&](const std::vector<uint32_t>& indices1,
          const std::vector<uint32_t>& indices2) {
        for (const uint32_t i : indices1) {
          CheckIndex(i, kf1.size(), kWhere);
          if (HasLandmark(kf1.landmark(i))) continue;
          const bool stereo1 = features1.HasStereo(i);
          const Eigen::Vector3d line =
              F21 * features1.points[i].cast<double>().homogeneous();
          const double line_norm2 = line.head<2>().squaredNorm();
          if (!(line_norm2 > 0.0)) continue;  // x1 at its epipole.
          BestTwo best;
          for (const uint32_t j : indices2) {
            CheckIndex(j, kf2.size(), kWhere);
            if (HasLandmark(kf2.landmark(j))) continue;
            const int dist = HammingDistance(features1.descriptors[i],
                                             features2.descriptors[j]);
            if (dist > options_.th_low) continue;
            const int level2 = Level(camera2, features2, j);
            const double scale2 = camera2.scales[level2];
            const Eigen::Vector2d x2 = features2.points[j].cast<double>();
            if (has_epipole && !stereo1 && !features2.HasStereo(j) &&
                (x2 - epipole_uv).squaredNorm() < 100.0 * scale2) {
              continue;
            }
            const double residual = line.dot(x2.homogeneous());
            if (residual * residual / line_norm2 >=
                kChi2Epipolar * scale2 * scale2) {
              continue;
            }
            best.Add(dist, j);
          }
          if (!best.Found() ||
              !best.PassesRatio(options_.triangulation_nn_ratio)) {
            continue;
          }
          const uint32_t j = best.index1;
          if (owner[j] < 0 || best.dist1 < owner_dist[j] ||
              (best.dist1 == owner_dist[j] && static_cast<int>(i) < owner[j])) {
            owner[j] = static_cast<int>(i);
            owner_dist[j] = best.dist1;
          }
        }
      });

  std::vector<int> match12(kf1.size(), -1);
  RotationHistogram histogram(options_.histogram_bins);
  for (size_t j = 0; j < owner.size(); ++j) {
    if (owner[j] < 0) continue;
    match12[owner[j]] = static_cast<int>(j);
    histogram.Add(features1.keypoints[owner[j]].angle_deg -
                      features2.keypoints[j].angle_deg,
                  owner[j]);
  }
  if (options_.check_orientation) {
    for (const uint32_t i : histogram.Rejected()) match12[i] = -1;
  }
  matches->clear();
  for (size_t i = 0; i < match12.size(); ++i) {
    if (match12[i] >= 0) matches->emplace_back(i, match12[i]);
  }
  return static_cast<int>(matches->size());
}

int Matcher::Fuse(Map* map, Keyframe* keyframe,
                  const std::vector<std::shared_ptr<Landmark>>& landmarks,
                  float th) const {
  constexpr const char* kWhere = "Fuse";
  DCSLAM_CHECK(map != nullptr && keyframe != nullptr,
               kWhere << ": null map or keyframe");
  DCSLAM_CHECK(th > 0.f, kWhere << ": th must be > 0, got " << th);
  const SlamCamera& camera = keyframe->camera();
  CheckCamera(camera, kWhere);
  const FrameFeatures& features = keyframe->features();
  const Projector projector(camera, keyframe->cam_from_world);
  int num_fused = 0;
  for (const std::shared_ptr<Landmark>& landmark : landmarks) {
    // Earlier fusions may have made it bad or put it into this keyframe.
    if (!HasLandmark(landmark) || landmark->IsObservedBy(keyframe)) continue;
    ProjectedLandmark projected;
    if (!projector.Project(landmark, kMinViewCos, &projected)) continue;
    const BestTwo best =
        SearchProjected(*keyframe, projected, th, [&](uint32_t j) {
          const int level = Level(camera, features, j);
          const Eigen::Vector2d error =
              projected.uv - features.points[j].cast<double>();
          double error2 = error.squaredNorm();
          double gate = kChi2Mono;
          if (projected.u_right >= 0.0 && features.HasStereo(j)) {
            const double error_right = projected.u_right - features.u_right[j];
            error2 += error_right * error_right;
            gate = kChi2Stereo;
          }
          return error2 * camera.inv_sigma2[level] <= gate;
        });
    if (!best.Found() || best.dist1 > options_.th_low) continue;
    const std::shared_ptr<Landmark> existing = keyframe->landmark(best.index1);
    if (HasLandmark(existing)) {
      // Keep the better established point (ORB-SLAM2: ties to the
      // candidate).
      const bool keep_existing =
          existing->num_observations() > landmark->num_observations();
      const std::shared_ptr<Landmark>& survivor =
          keep_existing ? existing : landmark;
      map->ReplaceLandmark(keep_existing ? landmark : existing, survivor);
      survivor->UpdateNormalAndDepth();
    } else {
      Map::Associate(landmark, keyframe, best.index1);
      landmark->UpdateDescriptor();
      landmark->UpdateNormalAndDepth();
    }
    ++num_fused;
  }
  return num_fused;
}

int Matcher::FuseWithPose(
    Map* map, Keyframe* keyframe, const Rigid3d& cam_from_world,
    const std::vector<std::shared_ptr<Landmark>>& landmarks, float th,
    std::vector<std::pair<std::shared_ptr<Landmark>,
                          std::shared_ptr<Landmark>>>* replace) const {
  constexpr const char* kWhere = "FuseWithPose";
  DCSLAM_CHECK(keyframe != nullptr && replace != nullptr,
               kWhere << ": null keyframe or output");
  DCSLAM_CHECK(th > 0.f, kWhere << ": th must be > 0, got " << th);
  const SlamCamera& camera = keyframe->camera();
  CheckCamera(camera, kWhere);
  const Projector projector(camera, cam_from_world);
  int count = 0;
  for (const std::shared_ptr<Landmark>& landmark : landmarks) {
    if (!HasLandmark(landmark) || landmark->IsObservedBy(keyframe)) continue;
    ProjectedLandmark projected;
    if (!projector.Project(landmark, kMinViewCos, &projected)) continue;
    const BestTwo best = SearchProjected(*keyframe, projected, th,
                                         [](uint32_t) { return true; });
    if (!best.Found() || best.dist1 > options_.th_low) continue;
    const std::shared_ptr<Landmark>& existing = keyframe->landmark(best.index1);
    if (HasLandmark(existing)) {
      replace->emplace_back(existing, landmark);
    } else {
      Map::Associate(landmark, keyframe, best.index1);
      landmark->UpdateDescriptor();
      landmark->UpdateNormalAndDepth();
    }
    ++count;
  }
  return count;
}

int Matcher::SearchByProjection(
    const Keyframe& keyframe, const Rigid3d& cam_from_world,
    const std::vector<std::shared_ptr<Landmark>>& landmarks, float th,
    std::vector<std::shared_ptr<Landmark>>* matches) const {
  constexpr const char* kWhere = "SearchByProjection(keyframe, pose)";
  DCSLAM_CHECK(matches != nullptr, kWhere << ": null output");
  DCSLAM_CHECK(th > 0.f, kWhere << ": th must be > 0, got " << th);
  if (matches->empty()) matches->resize(keyframe.size());
  DCSLAM_CHECK(matches->size() == keyframe.size(),
               kWhere << ": matches has " << matches->size() << " entries for "
                      << keyframe.size() << " features");
  CheckCamera(keyframe.camera(), kWhere);
  const Projector projector(keyframe.camera(), cam_from_world);
  const LandmarkSet already(*matches);
  int num_matches = 0;
  for (const std::shared_ptr<Landmark>& landmark : landmarks) {
    if (!HasLandmark(landmark) || already.Contains(landmark.get())) continue;
    ProjectedLandmark projected;
    if (!projector.Project(landmark, kMinViewCos, &projected)) continue;
    const BestTwo best =
        SearchProjected(keyframe, projected, th,
                        [&](uint32_t j) { return (*matches)[j] == nullptr; });
    if (!best.Found() || best.dist1 > options_.th_low) continue;
    (*matches)[best.index1] = landmark;
    ++num_matches;
  }
  return num_matches;
}

}  // namespace dcslam
