#include "colmap_ext/scene/model_comparison.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "colmap_ext/scene/synthetic.h"

namespace dcslam {
namespace {

TEST(ModelComparison, RecoversSimilarityAndFlagsOutliers) {
  const Reconstruction truth = SynthesizeScene(SyntheticSceneOptions());
  Reconstruction model = truth;
  const Sim3d model_from_truth(0.3,
                               ExpSO3<double>(Eigen::Vector3d(0.2, 1.0, -0.4)),
                               Eigen::Vector3d(4, 5, 6));
  model.Transform(model_from_truth);
  ModelComparison cmp = CompareModels(model, truth, ModelComparisonOptions());
  ASSERT_TRUE(cmp.aligned);
  EXPECT_EQ(cmp.num_common_images, truth.images.size());
  EXPECT_NEAR(cmp.reference_from_model.scale, 1.0 / 0.3, 1e-9);
  EXPECT_LT(cmp.position_rmse_m, 1e-9);
  EXPECT_LT(cmp.rotation_median_deg, 1e-6);
  ASSERT_EQ(cmp.images.size(), truth.images.size());
  for (const ComparedImage& image : cmp.images) {
    EXPECT_LT((image.aligned_center - image.reference_center).norm(), 1e-9);
  }
  const std::string csv = cmp.ImagesCsv();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'),
            static_cast<long>(truth.images.size()) + 1);
  EXPECT_EQ(csv.rfind("name,aligned_x,", 0), 0u);

  // One image folded onto another place: an outlier, visible in max error.
  Image& moved = model.images.begin()->second;
  moved.cam_from_world =
      std::next(model.images.begin(), 5)->second.cam_from_world;
  cmp = CompareModels(model, truth, ModelComparisonOptions());
  ASSERT_TRUE(cmp.aligned);
  EXPECT_EQ(cmp.num_inliers, truth.images.size() - 1);
  EXPECT_GT(cmp.position_max_m, 0.1);
}

TEST(ModelComparison, TooFewCommonImages) {
  const Reconstruction truth = SynthesizeScene(SyntheticSceneOptions());
  Reconstruction model = truth;
  for (auto& [id, image] : model.images) image.name = "other/" + image.name;
  const ModelComparison cmp =
      CompareModels(model, truth, ModelComparisonOptions());
  EXPECT_FALSE(cmp.aligned);
  EXPECT_TRUE(cmp.ToJson().at("position_rmse_m").is_null());
}

}  // namespace
}  // namespace dcslam
