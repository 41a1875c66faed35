#include "slam_frontend/unified/fragment_aligner.h"

#include <cmath>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct PosePair {
  Rigid3d world_from_cam;  // As mapped (fragment frame).
  Rigid3d predicted;       // world_from_cam2 from the trajectory.
};

std::vector<PosePair> PairsWithPrior(
    const Reconstruction& fragment,
    const std::map<image_t, Rigid3d>& world_from_doc) {
  std::vector<PosePair> pairs;
  for (const auto& [id, image] : fragment.images) {
    const auto it = world_from_doc.find(id);
    if (it == world_from_doc.end()) continue;
    pairs.push_back({image.cam_from_world.Inverse(), it->second});
  }
  return pairs;
}

double Extent(const std::vector<PosePair>& pairs) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const PosePair& p : pairs) mean += p.predicted.translation;
  mean /= std::max<size_t>(pairs.size(), 1);
  double extent = 0;
  for (const PosePair& p : pairs) {
    extent = std::max(extent, (p.predicted.translation - mean).norm());
  }
  return extent;
}

Rigid3d Apply(const Sim3d& new_from_old, const Rigid3d& world_from_cam) {
  return Rigid3d(new_from_old.rotation * world_from_cam.rotation,
                 new_from_old * world_from_cam.translation);
}

// Centre and rotation RMSE of the pairs under `world_from_fragment`.
void Errors(const std::vector<PosePair>& pairs, const std::vector<char>& use,
            const Sim3d& world_from_fragment, double* center_rmse_m,
            double* rotation_rmse_deg) {
  double sum_c = 0, sum_r = 0;
  int n = 0;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!use[i]) continue;
    const Rigid3d pose = Apply(world_from_fragment, pairs[i].world_from_cam);
    sum_c += (pose.translation - pairs[i].predicted.translation).squaredNorm();
    const double angle =
        pose.rotation.angularDistance(pairs[i].predicted.rotation);
    sum_r += angle * angle;
    ++n;
  }
  *center_rmse_m = n > 0 ? std::sqrt(sum_c / n) : 0;
  *rotation_rmse_deg = n > 0 ? std::sqrt(sum_r / n) * kRadToDeg : 0;
}

// Step 2: rigid correction on centres plus axis points (step 1 applied).
bool AxisAlignment(const std::vector<PosePair>& pairs,
                   const std::vector<char>& use, const Sim3d& step1,
                   double axis_length_m, Sim3d* correction) {
  std::vector<Eigen::Vector3d> src, dst;
  for (size_t i = 0; i < pairs.size(); ++i) {
    if (!use[i]) continue;
    const Rigid3d mapped = Apply(step1, pairs[i].world_from_cam);
    const Rigid3d& predicted = pairs[i].predicted;
    src.push_back(mapped.translation);
    dst.push_back(predicted.translation);
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d unit = Eigen::Vector3d::Unit(axis) * axis_length_m;
      src.push_back(mapped.translation + mapped.rotation * unit);
      dst.push_back(predicted.translation + predicted.rotation * unit);
    }
  }
  return EstimateAlignment(AlignmentModel::kRigid3, src, dst, {}, correction);
}

}  // namespace

void FragmentAlignerOptions::Check() const {
  DCSLAM_CHECK(
      min_sim3_images >= 3,
      "FragmentAligner.min_sim3_images must be >= 3, got " << min_sim3_images);
  DCSLAM_CHECK(min_sim3_extent_m >= 0 && max_center_error_m > 0 &&
                   max_center_error_fraction >= 0,
               "FragmentAligner distances must be positive");
  DCSLAM_CHECK(axis_length_fraction > 0 && min_axis_length_m > 0,
               "FragmentAligner axis lengths must be positive");
}

FragmentAlignment AlignFragment(
    const Reconstruction& fragment,
    const std::map<image_t, Rigid3d>& world_from_doc,
    const FragmentAlignerOptions& options) {
  options.Check();
  FragmentAlignment result;
  result.num_images = static_cast<int>(fragment.images.size());
  const std::vector<PosePair> pairs = PairsWithPrior(fragment, world_from_doc);
  result.num_with_prior = static_cast<int>(pairs.size());
  if (pairs.empty()) {
    result.method = "unplaced";
    return result;
  }
  result.extent_m = Extent(pairs);
  std::vector<char> use(pairs.size(), 1);
  Sim3d step1;
  result.method = "trajectory";
  if (result.num_with_prior >= options.min_sim3_images &&
      result.extent_m >= options.min_sim3_extent_m) {
    std::vector<Eigen::Vector3d> src, dst;
    for (const PosePair& p : pairs) {
      src.push_back(p.world_from_cam.translation);
      dst.push_back(p.predicted.translation);
    }
    RansacAlignmentOptions ransac;
    ransac.max_error =
        std::max(options.max_center_error_m,
                 options.max_center_error_fraction * result.extent_m);
    ransac.random_seed = options.random_seed;
    const RansacAlignmentResult fit =
        EstimateAlignmentRansac(AlignmentModel::kSim3, src, dst, ransac);
    if (fit.success &&
        static_cast<int>(fit.num_inliers) >= options.min_sim3_images) {
      step1 = fit.dst_from_src;
      use = fit.inlier_mask;
      result.method = "sim3";
    }
  }
  result.num_inliers = static_cast<int>(std::count(use.begin(), use.end(), 1));
  Errors(pairs, use, Sim3d(), &result.center_rmse_before_m,
         &result.rotation_rmse_before_deg);
  const double axis_length =
      std::max(options.min_axis_length_m,
               options.axis_length_fraction * result.extent_m);
  Sim3d correction;
  if (!AxisAlignment(pairs, use, step1, axis_length, &correction)) {
    correction = Sim3d();  // Cannot happen for >= 1 pose; keep step 1.
  }
  result.world_from_fragment = correction * step1;
  Errors(pairs, use, result.world_from_fragment, &result.center_rmse_m,
         &result.rotation_rmse_deg);
  return result;
}

std::map<image_t, Rigid3d> PredictedPoses(const UnifiedInputs& inputs) {
  const TrajectoryPrior prior(&inputs.localization,
                              inputs.priors.cam0_from_cam2,
                              inputs.priors.time_offset_ns);
  std::map<image_t, Rigid3d> poses;
  for (const auto& [id, info] : inputs.images) {
    Rigid3d world_from_cam2;
    if (prior.WorldFromDoc(info.timestamp_ns, &world_from_cam2)) {
      poses[id] = world_from_cam2;
    }
  }
  return poses;
}

namespace {

// Adds a fragment (already in the world frame) to `model`.
void MergeFragment(const Reconstruction& fragment, Reconstruction* model) {
  for (const auto& [id, image] : fragment.images) {
    DCSLAM_CHECK(model->images.count(id) == 0,
                 "image " << image.name << " is in two fragments");
    Image copy = image;
    for (Point2D& p : copy.points2D) p.point3D_id = kInvalidPoint3DId;
    model->images[id] = std::move(copy);
  }
  for (const auto& [id, point] : fragment.points3D) {
    const point3D_t new_id =
        model->AddPoint3D(point.xyz, point.track, point.color);
    model->points3D[new_id].error = point.error;
  }
}

Image UntrackedImage(const DocumentationImageInfo& info, const Camera& camera,
                     const Rigid3d& world_from_cam,
                     const FeatureKeypointsBlob* keypoints) {
  Image image;
  image.image_id = info.image_id;
  image.name = info.name;
  image.camera_id = camera.camera_id;
  image.cam_from_world = world_from_cam.Inverse();
  if (keypoints != nullptr) {
    image.points2D.resize(keypoints->rows());
    for (Eigen::Index i = 0; i < keypoints->rows(); ++i) {
      image.points2D[i].xy =
          Eigen::Vector2d((*keypoints)(i, 0), (*keypoints)(i, 1));
    }
  }
  return image;
}

}  // namespace

AlignedModel AlignFragments(
    const std::map<int64_t, Reconstruction>& fragments,
    const UnifiedInputs& inputs,
    const std::map<image_t, FeatureKeypointsBlob>& keypoints,
    const FragmentAlignerOptions& options) {
  options.Check();
  const std::map<image_t, Rigid3d> predicted = PredictedPoses(inputs);
  AlignedModel aligned;
  aligned.model.cameras[inputs.camera.camera_id] = inputs.camera;
  for (const auto& [fragment_id, fragment] : fragments) {
    FragmentAlignment alignment = AlignFragment(fragment, predicted, options);
    alignment.fragment_id = fragment_id;
    if (alignment.method != "unplaced") {
      Reconstruction placed = fragment;
      placed.Transform(alignment.world_from_fragment);
      MergeFragment(placed, &aligned.model);
    } else {
      for (const auto& [id, image] : fragment.images) {
        aligned.unplaced.push_back(id);
      }
    }
    aligned.fragments.push_back(alignment);
  }
  for (const auto& [id, info] : inputs.images) {
    if (info.group >= 0 || aligned.model.images.count(id) > 0) continue;
    const auto pose = predicted.find(id);
    if (pose == predicted.end()) {
      aligned.unplaced.push_back(id);
      continue;
    }
    const auto kp = keypoints.find(id);
    aligned.model.images[id] =
        UntrackedImage(info, inputs.camera, pose->second,
                       kp != keypoints.end() ? &kp->second : nullptr);
    aligned.untracked_placed.push_back(id);
  }
  return aligned;
}

Json FragmentAlignment::ToJson() const {
  Json j = Json::Object();
  j["fragment_id"] = fragment_id;
  j["method"] = method;
  j["num_images"] = num_images;
  j["num_with_prior"] = num_with_prior;
  j["num_inliers"] = num_inliers;
  j["extent_m"] = extent_m;
  j["scale"] = world_from_fragment.scale;
  j["center_rmse_before_m"] = center_rmse_before_m;
  j["center_rmse_m"] = center_rmse_m;
  j["rotation_rmse_before_deg"] = rotation_rmse_before_deg;
  j["rotation_rmse_deg"] = rotation_rmse_deg;
  return j;
}

Json AlignedModel::ToJson() const {
  Json j = Json::Object();
  Json list = Json::Array();
  for (const FragmentAlignment& f : fragments) list.push_back(f.ToJson());
  j["fragments"] = list;
  j["num_images"] = static_cast<int64_t>(model.images.size());
  j["num_points3D"] = static_cast<int64_t>(model.points3D.size());
  j["num_untracked_placed"] = static_cast<int64_t>(untracked_placed.size());
  j["num_unplaced"] = static_cast<int64_t>(unplaced.size());
  return j;
}

}  // namespace dcslam
