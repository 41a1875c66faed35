#!/usr/bin/env python3
"""Stock COLMAP SfM on simulated surveys: does it alias on repetitive ground?

For each scene and seed this renders a survey with `dcslam simulate_survey`,
runs COLMAP 3.8 (CPU SIFT, exhaustive or sequential matching, mapper) on the
documentation images, and scores every resulting model against the
simulator's true poses (groundtruth/sparse_cam2) with `dcslam model_comparer`.

Geometry rule: the largest model is correct if, after a Sim3 alignment to the
truth by image name, its camera-position RMSE is below 2% of the patch size
and no camera is off by more than 5% of it (a pass folded onto another fails
both). Prints a table and writes OUTPUT/summary.json.

Example (from the repository root, after scripts/build.sh):
  benchmarks/simulator/sfm_on_surveys.py --output_path /tmp/sfm \
      --preset tiny --scenes lawn,random --seeds 1,2
"""
import argparse
import json
import os
import shutil
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from benchmark_util import find_dcslam, run  # noqa: E402


def simulate(args, dcslam, scene, seed, dataset, log):
    if os.path.exists(os.path.join(dataset, "groundtruth", "truth.yaml")):
        return  # Already rendered (rendering is deterministic per seed).
    cmd = [dcslam, "simulate_survey", "--output_path", dataset, "--preset",
           args.preset, "--scene", scene, "--seed", str(seed), "--overwrite", "1"]
    cmd += args.simulator_args
    run(cmd, log)


def colmap_sfm(args, dataset, work, log):
    os.makedirs(work, exist_ok=True)
    images = sorted(os.listdir(os.path.join(dataset, "cam2", "data")))
    image_list = os.path.join(work, "image_list.txt")
    with open(image_list, "w") as f:
        f.writelines("cam2/data/%s\n" % name for name in images)
    database = os.path.join(work, "database.db")
    sparse = os.path.join(work, "sparse")
    for path in (database, sparse):
        if os.path.isdir(path):
            shutil.rmtree(path)
        elif os.path.exists(path):
            os.remove(path)
    os.makedirs(sparse)
    timings = {}
    start = time.time()
    run(["colmap", "feature_extractor", "--database_path", database,
         "--image_path", dataset, "--image_list_path", image_list,
         "--ImageReader.single_camera", "1",
         "--ImageReader.camera_model", "OPENCV",
         "--SiftExtraction.use_gpu", "0",
         "--SiftExtraction.max_num_features", str(args.max_num_features)], log)
    timings["feature_extractor_s"] = time.time() - start
    start = time.time()
    run(["colmap", args.matcher + "_matcher", "--database_path", database,
         "--SiftMatching.use_gpu", "0"], log)
    timings["matcher_s"] = time.time() - start
    start = time.time()
    run(["colmap", "mapper", "--database_path", database, "--image_path",
         dataset, "--output_path", sparse,
         "--Mapper.min_model_size", str(args.min_model_size)], log)
    timings["mapper_s"] = time.time() - start
    return len(images), sparse, timings


def score(dcslam, dataset, sparse, num_images, patch_m, log):
    models = []
    for name in sorted(os.listdir(sparse), key=lambda s: int(s) if s.isdigit() else 1 << 30):
        model = os.path.join(sparse, name)
        if not os.path.isdir(model):
            continue
        stats_file = os.path.join(model, "dcslam_stats.json")
        run([dcslam, "model_analyzer", "--path", model, "--output_path", stats_file], log)
        stats = json.load(open(stats_file))
        cmp_file = os.path.join(model, "dcslam_vs_truth.json")
        run([dcslam, "model_comparer", "--input_path", model, "--reference_path",
             os.path.join(dataset, "groundtruth", "sparse_cam2"),
             "--output_path", cmp_file], log)
        cmp = json.load(open(cmp_file))
        if not cmp["aligned"]:
            # No consistent Sim3 at the default inlier threshold (the model
            # is folded or collapsed): fit loosely to still report its error.
            run([dcslam, "model_comparer", "--input_path", model,
                 "--reference_path", os.path.join(dataset, "groundtruth", "sparse_cam2"),
                 "--Comparison.max_error_fraction", "0.5",
                 "--output_path", cmp_file], log)
            cmp = dict(json.load(open(cmp_file)), aligned=False)
        models.append({"model": name, "num_images": stats["num_images"],
                       "num_points3D": stats["num_points3D"],
                       "position_rmse_m": cmp["position_rmse_m"],
                       "position_max_m": cmp["position_max_m"],
                       "aligned": cmp["aligned"]})
    registered = sum(m["num_images"] for m in models)
    largest = max(models, key=lambda m: m["num_images"]) if models else None
    correct = bool(largest and largest["aligned"] and
                   largest["position_rmse_m"] < 0.02 * patch_m and
                   largest["position_max_m"] < 0.05 * patch_m)
    return {
        "num_images": num_images,
        "num_models": len(models),
        "registered_union_pct": 100.0 * min(registered, num_images) / num_images,
        "registered_largest_pct": 100.0 * (largest["num_images"] if largest else 0) / num_images,
        "largest_position_rmse_m": largest["position_rmse_m"] if largest else None,
        "largest_position_max_m": largest["position_max_m"] if largest else None,
        "geometry_correct": correct,
        "models": models,
    }


def read_truth(dataset):
    """The top-level scalar keys of groundtruth/truth.yaml (no YAML module)."""
    path = os.path.join(dataset, "groundtruth", "truth.yaml")
    if not os.path.exists(path):
        sys.exit("ERROR: %s: missing (not a simulated survey)" % path)
    truth = {}
    with open(path) as f:
        for line in f:
            if ":" in line and not line.startswith((" ", "#", "-")):
                key, value = line.split(":", 1)
                truth[key.strip()] = value.strip()
    return truth


def patch_size(dataset):
    values = read_truth(dataset)["patch_size_m"].strip("[]").split(",")
    return max(float(v) for v in values)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--output_path", required=True)
    parser.add_argument("--dataset_path", default="",
                        help="score this existing survey instead of simulating")
    parser.add_argument("--preset", default="tiny")
    parser.add_argument("--scenes", default="lawn,random")
    parser.add_argument("--seeds", default="1,2")
    parser.add_argument("--matcher", default="exhaustive", choices=["exhaustive", "sequential"])
    parser.add_argument("--max_num_features", type=int, default=1024)
    parser.add_argument("--min_model_size", type=int, default=10)
    parser.add_argument("--dcslam", default="")
    parser.add_argument("simulator_args", nargs="*",
                        help="extra simulate_survey options after --")
    args = parser.parse_args()
    dcslam = find_dcslam(args.dcslam)
    os.makedirs(args.output_path, exist_ok=True)
    rows = []
    runs = [(scene, int(seed)) for scene in args.scenes.split(",")
            for seed in args.seeds.split(",")]
    if args.dataset_path:
        truth = read_truth(args.dataset_path)
        runs = [(truth["scene"], int(truth["seed"]))]
    for scene, seed in runs:
        run_dir = os.path.join(args.output_path, "%s_seed%d" % (scene, seed))
        os.makedirs(run_dir, exist_ok=True)
        log = os.path.join(run_dir, "log.txt")
        if args.dataset_path:
            dataset = os.path.abspath(args.dataset_path)
        else:
            dataset = os.path.join(run_dir, "dataset")
            print("[%s seed %d] simulating..." % (scene, seed), flush=True)
            simulate(args, dcslam, scene, seed, dataset, log)
        print("[%s seed %d] COLMAP %s..." % (scene, seed, args.matcher), flush=True)
        start = time.time()
        num_images, sparse, timings = colmap_sfm(args, dataset, os.path.join(run_dir, "colmap"), log)
        result = score(dcslam, dataset, sparse, num_images, patch_size(dataset), log)
        result.update(timings)
        result["colmap_wall_s"] = time.time() - start
        result.update({"scene": scene, "seed": seed})
        rows.append(result)
        json.dump(result, open(os.path.join(run_dir, "result.json"), "w"), indent=2)
    settings = {"preset": args.preset, "matcher": args.matcher,
                "SiftExtraction.max_num_features": args.max_num_features,
                "SiftExtraction.use_gpu": 0, "SiftMatching.use_gpu": 0,
                "ImageReader.single_camera": 1, "ImageReader.camera_model": "OPENCV",
                "Mapper.min_model_size": args.min_model_size,
                "simulator_args": args.simulator_args}
    json.dump({"settings": settings, "runs": rows},
              open(os.path.join(args.output_path, "summary.json"), "w"), indent=2)
    print("\nCOLMAP 3.8 on simulated documentation images; settings: %s" % json.dumps(settings))
    header = "%-7s %4s %6s %9s %9s %6s %10s %10s %8s %8s" % (
        "scene", "seed", "images", "reg_all%", "reg_big%", "models",
        "rmse_m", "max_m", "correct", "time_s")
    print(header)
    print("-" * len(header))
    for r in rows:
        fmt = lambda v: "%.4f" % v if v is not None else "-"
        print("%-7s %4d %6d %9.1f %9.1f %6d %10s %10s %8s %8.0f" % (
            r["scene"], r["seed"], r["num_images"], r["registered_union_pct"],
            r["registered_largest_pct"], r["num_models"],
            fmt(r["largest_position_rmse_m"]), fmt(r["largest_position_max_m"]),
            "yes" if r["geometry_correct"] else "NO", r["colmap_wall_s"]))


if __name__ == "__main__":
    main()
