// Methods of the plain-data types of dual_bundle_adjuster.h: option and
// input checks, JSON reports.
#include <cmath>

#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/dual_bundle_adjuster.h"

namespace dcslam {
namespace {

bool IsPositive(double x) { return std::isfinite(x) && x > 0; }

bool IsValidRigid(const Rigid3d& pose) {
  return pose.translation.allFinite() && pose.rotation.coeffs().allFinite() &&
         pose.rotation.norm() > 1e-6;
}

}  // namespace

void CheckDualBundleInput(const DualBundleInput& input,
                          const Reconstruction& model) {
  DCSLAM_CHECK(!model.images.empty(), "AdjustDualBundle: empty model");
  DCSLAM_CHECK(input.localization != nullptr && input.localization->size() >= 2,
               "AdjustDualBundle: need a localization trajectory with >= 2 "
               "poses");
  DCSLAM_CHECK(IsPositive(input.extrinsic_sigma_m) &&
                   IsPositive(input.extrinsic_sigma_deg) &&
                   IsPositive(input.time_offset_sigma_s),
               "AdjustDualBundle: prior sigmas must be positive, got "
                   << input.extrinsic_sigma_m << " m, "
                   << input.extrinsic_sigma_deg << " deg, "
                   << input.time_offset_sigma_s << " s");
  DCSLAM_CHECK(IsValidRigid(input.cam0_from_cam2_prior) &&
                   (!input.cam0_from_cam2_initial ||
                    IsValidRigid(*input.cam0_from_cam2_initial)),
               "AdjustDualBundle: invalid cam0_from_cam2 prior or start");
  model.Validate();  // Unknown cameras, broken tracks.
  for (const auto& [camera_id, camera] : model.cameras) {
    DCSLAM_CHECK(camera.VerifyParams(), "AdjustDualBundle: camera "
                                            << camera_id << " ("
                                            << camera.ModelName()
                                            << ") has invalid parameters");
  }
  for (const auto& [image_id, image] : model.images) {
    DCSLAM_CHECK(input.image_timestamps_ns.count(image_id),
                 "AdjustDualBundle: image " << image_id << " (" << image.name
                                            << ") has no timestamp");
    DCSLAM_CHECK(IsValidRigid(image.cam_from_world),
                 "AdjustDualBundle: image " << image_id << " has an invalid "
                                            << "pose");
  }
  for (const auto& [image_id, correction] :
       input.image_time_corrections_initial_s) {
    DCSLAM_CHECK(std::isfinite(correction),
                 "AdjustDualBundle: initial time correction of image "
                     << image_id << " is not finite");
  }
}

void DualBundleAdjusterOptions::Check() const {
  const auto check_positive = [](double value, const char* name) {
    DCSLAM_CHECK(IsPositive(value), "DualBundleAdjusterOptions: "
                                        << name << " must be positive, got "
                                        << value);
  };
  const auto check_non_negative = [](double value, const char* name) {
    DCSLAM_CHECK(std::isfinite(value) && value >= 0,
                 "DualBundleAdjusterOptions: " << name << " must be >= 0, got "
                                               << value);
  };
  check_positive(huber_delta_px, "huber_delta_px");
  check_positive(pose_sigma_m, "pose_sigma_m");
  check_positive(pose_sigma_deg, "pose_sigma_deg");
  check_positive(pose_loss_scale, "pose_loss_scale");
  check_positive(image_time_sigma_s, "image_time_sigma_s");
  check_positive(max_reprojection_error_px, "max_reprojection_error_px");
  DCSLAM_CHECK(
      min_triangulation_angle_deg >= 0 && min_triangulation_angle_deg < 90,
      "DualBundleAdjusterOptions: min_triangulation_angle_deg must "
      "be in [0, 90), got "
          << min_triangulation_angle_deg);
  check_positive(trajectory_control_interval_s,
                 "trajectory_control_interval_s");
  check_non_negative(trajectory_drift_m_per_m, "trajectory_drift_m_per_m");
  check_non_negative(trajectory_drift_deg_per_m, "trajectory_drift_deg_per_m");
  check_positive(trajectory_drift_m_per_s, "trajectory_drift_m_per_s");
  check_positive(trajectory_drift_deg_per_s, "trajectory_drift_deg_per_s");
  check_positive(trajectory_chain_prior_sigma_m,
                 "trajectory_chain_prior_sigma_m");
  check_positive(trajectory_chain_prior_sigma_deg,
                 "trajectory_chain_prior_sigma_deg");
  check_non_negative(function_tolerance, "function_tolerance");
  check_non_negative(robust_function_tolerance, "robust_function_tolerance");
  check_non_negative(gradient_tolerance, "gradient_tolerance");
  check_non_negative(parameter_tolerance, "parameter_tolerance");
  DCSLAM_CHECK(
      num_outlier_rounds >= 0,
      "DualBundleAdjusterOptions: num_outlier_rounds must be >= 0, got "
          << num_outlier_rounds);
  DCSLAM_CHECK(
      max_num_iterations >= 1,
      "DualBundleAdjusterOptions: max_num_iterations must be >= 1, got "
          << max_num_iterations);
  DCSLAM_CHECK(max_images_dense_schur >= 0 && max_images_sparse_schur >= 0,
               "DualBundleAdjusterOptions: solver size limits must be >= 0");
  DCSLAM_CHECK(num_threads >= 1,
               "DualBundleAdjusterOptions: num_threads must be >= 1, got "
                   << num_threads);
}

Json DualResidualStats::ToJson() const {
  Json j = Json::Object();
  j["num_observations"] = num_observations;
  j["reprojection_rmse_px"] = reprojection_rmse_px;
  j["reprojection_median_px"] = reprojection_median_px;
  j["reprojection_max_px"] = reprojection_max_px;
  j["num_pose_constraints"] = num_pose_constraints;
  j["pose_translation_rms_m"] = pose_translation_rms_m;
  j["pose_rotation_rms_deg"] = pose_rotation_rms_deg;
  j["time_offset_prior_residual_s"] = time_offset_prior_residual_s;
  j["image_time_correction_rms_s"] = image_time_correction_rms_s;
  j["image_time_correction_max_s"] = image_time_correction_max_s;
  j["extrinsic_prior_translation_m"] = extrinsic_prior_translation_m;
  j["extrinsic_prior_rotation_deg"] = extrinsic_prior_rotation_deg;
  return j;
}

Json DualBundleResult::ToJson() const {
  Json j = Json::Object();
  j["cam0_from_cam2"] = Json::Object();
  j["cam0_from_cam2"]["qw_qx_qy_qz"] =
      QuaternionWxyzJson(cam0_from_cam2.rotation);
  j["cam0_from_cam2"]["t"] = Vector3Json(cam0_from_cam2.translation);
  j["time_offset_ns"] = time_offset_ns;
  j["time_offset_s"] = time_offset_s;
  j["before"] = before.ToJson();
  j["after"] = after.ToJson();
  j["initial_cost"] = initial_cost;
  j["final_cost"] = final_cost;
  j["observations_removed_per_round"] =
      Json::ArrayOf(observations_removed_per_round);
  j["points_deleted_per_round"] = Json::ArrayOf(points_deleted_per_round);
  j["num_solves"] = num_solves;
  j["num_iterations"] = num_iterations;
  j["termination"] = termination;
  j["linear_solver"] = linear_solver;
  j["images_without_pose_constraint"] =
      Json::ArrayOf(std::vector<int64_t>(images_without_pose_constraint.begin(),
                                         images_without_pose_constraint.end()));
  j["refined_trajectory"] = refined_trajectory.has_value();
  j["num_trajectory_controls"] = num_trajectory_controls;
  j["max_trajectory_correction_m"] = max_trajectory_correction_m;
  j["max_trajectory_correction_deg"] = max_trajectory_correction_deg;
  Json timings = Json::Object();
  timings["setup_ms"] = setup_ms;
  timings["solve_ms"] = solve_ms;
  timings["filter_ms"] = filter_ms;
  timings["total_ms"] = total_ms;
  j["timings"] = timings;
  return j;
}

}  // namespace dcslam
