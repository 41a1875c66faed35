// Evaluation commands.
#include <iostream>

#include "benchmarks/trajectory_eval/trajectory_eval.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/option_manager.h"
#include "slam_frontend/exe/commands.h"

namespace dcslam {

int RunTrajectoryEvaluator(int argc, char** argv) {
  std::string estimate_path, reference_path, output_path;
  std::string alignment = "SE3";
  TrajectoryEvalOptions eval;
  OptionManager options(
      "trajectory_evaluator",
      "Absolute (ATE) and relative (RPE) pose error of --estimate_path "
      "against --reference_path, both TUM files, with evo's conventions.");
  options.AddRequiredOption("estimate_path", &estimate_path);
  options.AddRequiredOption("reference_path", &reference_path);
  options.AddDefaultOption("output_path", &output_path, "optional JSON file");
  options.AddDefaultOption("Evaluation.alignment", &alignment,
                           "SE3, SIM3 or NONE");
  options.AddDefaultOption("Evaluation.max_time_difference_ns",
                           &eval.max_time_difference_ns);
  options.AddDefaultOption("Evaluation.time_offset_ns", &eval.time_offset_ns,
                           "added to the estimate's timestamps");
  options.AddDefaultOption("Evaluation.rpe_delta_m", &eval.rpe_delta_m);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  if (alignment == "SE3") {
    eval.alignment = AlignmentModel::kRigid3;
  } else if (alignment == "SIM3") {
    eval.alignment = AlignmentModel::kSim3;
  } else if (alignment == "NONE") {
    eval.align = false;
  } else {
    DCSLAM_THROW("--Evaluation.alignment must be SE3, SIM3 or NONE, not '"
                 << alignment << "'");
  }
  eval.Check();
  const TrajectoryEvalResult result =
      EvaluateTumTrajectories(estimate_path, reference_path, eval);
  const Json json = result.ToJson();
  std::cout << json.Dump();
  if (!output_path.empty()) WriteFileAtomic(output_path, json.Dump());
  return EXIT_SUCCESS;
}

}  // namespace dcslam
