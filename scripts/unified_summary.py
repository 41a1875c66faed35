#!/usr/bin/env python3
"""Prints the main job's unified-map result against the simulator's truth.

Usage: unified_summary.py WORKSPACE DATASET (after dcslam dual_mapper and
model_comparer into WORKSPACE/reports/unified_accuracy.json).
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))), "benchmarks"))
from benchmark_util import (extrinsic_error, matrix_from_report,  # noqa: E402
                            read_truth)


def main():
    ws, dataset = sys.argv[1], sys.argv[2]
    report = json.load(open(os.path.join(ws, "reports", "dual_mapper.json")))
    accuracy = json.load(open(os.path.join(ws, "reports",
                                           "unified_accuracy.json")))
    true_offset, true_tbs = read_truth(dataset)
    dt, dr = extrinsic_error(true_tbs, matrix_from_report(report["T_BS_cam2"]))
    print("unified model: %d of %d documentation images in %d model(s), "
          "camera RMSE %.1f mm (SE3 to the truth, extent %.2f m)" % (
              report["num_registered"], report["num_images"],
              report["num_models"], 1e3 * accuracy["position_rmse_m"],
              accuracy["reference_extent_m"]))
    print("  clock offset %.4f s (truth %.4f s, prior %.4f s); extrinsic "
          "error %.1f mm, %.2f deg; %.1f s end to end" % (
              report["time_offset_s"], true_offset,
              report["time_offset_prior_s"], 1e3 * dt, dr,
              report["wall_time_s"]))


if __name__ == "__main__":
    main()
