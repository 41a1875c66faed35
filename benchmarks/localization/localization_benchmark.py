#!/usr/bin/env python3
"""Localization SLAM accuracy and speed on simulated surveys.

For each camera configuration (WIDTHxHEIGHT@FPS), scene and seed this renders
a survey with `dcslam simulate_survey` (reused if already there), runs the
default `dcslam localization_mapper` on it, and scores the trajectory with
`dcslam trajectory_evaluator` against groundtruth/cam0.txt (evo conventions:
SE3 Umeyama alignment, RPE over 1 m of travelled distance).

Reported per run: tracked fraction, ATE RMSE (m and % of path length), RPE,
sub-maps, keyframes, per-stage timings (mean/median ms), wall time of the
whole command (vocabulary loading and final BA included) against the survey
duration, i.e. the real-time factor (< 1 is faster than real time).

The documentation camera is rendered at a low rate (--doc_rate_hz) because
only the localization camera is used here.

Example (from the repository root, after scripts/build.sh):
  benchmarks/localization/localization_benchmark.py --output_path /tmp/loc \
      --preset small --scenes lawn,marsh --configs 640x360@20,1280x720@60
"""
import argparse
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from benchmark_util import find_dcslam, run  # noqa: E402


def parse_config(text):
    size, fps = text.split("@")
    width, height = size.split("x")
    return int(width), int(height), float(fps)


def simulate(args, dcslam, scene, seed, config, dataset, log):
    if os.path.exists(os.path.join(dataset, "groundtruth", "truth.yaml")):
        return
    width, height, fps = config
    run([dcslam, "simulate_survey", "--output_path", dataset, "--preset",
         args.preset, "--scene", scene, "--seed", str(seed), "--overwrite", "1",
         "--Rig.loc_width", str(width), "--Rig.loc_height", str(height),
         "--Rig.loc_rate_hz", str(fps), "--Rig.doc_rate_hz",
         str(args.doc_rate_hz)] + args.simulator_args, log)


def localize(args, dcslam, dataset, workspace, log):
    start = time.monotonic()
    run([dcslam, "localization_mapper", "--dataset_path", dataset,
         "--workspace_path", workspace, "--overwrite", "1"] + args.mapper_args,
        log)
    wall = time.monotonic() - start
    with open(os.path.join(workspace, "reports",
                           "localization_mapper.json")) as f:
        report = json.load(f)
    evaluation = os.path.join(workspace, "trajectory_eval.json")
    run([dcslam, "trajectory_evaluator", "--estimate_path",
         os.path.join(workspace, "localization", "trajectory.txt"),
         "--reference_path", os.path.join(dataset, "groundtruth", "cam0.txt"),
         "--output_path", evaluation], log)
    with open(evaluation) as f:
        ate = json.load(f)
    return wall, report, ate


def stage(report, name, key="mean_ms"):
    timing = report["timings"].get(name)
    return timing[key] if timing else 0.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--output_path", required=True)
    parser.add_argument("--preset", default="small")
    parser.add_argument("--scenes", default="lawn,marsh")
    parser.add_argument("--seeds", default="1")
    parser.add_argument("--configs", default="640x360@20")
    parser.add_argument("--doc_rate_hz", type=float, default=0.5)
    parser.add_argument("--dataset_root", default="",
                        help="where datasets are rendered (default OUTPUT)")
    parser.add_argument("--dcslam", default="")
    parser.add_argument("--simulator_args", nargs="*", default=[])
    parser.add_argument("--mapper_args", nargs="*", default=[])
    args = parser.parse_args()
    dcslam = find_dcslam(args.dcslam)
    os.makedirs(args.output_path, exist_ok=True)
    dataset_root = args.dataset_root or args.output_path
    results = []
    for config_text in args.configs.split(","):
        config = parse_config(config_text)
        for scene in args.scenes.split(","):
            for seed in [int(s) for s in args.seeds.split(",")]:
                tag = "%s_%s_%d_%dx%d_%g" % (args.preset, scene, seed,
                                             config[0], config[1], config[2])
                dataset = os.path.join(dataset_root, tag)
                workspace = os.path.join(args.output_path, tag + "_ws")
                log = os.path.join(args.output_path, tag + ".log")
                print("== %s" % tag, flush=True)
                simulate(args, dcslam, scene, seed, config, dataset, log)
                wall, report, ate = localize(args, dcslam, dataset, workspace,
                                             log)
                duration = report["sequence_duration_s"]
                results.append({
                    "run": tag, "config": config_text, "scene": scene,
                    "seed": seed,
                    "num_frames": report["num_frames"],
                    "tracked_fraction": report["tracked_fraction"],
                    "ate_rmse_m": ate["ate_translation_m"]["rmse"],
                    "ate_percent_of_path": ate["ate_rmse_percent_of_path"],
                    "path_length_m": ate["path_length_m"],
                    "rpe_translation_rmse_m": ate["rpe_translation_m"]["rmse"],
                    "rpe_rotation_rmse_deg": ate["rpe_rotation_deg"]["rmse"],
                    "num_keyframes": report["num_keyframes"],
                    "num_submaps": report["num_submaps"],
                    "num_loops": report["loop_closing"]["num_loops_corrected"],
                    "extraction_ms": stage(report, "extraction"),
                    "stereo_ms": stage(report, "stereo_matching"),
                    "tracking_ms": stage(report, "tracking"),
                    "tracking_median_ms": stage(report, "tracking",
                                                "median_ms"),
                    "local_mapping_ms": stage(report, "local_mapping"),
                    "loop_closing_ms": stage(report, "loop_closing"),
                    "final_ba_s": stage(report, "final_ba") * 1e-3,
                    "wall_s": wall,
                    "survey_s": duration,
                    "real_time_factor": wall / duration if duration else 0.0,
                })
    with open(os.path.join(args.output_path, "summary.json"), "w") as f:
        json.dump(results, f, indent=2)
    header = ("| run | tracked | ATE mm | ATE % path | RPE mm/m | RPE deg/m | "
              "KFs | sub-maps | loops | extract ms | stereo ms | track ms | "
              "map ms/KF | wall s | survey s | RT factor |")
    print(header)
    print("|" + "---|" * 16)
    for r in results:
        print("| %s | %.3f | %.1f | %.3f | %.1f | %.3f | %d | %d | %d | %.1f | "
              "%.1f | %.1f | %.0f | %.1f | %.1f | %.2f |" % (
                  r["run"], r["tracked_fraction"], 1e3 * r["ate_rmse_m"],
                  r["ate_percent_of_path"], 1e3 * r["rpe_translation_rmse_m"],
                  r["rpe_rotation_rmse_deg"], r["num_keyframes"],
                  r["num_submaps"], r["num_loops"], r["extraction_ms"],
                  r["stereo_ms"], r["tracking_ms"], r["local_mapping_ms"],
                  r["wall_s"], r["survey_s"], r["real_time_factor"]))


if __name__ == "__main__":
    main()
