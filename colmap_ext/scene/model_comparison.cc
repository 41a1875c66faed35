#include "colmap_ext/scene/model_comparison.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/string.h"

namespace dcslam {

void ModelComparisonOptions::Check() const {
  DCSLAM_CHECK(max_error_fraction > 0 && max_error_fraction < 1,
               "max_error_fraction must be in (0, 1)");
}

Json ModelComparison::ToJson() const {
  Json j;
  j["num_reference_images"] = static_cast<int64_t>(num_reference_images);
  j["num_common_images"] = static_cast<int64_t>(num_common_images);
  j["num_inliers"] = static_cast<int64_t>(num_inliers);
  j["aligned"] = aligned;
  j["scale"] = reference_from_model.scale;
  j["reference_extent_m"] = reference_extent_m;
  // Errors exist only for an aligned model (null, not 0, otherwise).
  j["position_rmse_m"] = aligned ? Json(position_rmse_m) : Json();
  j["position_max_m"] = aligned ? Json(position_max_m) : Json();
  j["rotation_median_deg"] = aligned ? Json(rotation_median_deg) : Json();
  return j;
}

std::string ModelComparison::ImagesCsv() const {
  std::ostringstream ss;
  ss << "name,aligned_x,aligned_y,aligned_z,reference_x,reference_y,"
        "reference_z,error_m\n";
  for (const ComparedImage& image : images) {
    ss << image.name;
    for (const Eigen::Vector3d* v :
         {&image.aligned_center, &image.reference_center}) {
      for (int k = 0; k < 3; ++k) ss << "," << FormatDouble((*v)[k]);
    }
    ss << ","
       << FormatDouble((image.aligned_center - image.reference_center).norm())
       << "\n";
  }
  return ss.str();
}

ModelComparison CompareModels(const Reconstruction& model,
                              const Reconstruction& reference,
                              const ModelComparisonOptions& options) {
  options.Check();
  ModelComparison result;
  result.num_reference_images = reference.images.size();
  std::map<std::string, const Image*> by_name;
  for (const auto& [id, image] : reference.images) by_name[image.name] = &image;
  std::vector<Eigen::Vector3d> src, dst;
  std::vector<std::pair<const Image*, const Image*>> pairs;
  Eigen::AlignedBox3d box;
  for (const auto& [id, image] : model.images) {
    const auto it = by_name.find(image.name);
    if (it == by_name.end()) continue;
    src.push_back(image.ProjectionCenter());
    dst.push_back(it->second->ProjectionCenter());
    box.extend(dst.back());
    pairs.emplace_back(&image, it->second);
  }
  result.num_common_images = pairs.size();
  if (pairs.size() < 3) return result;
  result.reference_extent_m = box.diagonal().norm();
  RansacAlignmentOptions ransac;
  ransac.max_error =
      std::max(1e-9, options.max_error_fraction * result.reference_extent_m);
  const RansacAlignmentResult fit =
      EstimateAlignmentRansac(options.alignment, src, dst, ransac);
  if (!fit.success) return result;
  result.aligned = true;
  result.num_inliers = fit.num_inliers;
  result.reference_from_model = fit.dst_from_src;
  double sum_sq = 0.0;
  std::vector<double> angles;
  for (size_t i = 0; i < pairs.size(); ++i) {
    result.images.push_back(
        {pairs[i].first->name, fit.dst_from_src * src[i], dst[i]});
    const double e = (fit.dst_from_src * src[i] - dst[i]).norm();
    sum_sq += e * e;
    result.position_max_m = std::max(result.position_max_m, e);
    // Orientation in the reference frame: R_ref ~ R_model * R_s^T.
    const Eigen::Quaterniond aligned = pairs[i].first->cam_from_world.rotation *
                                       fit.dst_from_src.rotation.conjugate();
    angles.push_back(RotationAngleDeg(
        aligned.conjugate() * pairs[i].second->cam_from_world.rotation));
  }
  std::sort(result.images.begin(), result.images.end(),
            [](const ComparedImage& a, const ComparedImage& b) {
              return a.name < b.name;
            });
  result.position_rmse_m = std::sqrt(sum_sq / pairs.size());
  std::nth_element(angles.begin(), angles.begin() + angles.size() / 2,
                   angles.end());
  result.rotation_median_deg = angles[angles.size() / 2];
  return result;
}

}  // namespace dcslam
