// Commands over datasets and synthetic scenes.
#include <iostream>

#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/scene/synthetic.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/option_manager.h"
#include "colmap_ext/util/timer.h"
#include "exporters/workspace/workspace.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/exe/commands.h"

namespace dcslam {

int RunDatasetValidator(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  DatasetOptions dataset;
  OptionManager options("dataset_validator",
                        "Validates DATASET (docs/dataset_format.md) and prints "
                        "a JSON summary; with --workspace_path also writes "
                        "reports/dataset_validator.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddDefaultOption("workspace_path", &workspace_path);
  options.AddDefaultOption("Dataset.require_stereo", &dataset.require_stereo);
  options.AddDefaultOption("Dataset.require_documentation",
                           &dataset.require_documentation);
  options.AddDefaultOption("Dataset.check_image_files",
                           &dataset.check_image_files);
  options.AddDefaultOption("Dataset.check_image_size",
                           &dataset.check_image_size);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  const Dataset d = LoadDataset(dataset_path, dataset);
  const Json summary = d.Summary();
  std::cout << summary.Dump();
  if (!workspace_path.empty()) {
    const Workspace ws(workspace_path, /*overwrite=*/true);
    ws.CheckOutsideDataset(dataset_path);
    ws.WriteReport("dataset_validator", summary, &options);
  }
  return EXIT_SUCCESS;
}

int RunSyntheticDatabase(int argc, char** argv) {
  std::string workspace_path;
  bool overwrite = false;
  SyntheticSceneOptions scene;
  int model_id = static_cast<int>(scene.camera_model);
  OptionManager options(
      "synthetic_database",
      "Writes WORKSPACE/database.db (cameras, images, keypoints, descriptors, "
      "matches, two_view_geometries) for a synthetic downward-camera survey, "
      "and its exact model in WORKSPACE/groundtruth/sparse.");
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("overwrite", &overwrite);
  options.AddDefaultOption("Synthetic.num_images", &scene.num_images);
  options.AddDefaultOption("Synthetic.num_points", &scene.num_points);
  options.AddDefaultOption("Synthetic.num_passes", &scene.num_passes);
  options.AddDefaultOption("Synthetic.patch_size_m", &scene.patch_size_m);
  options.AddDefaultOption("Synthetic.height_m", &scene.height_m);
  options.AddDefaultOption("Synthetic.relief_m", &scene.relief_m);
  options.AddDefaultOption("Synthetic.camera_model_id", &model_id,
                           "COLMAP camera model id 0-10");
  options.AddDefaultOption("Synthetic.width", &scene.width);
  options.AddDefaultOption("Synthetic.height", &scene.height);
  options.AddDefaultOption("Synthetic.focal_length_px", &scene.focal_length_px);
  options.AddDefaultOption("Synthetic.keypoint_noise_px",
                           &scene.keypoint_noise_px);
  options.AddDefaultOption("Synthetic.num_distractor_keypoints",
                           &scene.num_distractor_keypoints);
  options.AddDefaultOption("Synthetic.min_shared_points",
                           &scene.min_shared_points);
  int64_t seed = 0;
  options.AddDefaultOption("Synthetic.seed", &seed);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  scene.seed = static_cast<uint64_t>(seed);
  scene.camera_model = static_cast<CameraModelId>(model_id);
  DCSLAM_CHECK(ExistsCameraModelWithId(scene.camera_model),
               "--Synthetic.camera_model_id " << model_id
                                              << " is not a COLMAP model id");
  scene.Check();

  Timer timer;
  const Workspace ws(workspace_path, overwrite);
  ws.ClaimOutputs("synthetic_database", {"database.db", "groundtruth/sparse"});
  if (overwrite) std::remove(ws.DatabasePath().c_str());
  const Reconstruction truth = SynthesizeScene(scene);
  Database database(ws.DatabasePath());
  const SyntheticDatabaseStats stats =
      WriteSyntheticDatabase(truth, scene, &database);
  const std::string model_dir = JoinPaths(ws.path(), "groundtruth", "sparse");
  CreateDirs(model_dir);
  WriteModel(truth, model_dir);

  Json report;
  report["num_images"] = static_cast<int64_t>(stats.num_images);
  report["num_points3D"] = static_cast<int64_t>(truth.points3D.size());
  report["num_keypoints"] = static_cast<int64_t>(stats.num_keypoints);
  report["num_verified_pairs"] = static_cast<int64_t>(stats.num_matched_pairs);
  report["database_path"] = ws.DatabasePath();
  report["groundtruth_model_path"] = model_dir;
  report["wall_time_s"] = timer.ElapsedSeconds();
  ws.WriteReport("synthetic_database", report, &options);
  std::cout << "Wrote " << stats.num_images << " images, "
            << truth.points3D.size() << " points, " << stats.num_matched_pairs
            << " verified pairs to " << ws.DatabasePath() << "\n";
  return EXIT_SUCCESS;
}

}  // namespace dcslam
