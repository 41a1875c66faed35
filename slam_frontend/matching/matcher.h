// Descriptor searches of the localization SLAM (ORB-SLAM2's ORBmatcher):
// projection searches for tracking, bag-of-words searches through the
// vocabulary's direct index, epipolar search for triangulation and landmark
// fusion for local mapping and loop closing.
//
// Common rules: candidates are scanned in index order and ties go to the
// lowest index, so results are deterministic. A feature "has a landmark"
// when its slot holds a landmark that is not bad. The projection searches
// into a SlamFrame never replace a landmark that has observations; a
// temporary one (no observations, e.g. stereo visual-odometry points) may be
// replaced. Keyframe/landmark calls need the caller to hold the map mutex.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "slam_frontend/map/frame.h"
#include "slam_frontend/map/keyframe.h"
#include "slam_frontend/map/landmark.h"
#include "slam_frontend/map/map.h"
#include "slam_frontend/map/slam_camera.h"

namespace dcslam {

struct MatcherOptions {
  int th_high = 100;  // Of 256 bits: projection searches.
  int th_low = 50;    // BoW / triangulation / fusion searches.
  // Rotation-consistency histogram: keep the 3 most voted bins (ORB-SLAM).
  bool check_orientation = true;
  int histogram_bins = 30;
  // Best / second-best ratio among the epipolar-consistent candidates of
  // SearchForTriangulation (ORB-SLAM2 builds that matcher with 0.6).
  float triangulation_nn_ratio = 0.6f;
  void Check() const;
};

// A landmark's expected appearance in a frame (ORB-SLAM2 Frame::isInFrustum).
struct ProjectedLandmark {
  std::shared_ptr<Landmark> landmark;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // Undistorted px.
  double u_right = -1;  // Predicted right u for stereo cameras, else -1.
  int predicted_level = 0;
  double view_cos = 1;  // cos between the viewing ray and the normal.
};

// Returns false if the landmark is null or bad, behind the camera, outside
// the undistorted image, outside [0.8 * min_distance, 1.2 * max_distance],
// or seen at view_cos < min_view_cos (ORB-SLAM uses 0.5). The normal is
// normalized here (Landmark keeps the mean of unit rays, which is shorter
// than 1). `projected` may be filled even when false is returned.
bool ProjectLandmark(const SlamCamera& camera, const Rigid3d& cam_from_world,
                     const std::shared_ptr<Landmark>& landmark,
                     double min_view_cos, ProjectedLandmark* projected);

class Matcher {
 public:
  explicit Matcher(const MatcherOptions& options);
  const MatcherOptions& options() const { return options_; }

  // Motion-model tracking (ORB-SLAM2 SearchByProjection(Frame&, const
  // Frame&, th, mono)): projects the last frame's non-outlier landmarks into
  // `current` with current->cam_from_world (the prediction), searching
  // radius_factor * scales[last octave] around it. For stereo, forward
  // motion (> baseline along the last view axis) allows only levels >= the
  // last octave, backward motion only levels <= it, otherwise +-1 level.
  // Stereo features must also agree on u_right within the radius.
  // th_high, orientation check. Sizes current->landmarks/outlier if needed
  // and fills them; returns the number of new matches.
  int SearchByProjection(const SlamFrame& last, float radius_factor,
                         SlamFrame* current) const;

  // Local-map tracking (ORB-SLAM2 SearchByProjection(Frame&,
  // vector<MapPoint*>, th)): radius = th * (view_cos > 0.998 ? 2.5 : 4.0) *
  // scales[predicted_level], levels [predicted_level - 1, predicted_level],
  // th_high, ratio test nn_ratio between best and second (only when both are
  // at the same level), no orientation check. Returns new matches.
  int SearchByProjection(const std::vector<ProjectedLandmark>& candidates,
                         float th, float nn_ratio, SlamFrame* frame) const;

  // Reference-keyframe tracking through the BoW direct index (both feature
  // vectors must exist, has_bow). th_low, ratio test, orientation check.
  // Fills the frame's free slots with the keyframe's non-bad landmarks
  // (call frame->ResetMatches() first for ORB-SLAM2's fresh matching).
  // Returns new matches.
  int SearchByBow(const Keyframe& keyframe, float nn_ratio, SlamFrame* frame) const;

  // Loop detection between keyframes: (*matches)[i] (size a.size()) = the
  // landmark of b matched to feature i of a (which must have a landmark), or
  // nullptr. Each landmark slot of b is used at most once. Returns matches.
  int SearchByBow(const Keyframe& a, const Keyframe& b, float nn_ratio,
                  std::vector<std::shared_ptr<Landmark>>* matches) const;

  // New-landmark triangulation candidates between two keyframes: features
  // without landmarks in both, through the BoW direct index, th_low, the
  // triangulation ratio test, squared epipolar distance (in kf2) < 3.84 *
  // sigma2(level of kf2's feature) with the fundamental matrix of their
  // poses, and, when neither feature is stereo (ORB-SLAM2), kf2 features
  // within sqrt(100 * scale) px of the epipole are rejected. One-to-one
  // (a kf2 feature claimed twice keeps the lower distance), orientation
  // check. Output pairs (feature in kf1, feature in kf2), sorted by the
  // first. Returns the number of pairs.
  int SearchForTriangulation(
      const Keyframe& kf1, const Keyframe& kf2,
      std::vector<std::pair<uint32_t, uint32_t>>* matches) const;

  // Fuses `landmarks` into `keyframe` (ORB-SLAM2 Fuse(KF, vector<MP>, th)):
  // project with keyframe->cam_from_world, radius th * scales[predicted
  // level], levels [level - 1, level], reprojection chi2 gate (5.99 mono /
  // 7.8 stereo, scaled by the feature's inv_sigma2), best descriptor <=
  // th_low. If the feature has a landmark, the one with more observations
  // survives (Map::ReplaceLandmark; on a tie the candidate, as ORB-SLAM2;
  // the survivor's normal and depth are updated), else the landmark is
  // associated (Map::Associate, UpdateDescriptor, UpdateNormalAndDepth).
  // Landmarks already observed by the keyframe (or made bad by an earlier
  // fusion in the same call) are skipped. Caller holds the map mutex.
  // Returns the fused count.
  int Fuse(Map* map, Keyframe* keyframe,
           const std::vector<std::shared_ptr<Landmark>>& landmarks,
           float th) const;

  // Loop correction (ORB-SLAM2 Fuse(KF, Scw, ...)) with an explicit pose:
  // like Fuse without the chi2 gate; if the best feature already has a
  // landmark, (existing, candidate) is appended to *replace (the caller
  // then runs map->ReplaceLandmark(existing, candidate)) instead of
  // replacing; otherwise the candidate is associated. `map` is unused
  // (associations go through the static Map::Associate) but kept for
  // symmetry. Returns the count of both.
  int FuseWithPose(
      Map* map, Keyframe* keyframe, const Rigid3d& cam_from_world,
      const std::vector<std::shared_ptr<Landmark>>& landmarks, float th,
      std::vector<std::pair<std::shared_ptr<Landmark>,
                            std::shared_ptr<Landmark>>>* replace) const;

  // Loop: projects landmarks with an explicit pose into keyframe (radius th
  // * scales[level], levels [level - 1, level], th_low), skipping landmarks
  // already in *matches and features already matched; fills *matches (size
  // keyframe.size(); an empty vector is sized). Returns new matches.
  int SearchByProjection(
      const Keyframe& keyframe, const Rigid3d& cam_from_world,
      const std::vector<std::shared_ptr<Landmark>>& landmarks, float th,
      std::vector<std::shared_ptr<Landmark>>* matches) const;

 private:
  MatcherOptions options_;
};

}  // namespace dcslam
