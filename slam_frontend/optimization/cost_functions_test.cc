#include "slam_frontend/optimization/cost_functions.h"

#include <gtest/gtest.h>

#include <random>

#include "slam_frontend/optimization/optimization_test_util.h"

namespace dcslam {
namespace {

// Evaluates a cost function; jacobians (row-major, one per block) optional.
Eigen::VectorXd Evaluate(const ceres::CostFunction& cost,
                         const std::vector<const double*>& parameters,
                         std::vector<Eigen::MatrixXd>* jacobians = nullptr) {
  Eigen::VectorXd residuals(cost.num_residuals());
  std::vector<std::vector<double>> storage;
  std::vector<double*> jacobian_ptrs;
  for (const int size : cost.parameter_block_sizes()) {
    storage.emplace_back(cost.num_residuals() * size);
    jacobian_ptrs.push_back(storage.back().data());
  }
  EXPECT_TRUE(cost.Evaluate(parameters.data(), residuals.data(),
                            jacobians ? jacobian_ptrs.data() : nullptr));
  if (jacobians != nullptr) {
    jacobians->clear();
    for (size_t i = 0; i < storage.size(); ++i) {
      const int cols = cost.parameter_block_sizes()[i];
      jacobians->push_back(
          Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                   Eigen::RowMajor>>(
              storage[i].data(), cost.num_residuals(), cols));
    }
  }
  return residuals;
}

TEST(CostFunctions, ReprojectionMatchesDoubleModel) {
  const StereoCamera camera = testing_util::TestCamera();
  const Rigid3d pose = testing_util::CamFromWorldAt(1.0, 0.05);
  const Eigen::Vector3d point(0.7, 1.1, 9.0);
  for (const bool stereo : {false, true}) {
    Observation obs;
    ASSERT_TRUE(testing_util::Project(camera, pose, point, stereo, &obs));
    obs.uv += Eigen::Vector2d(1.5, -2.0);
    if (stereo) obs.u_right += 0.7;
    obs.inv_sigma2 = 1.0 / 1.44;
    Eigen::Vector3d expected = ReprojectionError(camera, obs, pose * point) *
                               std::sqrt(obs.inv_sigma2);
    const int n = NumReprojectionResiduals(obs);
    const double* q = pose.rotation.coeffs().data();
    const double* t = pose.translation.data();
    std::vector<Eigen::MatrixXd> full_j, pose_j, point_j;
    const Eigen::VectorXd full = Evaluate(*CreateReprojectionCost(camera, obs),
                                          {q, t, point.data()}, &full_j);
    const Eigen::VectorXd pose_only = Evaluate(
        *CreatePoseReprojectionCost(camera, obs, point), {q, t}, &pose_j);
    const Eigen::VectorXd point_only =
        Evaluate(*CreatePointReprojectionCost(camera, obs, pose),
                 {point.data()}, &point_j);
    ASSERT_EQ(full.size(), n);
    EXPECT_LT((full - expected.head(n)).norm(), 1e-9);
    EXPECT_LT((pose_only - full).norm(), 1e-9);
    EXPECT_LT((point_only - full).norm(), 1e-9);
    EXPECT_LT((pose_j[0] - full_j[0]).norm(), 1e-9);
    EXPECT_LT((pose_j[1] - full_j[1]).norm(), 1e-9);
    EXPECT_LT((point_j[0] - full_j[2]).norm(), 1e-9);
    EXPECT_NEAR(full.squaredNorm(), ObservationChi2(camera, obs, pose * point),
                1e-9);
  }
}

TEST(CostFunctions, RelativePoseResidual) {
  const Rigid3d a = testing_util::CamFromWorldAt(0.0, 0.1);
  const Rigid3d b = testing_util::CamFromWorldAt(2.0, -0.2);
  const Rigid3d b_from_a = b * a.Inverse();
  const Matrix6d info = Matrix6d::Identity();
  auto residual = [&](const Rigid3d& measured, const Rigid3d& pa,
                      const Rigid3d& pb, const Matrix6d& sqrt_info) {
    return Evaluate(*CreateRelativePoseCost(measured, sqrt_info),
                    {pa.rotation.coeffs().data(), pa.translation.data(),
                     pb.rotation.coeffs().data(), pb.translation.data()});
  };
  EXPECT_LT(residual(b_from_a, a, b, info).norm(), 1e-12);

  // Measurement off by a known rotation and translation: delta =
  // measured^-1 * b_from_a = error, so residual = [phi; rho] of error.
  const Rigid3d error(ExpSO3<double>(Eigen::Vector3d(0.01, -0.02, 0.03)),
                      Eigen::Vector3d(0.1, 0.2, -0.3));
  const Eigen::VectorXd r = residual(b_from_a * error.Inverse(), a, b, info);
  const Vector6d log = LogSE3(error);
  EXPECT_LT((r.head<3>() - log.tail<3>()).norm(), 1e-12);
  EXPECT_LT((r.tail<3>() - log.head<3>()).norm(), 1e-12);
  EXPECT_LT((r.head<3>() - Eigen::Vector3d(0.01, -0.02, 0.03)).norm(), 1e-12);

  // sqrt_information multiplies the residual.
  Matrix6d scaled = Matrix6d::Identity();
  scaled.diagonal() << 1, 2, 3, 4, 5, 6;
  const Eigen::VectorXd rs = residual(b_from_a * error.Inverse(), a, b, scaled);
  EXPECT_LT((rs - scaled * r).norm(), 1e-12);

  // q and -q (poses and measurement) give the same residual.
  Rigid3d a_neg = a, b_neg = b, m_neg = b_from_a * error.Inverse();
  a_neg.rotation.coeffs() *= -1;
  b_neg.rotation.coeffs() *= -1;
  EXPECT_LT((residual(m_neg, a_neg, b, info) - r).norm(), 1e-12);
  EXPECT_LT((residual(m_neg, a, b_neg, info) - r).norm(), 1e-12);
  m_neg.rotation.coeffs() *= -1;
  EXPECT_LT((residual(m_neg, a, b, info) - r).norm(), 1e-12);
}

TEST(CostFunctions, PosePriorResidual) {
  const Rigid3d prior = testing_util::CamFromWorldAt(1.5, 0.2);
  const Matrix6d info = Matrix6d::Identity();
  auto residual = [](const Rigid3d& measured, const Rigid3d& pose,
                     const Matrix6d& sqrt_info) {
    return Evaluate(*CreatePosePriorCost(measured, sqrt_info),
                    {pose.rotation.coeffs().data(), pose.translation.data()});
  };
  EXPECT_LT(residual(prior, prior, info).norm(), 1e-12);

  // Pose off the prior by a known error: delta = prior^-1 * pose = error.
  const Rigid3d error(ExpSO3<double>(Eigen::Vector3d(-0.02, 0.01, 0.04)),
                      Eigen::Vector3d(0.3, -0.1, 0.2));
  const Rigid3d pose = prior * error;
  const Eigen::VectorXd r = residual(prior, pose, info);
  const Vector6d log = LogSE3(error);
  ASSERT_EQ(r.size(), 6);
  EXPECT_LT((r.head<3>() - log.tail<3>()).norm(), 1e-12);
  EXPECT_LT((r.tail<3>() - log.head<3>()).norm(), 1e-12);
  EXPECT_LT((r.head<3>() - Eigen::Vector3d(-0.02, 0.01, 0.04)).norm(), 1e-12);

  // Same as a relative pose from an identity pose a.
  const Rigid3d identity;
  const Eigen::VectorXd rel =
      Evaluate(*CreateRelativePoseCost(prior, info),
               {identity.rotation.coeffs().data(), identity.translation.data(),
                pose.rotation.coeffs().data(), pose.translation.data()});
  EXPECT_LT((rel - r).norm(), 1e-12);

  Matrix6d scaled = Matrix6d::Identity();
  scaled.diagonal() << 6, 5, 4, 3, 2, 1;
  scaled(0, 5) = 0.5;
  EXPECT_LT((residual(prior, pose, scaled) - scaled * r).norm(), 1e-12);

  // q and -q (pose and prior) give the same residual.
  Rigid3d pose_neg = pose, prior_neg = prior;
  pose_neg.rotation.coeffs() *= -1;
  prior_neg.rotation.coeffs() *= -1;
  EXPECT_LT((residual(prior, pose_neg, info) - r).norm(), 1e-12);
  EXPECT_LT((residual(prior_neg, pose, info) - r).norm(), 1e-12);
  EXPECT_LT((residual(prior_neg, pose_neg, info) - r).norm(), 1e-12);
}

}  // namespace
}  // namespace dcslam
