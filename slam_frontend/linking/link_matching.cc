#include "slam_frontend/linking/link_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace link_internal {
namespace {

constexpr int kBorderSamples = 16;  // Per image side.

struct Tentative {
  size_t landmark = 0;
  point2D_t keypoint = 0;
  int distance = 0;
};

// Pixel of a world point, if in front of the camera and inside the image.
// The normalized-plane box guards against the fold-back of polynomial
// distortion far outside the image.
bool Project(const CameraView& view, const Rigid3d& cam_from_world,
             const Eigen::Vector3d& xyz, Eigen::Vector2d* pixel) {
  const Eigen::Vector3d in_cam = cam_from_world * xyz;
  if (!(in_cam.z() > 0)) return false;
  const Eigen::Vector2d n = in_cam.head<2>() / in_cam.z();
  if ((n.array() < view.min_normalized.array()).any() ||
      (n.array() > view.max_normalized.array()).any()) {
    return false;
  }
  *pixel = view.camera->ImgFromCam(in_cam);
  return pixel->x() >= 0 && pixel->y() >= 0 &&
         pixel->x() < static_cast<double>(view.camera->width) &&
         pixel->y() < static_cast<double>(view.camera->height);
}

bool Available(const LinkImage& image, point2D_t keypoint, int64_t group,
               const std::vector<LinkLandmark>& landmarks) {
  const int own = image.landmark_of_keypoint[keypoint];
  return own < 0 || !landmarks[own].HasGroup(group);
}

// ORB-SLAM's SearchByProjection for one image: per landmark the best
// keypoint within `radius` of its projection (distance and ratio tests),
// then one landmark per keypoint (the smallest distance).
std::vector<Tentative> Search(const LinkImage& image, int64_t group,
                              const Rigid3d& cam_from_world,
                              const std::vector<size_t>& candidates,
                              const std::vector<LinkLandmark>& landmarks,
                              double radius,
                              const FragmentLinkerOptions& options) {
  std::vector<Tentative> found;
  const double radius2 = radius * radius;
  for (size_t li : candidates) {
    const LinkLandmark& landmark = landmarks[li];
    Eigen::Vector2d pixel;
    if (!Project(*image.view, cam_from_world, landmark.xyz, &pixel)) continue;
    int best = std::numeric_limits<int>::max(), second = best;
    point2D_t best_keypoint = 0;
    for (uint32_t k : image.grid->FeaturesInArea(static_cast<float>(pixel.x()),
                                                 static_cast<float>(pixel.y()),
                                                 static_cast<float>(radius))) {
      if ((image.image->points2D[k].xy - pixel).squaredNorm() > radius2 ||
          !Available(image, k, group, landmarks)) {
        continue;
      }
      const int d = HammingDistance(landmark.descriptor, image.descriptors[k]);
      if (d < best) {
        second = best;
        best = d;
        best_keypoint = k;
      } else if (d < second) {
        second = d;
      }
    }
    if (best > options.max_descriptor_distance) continue;
    if (second != std::numeric_limits<int>::max() &&
        !(best < options.lowe_ratio * second)) {
      continue;
    }
    found.push_back({li, best_keypoint, best});
  }
  std::sort(found.begin(), found.end(),
            [](const Tentative& a, const Tentative& b) {
              if (a.keypoint != b.keypoint) return a.keypoint < b.keypoint;
              if (a.distance != b.distance) return a.distance < b.distance;
              return a.landmark < b.landmark;
            });
  std::vector<Tentative> unique;
  for (const Tentative& t : found) {
    if (unique.empty() || unique.back().keypoint != t.keypoint) {
      unique.push_back(t);
    }
  }
  return unique;
}

// OpenCV works on object points relative to their centroid (world
// coordinates may be large): cam = R (x - c) + t', so t = t' - R c.
struct PnPInput {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalized;
};

void ToCv(const Rigid3d& pose, const Eigen::Vector3d& centre, cv::Mat* rvec,
          cv::Mat* tvec) {
  const Eigen::Vector3d r = LogSO3(pose.rotation);
  const Eigen::Vector3d t = pose.translation + pose.rotation * centre;
  *rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
  *tvec = (cv::Mat_<double>(3, 1) << t.x(), t.y(), t.z());
}

Rigid3d FromCv(const cv::Mat& rvec, const cv::Mat& tvec,
               const Eigen::Vector3d& centre) {
  const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1),
                          rvec.at<double>(2));
  const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1),
                          tvec.at<double>(2));
  const Eigen::Quaterniond q = ExpSO3(r);
  return Rigid3d(q, t - q * centre);
}

bool IsFinite(const Rigid3d& pose) {
  return pose.translation.allFinite() && pose.rotation.coeffs().allFinite();
}

PnPInput MakePnPInput(const LinkImage& image,
                      const std::vector<Tentative>& matches,
                      const std::vector<LinkLandmark>& landmarks) {
  PnPInput input;
  for (const Tentative& t : matches) input.centre += landmarks[t.landmark].xyz;
  if (!matches.empty()) input.centre /= static_cast<double>(matches.size());
  for (const Tentative& t : matches) {
    const Eigen::Vector3d x = landmarks[t.landmark].xyz - input.centre;
    const Eigen::Vector2d n =
        image.view->camera->CamFromImg(image.image->points2D[t.keypoint].xy);
    input.object.emplace_back(x.x(), x.y(), x.z());
    input.normalized.emplace_back(n.x(), n.y());
  }
  return input;
}

// RANSAC PnP (AP3P samples, OpenCV's fixed-seed RANSAC) on undistorted
// normalized coordinates. False if it fails or finds too few inliers.
bool RansacPose(const LinkImage& image, const std::vector<Tentative>& matches,
                const std::vector<LinkLandmark>& landmarks,
                const FragmentLinkerOptions& options, Rigid3d* pose) {
  const PnPInput input = MakePnPInput(image, matches, landmarks);
  cv::Mat rvec, tvec;
  std::vector<int> inliers;
  try {
    const bool ok = cv::solvePnPRansac(
        input.object, input.normalized, cv::Mat::eye(3, 3, CV_64F),
        cv::noArray(), rvec, tvec, false, options.ransac_iterations,
        options.max_reprojection_error_px / image.view->focal_px,
        options.ransac_confidence, inliers, cv::SOLVEPNP_AP3P);
    if (!ok || static_cast<int>(inliers.size()) < options.min_pose_inliers) {
      return false;
    }
  } catch (const cv::Exception&) {
    return false;  // Degenerate samples.
  }
  *pose = FromCv(rvec, tvec, input.centre);
  return IsFinite(*pose);
}

// Levenberg-Marquardt on the normalized reprojection error.
void RefinePose(const LinkImage& image, const std::vector<Tentative>& matches,
                const std::vector<LinkLandmark>& landmarks, Rigid3d* pose) {
  if (matches.size() < 4) return;
  const PnPInput input = MakePnPInput(image, matches, landmarks);
  cv::Mat rvec, tvec;
  ToCv(*pose, input.centre, &rvec, &tvec);
  try {
    cv::solvePnPRefineLM(input.object, input.normalized,
                         cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec, tvec);
  } catch (const cv::Exception&) {
    return;
  }
  const Rigid3d refined = FromCv(rvec, tvec, input.centre);
  if (IsFinite(refined)) *pose = refined;
}

// Pixel reprojection errors (infinite behind the camera).
std::vector<double> ErrorsPx(const LinkImage& image, const Rigid3d& pose,
                             const std::vector<Tentative>& matches,
                             const std::vector<LinkLandmark>& landmarks) {
  std::vector<double> errors;
  for (const Tentative& t : matches) {
    const Eigen::Vector3d in_cam = pose * landmarks[t.landmark].xyz;
    errors.push_back(in_cam.z() > 0 ? (image.view->camera->ImgFromCam(in_cam) -
                                       image.image->points2D[t.keypoint].xy)
                                          .norm()
                                    : std::numeric_limits<double>::infinity());
  }
  return errors;
}

std::vector<Tentative> Within(const std::vector<Tentative>& matches,
                              const std::vector<double>& errors,
                              double max_error) {
  std::vector<Tentative> kept;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (errors[i] <= max_error) kept.push_back(matches[i]);
  }
  return kept;
}

// Keeps the matches within the error bound after one refinement on them.
std::vector<Tentative> RefineAndGate(const LinkImage& image,
                                     const std::vector<Tentative>& matches,
                                     const std::vector<LinkLandmark>& landmarks,
                                     double max_error, Rigid3d* pose) {
  std::vector<Tentative> kept =
      Within(matches, ErrorsPx(image, *pose, matches, landmarks), max_error);
  RefinePose(image, kept, landmarks, pose);
  return Within(matches, ErrorsPx(image, *pose, matches, landmarks), max_error);
}

bool PlausibleShift(const Rigid3d& estimate, const Rigid3d& prior,
                    const FragmentLinkerOptions& options) {
  const double shift =
      (estimate.Inverse().translation - prior.Inverse().translation).norm();
  const double angle =
      RotationAngleDeg(estimate.rotation * prior.rotation.conjugate());
  return shift <= options.max_pose_shift_m &&
         angle <= options.max_pose_rotation_deg;
}

}  // namespace

bool LinkLandmark::HasGroup(int64_t group) const {
  return std::binary_search(groups.begin(), groups.end(), group);
}

CameraView MakeCameraView(const Camera& camera) {
  CameraView view;
  view.camera = &camera;
  view.focal_px = camera.MeanFocalLength();
  const double w = static_cast<double>(camera.width);
  const double h = static_cast<double>(camera.height);
  for (int i = 0; i <= kBorderSamples; ++i) {
    const double t = static_cast<double>(i) / kBorderSamples;
    for (const Eigen::Vector2d& pixel :
         {Eigen::Vector2d(t * w, 0), Eigen::Vector2d(t * w, h),
          Eigen::Vector2d(0, t * h), Eigen::Vector2d(w, t * h)}) {
      view.border.push_back(camera.CamFromImg(pixel));
    }
  }
  Eigen::Vector2d lo = view.border[0], hi = view.border[0];
  for (const Eigen::Vector2d& n : view.border) {
    lo = lo.cwiseMin(n);
    hi = hi.cwiseMax(n);
  }
  DCSLAM_CHECK(
      lo.allFinite() && hi.allFinite() && (hi.array() > lo.array()).all(),
      "camera " << camera.camera_id << ": cannot undistort its image border");
  const Eigen::Vector2d pad = 0.05 * (hi - lo);
  view.min_normalized = lo - pad;
  view.max_normalized = hi + pad;
  return view;
}

OrbDescriptor DistinctiveDescriptor(
    const std::vector<OrbDescriptor>& descriptors) {
  DCSLAM_CHECK(!descriptors.empty(), "DistinctiveDescriptor: no descriptors");
  const size_t n = descriptors.size();
  if (n <= 2) return descriptors[0];
  size_t best = 0;
  int best_median = std::numeric_limits<int>::max();
  std::vector<int> row(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      row[j] = HammingDistance(descriptors[i], descriptors[j]);
    }
    std::nth_element(row.begin(), row.begin() + (n - 1) / 2, row.end());
    const int median = row[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      best = i;
    }
  }
  return descriptors[best];
}

void FrustumBox(const LinkImage& image, double pad_m, Eigen::Vector3d* lo,
                Eigen::Vector3d* hi) {
  const Rigid3d world_from_cam = image.image->cam_from_world.Inverse();
  *lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  *hi = -*lo;
  for (const double depth : {image.min_depth, image.max_depth}) {
    for (const Eigen::Vector2d& n : image.view->border) {
      const Eigen::Vector3d x = world_from_cam * (depth * n.homogeneous());
      *lo = lo->cwiseMin(x);
      *hi = hi->cwiseMax(x);
    }
  }
  *lo = lo->array() - pad_m;
  *hi = hi->array() + pad_m;
}

UnitOutcome MatchUnit(const LinkImage& image, int64_t group,
                      const std::vector<size_t>& candidates,
                      const std::vector<LinkLandmark>& landmarks,
                      const FragmentLinkerOptions& options) {
  UnitOutcome outcome;
  const Rigid3d& prior = image.image->cam_from_world;
  const std::vector<Tentative> wide =
      Search(image, group, prior, candidates, landmarks,
             options.search_radius_px, options);
  outcome.num_candidate_matches = static_cast<int>(wide.size());
  if (static_cast<int>(wide.size()) < options.min_pose_inliers) return outcome;
  outcome.tried = true;
  Rigid3d pose;
  if (!RansacPose(image, wide, landmarks, options, &pose)) return outcome;
  const double max_error = options.max_reprojection_error_px;
  std::vector<Tentative> kept =
      RefineAndGate(image, wide, landmarks, max_error, &pose);
  if (options.guided_search_radius_px > 0 &&
      static_cast<int>(kept.size()) >= options.min_pose_inliers) {
    const Rigid3d stage1 = pose;
    std::vector<Tentative> guided =
        Search(image, group, pose, candidates, landmarks,
               options.guided_search_radius_px, options);
    guided = RefineAndGate(image, guided, landmarks, max_error, &pose);
    if (guided.size() >= kept.size()) {
      kept = std::move(guided);
    } else {
      pose = stage1;
    }
  }
  if (static_cast<int>(kept.size()) < options.min_pose_inliers) return outcome;
  if (!PlausibleShift(pose, prior, options)) {
    outcome.rejected_shift = true;
    return outcome;
  }
  outcome.validated = true;
  const std::vector<double> errors = ErrorsPx(image, pose, kept, landmarks);
  for (size_t i = 0; i < kept.size(); ++i) {
    outcome.matches.push_back({image.image->image_id, kept[i].keypoint,
                               kept[i].landmark, group, errors[i]});
  }
  return outcome;
}

}  // namespace link_internal
}  // namespace dcslam
