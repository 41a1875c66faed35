// Internals of the fragment linker (include only from slam_frontend/linking):
// the per-image and per-landmark data it prepares, and the guided matching
// with pose validation of one image against one other group's landmarks.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"
#include "colmap_ext/scene/reconstruction.h"
#include "slam_frontend/features/keypoint_grid.h"
#include "slam_frontend/features/orb_descriptor.h"
#include "slam_frontend/linking/fragment_linker.h"

namespace dcslam {
namespace link_internal {

// A camera's undistorted view: the bounding box of its image border on the
// normalized plane z = 1, and points along that border there.
struct CameraView {
  const Camera* camera = nullptr;
  Eigen::Vector2d min_normalized, max_normalized;
  std::vector<Eigen::Vector2d> border;  // Normalized.
  double focal_px = 1.0;
};
CameraView MakeCameraView(const Camera& camera);

struct LinkImage {
  const Image* image = nullptr;
  const CameraView* view = nullptr;
  int64_t group = 0;
  std::vector<OrbDescriptor> descriptors;  // Per keypoint.
  std::unique_ptr<KeypointGrid> grid;
  // Per keypoint: index of the landmark it observes, -1 if none.
  std::vector<int> landmark_of_keypoint;
  double min_depth = 0, max_depth = 0;  // Search range along the axis.
};

struct LinkLandmark {
  point3D_t id = kInvalidPoint3DId;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  OrbDescriptor descriptor{};
  // Groups of the images observing it (sorted), and the one whose frame
  // its position is in: the most observations, ties to the first element.
  std::vector<int64_t> groups;
  int64_t frame_group = 0;
  bool HasGroup(int64_t group) const;
};

// A validated match of keypoint (image_id, point2D_idx) to a landmark.
struct Correspondence {
  image_t image_id = kInvalidImageId;
  point2D_t point2D_idx = kInvalidPoint2DIdx;
  size_t landmark = 0;  // Index into the landmark vector.
  int64_t landmark_group = 0;
  double error_px = 0;  // Under the (image, group) pose.
};

struct UnitOutcome {
  bool tried = false;  // Enough descriptor matches for a pose.
  bool validated = false;
  bool rejected_shift = false;
  int num_candidate_matches = 0;
  std::vector<Correspondence> matches;
};

// ORB-SLAM's ComputeDistinctiveDescriptors: the descriptor with the least
// median Hamming distance to the others. `descriptors` must not be empty.
OrbDescriptor DistinctiveDescriptor(
    const std::vector<OrbDescriptor>& descriptors);

// The world box the image may see between its depths, padded by `pad_m`.
void FrustumBox(const LinkImage& image, double pad_m, Eigen::Vector3d* lo,
                Eigen::Vector3d* hi);

// Matches `candidates` (indices into `landmarks`, all of one frame group)
// to the image's keypoints whose landmark (if any) is not already of that
// group, validates them by a pose, and returns the outcome.
UnitOutcome MatchUnit(const LinkImage& image, int64_t group,
                      const std::vector<size_t>& candidates,
                      const std::vector<LinkLandmark>& landmarks,
                      const FragmentLinkerOptions& options);

}  // namespace link_internal
}  // namespace dcslam
