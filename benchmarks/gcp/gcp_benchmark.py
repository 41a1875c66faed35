#!/usr/bin/env python3
"""GCP accuracy of the unified map on simulated surveys (the paper's Fig. 4).

For each scene and seed this renders a survey with `dcslam simulate_survey`
(reused if there), maps it with `dcslam dual_mapper` into OUTPUT/ws_<run>
(reused if that finished before), then runs `dcslam gcp_evaluator` on the
mapped model three times, into workspaces of its own:

  survey / triangulation  the default, against DATASET/gcp.csv, the tag
          centres with the simulated total-station noise
          (Tags.gcp_sigma_m, 3 mm), as users compare;
  truth / triangulation   against groundtruth/gcp_true.csv, the exact
          centres, which isolates the map's own error;
  truth / mesh            the same with the paper's estimate, the mean of
          the views' mesh back-projections
          (--GcpEvaluator.position_source mesh).

Per run the table gives the tags compared, the inter-tag distance errors
(mean and max |relative error|), the regression through the origin (slope,
R^2), the Helmert fit's residual RMS and its leave-one-out (check point)
RMS, the largest mesh-vs-triangulation difference of a tag, the tag side
length error, and the evaluator's time. Targets (issue "GCP evaluator"):
mean |relative error| < 0.3%, |slope - 1| < 0.3%, R^2 >= 0.999.

Writes OUTPUT/gcp_results.json and OUTPUT/gcp_table.md.

Example (from the repository root, after scripts/build.sh):
  benchmarks/gcp/gcp_benchmark.py --output_path /tmp/gcp \
      --scenes lawn,marsh --seeds 1,2
"""
import json
import os
import shutil
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
from benchmark_util import (parse_survey_arguments, run,  # noqa: E402
                            survey_argument_parser, surveys, truth_scalar)

REFERENCES = {
    "survey": "gcp.csv",
    "truth": os.path.join("groundtruth", "gcp_true.csv"),
}
CONFIGS = [("survey", "triangulation"), ("truth", "triangulation"),
           ("truth", "mesh")]


def tag_size(dataset):
    value = truth_scalar(dataset, "tag_size_m")
    return float(value) if value else 0.0


def map_survey(dcslam, dataset, workspace, extra, log):
    report = os.path.join(workspace, "reports", "dual_mapper.json")
    if not os.path.exists(report):
        if os.path.exists(workspace):
            shutil.rmtree(workspace)
        run([dcslam, "dual_mapper", "--dataset_path", dataset,
             "--workspace_path", workspace] + extra, log)
    with open(report) as f:
        return json.load(f)


def evaluate(dcslam, dataset, model, workspace, reference, source, extra,
             log):
    run([dcslam, "gcp_evaluator", "--dataset_path", dataset,
         "--workspace_path", workspace, "--input_path", model,
         "--overwrite", "1", "--GcpEvaluator.reference_path", reference,
         "--GcpEvaluator.position_source", source,
         "--GcpEvaluator.tag_size_m", str(tag_size(dataset))] + extra, log)
    with open(os.path.join(workspace, "reports", "gcp_evaluator.json")) as f:
        return json.load(f)


def summarize(tag, kind, source, mapped, r):
    h = r.get("helmert") or {}
    tri = [t.get("mesh_minus_triangulated_m", 0.0) for t in r["tags"]]
    side = r.get("side_length", {}).get("mean_relative_error")
    row = {
        "run": tag, "reference": kind, "position": source,
        "num_registered": mapped["num_registered"],
        "num_images": mapped["num_images"],
        "num_tags_detected": r["num_tags_detected"],
        "num_tags_matched": r["num_tags_matched"],
        "num_pairs": r["num_pairs"],
        "mean_abs_relative_error": r["mean_abs_relative_error"],
        "max_abs_relative_error": r["max_abs_relative_error"],
        "slope": r["slope"], "r2": r["r2"],
        "helmert_rms_m": h.get("rms_m"),
        "leave_one_out_rms_m": h.get("leave_one_out_rms_m"),
        "max_mesh_minus_triangulated_m": max(tri) if tri else None,
        "side_length_relative_error": side,
        "time_s": r["timings"]["total_s"],
        "warnings": r["warnings"],
    }
    row["targets_met"] = (
        row["mean_abs_relative_error"] is not None and
        row["mean_abs_relative_error"] < 0.003 and
        abs(row["slope"] - 1.0) < 0.003 and row["r2"] >= 0.999)
    return row


def fmt(value, scale=1.0, digits=2):
    return "-" if value is None else "%.*f" % (digits, scale * value)


def table(rows):
    lines = [
        "| run | reference | position | images | tags | mean abs rel. err % | "
        "max abs rel. err % | slope | R^2 | Helmert RMS mm | LOO RMS mm | "
        "mesh-tri max mm | side err % | time s | targets |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            "| %s | %s | %s | %d/%d | %d | %s | %s | %s | %s | %s | %s | %s | %s "
            "| %.1f | %s |" % (
                r["run"], r["reference"], r["position"], r["num_registered"],
                r["num_images"], r["num_tags_matched"],
                fmt(r["mean_abs_relative_error"], 100, 3),
                fmt(r["max_abs_relative_error"], 100, 3),
                fmt(r["slope"], 1, 5), fmt(r["r2"], 1, 6),
                fmt(r["helmert_rms_m"], 1e3, 1),
                fmt(r["leave_one_out_rms_m"], 1e3, 1),
                fmt(r["max_mesh_minus_triangulated_m"], 1e3, 1),
                fmt(r["side_length_relative_error"], 100, 2), r["time_s"],
                "yes" if r["targets_met"] else "NO"))
    return "\n".join(lines) + "\n"


def main():
    parser = survey_argument_parser(__doc__.split("\n")[0], "gcp_evaluator")
    parser.add_argument("--dual_mapper_args", default="",
                        help="extra dual_mapper options, one string")
    args, dcslam, dataset_root = parse_survey_arguments(parser)
    mapper_extra = args.dual_mapper_args.split()
    rows = []
    for scene, seed, tag, dataset, log in surveys(args, dcslam, dataset_root):
        workspace = os.path.join(args.output_path, "ws_" + tag)
        mapped = map_survey(dcslam, dataset, workspace, mapper_extra, log)
        model = os.path.join(workspace, "sparse", "0")
        for kind, source in CONFIGS:
            out = os.path.join(args.output_path,
                               "gcp_%s_%s_%s" % (tag, kind, source))
            r = evaluate(dcslam, dataset, model, out,
                         os.path.join(dataset, REFERENCES[kind]), source,
                         args.mapper_args, log)
            rows.append(summarize(tag, kind, source, mapped, r))
            print(table(rows[-1:]).splitlines()[-1], flush=True)
    with open(os.path.join(args.output_path, "gcp_results.json"), "w") as f:
        json.dump({"runs": rows}, f, indent=2)
    text = table(rows)
    with open(os.path.join(args.output_path, "gcp_table.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
