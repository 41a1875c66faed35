// Triangulation, fusion, keyframe culling and local BA of LocalMapper.
#include <Eigen/SVD>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "slam_frontend/localization/local_mapper.h"

namespace dcslam {
namespace {

constexpr double kChi2Mono = 5.991;
constexpr double kChi2Stereo = 7.8;

Eigen::Vector3d NormalizedRay(const SlamCamera& camera,
                              const Eigen::Vector2f& uv) {
  return {(uv.x() - camera.pinhole.cx) / camera.pinhole.fx,
          (uv.y() - camera.pinhole.cy) / camera.pinhole.fy, 1.0};
}

// Linear (DLT) triangulation from two normalized observations.
bool TriangulateDlt(const Rigid3d& cam1_from_world,
                    const Rigid3d& cam2_from_world, const Eigen::Vector3d& x1,
                    const Eigen::Vector3d& x2, Eigen::Vector3d* point) {
  const Matrix3x4d P1 = cam1_from_world.ToMatrix();
  const Matrix3x4d P2 = cam2_from_world.ToMatrix();
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (std::abs(h(3)) < 1e-12) return false;
  *point = h.head<3>() / h(3);
  return true;
}

// Reprojection check of a new point in one keyframe (chi2 at the
// feature's scale; stereo adds the right-image residual).
bool ReprojectsWell(const Keyframe& keyframe, size_t feature,
                    const Eigen::Vector3d& point_world) {
  const Observation obs =
      FeatureObservation(keyframe.camera(), keyframe.features(), feature);
  return !IsOutlierObservation(keyframe.camera().pinhole, obs,
                               keyframe.cam_from_world * point_world, kChi2Mono,
                               kChi2Stereo);
}

}  // namespace

void LocalMapper::TriangulateLandmarks(Keyframe* keyframe) {
  const SlamCamera& camera = keyframe->camera();
  const FrameFeatures& f1 = keyframe->features();
  const Eigen::Vector3d center1 = keyframe->Center();
  const Eigen::Matrix3d world_from_cam1 =
      keyframe->cam_from_world.rotation.toRotationMatrix().transpose();
  const int group = map_->FrameGroup(keyframe->submap_id());
  const double ratio_factor = 1.5 * camera.scale_factor;

  for (Keyframe* other :
       keyframe->BestCovisibles(options_.num_triangulation_neighbors)) {
    if (other->bad || map_->FrameGroup(other->submap_id()) != group) continue;
    const Eigen::Vector3d center2 = other->Center();
    if ((center2 - center1).norm() < camera.pinhole.baseline_m) continue;
    std::vector<std::pair<uint32_t, uint32_t>> matches;
    matcher_.SearchForTriangulation(*keyframe, *other, &matches);
    const FrameFeatures& f2 = other->features();
    const Eigen::Matrix3d world_from_cam2 =
        other->cam_from_world.rotation.toRotationMatrix().transpose();
    for (const auto& [i1, i2] : matches) {
      const Eigen::Vector3d x1 = NormalizedRay(camera, f1.points[i1]);
      const Eigen::Vector3d x2 = NormalizedRay(camera, f2.points[i2]);
      const Eigen::Vector3d ray1 = world_from_cam1 * x1;
      const Eigen::Vector3d ray2 = world_from_cam2 * x2;
      const double cos_rays = ray1.dot(ray2) / (ray1.norm() * ray2.norm());
      const bool stereo1 = f1.HasStereo(i1);
      const bool stereo2 = f2.HasStereo(i2);
      const double half_b = 0.5 * camera.pinhole.baseline_m;
      const double cos_stereo1 =
          stereo1 ? std::cos(2.0 * std::atan2(half_b, f1.depth[i1])) : 2.0;
      const double cos_stereo2 =
          stereo2 ? std::cos(2.0 * std::atan2(half_b, f2.depth[i2])) : 2.0;
      const double cos_stereo = std::min(cos_stereo1, cos_stereo2);

      Eigen::Vector3d point;
      if (cos_rays < cos_stereo && cos_rays > 0 &&
          (stereo1 || stereo2 || cos_rays < options_.max_cos_parallax)) {
        if (!TriangulateDlt(keyframe->cam_from_world, other->cam_from_world, x1,
                            x2, &point)) {
          continue;
        }
      } else if (stereo1 && cos_stereo1 < cos_stereo2) {
        point = keyframe->UnprojectStereo(i1);
      } else if (stereo2 && cos_stereo2 < cos_stereo1) {
        point = other->UnprojectStereo(i2);
      } else {
        continue;  // Too little parallax.
      }
      if (!ReprojectsWell(*keyframe, i1, point) ||
          !ReprojectsWell(*other, i2, point)) {
        continue;
      }
      // Scale consistency between the two detections.
      const double dist1 = (point - center1).norm();
      const double dist2 = (point - center2).norm();
      if (dist1 <= 0 || dist2 <= 0) continue;
      const double ratio_dist = dist2 / dist1;
      const double ratio_octave =
          camera.scales[f1.octave(i1)] / camera.scales[f2.octave(i2)];
      if (ratio_dist * ratio_factor < ratio_octave ||
          ratio_dist > ratio_octave * ratio_factor) {
        continue;
      }
      std::shared_ptr<Landmark> landmark = map_->AddLandmark(point, keyframe);
      Map::Associate(landmark, keyframe, i1);
      Map::Associate(landmark, other, i2);
      landmark->UpdateDescriptor();
      landmark->UpdateNormalAndDepth();
      recent_landmarks_.push_back(landmark);
      stats_.num_triangulated++;
    }
  }
}

void LocalMapper::FuseWithNeighbors(Keyframe* keyframe) {
  const int group = map_->FrameGroup(keyframe->submap_id());
  std::vector<Keyframe*> targets;
  std::unordered_set<uint64_t> included{keyframe->id()};
  auto add = [&](Keyframe* kf) {
    if (kf->bad || map_->FrameGroup(kf->submap_id()) != group) return;
    if (included.insert(kf->id()).second) targets.push_back(kf);
  };
  for (Keyframe* neighbor :
       keyframe->BestCovisibles(options_.num_fusion_neighbors)) {
    add(neighbor);
    for (Keyframe* second :
         neighbor->BestCovisibles(options_.num_second_fusion_neighbors)) {
      add(second);
    }
  }
  std::vector<std::shared_ptr<Landmark>> own;
  for (const auto& landmark : keyframe->landmarks()) {
    if (landmark != nullptr && !landmark->bad) own.push_back(landmark);
  }
  for (Keyframe* target : targets) {
    stats_.num_fused += matcher_.Fuse(map_, target, own, options_.fuse_radius);
  }
  const std::vector<std::shared_ptr<Landmark>> candidates =
      UniqueLandmarks(targets);
  stats_.num_fused +=
      matcher_.Fuse(map_, keyframe, candidates, options_.fuse_radius);
  for (const auto& landmark : keyframe->landmarks()) {
    if (landmark == nullptr || landmark->bad) continue;
    landmark->UpdateDescriptor();
    landmark->UpdateNormalAndDepth();
  }
  keyframe->UpdateConnections();
}

// ORB-SLAM2's KeyFrameCulling: a keyframe whose close landmarks are mostly
// seen by 3 other keyframes at the same or a finer scale is redundant.
void LocalMapper::CullKeyframes(Keyframe* keyframe) {
  for (Keyframe* candidate : keyframe->Covisibles()) {
    if (candidate->bad || candidate->protect_count > 0 ||
        candidate->parent() == nullptr) {
      continue;
    }
    const FrameFeatures& f = candidate->features();
    const double close = candidate->camera().close_depth_m;
    int total = 0;
    int redundant = 0;
    for (size_t i = 0; i < candidate->size(); ++i) {
      const auto& landmark = candidate->landmark(i);
      if (landmark == nullptr || landmark->bad) continue;
      if (candidate->camera().IsStereo() &&
          (f.depth[i] > close || f.depth[i] < 0)) {
        continue;
      }
      ++total;
      if (landmark->observations().size() <= 3) continue;
      const int level = f.octave(i);
      int seen_by = 0;
      for (const auto& [kf_id, obs] : landmark->observations()) {
        if (obs.keyframe == candidate) continue;
        if (obs.keyframe->features().octave(obs.feature) <= level + 1 &&
            ++seen_by >= 3) {
          break;
        }
      }
      if (seen_by >= 3) ++redundant;
    }
    if (total > 0 && redundant > options_.redundant_fraction * total) {
      const uint64_t id = candidate->id();
      if (map_->EraseKeyframe(candidate->shared_from_this())) {
        stats_.num_culled_keyframes++;
        if (on_culled_) on_culled_(id);
      }
    }
  }
}

}  // namespace dcslam
