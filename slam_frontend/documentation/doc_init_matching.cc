#include "slam_frontend/documentation/doc_init_matching.h"

#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "slam_frontend/features/orb_descriptor.h"
#include "slam_frontend/matching/match_util.h"

namespace dcslam {
namespace {

// Best candidate per f1 feature (ratio test), one to one (a claimed f2
// feature keeps the closer f1 feature), then the rotation check.
// `candidates(i1, &out)` lists the f2 features to consider for i1.
template <typename CandidateFn>
FeatureMatches MatchWithCandidates(const FrameFeatures& f1,
                                   const FrameFeatures& f2,
                                   const InitMatchOptions& options,
                                   CandidateFn&& candidates) {
  std::vector<int> owner(f2.size(), -1);  // f2 index -> f1 index.
  std::vector<int> owner_distance(f2.size(), BestTwo::kNone);
  std::vector<uint32_t> list;
  for (uint32_t i1 = 0; i1 < f1.size(); ++i1) {
    list.clear();
    candidates(i1, &list);
    BestTwo best;
    for (uint32_t i2 : list) {
      best.Add(HammingDistance(f1.descriptors[i1], f2.descriptors[i2]),
               static_cast<int>(i2));
    }
    if (!best.Found() || best.dist1 > options.max_distance ||
        !best.PassesRatio(options.nn_ratio)) {
      continue;
    }
    const int i2 = best.index1;
    if (best.dist1 < owner_distance[i2]) {
      owner[i2] = static_cast<int>(i1);
      owner_distance[i2] = best.dist1;
    }
  }
  FeatureMatches matches;
  for (uint32_t i2 = 0; i2 < f2.size(); ++i2) {
    if (owner[i2] >= 0) matches.emplace_back(owner[i2], i2);
  }
  std::sort(matches.begin(), matches.end());
  if (!options.check_orientation || matches.empty()) return matches;
  RotationHistogram histogram(options.histogram_bins);
  for (uint32_t m = 0; m < matches.size(); ++m) {
    histogram.Add(f1.keypoints[matches[m].first].angle_deg -
                      f2.keypoints[matches[m].second].angle_deg,
                  m);
  }
  const std::vector<uint32_t> rejected = histogram.Rejected();
  FeatureMatches kept;
  size_t r = 0;
  for (uint32_t m = 0; m < matches.size(); ++m) {
    if (r < rejected.size() && rejected[r] == m) {
      ++r;
      continue;
    }
    kept.push_back(matches[m]);
  }
  return kept;
}

// Clips the segment a-b to the box [lo, hi]^2 (Liang-Barsky); false if
// nothing is left.
bool ClipSegment(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                 Eigen::Vector2d* a, Eigen::Vector2d* b) {
  const Eigen::Vector2d d = *b - *a;
  double t0 = 0, t1 = 1;
  for (int k = 0; k < 2; ++k) {
    const double p[2] = {-d[k], d[k]};
    const double q[2] = {(*a)[k] - lo[k], hi[k] - (*a)[k]};
    for (int s = 0; s < 2; ++s) {
      if (std::abs(p[s]) < 1e-12) {
        if (q[s] < 0) return false;
        continue;
      }
      const double t = q[s] / p[s];
      if (p[s] < 0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
    }
  }
  if (t0 > t1) return false;
  const Eigen::Vector2d start = *a + t0 * d;
  *b = *a + t1 * d;
  *a = start;
  return true;
}

}  // namespace

void InitMatchOptions::Check() const {
  DCSLAM_CHECK(max_distance > 0 && max_distance <= 256,
               "initialization matching: max_distance must be in (0, 256]");
  DCSLAM_CHECK(nn_ratio > 0 && nn_ratio <= 1,
               "initialization matching: nn_ratio must be in (0, 1]");
  DCSLAM_CHECK(histogram_bins > 0,
               "initialization matching: histogram_bins must be > 0");
}

FeatureMatches MatchInWindow(const FrameFeatures& f1, const FrameFeatures& f2,
                             double radius_px,
                             const InitMatchOptions& options) {
  options.Check();
  DCSLAM_CHECK(radius_px > 0, "MatchInWindow: radius must be > 0");
  return MatchWithCandidates(
      f1, f2, options, [&](uint32_t i1, std::vector<uint32_t>* out) {
        const int level = f1.octave(i1);
        *out = f2.FeaturesInArea(f1.points[i1].x(), f1.points[i1].y(),
                                 static_cast<float>(radius_px), level, level);
      });
}

FeatureMatches MatchAlongEpipolarSegments(
    const SlamCamera& camera, const FrameFeatures& f1, const FrameFeatures& f2,
    const Rigid3d& cam2_from_cam1, double min_depth_m, double max_depth_m,
    double band_px, const InitMatchOptions& options) {
  options.Check();
  DCSLAM_CHECK(min_depth_m > 0 && max_depth_m > min_depth_m && band_px > 0,
               "MatchAlongEpipolarSegments: need 0 < min_depth < max_depth "
               "and band > 0");
  const Eigen::Matrix3d R = cam2_from_cam1.rotation.toRotationMatrix();
  const Eigen::Vector3d& t = cam2_from_cam1.translation;
  const Eigen::Vector2d lo(camera.min_x, camera.min_y);
  const Eigen::Vector2d hi(camera.max_x, camera.max_y);
  std::vector<uint32_t> stamp(f2.size(), UINT32_MAX);
  return MatchWithCandidates(
      f1, f2, options, [&](uint32_t i1, std::vector<uint32_t>* out) {
        const int level = f1.octave(i1);
        const double band = band_px * camera.scales[level] / camera.scales[0];
        const Eigen::Vector3d ray =
            R * camera.Unproject(f1.points[i1].cast<double>(), 1.0);
        // Depths with the point in front of camera 2 (z >= 1 cm).
        double d0 = min_depth_m, d1 = max_depth_m;
        if (ray.z() > 1e-9) {
          d0 = std::max(d0, (0.01 - t.z()) / ray.z());
        } else if (ray.z() < -1e-9) {
          d1 = std::min(d1, (0.01 - t.z()) / ray.z());
        } else if (t.z() < 0.01) {
          return;
        }
        if (d0 >= d1) return;
        Eigen::Vector2d a = camera.Project(ray * d0 + t);
        Eigen::Vector2d b = camera.Project(ray * d1 + t);
        const Eigen::Vector2d margin = Eigen::Vector2d::Constant(band);
        if (!ClipSegment(lo - margin, hi + margin, &a, &b)) return;
        const Eigen::Vector2d dir = b - a;
        const double length = dir.norm();
        const int steps = 1 + static_cast<int>(length / band);
        for (int s = 0; s <= steps; ++s) {
          const Eigen::Vector2d c = a + dir * (static_cast<double>(s) / steps);
          for (uint32_t i2 : f2.FeaturesInArea(
                   static_cast<float>(c.x()), static_cast<float>(c.y()),
                   static_cast<float>(1.5 * band), level - 1, level + 1)) {
            if (stamp[i2] == i1) continue;
            stamp[i2] = i1;
            // Distance to the segment.
            const Eigen::Vector2d p = f2.points[i2].cast<double>();
            double u = length > 0 ? (p - a).dot(dir) / (length * length) : 0;
            u = std::clamp(u, 0.0, 1.0);
            if ((a + u * dir - p).norm() <= band) out->push_back(i2);
          }
        }
        std::sort(out->begin(), out->end());
      });
}

}  // namespace dcslam
