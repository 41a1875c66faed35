#!/usr/bin/env python3
"""Documentation SLAM fragmentation, accuracy and speed on simulated surveys.

For each scene and seed this renders a survey with `dcslam simulate_survey`
(reused if already there; the documentation camera at the preset's rate and
size, the localization camera at --loc_config to keep rendering short), maps
its localization camera once with `dcslam localization_mapper`, then runs
`dcslam documentation_mapper` in each mode on a copy of that workspace:

  guided     the default: trajectory-guided prediction, initialization and
             retries; a fragment ends after 4 consecutive failures
  guided_n1  the same, but a fragment ends at the first failure
  paper      the paper's behaviour: constant-velocity prediction, window
             matching at initialization, a fragment ends at the first failure

With --offset_errors_s E1,E2,... the guided mode also runs with the
clock-offset prior of cam2/sensor.yaml shifted by each error (modes
guided_dt<E>), to show how a wrong prior degrades the fragments.

Each fragment model is scored with `dcslam model_comparer` against
groundtruth/sparse_cam2 (Sim3 on camera centres): position RMSE as a fraction
of the fragment's extent, and its scale error.

Example (from the repository root, after scripts/build.sh):
  benchmarks/documentation/documentation_benchmark.py --output_path /tmp/doc \
      --scenes lawn,marsh --seeds 1
  # with 6 blackouts of 0.6 s of the documentation camera:
  benchmarks/documentation/documentation_benchmark.py --output_path /tmp/doc \
      --tag_suffix _docfail --simulator_args "--Failures.num_failures 6 \
      --Failures.duration_s 0.6 --Failures.camera documentation"
"""
import json
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from benchmark_util import (map_localization_once, offset_prior,  # noqa
                            parse_survey_arguments, run,
                            survey_argument_parser, surveys)

MODES = {
    "guided": [],
    "guided_n1": ["--DocTracking.max_failed_frames", "1"],
    "paper": ["--DocTracking.trajectory_guided", "0"],
}


def score_fragment(dcslam, dataset, model, output, log):
    run([dcslam, "model_comparer", "--input_path", model, "--reference_path",
         os.path.join(dataset, "groundtruth", "sparse_cam2"), "--output_path",
         output], log)
    with open(output) as f:
        return json.load(f)


def mode_args(mode, dataset):
    if mode.startswith("guided_dt"):
        error = float(mode[len("guided_dt"):])
        return ["--Documentation.time_offset_s",
                repr(offset_prior(dataset) + error)]
    return MODES[mode]


def map_documentation(args, dcslam, dataset, base, workspace, mode, log):
    if os.path.exists(workspace):
        shutil.rmtree(workspace)
    shutil.copytree(base, workspace)
    start = time.monotonic()
    run([dcslam, "documentation_mapper", "--dataset_path", dataset,
         "--workspace_path", workspace] + mode_args(mode, dataset) +
        args.mapper_args, log)
    wall = time.monotonic() - start
    with open(os.path.join(workspace, "reports",
                           "documentation_mapper.json")) as f:
        report = json.load(f)
    scores = []
    for fragment in report["fragments"]:
        if fragment["num_images"] < 3:
            continue
        model = os.path.join(workspace, "fragments", str(fragment["id"]))
        score = score_fragment(dcslam, dataset, model,
                               model + "_vs_truth.json", log)
        score["relative_rmse"] = (score["position_rmse_m"] /
                                  max(score["reference_extent_m"], 1e-9))
        scores.append(score)
    return wall, report, scores


def summarize(tag, scene, seed, mode, wall, report, scores):
    sizes = sorted((f["num_images"] for f in report["fragments"]),
                   reverse=True)
    num_images = report["num_images"]
    return {
        "run": tag, "scene": scene, "seed": seed, "mode": mode,
        "num_images": num_images,
        "num_tracked": report["num_tracked"],
        "tracked_fraction": report["tracked_fraction"],
        "num_fragments": report["num_fragments"],
        "images_per_fragment": sizes,
        "largest_fragment_fraction": sizes[0] / num_images if sizes else 0.0,
        "max_relative_rmse": max((s["relative_rmse"] for s in scores),
                                 default=0.0),
        "max_scale_error": max((abs(s["scale"] - 1) for s in scores),
                               default=0.0),
        "time_per_image_s": report["time_per_image_s"],
        "wall_s": wall,
    }


def print_table(results):
    header = ("| run | mode | images | tracked | fragments | images per "
              "fragment | largest | max RMSE/extent | max scale err | "
              "s/image | wall s |")
    print(header)
    print("|" + "---|" * 11)
    for r in results:
        sizes = r["images_per_fragment"]
        shown = ",".join(str(s) for s in sizes[:8])
        if len(sizes) > 8:
            shown += ",..."
        print("| %s | %s | %d | %.1f%% | %d | %s | %.1f%% | %.3f%% | %.2f%% | "
              "%.3f | %.1f |" % (
                  r["run"], r["mode"], r["num_images"],
                  100 * r["tracked_fraction"], r["num_fragments"], shown,
                  100 * r["largest_fragment_fraction"],
                  100 * r["max_relative_rmse"], 100 * r["max_scale_error"],
                  r["time_per_image_s"], r["wall_s"]))


def main():
    parser = survey_argument_parser(__doc__.split("\n")[0],
                                    "documentation_mapper")
    parser.add_argument("--modes", default=",".join(MODES))
    parser.add_argument("--offset_errors_s", default="",
                        help="comma list: also run guided with the clock "
                        "offset prior shifted by these errors")
    args, dcslam, dataset_root = parse_survey_arguments(parser)
    modes = args.modes.split(",") + [
        "guided_dt%g" % float(e) for e in args.offset_errors_s.split(",") if e]
    results = []
    for scene, seed, tag, dataset, log in surveys(args, dcslam,
                                                  dataset_root):
        base = os.path.join(args.output_path, tag + "_localization")
        map_localization_once(dcslam, dataset, base, log)
        for mode in modes:
            workspace = os.path.join(args.output_path, tag + "_" + mode)
            wall, report, scores = map_documentation(
                args, dcslam, dataset, base, workspace, mode, log)
            results.append(summarize(tag, scene, seed, mode, wall, report,
                                     scores))
            print_table(results[-1:])
    with open(os.path.join(args.output_path, "summary.json"), "w") as f:
        json.dump(results, f, indent=2)
    print_table(results)


if __name__ == "__main__":
    main()
