#include "slam_frontend/map/frame.h"

#include <algorithm>

#include "slam_frontend/features/undistort.h"
#include "slam_frontend/map/landmark.h"

namespace dcslam {

std::shared_ptr<FrameFeatures> MakeFrameFeatures(
    const SlamCamera& camera, const OrbFeatures& left,
    const std::vector<float>& u_right, const std::vector<float>& depth) {
  auto features = std::make_shared<FrameFeatures>();
  features->keypoints = left.keypoints;
  features->descriptors = left.descriptors;
  features->points = UndistortKeypoints(camera.camera, left.keypoints);
  const size_t n = left.keypoints.size();
  features->u_right =
      u_right.size() == n ? u_right : std::vector<float>(n, -1.f);
  features->depth = depth.size() == n ? depth : std::vector<float>(n, -1.f);
  std::vector<int> octaves(n);
  for (size_t i = 0; i < n; ++i) octaves[i] = left.keypoints[i].octave;
  features->grid = std::make_unique<KeypointGrid>(features->points, octaves,
                                                  camera.width, camera.height);
  return features;
}

void ComputeBow(const Vocabulary& vocabulary, FrameFeatures* features) {
  if (features->has_bow) return;
  const int levels_up = std::max(1, vocabulary.depth() - 2);
  vocabulary.Transform(features->descriptors, &features->bow,
                       &features->feature_vector, levels_up);
  features->has_bow = true;
}

Observation FeatureObservation(const SlamCamera& camera,
                               const FrameFeatures& features, size_t i) {
  Observation obs;
  obs.uv = features.points[i].cast<double>();
  obs.u_right = features.u_right[i];
  obs.inv_sigma2 = camera.inv_sigma2[features.octave(i)];
  return obs;
}

std::vector<std::pair<float, uint32_t>> StereoFeaturesByDepth(
    const FrameFeatures& features) {
  std::vector<std::pair<float, uint32_t>> by_depth;
  for (uint32_t i = 0; i < features.size(); ++i) {
    if (features.HasStereo(i)) by_depth.emplace_back(features.depth[i], i);
  }
  std::sort(by_depth.begin(), by_depth.end());
  return by_depth;
}

Eigen::Vector3d SlamFrame::UnprojectStereo(size_t i) const {
  const Eigen::Vector3d point_cam =
      camera->Unproject(features->points[i].cast<double>(), features->depth[i]);
  return cam_from_world.Inverse() * point_cam;
}

int SlamFrame::NumTrackedLandmarks() const {
  int count = 0;
  for (size_t i = 0; i < landmarks.size(); ++i) {
    if (landmarks[i] != nullptr && !outlier[i]) ++count;
  }
  return count;
}

}  // namespace dcslam
