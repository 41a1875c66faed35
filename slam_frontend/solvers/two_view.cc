#include "slam_frontend/solvers/two_view.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "slam_frontend/solvers/two_view_models.h"

namespace dcslam {
namespace {

constexpr int kSampleSize = 8;
// Least-squares refits of the best RANSAC model (each must raise the score).
constexpr int kMaxRefits = 3;
// ORB-SLAM2: points whose rays meet at less than acos(0.99998) = 0.36 deg are
// too far to test cheirality and are not triangulated.
constexpr double kMaxCosParallax = 0.99998;
// Refit/rescore rounds of the calibrated local optimization (F branch) and
// the number of homography motions that seed it besides E = K^T F K.
constexpr int kCalibratedRounds = 2;
constexpr int kHomographySeeds = 2;
// Ambiguity ratios of ORB-SLAM2's ReconstructH / ReconstructF.
constexpr double kSecondBestRatioH = 0.75;
constexpr double kSecondBestRatioF = 0.7;

constexpr double kRadToDeg = 180.0 / M_PI;

void CheckCamera(const TwoViewCamera& camera, const char* name) {
  DCSLAM_CHECK(std::isfinite(camera.fx) && std::isfinite(camera.fy) &&
                   camera.fx > 0 && camera.fy > 0 && std::isfinite(camera.cx) &&
                   std::isfinite(camera.cy),
               name << ": focal lengths must be finite and > 0 and the "
                       "principal point finite (fx="
                    << camera.fx << ", fy=" << camera.fy << ", cx=" << camera.cx
                    << ", cy=" << camera.cy << ")");
}

void CheckMatches(const std::vector<Eigen::Vector2d>& points1,
                  const std::vector<Eigen::Vector2d>& points2) {
  DCSLAM_CHECK(points1.size() == points2.size(),
               "two-view matches: " << points1.size() << " points in view 1 vs "
                                    << points2.size() << " in view 2");
  for (size_t i = 0; i < points1.size(); ++i) {
    DCSLAM_CHECK(points1[i].allFinite() && points2[i].allFinite(),
                 "two-view matches: match " << i << " is not finite");
  }
}

Eigen::Matrix3d CameraMatrix(const TwoViewCamera& c) {
  Eigen::Matrix3d K;
  K << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1;
  return K;
}

Eigen::Vector2d Normalize(const TwoViewCamera& c, const Eigen::Vector2d& x) {
  return {(x.x() - c.cx) / c.fx, (x.y() - c.cy) / c.fy};
}

Eigen::Vector2d Project(const TwoViewCamera& c, const Eigen::Vector3d& p) {
  return {c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy};
}

// Homogeneous DLT; false if the point is at infinity or not finite.
bool TriangulateDlt(const Matrix3x4d& P1, const Matrix3x4d& P2,
                    const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                    Eigen::Vector3d* point) {
  Eigen::Matrix4d A;
  A.row(0) = x1.x() * P1.row(2) - P1.row(0);
  A.row(1) = x1.y() * P1.row(2) - P1.row(1);
  A.row(2) = x2.x() * P2.row(2) - P2.row(0);
  A.row(3) = x2.y() * P2.row(2) - P2.row(1);
  const Eigen::JacobiSVD<Eigen::Matrix4d> svd(A, Eigen::ComputeFullV);
  const Eigen::Vector4d h = svd.matrixV().col(3);
  if (!(std::abs(h(3)) > 1e-12 * h.head<3>().norm())) return false;
  *point = h.head<3>() / h(3);
  return point->allFinite();
}

// The same kSampleSize-subsets for H and F (partial Fisher-Yates on one
// permutation, so the members of a set are distinct). The modulo bias of
// rng() % n is below n / 2^64.
std::vector<std::vector<int>> SampleSets(int n, int iterations, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  std::vector<std::vector<int>> sets(iterations);
  for (std::vector<int>& set : sets) {
    for (int j = 0; j < kSampleSize; ++j) {
      const int k = j + static_cast<int>(rng() % static_cast<uint64_t>(n - j));
      std::swap(perm[j], perm[k]);
    }
    set.assign(perm.begin(), perm.begin() + kSampleSize);
  }
  return sets;
}

struct ModelFit {
  Eigen::Matrix3d model = Eigen::Matrix3d::Zero();
  ModelScore score;
  std::vector<char> inliers;
};

using Estimator = bool (*)(const std::vector<Eigen::Vector2d>&,
                           const std::vector<Eigen::Vector2d>&,
                           const std::vector<int>&, Eigen::Matrix3d*);
using Scorer = ModelScore (*)(const Eigen::Matrix3d&,
                              const std::vector<Eigen::Vector2d>&,
                              const std::vector<Eigen::Vector2d>&, double,
                              std::vector<char>*, double);

ModelFit RunRansac(const std::vector<std::vector<int>>& sets,
                   const std::vector<Eigen::Vector2d>& points1,
                   const std::vector<Eigen::Vector2d>& points2, double sigma,
                   Estimator estimate, Scorer score) {
  ModelFit best;
  best.inliers.assign(points1.size(), 0);
  bool found = false;
  Eigen::Matrix3d model;
  for (const std::vector<int>& set : sets) {
    if (!estimate(points1, points2, set, &model)) continue;
    // Models that cannot beat the best are abandoned early; the margin
    // covers rounding so no potential winner is cut.
    const double give_up_below =
        found ? best.score.score - 1e-9 * (1 + best.score.score)
              : -std::numeric_limits<double>::infinity();
    const ModelScore s =
        score(model, points1, points2, sigma, nullptr, give_up_below);
    if (s.complete && (!found || s.score > best.score.score)) {
      best.model = model;
      best.score = s;
      found = true;
    }
  }
  if (!found) return best;
  score(best.model, points1, points2, sigma, &best.inliers,
        -std::numeric_limits<double>::infinity());
  std::vector<int> indices;
  std::vector<char> inliers;
  for (int refit = 0; refit < kMaxRefits; ++refit) {
    indices.clear();
    for (size_t i = 0; i < best.inliers.size(); ++i) {
      if (best.inliers[i]) indices.push_back(static_cast<int>(i));
    }
    if (!estimate(points1, points2, indices, &model)) break;
    const ModelScore s = score(model, points1, points2, sigma, &inliers,
                               -std::numeric_limits<double>::infinity());
    if (!(s.score > best.score.score)) break;
    best.model = model;
    best.score = s;
    best.inliers.swap(inliers);
  }
  return best;
}

// Ray midpoint in cam1 (cam2's ray direction rotated into cam1 and its
// centre): cheaper than the DLT, so it screens the motion candidates. False
// for parallel rays.
bool TriangulateMidpoint(const Eigen::Matrix3d& cam1_from_cam2_rotation,
                         const Eigen::Vector3d& center2,
                         const Eigen::Vector2d& x1, const Eigen::Vector2d& x2,
                         Eigen::Vector3d* point) {
  const Eigen::Vector3d f1 = x1.homogeneous();
  const Eigen::Vector3d f2 = cam1_from_cam2_rotation * x2.homogeneous();
  // Least squares of depth1 * f1 - depth2 * f2 = center2.
  const double a = f1.dot(f1), b = f1.dot(f2), c = f2.dot(f2);
  const double d = f1.dot(center2), e = f2.dot(center2);
  const double det = a * c - b * b;
  if (!(det > 1e-14 * a * c)) return false;
  const double depth1 = (c * d - b * e) / det;
  const double depth2 = (b * d - a * e) / det;
  *point = 0.5 * (depth1 * f1 + center2 + depth2 * f2);
  return point->allFinite();
}

struct MotionCheck {
  int num_good = 0;  // ORB-SLAM2's nGood, including low-parallax points
  int num_triangulated = 0;
  double parallax_deg = 0;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> triangulated;
};

enum class Triangulation { kMidpoint, kDlt };

// Inputs shared by the motion checks.
struct Matches {
  const TwoViewCamera& camera;
  const std::vector<Eigen::Vector2d>& points1;
  const std::vector<Eigen::Vector2d>& points2;
  std::vector<Eigen::Vector2d> normalized1, normalized2;
};

// ORB-SLAM2 CheckRT: triangulates every model inlier under one motion.
MotionCheck CheckMotion(const Rigid3d& cam2_from_cam1,
                        Triangulation triangulation, const Matches& m,
                        const std::vector<char>& inliers, double sigma) {
  const size_t n = m.points1.size();
  MotionCheck check;
  check.points.assign(n, Eigen::Vector3d::Zero());
  check.triangulated.assign(n, 0);
  const double max_error2 = 4.0 * sigma * sigma;
  const Matrix3x4d P1 = Rigid3d().ToMatrix();
  const Matrix3x4d P2 = cam2_from_cam1.ToMatrix();
  const Eigen::Matrix3d cam1_from_cam2_rotation =
      cam2_from_cam1.rotation.toRotationMatrix().transpose();
  const Eigen::Vector3d center2 = cam2_from_cam1.Inverse().translation;
  std::vector<double> cos_parallax;
  cos_parallax.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    if (!inliers[i]) continue;
    Eigen::Vector3d p1;
    const bool ok =
        triangulation == Triangulation::kDlt
            ? TriangulateDlt(P1, P2, m.normalized1[i], m.normalized2[i], &p1)
            : TriangulateMidpoint(cam1_from_cam2_rotation, center2,
                                  m.normalized1[i], m.normalized2[i], &p1);
    if (!ok) continue;
    const Eigen::Vector3d ray2 = p1 - center2;
    const double cos = p1.dot(ray2) / (p1.norm() * ray2.norm());
    if (!std::isfinite(cos)) continue;
    const bool enough_parallax = cos < kMaxCosParallax;
    const Eigen::Vector3d p2 = cam2_from_cam1 * p1;
    if (enough_parallax && (p1.z() <= 0 || p2.z() <= 0)) continue;
    if (!((Project(m.camera, p1) - m.points1[i]).squaredNorm() <= max_error2) ||
        !((Project(m.camera, p2) - m.points2[i]).squaredNorm() <= max_error2)) {
      continue;
    }
    cos_parallax.push_back(cos);
    ++check.num_good;
    if (enough_parallax) {
      check.triangulated[i] = 1;
      check.points[i] = p1;
      ++check.num_triangulated;
    }
  }
  if (!cos_parallax.empty()) {
    // The median parallax is the parallax of the median cosine.
    auto mid = cos_parallax.begin() + cos_parallax.size() / 2;
    std::nth_element(cos_parallax.begin(), mid, cos_parallax.end());
    check.parallax_deg = std::acos(std::clamp(*mid, -1.0, 1.0)) * kRadToDeg;
  }
  return check;
}

// A calibrated motion with its F score (ScoreFundamental of
// K^-T [t]x R K^-1) and inliers.
struct CalibratedFit {
  Rigid3d motion;
  ModelScore score;
  std::vector<char> inliers;
};

CalibratedFit ScoreMotion(const Rigid3d& motion, const Matches& m,
                          double sigma) {
  const Eigen::Matrix3d K_inv = CameraMatrix(m.camera).inverse();
  CalibratedFit fit;
  fit.motion = motion;
  fit.score =
      ScoreFundamental(K_inv.transpose() * EssentialFromPose(motion) * K_inv,
                       m.points1, m.points2, sigma, &fit.inliers);
  return fit;
}

// Local optimization on the essential manifold: refit the motion to the
// Sampson error of its inliers and rescore, while the score rises.
CalibratedFit OptimizeMotion(const Rigid3d& seed, const Matches& m,
                             double sigma) {
  const Eigen::Matrix3d K = CameraMatrix(m.camera);
  CalibratedFit best = ScoreMotion(seed, m, sigma);
  std::vector<int> indices;
  for (int round = 0; round < kCalibratedRounds; ++round) {
    indices.clear();
    for (size_t i = 0; i < best.inliers.size(); ++i) {
      if (best.inliers[i]) indices.push_back(static_cast<int>(i));
    }
    CalibratedFit fit = ScoreMotion(
        RefineRelativePose(K, K, m.points1, m.points2, indices, best.motion), m,
        sigma);
    if (!(fit.score.score > best.score.score)) break;
    best = std::move(fit);
  }
  return best;
}

// Within 1 deg of rotation and 5 deg of translation direction.
bool SameMotion(const Rigid3d& a, const Rigid3d& b) {
  const double cos_t =
      a.translation.normalized().dot(b.translation.normalized());
  return a.rotation.angularDistance(b.rotation) < 1.0 / kRadToDeg &&
         cos_t > std::cos(5.0 / kRadToDeg);
}

bool AgreesWithPrior(const Rigid3d& motion, const TwoViewOptions& options) {
  const Rigid3d& prior = *options.motion_prior;
  const double cos_t =
      motion.translation.normalized().dot(prior.translation.normalized());
  return motion.rotation.angularDistance(prior.rotation) * kRadToDeg <=
             options.max_prior_rotation_deg &&
         std::acos(std::clamp(cos_t, -1.0, 1.0)) * kRadToDeg <=
             options.max_prior_direction_deg;
}

std::string Describe(const std::string& reason, const std::string& detail) {
  return reason + ": " + detail;
}

// ORB-SLAM2 ReconstructH/F: screens every motion (midpoint triangulation),
// checks the winner again with the DLT and keeps it if it is a clear winner
// with enough good points and parallax.
void SelectMotion(const std::vector<Rigid3d>& motions, double second_ratio,
                  const Matches& matches, int num_inliers,
                  const TwoViewOptions& options, TwoViewResult* result) {
  if (motions.empty()) {
    result->failure = Describe("too few triangulated", "no motion candidate");
    return;
  }
  const double sigma = options.sigma_px;
  std::vector<int> good(motions.size());
  for (size_t i = 0; i < motions.size(); ++i) {
    good[i] = CheckMotion(motions[i], Triangulation::kMidpoint, matches,
                          result->inliers, sigma)
                  .num_good;
  }
  // The winner among the candidates `allowed`, and the runner-up among the
  // allowed motions that really differ from it (noise splits a descent's
  // single H motion into two close ones).
  auto select = [&](auto allowed, int* best, int* second) {
    *best = -1;
    *second = 0;
    for (size_t i = 0; i < motions.size(); ++i) {
      if (allowed(i) && (*best < 0 || good[i] > good[*best])) {
        *best = static_cast<int>(i);
      }
    }
    if (*best < 0) return;
    for (size_t i = 0; i < motions.size(); ++i) {
      if (allowed(i) && static_cast<int>(i) != *best &&
          !SameMotion(motions[i], motions[*best])) {
        *second = std::max(*second, good[i]);
      }
    }
  };
  int best = -1, second = 0;
  select([](size_t) { return true; }, &best, &second);
  if (options.motion_prior) {
    // The prior only settles ties: a clear winner that contradicts it is a
    // failure, never a reason to take a loser that agrees with it (a prior
    // off in time at a turn agrees with wrong motions).
    const bool clear = second <= second_ratio * good[best];
    if (clear && !AgreesWithPrior(motions[best], options)) {
      result->failure =
          Describe("disagrees with the prior",
                   "the clear winner among " + std::to_string(motions.size()) +
                       " motion candidates is outside "
                       "the prior's bounds");
      return;
    }
    if (!clear) {
      select([&](size_t i) { return AgreesWithPrior(motions[i], options); },
             &best, &second);
    }
    if (best < 0) {
      result->failure = Describe("disagrees with the prior",
                                 std::to_string(motions.size()) +
                                     " motion candidates, none within the "
                                     "prior's rotation/direction bounds");
      return;
    }
  }
  const Rigid3d& motion = motions[best];
  MotionCheck winner =
      CheckMotion(motion, Triangulation::kDlt, matches, result->inliers, sigma);
  const int required =
      std::max(options.min_triangulated,
               static_cast<int>(
                   std::ceil(options.min_triangulated_fraction * num_inliers)));
  result->parallax_deg = winner.parallax_deg;
  std::ostringstream detail;
  if (winner.num_good < required) {
    detail << "best motion has " << winner.num_good << " good points of "
           << num_inliers << " inliers, need " << required;
    result->failure = Describe("too few triangulated", detail.str());
  } else if (winner.parallax_deg < options.min_parallax_deg) {
    detail << "median " << winner.parallax_deg << " deg < "
           << options.min_parallax_deg << " deg";
    result->failure = Describe("low parallax", detail.str());
  } else if (second > second_ratio * good[best]) {
    detail << "second best motion has " << second << " good points vs "
           << good[best];
    result->failure = Describe("ambiguous", detail.str());
  } else if (winner.num_triangulated < options.min_triangulated) {
    detail << winner.num_triangulated << " points with parallax, need "
           << options.min_triangulated;
    result->failure = Describe("too few triangulated", detail.str());
  } else {
    result->success = true;
    result->cam2_from_cam1 = motion;
    result->E = EssentialFromPose(motion);
    result->points.swap(winner.points);
    result->triangulated.swap(winner.triangulated);
    result->num_triangulated = winner.num_triangulated;
  }
}

// The F branch's motion: E = K^T F K of the RANSAC F is not essential and
// on near-planar ground (lawns) the 8-point F is near-degenerate, so its
// inliers can follow a wrong epipole. The motion of E and the best
// homography motions (screened on the H inliers) each seed OptimizeMotion;
// the highest F score wins. All four decompositions of E share the score,
// so cheirality is left to SelectMotion.
CalibratedFit FitCalibratedMotion(const Eigen::Matrix3d& K,
                                  const std::vector<Rigid3d>& h_motions,
                                  const std::vector<char>& h_inliers,
                                  const Matches& matches, double sigma,
                                  const Eigen::Matrix3d& F) {
  std::vector<Rigid3d> seeds = {DecomposeEssential(K.transpose() * F * K)[0]};
  std::vector<std::pair<int, size_t>> ranked;  // (-good, index)
  for (size_t i = 0; i < h_motions.size(); ++i) {
    ranked.emplace_back(-CheckMotion(h_motions[i], Triangulation::kMidpoint,
                                     matches, h_inliers, sigma)
                             .num_good,
                        i);
  }
  std::sort(ranked.begin(), ranked.end());
  for (size_t i = 0; i < ranked.size() && i < kHomographySeeds; ++i) {
    seeds.push_back(h_motions[ranked[i].second]);
  }
  CalibratedFit best;
  for (const Rigid3d& seed : seeds) {
    CalibratedFit fit = OptimizeMotion(seed, matches, sigma);
    if (best.inliers.empty() || fit.score.score > best.score.score) {
      best = std::move(fit);
    }
  }
  return best;
}

}  // namespace

void TwoViewOptions::Check() const {
  DCSLAM_CHECK(std::isfinite(sigma_px) && sigma_px > 0,
               "two-view sigma_px must be > 0, got " << sigma_px);
  DCSLAM_CHECK(max_iterations >= 1,
               "two-view max_iterations must be >= 1, got " << max_iterations);
  DCSLAM_CHECK(
      min_parallax_deg >= 0 && min_parallax_deg < 90,
      "two-view min_parallax_deg must be in [0, 90), got " << min_parallax_deg);
  DCSLAM_CHECK(
      min_triangulated >= 1,
      "two-view min_triangulated must be >= 1, got " << min_triangulated);
  DCSLAM_CHECK(min_triangulated_fraction >= 0 && min_triangulated_fraction <= 1,
               "two-view min_triangulated_fraction must be in [0, 1], got "
                   << min_triangulated_fraction);
  DCSLAM_CHECK(!motion_prior ||
                   (motion_prior->translation.norm() > 0 &&
                    max_prior_rotation_deg > 0 && max_prior_direction_deg > 0),
               "two-view motion_prior needs a translation and positive "
               "bounds");
  DCSLAM_CHECK(homography_ratio_threshold > 0 && homography_ratio_threshold < 1,
               "two-view homography_ratio_threshold must be in (0, 1), got "
                   << homography_ratio_threshold);
}

TwoViewResult InitializeTwoView(const TwoViewCamera& camera,
                                const std::vector<Eigen::Vector2d>& points1,
                                const std::vector<Eigen::Vector2d>& points2,
                                const TwoViewOptions& options) {
  options.Check();
  CheckCamera(camera, "two-view camera");
  CheckMatches(points1, points2);
  const int n = static_cast<int>(points1.size());
  TwoViewResult result;
  result.points.assign(n, Eigen::Vector3d::Zero());
  result.triangulated.assign(n, 0);
  result.inliers.assign(n, 0);
  const int min_matches = std::max(kSampleSize, options.min_triangulated);
  if (n < min_matches) {
    result.failure =
        Describe("too few matches",
                 std::to_string(n) + " < " + std::to_string(min_matches));
    return result;
  }

  const std::vector<std::vector<int>> sets =
      SampleSets(n, options.max_iterations, options.random_seed);
  ModelFit h = RunRansac(sets, points1, points2, options.sigma_px,
                         &EstimateHomography, &ScoreHomography);
  ModelFit f = RunRansac(sets, points1, points2, options.sigma_px,
                         &EstimateFundamental, &ScoreFundamental);
  result.H = h.model;
  result.F = f.model;
  result.score_h = h.score.score;
  result.score_f = f.score.score;
  const double total = result.score_h + result.score_f;
  const bool use_h =
      total > 0 && result.score_h / total > options.homography_ratio_threshold;
  result.model = use_h ? TwoViewResult::Model::kHomography
                       : TwoViewResult::Model::kFundamental;
  ModelFit& chosen = use_h ? h : f;
  result.inliers = chosen.inliers;
  const int num_inliers = chosen.score.num_inliers;
  if (num_inliers < options.min_triangulated) {
    result.failure = Describe(
        "too few inliers", std::to_string(num_inliers) + " of " +
                               std::to_string(n) + " matches fit the " +
                               (use_h ? "homography" : "fundamental matrix"));
    return result;
  }

  Matches matches{camera, points1, points2, {}, {}};
  matches.normalized1.resize(n);
  matches.normalized2.resize(n);
  for (int i = 0; i < n; ++i) {
    matches.normalized1[i] = Normalize(camera, points1[i]);
    matches.normalized2[i] = Normalize(camera, points2[i]);
  }
  const Eigen::Matrix3d K = CameraMatrix(camera);
  const Eigen::Matrix3d K_inv = K.inverse();
  const std::vector<Rigid3d> h_motions =
      DecomposeHomography(K_inv * result.H * K, nullptr);
  if (use_h) {
    if (h_motions.empty()) {
      result.failure =
          Describe("low parallax",
                   "the homography is a rotation (equal singular values)");
      return result;
    }
    SelectMotion(h_motions, kSecondBestRatioH, matches, num_inliers, options,
                 &result);
    return result;
  }
  const CalibratedFit fit = FitCalibratedMotion(
      K, h_motions, h.inliers, matches, options.sigma_px, f.model);
  result.inliers = fit.inliers;
  if (fit.score.num_inliers < options.min_triangulated) {
    result.failure =
        Describe("too few inliers", std::to_string(fit.score.num_inliers) +
                                        " of " + std::to_string(n) +
                                        " matches fit the calibrated motion");
    return result;
  }
  SelectMotion(DecomposeEssential(EssentialFromPose(fit.motion)),
               kSecondBestRatioF, matches, fit.score.num_inliers, options,
               &result);
  return result;
}

RelativeGeometry GeometryFromPoses(const TwoViewCamera& camera1,
                                   const TwoViewCamera& camera2,
                                   const Rigid3d& cam1_from_world,
                                   const Rigid3d& cam2_from_world,
                                   const std::vector<Eigen::Vector2d>& points1,
                                   const std::vector<Eigen::Vector2d>& points2,
                                   double max_error_px) {
  CheckCamera(camera1, "two-view camera 1");
  CheckCamera(camera2, "two-view camera 2");
  CheckMatches(points1, points2);
  DCSLAM_CHECK(std::isfinite(max_error_px) && max_error_px > 0,
               "two-view max_error_px must be > 0, got " << max_error_px);
  RelativeGeometry geometry;
  geometry.cam2_from_cam1 = cam2_from_world * cam1_from_world.Inverse();
  const double baseline = geometry.cam2_from_cam1.translation.norm();
  DCSLAM_CHECK(baseline > 1e-12 && std::isfinite(baseline),
               "two-view geometry from poses: the camera centres coincide "
               "(baseline "
                   << baseline << "), E is undefined");
  geometry.E = EssentialFromPose(geometry.cam2_from_cam1);
  const Eigen::Matrix3d F = CameraMatrix(camera2).inverse().transpose() *
                            geometry.E * CameraMatrix(camera1).inverse();
  geometry.F = F / F.norm();
  const double max_error2 = max_error_px * max_error_px;
  geometry.inliers.assign(points1.size(), 0);
  for (size_t i = 0; i < points1.size(); ++i) {
    if (SampsonErrorSquared(geometry.F, points1[i], points2[i]) < max_error2) {
      geometry.inliers[i] = 1;
      ++geometry.num_inliers;
    }
  }
  return geometry;
}

bool TriangulatePoint(const Rigid3d& cam1_from_world,
                      const Rigid3d& cam2_from_world,
                      const Eigen::Vector2d& normalized1,
                      const Eigen::Vector2d& normalized2,
                      Eigen::Vector3d* point_world) {
  Eigen::Vector3d point;
  if (!TriangulateDlt(cam1_from_world.ToMatrix(), cam2_from_world.ToMatrix(),
                      normalized1, normalized2, &point)) {
    return false;
  }
  if (!((cam1_from_world * point).z() > 0) ||
      !((cam2_from_world * point).z() > 0)) {
    return false;
  }
  *point_world = point;
  return true;
}

}  // namespace dcslam
