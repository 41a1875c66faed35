#!/usr/bin/env python3
"""The unified map on simulated surveys: one model, accuracy, clock, extrinsic.

For each scene and seed this renders a survey with `dcslam simulate_survey`
(reused if already there; the documentation camera at the preset's rate and
size, the localization camera at --loc_config to keep rendering short) and
runs `dcslam dual_mapper` end to end into a fresh workspace, once per
configuration:

  off   the paper's optimization: --DualBundleAdjuster.refine_trajectory 0
  on    the default, the localization trajectory refined too (beyond the
        paper)

The localization SLAM runs once per survey (`dcslam localization_mapper`,
threaded as users run it) and every configuration maps a copy of that
workspace with --DualMapper.reuse_localization 1, so all configurations
adjust the same trajectory. Wall times are end to end: the localization's
plus dual_mapper's.

With --offset_errors_s E1,... each configuration also runs with the
clock-offset prior of cam2/sensor.yaml shifted by each error.

Scores, against the simulator's truth:
  - the share of documentation images in the one model (sparse/0);
  - documentation camera position RMSE after an SE3 alignment (no scale) by
    `dcslam model_comparer`, and its rotation error;
  - |estimated - true| clock offset (groundtruth/truth.yaml time_offset_s);
  - the extrinsic T_dl error (translation, rotation) against T_BS_cam2.
The comparison with stock COLMAP on the same images is
benchmarks/compare_sfm.

Example (from the repository root, after scripts/build.sh):
  benchmarks/unified/dual_mapper_benchmark.py --output_path /tmp/dual \
      --scenes lawn,marsh --seeds 1,2,3
"""
import json
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from benchmark_util import (extrinsic_error, map_localization_once,  # noqa
                            matrix_from_report, offset_prior,
                            parse_survey_arguments, read_truth, run,
                            survey_argument_parser, surveys)

CONFIGS = {
    "off": ["--DualBundleAdjuster.refine_trajectory", "0"],
    "on": ["--DualBundleAdjuster.refine_trajectory", "1"],
}


def score_model(dcslam, dataset, workspace, log):
    output = os.path.join(workspace, "reports", "sparse0_vs_truth.json")
    run([dcslam, "model_comparer", "--input_path",
         os.path.join(workspace, "sparse", "0"), "--reference_path",
         os.path.join(dataset, "groundtruth", "sparse_cam2"),
         "--Comparison.estimate_scale", "0", "--output_path", output], log)
    with open(output) as f:
        return json.load(f)


def run_config(args, dcslam, dataset, base, workspace, extra, log):
    report_path = os.path.join(workspace, "reports", "dual_mapper.json")
    if not (args.reuse and os.path.exists(report_path)):
        if os.path.exists(workspace):
            shutil.rmtree(workspace)
        shutil.copytree(base, workspace)
        run([dcslam, "dual_mapper", "--dataset_path", dataset,
             "--workspace_path", workspace, "--DualMapper.reuse_localization",
             "1"] + extra + args.mapper_args, log)
    with open(report_path) as f:
        report = json.load(f)
    if "T_BS_cam2_prior" not in report:  # Workspaces of older versions.
        with open(os.path.join(workspace, "reports",
                               "dual_bundle_adjuster.json")) as f:
            report["T_BS_cam2_prior"] = json.load(f)["T_BS_cam2_prior"]
    return (report["wall_time_s"], report,
            score_model(dcslam, dataset, workspace, log))


def summarize(tag, config, wall, report, score, truth_offset, truth_tbs):
    dt, dr = extrinsic_error(truth_tbs, matrix_from_report(report["T_BS_cam2"]))
    prior_dt, prior_dr = extrinsic_error(
        truth_tbs, matrix_from_report(report["T_BS_cam2_prior"]))
    return {
        "run": tag, "config": config,
        "num_images": report["num_images"],
        "num_registered": report["num_registered"],
        "num_models": report["num_models"],
        "registered_fraction": report["num_registered"] / report["num_images"],
        "position_rmse_m": score["position_rmse_m"],
        "position_max_m": score["position_max_m"],
        "rotation_median_deg": score["rotation_median_deg"],
        "time_offset_prior_error_s": report["time_offset_prior_s"] - truth_offset,
        "time_offset_error_s": report["time_offset_s"] - truth_offset,
        "extrinsic_error_m": dt, "extrinsic_error_deg": dr,
        "extrinsic_prior_error_m": prior_dt,
        "extrinsic_prior_error_deg": prior_dr,
        "wall_s": wall,
    }


def print_table(results):
    print("| run | config | in one model | RMSE mm | max mm | prior off ms | "
          "offset err ms | T_dl err mm / deg | (prior's) | wall s |")
    print("|" + "---|" * 10)
    for r in results:
        print("| %s | %s | %d/%d (%.1f%%) | %.2f | %.2f | %.0f | %.2f | "
              "%.1f / %.3f | %.1f / %.2f | %.0f |" % (
                  r["run"], r["config"], r["num_registered"], r["num_images"],
                  100 * r["registered_fraction"], 1e3 * r["position_rmse_m"],
                  1e3 * r["position_max_m"],
                  1e3 * r["time_offset_prior_error_s"],
                  1e3 * abs(r["time_offset_error_s"]),
                  1e3 * r["extrinsic_error_m"], r["extrinsic_error_deg"],
                  1e3 * r["extrinsic_prior_error_m"],
                  r["extrinsic_prior_error_deg"], r["wall_s"]))


def main():
    parser = survey_argument_parser(__doc__.split("\n")[0], "dual_mapper")
    parser.add_argument("--configs", default=",".join(CONFIGS))
    parser.add_argument("--offset_errors_s", default="",
                        help="comma list: also run with the clock-offset "
                        "prior shifted by these errors")
    parser.add_argument("--reuse", action="store_true",
                        help="score existing workspaces instead of mapping "
                        "again (their reported wall time is used)")
    args, dcslam, dataset_root = parse_survey_arguments(parser)
    errors = [0.0] + [float(e) for e in args.offset_errors_s.split(",") if e]
    results = []
    for _, _, tag, dataset, log in surveys(args, dcslam, dataset_root):
        truth_offset, truth_tbs = read_truth(dataset)
        base = os.path.join(args.output_path, tag + "_localization")
        localization_s = map_localization_once(dcslam, dataset, base, log)
        for error in errors:
            for config in args.configs.split(","):
                extra = list(CONFIGS[config])
                name = config
                if error:
                    name += "_dt%g" % error
                    extra += ["--Documentation.time_offset_s",
                              repr(offset_prior(dataset) + error)]
                workspace = os.path.join(args.output_path,
                                         tag + "_" + name)
                wall, report, score = run_config(args, dcslam, dataset, base,
                                                 workspace, extra, log)
                wall += localization_s
                results.append(summarize(tag, name, wall, report, score,
                                         truth_offset, truth_tbs))
                print_table(results[-1:])
                sys.stdout.flush()
    print()
    print_table(results)
    with open(os.path.join(args.output_path, "summary.json"), "w") as f:
        json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
