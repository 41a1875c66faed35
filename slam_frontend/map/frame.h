// One stereo frame: its features (immutable once built and shared with the
// keyframe made from it) and the tracking state (pose, landmark matches).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/features/keypoint_grid.h"
#include "slam_frontend/features/orb_extractor.h"
#include "slam_frontend/map/slam_camera.h"
#include "slam_frontend/optimization/observation.h"

namespace dcslam {

class Keyframe;
class Landmark;

struct FrameFeatures {
  std::vector<OrbKeypoint> keypoints;   // Raw pixels, left image.
  std::vector<Eigen::Vector2f> points;  // Undistorted pixels.
  std::vector<float> u_right;           // < 0: no stereo match.
  std::vector<float> depth;             // < 0: no stereo match.
  std::vector<OrbDescriptor> descriptors;
  std::unique_ptr<KeypointGrid> grid;  // Over `points`.
  // Filled once, before the features are shared (keyframes always have it;
  // frames only when reference-keyframe tracking needs it).
  BowVector bow;
  FeatureVector feature_vector;
  bool has_bow = false;

  size_t size() const { return keypoints.size(); }
  bool HasStereo(size_t i) const { return depth[i] > 0.f; }
  int octave(size_t i) const { return keypoints[i].octave; }
  std::vector<uint32_t> FeaturesInArea(float x, float y, float radius,
                                       int min_level = -1,
                                       int max_level = -1) const {
    return grid->FeaturesInArea(x, y, radius, min_level, max_level);
  }
};

// Fills features->bow and feature_vector once (no-op if has_bow), with the
// direct index a few levels above the leaves, as the matcher expects.
void ComputeBow(const Vocabulary& vocabulary, FrameFeatures* features);

// The measurement of feature i for the optimizers (undistorted pixel,
// right-image u or -1, information of its pyramid level).
Observation FeatureObservation(const SlamCamera& camera,
                               const FrameFeatures& features, size_t i);

// (depth, index) of the features with a stereo depth, nearest first.
std::vector<std::pair<float, uint32_t>> StereoFeaturesByDepth(
    const FrameFeatures& features);

// Builds the per-feature arrays and the grid from extracted features and
// stereo matches.
std::shared_ptr<FrameFeatures> MakeFrameFeatures(
    const SlamCamera& camera, const OrbFeatures& left,
    const std::vector<float>& u_right, const std::vector<float>& depth);

struct SlamFrame {
  uint64_t index = 0;  // Position in the input sequence.
  int64_t timestamp_ns = 0;
  std::shared_ptr<const SlamCamera> camera;
  std::shared_ptr<FrameFeatures> features;

  bool has_pose = false;
  Rigid3d cam_from_world;
  // Per feature: the matched landmark (nullptr if none) and whether pose
  // optimization rejected the match.
  std::vector<std::shared_ptr<Landmark>> landmarks;
  std::vector<char> outlier;
  std::shared_ptr<Keyframe> reference_keyframe;

  size_t size() const { return features->size(); }
  void ResetMatches() {
    landmarks.assign(size(), nullptr);
    outlier.assign(size(), 0);
  }
  Eigen::Vector3d Center() const {
    return cam_from_world.Inverse().translation;
  }
  // World point of a feature with a stereo depth.
  Eigen::Vector3d UnprojectStereo(size_t i) const;
  int NumTrackedLandmarks() const;
};

}  // namespace dcslam
