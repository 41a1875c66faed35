#include "slam_frontend/unified/dual_mapper.h"

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/timer.h"
#include "slam_frontend/documentation/documentation_output.h"
#include "slam_frontend/localization/localization_output.h"
#include "slam_frontend/unified/unified_output.h"

namespace dcslam {
namespace {

// Runs one stage, writes its report, and records its wall time.
template <typename Fn>
Json RunStage(const Workspace& workspace, const std::string& name, Fn&& fn,
              Json* timings) {
  DCSLAM_LOG(INFO) << "dual_mapper: " << name;
  const Timer timer;
  Json report = fn();
  const double wall_s = timer.ElapsedSeconds();
  (*timings)[name + "_s"] = wall_s;
  if (!report.contains("wall_time_s")) report["wall_time_s"] = wall_s;
  workspace.WriteReport(name, report, nullptr);
  return report;
}

// Images that had no landmarks when aligned and still have too few: placed
// again from the trajectory with the adjusted offset, extrinsic and time.
int ReplaceUnregistered(const UnifiedInputs& inputs,
                        const DualBundleResult& adjusted, int min_observations,
                        Reconstruction* model) {
  int count = 0;
  for (auto& [id, image] : model->images) {
    const DocumentationImageInfo& info = inputs.images.at(id);
    if (info.group >= 0 ||
        static_cast<int>(image.NumPoints3D()) >= min_observations) {
      continue;
    }
    const auto t = adjusted.localization_times_ns.find(id);
    Rigid3d world_from_cam0;
    if (t == adjusted.localization_times_ns.end() ||
        !inputs.localization.Interpolate(t->second, &world_from_cam0)) {
      continue;
    }
    image.cam_from_world =
        (world_from_cam0 * adjusted.cam0_from_cam2).Inverse();
    ++count;
  }
  return count;
}

Json DualMapperSummary(const Json& adjusted) {
  Json summary = Json::Object();
  for (const char* key :
       {"time_offset_s", "time_offset_prior_s", "T_BS_cam2", "num_images",
        "num_registered", "num_models", "num_points3D"}) {
    summary[key] = adjusted.at(key);
  }
  return summary;
}

}  // namespace

void DualMapperOptions::Check() const {
  localization.Check();
  documentation.Check();
  aligner.Check();
  linker.Check();
  adjuster.Check();
  DCSLAM_CHECK(num_rounds >= 1, "DualMapper.num_rounds must be >= 1");
  DCSLAM_CHECK(relink_search_radius_px > 0,
               "DualMapper.relink_search_radius_px must be positive");
}

std::vector<std::pair<std::string, std::vector<std::string>>>
DualMapperOutputs() {
  return {{"localization_mapper", LocalizationOutputs()},
          {"documentation_mapper", DocumentationOutputs()},
          {"fragment_aligner", FragmentAlignerOutputs()},
          {"fragment_linker", FragmentLinkerOutputs()},
          {"dual_bundle_adjuster", DualBundleAdjusterOutputs()},
          {"dual_mapper", {"reports/dual_mapper.json"}}};
}

Json RunDualMapper(const Workspace& workspace, const std::string& dataset_path,
                   const DualMapperOptions& options) {
  options.Check();
  const Timer timer;
  workspace.CheckOutsideDataset(dataset_path);
  const bool map_localization =
      !(options.reuse_localization &&
        ExistsFile(workspace.LocalizationTrajectoryPath()));
  for (const auto& [stage, outputs] : DualMapperOutputs()) {
    if (stage == "localization_mapper" && !map_localization) continue;
    workspace.ClaimOutputs(stage, outputs);
  }
  Json timings = Json::Object();
  if (map_localization) {
    RunStage(
        workspace, "localization_mapper",
        [&] {
          return RunLocalizationStage(workspace, dataset_path,
                                      options.localization);
        },
        &timings);
  } else {
    DCSLAM_LOG(INFO) << "dual_mapper: reusing the localization in "
                     << workspace.LocalizationDir();
  }
  RunStage(
      workspace, "documentation_mapper",
      [&] {
        return RunDocumentationStage(workspace, dataset_path,
                                     options.documentation);
      },
      &timings);
  UnifiedInputs inputs = LoadStageInputs(workspace, dataset_path);
  Reconstruction model;
  RunStage(
      workspace, "fragment_aligner",
      [&] { return AlignModel(workspace, options.aligner, &inputs, &model); },
      &timings);

  FragmentLinkerStageOptions linker = options.linker;
  DualBundleResult adjusted;
  Json rounds = Json::Array();
  for (int round = 0; round < options.num_rounds; ++round) {
    Json entry = Json::Object();
    if (round > 0) {
      entry["replaced_images"] = ReplaceUnregistered(
          inputs, adjusted, linker.linker.min_registration_matches, &model);
      linker.linker.search_radius_px = options.relink_search_radius_px;
    }
    Timer stage;
    entry["linker"] = LinkModel(workspace, inputs, linker, &model);
    entry["linker_s"] = stage.ElapsedSeconds();
    stage.Restart();
    adjusted = AdjustModel(inputs, options.adjuster.adjuster,
                           round > 0 ? &adjusted : nullptr, &model);
    entry["adjuster"] = adjusted.ToJson();
    entry["adjuster_s"] = stage.ElapsedSeconds();
    entry["time_offset_s"] = adjusted.time_offset_s;
    rounds.push_back(entry);
    DCSLAM_LOG(INFO) << "dual_mapper: round " << round + 1 << ": offset "
                     << adjusted.time_offset_s << " s, " << model.images.size()
                     << " images";
  }
  Json linked = rounds[rounds.size() - 1].at("linker");
  linked["pairs"] = WriteCrossFragmentPairs(workspace, inputs, linker, model);
  WriteModelReplacing(model, LinkedModelDir(workspace));
  workspace.WriteReport("fragment_linker", linked, nullptr);
  Json final_report =
      WriteAdjustedModel(workspace, inputs, options.adjuster, adjusted, model);
  workspace.WriteReport("dual_bundle_adjuster", final_report, nullptr);

  Json report = DualMapperSummary(final_report);
  report["reused_localization"] = !map_localization;
  report["rounds"] = rounds;
  timings["total_s"] = timer.ElapsedSeconds();
  report["timings"] = timings;
  report["wall_time_s"] = timer.ElapsedSeconds();
  return report;
}

}  // namespace dcslam
