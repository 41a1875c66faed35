#!/usr/bin/env python3
"""Prints the main job's unified-map result against the simulator's truth.

Usage: unified_summary.py WORKSPACE DATASET (after dcslam dual_mapper and
model_comparer into WORKSPACE/reports/unified_accuracy.json).
"""
import json
import math
import os
import sys


def truth(dataset):
    with open(os.path.join(dataset, "groundtruth", "truth.yaml")) as f:
        text = f.read()
    offset = next(float(line.split(":")[1]) for line in text.splitlines()
                  if line.startswith("time_offset_s:"))
    block = text[text.index("T_BS_cam2:"):]
    values = [float(v) for v in
              block[block.index("[") + 1:block.index("]")].split(",")]
    return offset, [values[4 * r:4 * r + 4] for r in range(4)]


def main():
    ws, dataset = sys.argv[1], sys.argv[2]
    report = json.load(open(os.path.join(ws, "reports", "dual_mapper.json")))
    accuracy = json.load(open(os.path.join(ws, "reports",
                                           "unified_accuracy.json")))
    true_offset, true_tbs = truth(dataset)
    d = report["T_BS_cam2"]["data"]
    est = [d[4 * r:4 * r + 4] for r in range(4)]
    dt = math.sqrt(sum((true_tbs[r][3] - est[r][3]) ** 2 for r in range(3)))
    trace = sum(true_tbs[k][r] * est[k][r] for r in range(3) for k in range(3))
    dr = math.degrees(math.acos(max(-1.0, min(1.0, (trace - 1) / 2))))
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
