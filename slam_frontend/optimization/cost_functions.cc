// Cost functors: autodiff ones (the only translation unit that instantiates
// them) and the analytic pose-only reprojection used by tracking.
#include "slam_frontend/optimization/cost_functions.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/sized_cost_function.h>

#include <cmath>

#include "slam_frontend/optimization/se3_error.h"

namespace dcslam {
namespace {

// Measurement and intrinsics shared by the reprojection functors.
struct ReprojectionModel {
  ReprojectionModel(const StereoCamera& camera, const Observation& obs)
      : fx(camera.fx),
        fy(camera.fy),
        cx(camera.cx),
        cy(camera.cy),
        bf(camera.FocalBaseline()),
        u(obs.uv.x()),
        v(obs.uv.y()),
        u_right(obs.u_right),
        sqrt_info(std::sqrt(obs.inv_sigma2)) {}

  template <typename T, bool kStereo>
  void Residuals(const Vector3<T>& p_cam, T* residuals) const {
    const T inv_z = T(1.0) / p_cam.z();
    const T u_proj = T(fx) * p_cam.x() * inv_z + T(cx);
    const T v_proj = T(fy) * p_cam.y() * inv_z + T(cy);
    residuals[0] = T(sqrt_info) * (T(u) - u_proj);
    residuals[1] = T(sqrt_info) * (T(v) - v_proj);
    if constexpr (kStereo) {
      residuals[2] = T(sqrt_info) * (T(u_right) - (u_proj - T(bf) * inv_z));
    }
  }

  double fx, fy, cx, cy, bf, u, v, u_right, sqrt_info;
};

template <bool kStereo>
struct ReprojectionFunctor {
  explicit ReprojectionFunctor(const ReprojectionModel& model) : model(model) {}
  template <typename T>
  bool operator()(const T* q_ptr, const T* t_ptr, const T* x_ptr,
                  T* residuals) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    const Eigen::Map<const Vector3<T>> t(t_ptr);
    const Eigen::Map<const Vector3<T>> x(x_ptr);
    model.Residuals<T, kStereo>(q * x + t, residuals);
    return true;
  }
  ReprojectionModel model;
};

// Pose-only reprojection with an analytic Jacobian: it runs for every
// observation of every tracked frame, and autodiff was half of its cost.
// Differentiates exactly the rotation formula Eigen uses for q * X,
//   q * X = X + w * c + v x c,  c = 2 v x X,  q = (v, w),
// so value and Jacobian match the autodiff reprojection cost (tested).
template <int kNumResiduals>
class PoseReprojectionCost final
    : public ceres::SizedCostFunction<kNumResiduals, 4, 3> {
 public:
  PoseReprojectionCost(const ReprojectionModel& model,
                       const Eigen::Vector3d& point_world)
      : model_(model), x_(point_world) {}

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const final {
    const Eigen::Map<const Eigen::Quaterniond> q(parameters[0]);
    const Eigen::Map<const Eigen::Vector3d> t(parameters[1]);
    const Eigen::Vector3d p = q * x_ + t;
    model_.Residuals<double, kNumResiduals == 3>(p, residuals);
    if (jacobians == nullptr) return true;
    // d(residual)/d(p_cam) = -sqrt_info * d(projection)/d(p_cam).
    const double inv_z = 1.0 / p.z();
    const double s = model_.sqrt_info * inv_z;
    Eigen::Matrix<double, kNumResiduals, 3> d_p;
    d_p.row(0) << -s * model_.fx, 0.0, s * model_.fx * p.x() * inv_z;
    d_p.row(1) << 0.0, -s * model_.fy, s * model_.fy * p.y() * inv_z;
    if constexpr (kNumResiduals == 3) {
      d_p.row(2) = d_p.row(0);
      d_p(2, 2) -= s * model_.bf * inv_z;
    }
    if (jacobians[0] != nullptr) {
      const Eigen::Vector3d v = q.vec();
      const double w = q.w();
      Eigen::Matrix<double, 3, 4> d_q;  // columns: x, y, z, w
      d_q.leftCols<3>() = -2.0 * w * Hat<double>(x_) +
                          2.0 * (v.dot(x_) * Eigen::Matrix3d::Identity() +
                                 v * x_.transpose() - 2.0 * x_ * v.transpose());
      d_q.col(3) = 2.0 * v.cross(x_);
      Eigen::Map<Eigen::Matrix<double, kNumResiduals, 4, Eigen::RowMajor>> j_q(
          jacobians[0]);
      j_q = d_p * d_q;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, kNumResiduals, 3, Eigen::RowMajor>> j_t(
          jacobians[1]);
      j_t = d_p;
    }
    return true;
  }

 private:
  ReprojectionModel model_;
  Eigen::Vector3d x_;
};

template <bool kStereo>
struct PointReprojectionFunctor {
  PointReprojectionFunctor(const ReprojectionModel& model,
                           const Rigid3d& cam_from_world)
      : model(model),
        rotation(cam_from_world.rotation.toRotationMatrix()),
        translation(cam_from_world.translation) {}
  template <typename T>
  bool operator()(const T* x_ptr, T* residuals) const {
    const Eigen::Map<const Vector3<T>> x(x_ptr);
    model.Residuals<T, kStereo>(rotation.cast<T>() * x + translation.cast<T>(),
                                residuals);
    return true;
  }
  ReprojectionModel model;
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
};

struct RelativePoseFunctor {
  RelativePoseFunctor(const Rigid3d& b_from_a, const Matrix6d& sqrt_information)
      : a_from_b_measured(b_from_a.Inverse()),
        sqrt_information(sqrt_information) {}
  template <typename T>
  bool operator()(const T* qa_ptr, const T* ta_ptr, const T* qb_ptr,
                  const T* tb_ptr, T* residuals_ptr) const {
    const Eigen::Map<const Eigen::Quaternion<T>> qa(qa_ptr);
    const Eigen::Map<const Vector3<T>> ta(ta_ptr);
    const Eigen::Map<const Eigen::Quaternion<T>> qb(qb_ptr);
    const Eigen::Map<const Vector3<T>> tb(tb_ptr);
    // b_from_a = cam_b_from_world * world_from_cam_a.
    const Eigen::Quaternion<T> q_ba = qb * qa.conjugate();
    const Vector3<T> t_ba = tb - q_ba * ta;
    const Eigen::Quaternion<T> q_m = a_from_b_measured.rotation.cast<T>();
    const Rigid3<T> delta(q_m * q_ba,
                          q_m * t_ba + a_from_b_measured.translation.cast<T>());
    WeightedSE3Error(delta, sqrt_information, residuals_ptr);
    return true;
  }
  Rigid3d a_from_b_measured;
  Matrix6d sqrt_information;
};

struct PosePriorFunctor {
  PosePriorFunctor(const Rigid3d& prior_cam_from_world,
                   const Matrix6d& sqrt_information)
      : world_from_prior(prior_cam_from_world.Inverse()),
        sqrt_information(sqrt_information) {}
  template <typename T>
  bool operator()(const T* q_ptr, const T* t_ptr, T* residuals_ptr) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q(q_ptr);
    const Eigen::Map<const Vector3<T>> t(t_ptr);
    // delta = prior^-1 * cam_from_world = world_from_prior * cam_from_world.
    const Eigen::Quaternion<T> q_p = world_from_prior.rotation.cast<T>();
    const Rigid3<T> delta(q_p * q,
                          q_p * t + world_from_prior.translation.cast<T>());
    WeightedSE3Error(delta, sqrt_information, residuals_ptr);
    return true;
  }
  Rigid3d world_from_prior;
  Matrix6d sqrt_information;
};

}  // namespace

std::unique_ptr<ceres::CostFunction> CreateReprojectionCost(
    const StereoCamera& camera, const Observation& obs) {
  const ReprojectionModel model(camera, obs);
  if (obs.IsStereo()) {
    return std::make_unique<
        ceres::AutoDiffCostFunction<ReprojectionFunctor<true>, 3, 4, 3, 3>>(
        new ReprojectionFunctor<true>(model));
  }
  return std::make_unique<
      ceres::AutoDiffCostFunction<ReprojectionFunctor<false>, 2, 4, 3, 3>>(
      new ReprojectionFunctor<false>(model));
}

std::unique_ptr<ceres::CostFunction> CreatePoseReprojectionCost(
    const StereoCamera& camera, const Observation& obs,
    const Eigen::Vector3d& point_world) {
  const ReprojectionModel model(camera, obs);
  if (obs.IsStereo()) {
    return std::make_unique<PoseReprojectionCost<3>>(model, point_world);
  }
  return std::make_unique<PoseReprojectionCost<2>>(model, point_world);
}

std::unique_ptr<ceres::CostFunction> CreatePointReprojectionCost(
    const StereoCamera& camera, const Observation& obs,
    const Rigid3d& cam_from_world) {
  const ReprojectionModel model(camera, obs);
  if (obs.IsStereo()) {
    return std::make_unique<
        ceres::AutoDiffCostFunction<PointReprojectionFunctor<true>, 3, 3>>(
        new PointReprojectionFunctor<true>(model, cam_from_world));
  }
  return std::make_unique<
      ceres::AutoDiffCostFunction<PointReprojectionFunctor<false>, 2, 3>>(
      new PointReprojectionFunctor<false>(model, cam_from_world));
}

std::unique_ptr<ceres::CostFunction> CreateRelativePoseCost(
    const Rigid3d& b_from_a, const Matrix6d& sqrt_information) {
  return std::make_unique<
      ceres::AutoDiffCostFunction<RelativePoseFunctor, 6, 4, 3, 4, 3>>(
      new RelativePoseFunctor(b_from_a, sqrt_information));
}

std::unique_ptr<ceres::CostFunction> CreatePosePriorCost(
    const Rigid3d& prior_cam_from_world, const Matrix6d& sqrt_information) {
  return std::make_unique<
      ceres::AutoDiffCostFunction<PosePriorFunctor, 6, 4, 3>>(
      new PosePriorFunctor(prior_cam_from_world, sqrt_information));
}

}  // namespace dcslam
