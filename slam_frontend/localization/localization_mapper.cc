#include "slam_frontend/localization/localization_mapper.h"

#include <cmath>
#include <exception>
#include <thread>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/localization/bounded_queue.h"

namespace dcslam {

void LocalizationMapperOptions::Check() const {
  DCSLAM_CHECK(num_features >= 0, "Localization.num_features must be >= 0");
  DCSLAM_CHECK(motion_model_radius_px >= 0,
               "Localization.motion_model_radius_px must be >= 0");
  DCSLAM_CHECK(keyframe_interval_s > 0,
               "Localization.keyframe_interval_s must be > 0");
  DCSLAM_CHECK(registration_gap_s >= 0,
               "Localization.registration_gap_s must be >= 0");
  DCSLAM_CHECK(close_depth_baselines > 0,
               "Localization.close_depth_baselines must be > 0");
  stereo.Check();
  mapping.Check();
  loop.Check();
}

void ResolveForCamera(int width, int height, double fps,
                      LocalizationMapperOptions* options) {
  DCSLAM_CHECK(width > 0 && height > 0,
               "bad image size " << width << "x" << height);
  DCSLAM_CHECK(fps > 0, "bad frame rate " << fps);
  if (options->num_features > 0) {
    options->extractor.max_num_features = options->num_features;
  } else {
    const double area_ratio = width * height / (640.0 * 360.0);
    options->extractor.max_num_features = static_cast<int>(std::lround(
        std::min(2000.0, std::max(1000.0, 1000.0 * std::sqrt(area_ratio)))));
  }
  TrackerOptions& tracking = options->tracking;
  tracking.feature_budget = options->extractor.max_num_features;
  tracking.motion_model_radius_px = options->motion_model_radius_px > 0
                                        ? options->motion_model_radius_px
                                        : std::max(7.0, 7.0 * width / 752.0);
  tracking.max_frames_between_keyframes = std::max(
      1, static_cast<int>(std::lround(options->keyframe_interval_s * fps)));
  tracking.max_registration_gap_frames =
      static_cast<int>(std::lround(options->registration_gap_s * fps));
}

std::shared_ptr<const SlamCamera> MakeSlamCamera(
    const Camera& left, const Rigid3d& left_from_right,
    const OrbExtractorOptions& extractor, double close_depth_baselines) {
  auto camera = std::make_shared<SlamCamera>();
  camera->camera = left;
  camera->width = static_cast<int>(left.width);
  camera->height = static_cast<int>(left.height);
  camera->pinhole.fx = left.FocalLengthX();
  camera->pinhole.fy = left.FocalLengthY();
  camera->pinhole.cx = left.PrincipalPointX();
  camera->pinhole.cy = left.PrincipalPointY();
  const Eigen::Vector3d t = left_from_right.translation;
  const double angle =
      Eigen::AngleAxisd(left_from_right.rotation).angle() * 180.0 / M_PI;
  DCSLAM_CHECK(t.x() > 0 && std::abs(t.y()) < 1e-3 * t.x() &&
                   std::abs(t.z()) < 1e-3 * t.x() && angle < 0.01,
               "the stereo pair is not rectified (cam0_from_cam1 translation "
                   << t.transpose() << " m, rotation " << angle
                   << " deg); rectify it first");
  camera->pinhole.baseline_m = t.x();
  camera->min_x = 0.f;
  camera->min_y = 0.f;
  camera->max_x = static_cast<float>(left.width);
  camera->max_y = static_cast<float>(left.height);
  const OrbExtractor orb(extractor);
  camera->scale_factor = extractor.scale_factor;
  camera->scales = orb.scales();
  camera->inv_sigma2 = orb.inv_sigma2();
  camera->close_depth_m = close_depth_baselines * t.x();
  return camera;
}

Rigid3d FrameRecord::CamFromWorld() const {
  return cam_from_reference * reference_keyframe->CurrentCamFromWorld();
}

std::vector<TimedPose> LocalizationRun::TrackedPoses() const {
  std::vector<TimedPose> poses;
  for (const FrameRecord& frame : frames) {
    if (!frame.tracked) continue;
    poses.push_back({frame.timestamp_ns, frame.CamFromWorld().Inverse()});
  }
  return poses;
}

Trajectory LocalizationRun::ToTrajectory() const {
  Trajectory trajectory;
  bool gap = false;
  int submap = -1;
  for (const FrameRecord& frame : frames) {
    if (!frame.tracked) {
      gap = true;
      continue;
    }
    bool break_before = gap;
    if (frame.submap_id != submap && submap >= 0 &&
        map->FrameGroup(frame.submap_id) != map->FrameGroup(submap)) {
      break_before = true;
    }
    trajectory.Add(frame.timestamp_ns, frame.CamFromWorld().Inverse(),
                   break_before);
    gap = false;
    submap = frame.submap_id;
  }
  return trajectory;
}

std::vector<std::pair<int64_t, int64_t>> LocalizationRun::LostSpans() const {
  std::vector<std::pair<int64_t, int64_t>> spans;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].tracked) continue;
    size_t j = i;
    while (j + 1 < frames.size() && !frames[j + 1].tracked) ++j;
    spans.emplace_back(frames[i].timestamp_ns, frames[j].timestamp_ns);
    i = j;
  }
  return spans;
}

}  // namespace dcslam
