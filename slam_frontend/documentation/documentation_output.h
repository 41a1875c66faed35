// Writes a documentation run into the workspace: the database entries (the
// documentation camera and its dcslam_sensors row, every documentation
// image with ORB keypoints and descriptors, image times, matches and
// two-view geometries of keyframe pairs within a fragment, fragment
// membership, landmark tracks) and one COLMAP model per fragment
// (fragments/<k>/). Model tracks index the database keypoints, so
// `colmap point_triangulator` / `bundle_adjuster` / `mapper` accept them.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/documentation/documentation_mapper.h"

namespace dcslam {

// Documentation landmark ids in dcslam_landmark_tracks are the map's ids
// plus this offset, so they never collide with localization landmarks
// (whose ids count from 0 and stay far below 2^40).
inline constexpr uint64_t kDocumentationLandmarkIdOffset = uint64_t{1} << 40;
// dcslam_fragments.fragment_id of a documentation image that belonged to a
// fragment in an earlier run but not in this one (the database has no
// per-image delete for that table).
inline constexpr int64_t kNoFragment = -1;
inline constexpr sensor_t kDocumentationSensorId = 2;

struct DocumentationOutputOptions {
  // A keyframe pair of a fragment gets matches when it shares this many
  // landmarks.
  int min_pair_landmarks = 15;
  // Sampson error bound of the pose-derived geometry (COLMAP 3.8's default
  // TwoViewGeometry max_error is 4 px) and the inliers a pair needs to be
  // CALIBRATED (COLMAP's min_num_inliers); fewer give DEGENERATE.
  double max_epipolar_error_px = 4.0;
  int min_pair_inliers = 15;
  // Point colours from the image files (decoded at a reduced size); grey
  // otherwise or where an image cannot be read.
  bool sample_colors = true;
  void Check() const;
};

// Workspace paths this command claims (Workspace::ClaimOutputs).
std::vector<std::string> DocumentationOutputs();

// The tracked images of one fragment as a COLMAP model. `image_ids`: image
// index (DocImageRecord::index) -> database image id. points2D are all the
// image's keypoints in database order; points3D are the non-bad landmarks
// observed by >= 2 of its images, coloured grey. The caller holds the map's
// mutex if other threads may still change it.
Reconstruction FragmentModel(const DocumentationRun& run, int fragment_id,
                             const Camera& camera,
                             const std::map<uint64_t, image_t>& image_ids);

// Colours every point from the first image (by id) observing it, read from
// `image_root`/<name>. Returns the names of images that could not be read.
std::vector<std::string> ColorPointsFromImages(const std::string& image_root,
                                               Reconstruction* model);

// Writes everything above into the workspace (database in one transaction,
// replacing this command's earlier documentation rows on a rerun and
// leaving every other row alone). `dataset` supplies cam2's calibration and
// the image files. Returns run.report extended with what was written.
Json WriteDocumentationOutputs(
    const Workspace& workspace, const Dataset& dataset,
    const DocumentationRun& run,
    const DocumentationOutputOptions& options = DocumentationOutputOptions());

}  // namespace dcslam
