// Per-image poses of a sparse model for export: which images (one camera),
// when they were taken, and the tables written from them (TUM, CSV, the GIS
// pose table with omega/phi/kappa). docs/dense_mvs.md defines the formats.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/geometry/trajectory.h"
#include "colmap_ext/scene/reconstruction.h"

namespace dcslam {

// Images of `rec` chosen by `selector`, by image id:
//   ""           every image (all_if_empty) or every image of the camera
//                with the most images (error if two cameras tie);
//   "<digits>"   every image of that camera id;
//   otherwise    every image whose name starts with it ("cam2/", "cam0/").
// Throws dcslam::Error naming `model_path` if nothing matches.
// `description` (optional) receives a one-line account of the choice.
std::vector<image_t> SelectImages(const Reconstruction& rec,
                                  const std::string& selector,
                                  bool all_if_empty,
                                  const std::string& model_path,
                                  std::string* description = nullptr);

// The time in a file name, by the rule image_importer uses
// (TimestampFromFileStem of the name without its last extension):
// "cam2/data/1700000000000000000.jpg" is integer nanoseconds,
// "1700000000.25.png" decimal seconds; nullopt for other names.
std::optional<int64_t> TimestampFromImageName(const std::string& name);

enum class TimeSource { kNone, kDatabase, kFileName };
std::string TimeSourceName(TimeSource source);

struct ImageTimes {
  TimeSource source = TimeSource::kNone;
  std::map<image_t, int64_t> timestamp_ns;  // Empty for kNone.
};

// Name times whose median interval is below this are frame counters.
constexpr int64_t kMinNameFrameIntervalNs = 1000;

// Times of `images`: from the database's dcslam_image_times if
// database_path is set (every image must have one, found by name), else
// from numeric file names if every image has one and they are not frame
// counters (kMinNameFrameIntervalNs), else kNone. Throws
// dcslam::Error naming the database or the image for missing times.
ImageTimes ResolveImageTimes(const Reconstruction& rec,
                             const std::vector<image_t>& images,
                             const std::string& database_path);

// world_from_cam of each image at its time, sorted by time. Throws
// dcslam::Error (naming `model_path`) without times or if two images share
// a timestamp, which a TUM file cannot hold.
std::vector<TimedPose> ImageTrajectory(const Reconstruction& rec,
                                       const std::vector<image_t>& images,
                                       const ImageTimes& times,
                                       const std::string& model_path);

// "timestamp_ns,tx,ty,tz,qw,qx,qy,qz" then one row per pose; numbers are
// written with the shortest text that reads back exactly.
std::string TrajectoryCsvString(const std::vector<TimedPose>& poses);

// Photogrammetric angles in degrees: world_from_photo = Rx(omega) *
// Ry(phi) * Rz(kappa), where the photo frame is x right, y up the image, z
// out of the lens towards the viewer (COLMAP's camera frame turned 180
// degrees about x). A nadir image whose top points to +y has all three 0.
struct OmegaPhiKappa {
  double omega_deg = 0.0;
  double phi_deg = 0.0;
  double kappa_deg = 0.0;
};
OmegaPhiKappa OmegaPhiKappaFromWorldFromCam(const Eigen::Matrix3d& rotation);
Eigen::Matrix3d WorldFromCamFromOmegaPhiKappa(const OmegaPhiKappa& angles);

// The GIS pose table (CSV with header): name, timestamp_ns, time_utc
// (FormatIso8601Ns; both empty without times), camera centre x,y,z,
// world_from_cam quaternion qw,qx,qy,qz, omega/phi/kappa in degrees,
// num_points3D. Rows by time if known, else by name.
std::string PoseTableString(const Reconstruction& rec,
                            const std::vector<image_t>& images,
                            const ImageTimes& times);

}  // namespace dcslam
