#include "slam_frontend/unified/unified_stages.h"

#include <filesystem>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "importers/dataset/dataset.h"
#include "importers/dataset/dataset_files.h"
#include "slam_frontend/unified/unified_output.h"

namespace dcslam {
namespace {

Json WarningsJson(const std::vector<std::string>& warnings) {
  Json json = Json::Array();
  for (const std::string& w : warnings) {
    DCSLAM_LOG(WARNING) << w;
    json.push_back(w);
  }
  return json;
}

std::map<image_t, FeatureKeypointsBlob> UntrackedKeypoints(
    const Workspace& workspace, const UnifiedInputs& inputs) {
  const Database database(workspace.DatabasePath(), OpenMode::kReadOnly);
  std::map<image_t, FeatureKeypointsBlob> keypoints;
  for (const auto& [id, info] : inputs.images) {
    if (info.group < 0) keypoints[id] = database.ReadKeypoints(id);
  }
  return keypoints;
}

Reconstruction ReadStageModel(const std::string& dir,
                              const std::string& stage_before) {
  DCSLAM_CHECK(IsModelDir(dir), dir << " is not a model: run dcslam "
                                    << stage_before
                                    << " on this workspace "
                                       "first");
  return ReadModel(dir);
}

Json EurocMatrixJson(const Rigid3d& pose) {
  const Eigen::Matrix4d m = pose.ToMatrix4();
  Json data = Json::Array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) data.push_back(m(r, c));
  }
  Json j = Json::Object();
  j["cols"] = 4;
  j["rows"] = 4;
  j["data"] = data;
  return j;
}

// documentation/image_times.csv: each image's own-clock timestamp and the
// localization time the adjustment found for it.
void WriteImageTimes(const Workspace& workspace, const UnifiedInputs& inputs,
                     const DualBundleResult& result) {
  std::string csv =
      "#image_name,timestamp_ns,localization_time_ns,correction_s\n";
  for (const auto& [id, t_loc] : result.localization_times_ns) {
    const DocumentationImageInfo& info = inputs.images.at(id);
    const auto delta = result.image_time_corrections_s.find(id);
    csv += info.name + "," + std::to_string(info.timestamp_ns) + "," +
           std::to_string(t_loc) + "," +
           std::to_string(delta != result.image_time_corrections_s.end()
                              ? delta->second
                              : 0.0) +
           "\n";
  }
  WriteFileAtomic(
      JoinPaths(workspace.path(), "documentation", "image_times.csv"), csv);
}

}  // namespace

std::vector<std::string> FragmentAlignerOutputs() {
  return {"unified/aligned", "reports/fragment_aligner.json"};
}

std::vector<std::string> FragmentLinkerOutputs() {
  return {"unified/linked", "reports/fragment_linker.json"};
}

std::vector<std::string> DualBundleAdjusterOutputs() {
  return {"sparse/0", "documentation", "localization/trajectory_refined.txt",
          "reports/dual_bundle_adjuster.json"};
}

void FragmentLinkerStageOptions::Check() const {
  linker.Check();
  pairs.Check();
  DCSLAM_CHECK(chunk_s >= 0, "FragmentLinker.chunk_s must be >= 0");
}

std::map<image_t, int64_t> LinkGroups(const UnifiedInputs& inputs,
                                      double chunk_s) {
  constexpr int64_t kChunksPerFragment = int64_t{1} << 24;
  std::map<int64_t, int64_t> fragment_start_ns;
  for (const auto& [id, info] : inputs.images) {
    if (info.group < 0) continue;
    auto [it, added] = fragment_start_ns.emplace(info.group, info.timestamp_ns);
    if (!added) it->second = std::min(it->second, info.timestamp_ns);
  }
  std::map<image_t, int64_t> groups;
  for (const auto& [id, info] : inputs.images) {
    if (info.group < 0 || chunk_s <= 0) {
      groups[id] = info.group;
      continue;
    }
    const double t =
        (info.timestamp_ns - fragment_start_ns.at(info.group)) * 1e-9;
    const int64_t chunk = std::min<int64_t>(static_cast<int64_t>(t / chunk_s),
                                            kChunksPerFragment - 1);
    groups[id] = info.group * kChunksPerFragment + chunk;
  }
  return groups;
}

DualBundleAdjusterOptions
DualBundleAdjusterStageOptions::DefaultAdjusterOptions() {
  DualBundleAdjusterOptions options;
  options.refine_trajectory = true;
  options.refine_focal_length = false;
  options.refine_principal_point = false;
  options.refine_extra_params = false;
  return options;
}

void DualBundleAdjusterStageOptions::Check() const {
  adjuster.Check();
  DCSLAM_CHECK(min_image_observations >= 0,
               "DualBundleAdjuster.min_image_observations must be >= 0");
}

std::string AlignedModelDir(const Workspace& workspace) {
  return JoinPaths(workspace.path(), "unified", "aligned");
}

std::string RefinedTrajectoryPath(const Workspace& workspace) {
  return JoinPaths(workspace.LocalizationDir(), "trajectory_refined.txt");
}

std::string LinkedModelDir(const Workspace& workspace) {
  return JoinPaths(workspace.path(), "unified", "linked");
}

UnifiedInputs LoadStageInputs(const Workspace& workspace,
                              const std::string& dataset_path) {
  workspace.CheckOutsideDataset(dataset_path);
  DatasetOptions options;
  options.require_documentation = true;
  return LoadUnifiedInputs(workspace, LoadDataset(dataset_path, options));
}

Json AlignModel(const Workspace& workspace,
                const FragmentAlignerOptions& options, UnifiedInputs* inputs,
                Reconstruction* model) {
  options.Check();
  const std::map<int64_t, Reconstruction> fragments =
      LoadFragmentModels(workspace, *inputs);
  AlignedModel aligned = AlignFragments(
      fragments, *inputs, UntrackedKeypoints(workspace, *inputs), options);
  for (const FragmentAlignment& f : aligned.fragments) {
    if (f.method == "unplaced") {
      inputs->warnings.push_back("fragment " + std::to_string(f.fragment_id) +
                                 " has no image with a trajectory pose: left "
                                 "out");
    }
  }
  WriteModelReplacing(aligned.model, AlignedModelDir(workspace));
  Json report = aligned.ToJson();
  report["output_path"] = AlignedModelDir(workspace);
  report["time_offset_prior_s"] = inputs->priors.time_offset_ns * 1e-9;
  report["warnings"] = WarningsJson(inputs->warnings);
  *model = std::move(aligned.model);
  return report;
}

Json RunFragmentAlignerStage(const Workspace& workspace,
                             const std::string& dataset_path,
                             const FragmentAlignerOptions& options) {
  options.Check();
  const Timer timer;
  workspace.ClaimOutputs("fragment_aligner", FragmentAlignerOutputs());
  UnifiedInputs inputs = LoadStageInputs(workspace, dataset_path);
  Reconstruction model;
  Json report = AlignModel(workspace, options, &inputs, &model);
  report["wall_time_s"] = timer.ElapsedSeconds();
  return report;
}

Json LinkModel(const Workspace& workspace, const UnifiedInputs& inputs,
               const FragmentLinkerStageOptions& options,
               Reconstruction* model) {
  options.Check();
  std::vector<image_t> ids;
  for (const auto& [id, image] : model->images) ids.push_back(id);
  const Database database(workspace.DatabasePath(), OpenMode::kReadOnly);
  const std::map<image_t, LinkImageFeatures> features =
      ReadLinkFeatures(database, ids);
  return LinkFragments(LinkGroups(inputs, options.chunk_s), features,
                       options.linker, model)
      .ToJson();
}

Json WriteCrossFragmentPairs(const Workspace& workspace,
                             const UnifiedInputs& inputs,
                             const FragmentLinkerStageOptions& options,
                             const Reconstruction& model) {
  Database database(workspace.DatabasePath(), OpenMode::kReadWrite);
  return WriteLinkPairs(model, LinkGroups(inputs, options.chunk_s),
                        options.pairs, &database)
      .ToJson();
}

Json RunFragmentLinkerStage(const Workspace& workspace,
                            const std::string& dataset_path,
                            const FragmentLinkerStageOptions& options) {
  options.Check();
  const Timer timer;
  workspace.ClaimOutputs("fragment_linker", FragmentLinkerOutputs());
  const UnifiedInputs inputs = LoadStageInputs(workspace, dataset_path);
  Reconstruction model =
      ReadStageModel(AlignedModelDir(workspace), "fragment_aligner");
  Json report = LinkModel(workspace, inputs, options, &model);
  report["pairs"] = WriteCrossFragmentPairs(workspace, inputs, options, model);
  WriteModelReplacing(model, LinkedModelDir(workspace));
  report["output_path"] = LinkedModelDir(workspace);
  report["wall_time_s"] = timer.ElapsedSeconds();
  report["warnings"] = WarningsJson(inputs.warnings);
  return report;
}

DualBundleResult AdjustModel(const UnifiedInputs& inputs,
                             const DualBundleAdjusterOptions& options,
                             const DualBundleResult* start,
                             Reconstruction* model) {
  DualBundleInput input;
  input.localization = &inputs.localization;
  for (const auto& [id, image] : model->images) {
    input.image_timestamps_ns[id] = inputs.images.at(id).timestamp_ns;
  }
  const DocumentationPriors& priors = inputs.priors;
  input.cam0_from_cam2_prior = priors.cam0_from_cam2;
  input.extrinsic_sigma_m = priors.extrinsic_sigma_m;
  input.extrinsic_sigma_deg = priors.extrinsic_sigma_deg;
  input.time_offset_prior_ns = priors.time_offset_ns;
  input.time_offset_sigma_s = priors.time_offset_sigma_s;
  if (start != nullptr) {
    input.cam0_from_cam2_initial = start->cam0_from_cam2;
    input.time_offset_initial_ns = start->time_offset_ns;
    input.image_time_corrections_initial_s = start->image_time_corrections_s;
  }
  return AdjustDualBundle(input, options, model);
}

Json WriteAdjustedModel(const Workspace& workspace, const UnifiedInputs& inputs,
                        const DualBundleAdjusterStageOptions& options,
                        const DualBundleResult& result,
                        const Reconstruction& model) {
  const Database database(workspace.DatabasePath(), OpenMode::kReadOnly);
  const std::optional<DatabaseSensor> cam0 =
      database.ReadSensorWithName("cam0");
  DCSLAM_CHECK(cam0 && cam0->camera_id != kInvalidCameraId,
               workspace.DatabasePath() << " has no localization camera");
  const UnifiedModelResult unified =
      UnifiedModel(model, database.ReadCamera(cam0->camera_id),
                   result.cam0_from_cam2, options.min_image_observations);
  WriteUnifiedModel(workspace, unified.model, ImageTimestamps(inputs));
  WriteImageTimes(workspace, inputs, result);
  Json report = result.ToJson();
  if (result.refined_trajectory) {
    WriteTumTrajectory(RefinedTrajectoryPath(workspace),
                       result.refined_trajectory->knots());
    report["refined_trajectory_path"] = RefinedTrajectoryPath(workspace);
  }
  report["time_offset_s"] = result.time_offset_s;
  report["time_offset_prior_s"] = inputs.priors.time_offset_ns * 1e-9;
  report["T_BS_cam2"] = EurocMatrixJson(result.cam0_from_cam2);
  report["T_BS_cam2_prior"] = EurocMatrixJson(inputs.priors.cam0_from_cam2);
  report["num_images"] = static_cast<int64_t>(inputs.images.size());
  report["num_registered"] = static_cast<int64_t>(unified.model.images.size());
  report["num_models"] = unified.model.images.empty() ? 0 : 1;
  report["num_points3D"] = static_cast<int64_t>(unified.model.points3D.size());
  Json dropped = Json::Array();
  for (const image_t id : unified.dropped) {
    dropped.push_back(inputs.images.at(id).name);
  }
  report["dropped_images"] = dropped;
  Json missing = Json::Array();
  for (const auto& [id, info] : inputs.images) {
    if (model.images.count(id) == 0) missing.push_back(info.name);
  }
  report["unplaced_images"] = missing;
  report["output_path"] = workspace.UnifiedModelDir();
  return report;
}

Json RunDualBundleAdjusterStage(const Workspace& workspace,
                                const std::string& dataset_path,
                                const DualBundleAdjusterStageOptions& options) {
  options.Check();
  const Timer timer;
  workspace.ClaimOutputs("dual_bundle_adjuster", DualBundleAdjusterOutputs());
  const UnifiedInputs inputs = LoadStageInputs(workspace, dataset_path);
  Reconstruction model =
      ReadStageModel(LinkedModelDir(workspace), "fragment_linker");
  const DualBundleResult result =
      AdjustModel(inputs, options.adjuster, nullptr, &model);
  Json report = WriteAdjustedModel(workspace, inputs, options, result, model);
  report["wall_time_s"] = timer.ElapsedSeconds();
  report["warnings"] = WarningsJson(inputs.warnings);
  return report;
}

}  // namespace dcslam
