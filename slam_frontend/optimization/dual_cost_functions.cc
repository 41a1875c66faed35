// Autodiff functors of the dual-camera bundle adjustment; the only
// translation unit that instantiates them.
#include "slam_frontend/optimization/dual_cost_functions.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/optimization/se3_error.h"

namespace dcslam {
namespace {

template <typename T>
Rigid3<T> PoseFromBlocks(const T* q_ptr, const T* t_ptr) {
  return Rigid3<T>(Eigen::Quaternion<T>(q_ptr), Vector3<T>(t_ptr));
}

template <typename T>
Rigid3<T> Blend(const TrajectoryControlInterval& interval,
                const Rigid3<T>& world_from_control0,
                const Rigid3<T>& world_from_control1, const T& t,
                const Rigid3<T>& original) {
  const Rigid3<T> pred0 =
      world_from_control0 *
      (interval.world_from_cam0_t0.Inverse().template Cast<T>() * original);
  const Rigid3<T> pred1 =
      world_from_control1 *
      (interval.world_from_cam0_t1.Inverse().template Cast<T>() * original);
  const T alpha = (t - T(interval.t0_s)) / T(interval.t1_s - interval.t0_s);
  const Vector3<T> omega =
      LogSO3<T>(pred0.rotation.conjugate() * pred1.rotation) * alpha;
  return Rigid3<T>(
      pred0.rotation * ExpSO3<T>(omega),
      pred0.translation + (pred1.translation - pred0.translation) * alpha);
}

template <typename CameraModel>
class ReprojErrorCostFunction {
 public:
  explicit ReprojErrorCostFunction(const Eigen::Vector2d& observed_xy)
      : observed_x_(observed_xy.x()), observed_y_(observed_xy.y()) {}

  static std::unique_ptr<ceres::CostFunction> Create(
      const Eigen::Vector2d& observed_xy) {
    constexpr int kNumParams = static_cast<int>(CameraModel::num_params);
    return std::make_unique<ceres::AutoDiffCostFunction<
        ReprojErrorCostFunction, 2, 4, 3, 3, kNumParams>>(
        new ReprojErrorCostFunction(observed_xy));
  }

  template <typename T>
  bool operator()(const T* q_ptr, const T* t_ptr, const T* x_ptr,
                  const T* camera_params, T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    const Eigen::Map<const Vector3<T>> t(t_ptr);
    const Eigen::Map<const Vector3<T>> x(x_ptr);
    const Vector3<T> p = q * x + t;
    T u, v;
    CameraModel::ImgFromCam(camera_params, p.x(), p.y(), p.z(), &u, &v);
    residuals[0] = T(observed_x_) - u;
    residuals[1] = T(observed_y_) - v;
    return true;
  }

 private:
  double observed_x_;
  double observed_y_;
};

template <typename CameraModel>
class FixedCameraReprojErrorCostFunction {
 public:
  static constexpr int kNumParams = static_cast<int>(CameraModel::num_params);
  FixedCameraReprojErrorCostFunction(const std::vector<double>& params,
                                     const Eigen::Vector2d& observed_xy)
      : reprojection_(observed_xy) {
    std::copy(params.begin(), params.end(), params_.begin());
  }
  template <typename T>
  bool operator()(const T* q_ptr, const T* t_ptr, const T* x_ptr,
                  T* residuals) const {
    std::array<T, kNumParams> params;
    for (int i = 0; i < kNumParams; ++i) params[i] = T(params_[i]);
    return reprojection_(q_ptr, t_ptr, x_ptr, params.data(), residuals);
  }

 private:
  ReprojErrorCostFunction<CameraModel> reprojection_;
  std::array<double, kNumParams> params_;
};

// One trajectory segment as Trajectory interpolates it (SLERP, linear
// centre), evaluable beyond its ends.
struct LinearSegment {
  LinearSegment(const Trajectory& trajectory, size_t k) {
    const TimedPose& a = trajectory.knots()[k];
    const TimedPose& b = trajectory.knots()[k + 1];
    t0_s = trajectory.ToRelativeSeconds(a.timestamp_ns);
    dt_s = trajectory.ToRelativeSeconds(b.timestamp_ns) - t0_s;
    q0 = a.world_from_cam.rotation;
    omega = LogSO3<double>(q0.conjugate() * b.world_from_cam.rotation);
    p0 = a.world_from_cam.translation;
    dp = b.world_from_cam.translation - p0;
  }
  template <typename T>
  Rigid3<T> At(const T& t) const {
    const T alpha = (t - T(t0_s)) / T(dt_s);
    return Rigid3<T>(q0.cast<T>() * ExpSO3<T>(omega.cast<T>() * alpha),
                     p0.cast<T>() + dp.cast<T>() * alpha);
  }
  double t0_s, dt_s;
  Eigen::Quaterniond q0;
  Eigen::Vector3d omega, p0, dp;
};

// Shared by both pose-constraint functors: the time, X_l(t) in the span
// (end segments extrapolated), and E's residual.
struct PoseConstraintModel {
  PoseConstraintModel(const Trajectory* localization,
                      const TrajectorySpan& span, double base_time_s,
                      const Matrix6d& sqrt_information)
      : localization(localization),
        head(*localization, span.first_knot),
        tail(*localization, span.last_knot - 1),
        span_t0_s(head.t0_s),
        span_t1_s(tail.t0_s + tail.dt_s),
        base_time_s(base_time_s),
        sqrt_information(sqrt_information) {}

  template <typename T>
  T Time(const T* offset, const T* correction) const {
    return T(base_time_s) + offset[0] + correction[0];
  }
  template <typename T>
  Rigid3<T> Localization(const T& t) const {
    const double ts = ScalarValue(t);
    Rigid3<T> pose;
    if (ts > span_t0_s && ts < span_t1_s &&
        localization->InterpolateAt(t, &pose)) {
      return pose;
    }
    return ts <= span_t0_s ? head.At(t) : tail.At(t);
  }
  template <typename T>
  void Residual(const T* q_cw, const T* t_cw, const T* q_dl, const T* t_dl,
                const Rigid3<T>& world_from_cam0, T* residuals) const {
    const Rigid3<T> error = PoseFromBlocks(q_cw, t_cw) *
                            (world_from_cam0 * PoseFromBlocks(q_dl, t_dl));
    WeightedSE3Error(error, sqrt_information, residuals);
  }

  const Trajectory* localization;
  LinearSegment head;  // First and last segment of the span.
  LinearSegment tail;
  double span_t0_s, span_t1_s;
  double base_time_s;
  Matrix6d sqrt_information;
};

class TrajectoryPoseFunctor {
 public:
  explicit TrajectoryPoseFunctor(const PoseConstraintModel& model)
      : model_(model) {}
  template <typename T>
  bool operator()(const T* q_cw, const T* t_cw, const T* q_dl, const T* t_dl,
                  const T* offset, const T* correction, T* residuals) const {
    model_.Residual(q_cw, t_cw, q_dl, t_dl,
                    model_.Localization(model_.Time(offset, correction)),
                    residuals);
    return true;
  }

 private:
  PoseConstraintModel model_;
};

class CorrectedTrajectoryPoseFunctor {
 public:
  CorrectedTrajectoryPoseFunctor(const PoseConstraintModel& model,
                                 const TrajectoryControlInterval& interval)
      : model_(model), interval_(interval) {}
  template <typename T>
  bool operator()(const T* q_cw, const T* t_cw, const T* q_dl, const T* t_dl,
                  const T* offset, const T* correction, const T* q_c0,
                  const T* t_c0, const T* q_c1, const T* t_c1,
                  T* residuals) const {
    const T t = model_.Time(offset, correction);
    const Rigid3<T> corrected =
        Blend(interval_, PoseFromBlocks(q_c0, t_c0), PoseFromBlocks(q_c1, t_c1),
              t, model_.Localization(t));
    model_.Residual(q_cw, t_cw, q_dl, t_dl, corrected, residuals);
    return true;
  }

 private:
  PoseConstraintModel model_;
  TrajectoryControlInterval interval_;
};

struct ControlRelativeMotionFunctor {
  template <typename T>
  bool operator()(const T* q_a, const T* t_a, const T* q_b, const T* t_b,
                  T* residuals) const {
    const Rigid3<T> a_from_b =
        PoseFromBlocks(q_a, t_a).Inverse() * PoseFromBlocks(q_b, t_b);
    WeightedSE3Error(b_from_a_measured.template Cast<T>() * a_from_b,
                     sqrt_information, residuals);
    return true;
  }
  Rigid3d b_from_a_measured;
  Matrix6d sqrt_information;
};

class ScalarPriorCost final : public ceres::SizedCostFunction<1, 1> {
 public:
  ScalarPriorCost(double prior, double sigma)
      : prior_(prior), inv_sigma_(1.0 / sigma) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const final {
    residuals[0] = (parameters[0][0] - prior_) * inv_sigma_;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      jacobians[0][0] = inv_sigma_;
    }
    return true;
  }

 private:
  double prior_;
  double inv_sigma_;
};

// Throws unless span is a valid span of localization.
void CheckSpan(const Trajectory* localization, const TrajectorySpan& span) {
  DCSLAM_CHECK(localization != nullptr, "pose constraint: null trajectory");
  DCSLAM_CHECK(
      span.first_knot < span.last_knot && span.last_knot < localization->size(),
      "pose constraint: bad trajectory span [" << span.first_knot << ", "
                                               << span.last_knot << "]");
}

}  // namespace

Matrix6d SE3SqrtInformation(double sigma_rotation_rad, double sigma_m) {
  DCSLAM_CHECK(std::isfinite(sigma_rotation_rad) && sigma_rotation_rad > 0 &&
                   std::isfinite(sigma_m) && sigma_m > 0,
               "SE3 sigmas must be positive, got "
                   << sigma_rotation_rad << " rad, " << sigma_m << " m");
  Vector6d diagonal;
  diagonal << Eigen::Vector3d::Constant(1.0 / sigma_rotation_rad),
      Eigen::Vector3d::Constant(1.0 / sigma_m);
  return diagonal.asDiagonal();
}

std::unique_ptr<ceres::CostFunction> CreateCameraReprojectionCost(
    CameraModelId model_id, const Eigen::Vector2d& observed_xy) {
  return VisitCameraModel(model_id, [&](auto model) {
    using CameraModel = decltype(model);
    return ReprojErrorCostFunction<CameraModel>::Create(observed_xy);
  });
}

std::vector<TrajectorySpan> ValidTrajectorySpans(const Trajectory& trajectory) {
  const std::vector<TimedPose>& knots = trajectory.knots();
  const auto valid = [&](size_t k) {
    const int64_t t0 = knots[k].timestamp_ns;
    const int64_t mid = t0 + (knots[k + 1].timestamp_ns - t0) / 2;
    return trajectory.FindSegmentNs(mid) == static_cast<int>(k);
  };
  std::vector<TrajectorySpan> spans;
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    if (!valid(k)) continue;
    if (!spans.empty() && spans.back().last_knot == k) {
      spans.back().last_knot = k + 1;
    } else {
      spans.push_back({k, k + 1});
    }
  }
  return spans;
}

std::unique_ptr<ceres::CostFunction> CreateFixedCameraReprojectionCost(
    CameraModelId model_id, const std::vector<double>& camera_params,
    const Eigen::Vector2d& observed_xy) {
  return VisitCameraModel(
      model_id, [&](auto model) -> std::unique_ptr<ceres::CostFunction> {
        using Cost = FixedCameraReprojErrorCostFunction<decltype(model)>;
        DCSLAM_CHECK(camera_params.size() == decltype(model)::num_params,
                     "camera model " << decltype(model)::name << " needs "
                                     << decltype(model)::num_params
                                     << " parameters, got "
                                     << camera_params.size());
        return std::make_unique<ceres::AutoDiffCostFunction<Cost, 2, 4, 3, 3>>(
            new Cost(camera_params, observed_xy));
      });
}

std::unique_ptr<ceres::CostFunction> CreateTrajectoryPoseCost(
    const Trajectory* localization, const TrajectorySpan& span,
    double base_time_s, const Matrix6d& sqrt_information) {
  CheckSpan(localization, span);
  const PoseConstraintModel model(localization, span, base_time_s,
                                  sqrt_information);
  return std::make_unique<
      ceres::AutoDiffCostFunction<TrajectoryPoseFunctor, 6, 4, 3, 4, 3, 1, 1>>(
      new TrajectoryPoseFunctor(model));
}

Rigid3d CorrectedWorldFromCam0(const TrajectoryControlInterval& interval,
                               const Rigid3d& world_from_control0,
                               const Rigid3d& world_from_control1,
                               double t_rel_s,
                               const Rigid3d& original_world_from_cam0) {
  return Blend(interval, world_from_control0, world_from_control1, t_rel_s,
               original_world_from_cam0);
}

std::unique_ptr<ceres::CostFunction> CreateCorrectedTrajectoryPoseCost(
    const Trajectory* localization, const TrajectorySpan& span,
    double base_time_s, const TrajectoryControlInterval& interval,
    const Matrix6d& sqrt_information) {
  CheckSpan(localization, span);
  DCSLAM_CHECK(interval.t1_s > interval.t0_s,
               "trajectory control interval must have t1 > t0, got ["
                   << interval.t0_s << ", " << interval.t1_s << "]");
  const PoseConstraintModel model(localization, span, base_time_s,
                                  sqrt_information);
  return std::make_unique<ceres::AutoDiffCostFunction<
      CorrectedTrajectoryPoseFunctor, 6, 4, 3, 4, 3, 1, 1, 4, 3, 4, 3>>(
      new CorrectedTrajectoryPoseFunctor(model, interval));
}

std::unique_ptr<ceres::CostFunction> CreateControlRelativeMotionCost(
    const Rigid3d& a_from_b, const Matrix6d& sqrt_information) {
  return std::make_unique<
      ceres::AutoDiffCostFunction<ControlRelativeMotionFunctor, 6, 4, 3, 4, 3>>(
      new ControlRelativeMotionFunctor{a_from_b.Inverse(), sqrt_information});
}

std::unique_ptr<ceres::CostFunction> CreateScalarPriorCost(double prior,
                                                           double sigma) {
  DCSLAM_CHECK(std::isfinite(prior) && std::isfinite(sigma) && sigma > 0,
               "scalar prior needs a finite value and a positive sigma, got "
                   << prior << " / " << sigma);
  return std::make_unique<ScalarPriorCost>(prior, sigma);
}

}  // namespace dcslam
