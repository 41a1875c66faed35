#!/usr/bin/env bash
# The README's main job on the embedded default. The pipeline is built stage
# by stage (see docs/status.md); this runs every stage that works today, end
# to end:
#   1. dcslam simulates a tiny dual-camera lawn survey (stereo localization +
#      downward documentation camera, AprilTag GCPs, exact ground truth),
#   2. dcslam validates it as a dataset,
#   3. dcslam dual_mapper maps it: the localization SLAM (its trajectory is
#      scored against the truth), the documentation SLAM into fragments, then
#      fragment alignment, linking and the dual-camera bundle adjustment into
#      one model, sparse/0, scored against the truth together with the
#      estimated clock offset and extrinsic,
#   4. dcslam gcp_evaluator measures the model's accuracy on the AprilTag
#      ground control points against DATASET/gcp.csv (inter-tag distances,
#      regression, Helmert fit),
#   5. benchmarks/compare_sfm runs stock COLMAP (CPU SIFT; exhaustive and
#      sequential matching, mapper) and DC-SLAM on the documentation images,
#      scores each against the truth and prints the paper's Table I,
#   6. COLMAP interop: a synthetic survey written by dcslam as a COLMAP
#      database is reconstructed by `colmap mapper` and compared.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR="${DCSLAM_BUILD_DIR:-build}"
WS="${1:-workspace/main_job}"
DATASET="${2:-workspace/tiny_lawn}"
DCSLAM="$BUILD_DIR/dcslam"
mkdir -p "$WS/reports"

# 1. Render once; a finished survey is reused (rendering is deterministic).
if [ ! -f "$DATASET/groundtruth/truth.yaml" ]; then
  "$DCSLAM" simulate_survey --output_path "$DATASET" --preset tiny \
    --scene lawn --seed 1 --overwrite 1
fi
# 2.
"$DCSLAM" dataset_validator --dataset_path "$DATASET" --workspace_path "$WS"
# 3. The main job is repeatable: it replaces its own earlier outputs.
"$DCSLAM" dual_mapper --dataset_path "$DATASET" --workspace_path "$WS" \
  --overwrite 1
"$DCSLAM" trajectory_evaluator \
  --estimate_path "$WS/localization/trajectory.txt" \
  --reference_path "$DATASET/groundtruth/cam0.txt" \
  --output_path "$WS/reports/localization_accuracy.json" > /dev/null
python3 -c 'import json,sys; r=json.load(open(sys.argv[1])); print("localization ATE RMSE %.1f mm over %.2f m (%.3f%% of path)" % (1e3*r["ate_translation_m"]["rmse"], r["path_length_m"], r["ate_rmse_percent_of_path"]))' "$WS/reports/localization_accuracy.json"
"$DCSLAM" model_comparer --input_path "$WS/sparse/0" \
  --reference_path "$DATASET/groundtruth/sparse_cam2" \
  --Comparison.estimate_scale 0 \
  --output_path "$WS/reports/unified_accuracy.json" > /dev/null
python3 scripts/unified_summary.py "$WS" "$DATASET"
# 4.
"$DCSLAM" gcp_evaluator --dataset_path "$DATASET" --workspace_path "$WS" \
  --overwrite 1
# 5.
python3 benchmarks/compare_sfm --dataset_path "$DATASET" \
  --output_path "$WS/compare_sfm" --dcslam "$DCSLAM" --rerun \
  > "$WS/reports/compare_sfm.log"
# 6. The camera is calibrated (prior focal length): keep intrinsics fixed,
# as refining them on a near-planar downward survey trades focal length
# against height.
SYN="$WS/synthetic"
mkdir -p "$SYN"
"$DCSLAM" synthetic_database --workspace_path "$SYN" --overwrite 1 \
  --Synthetic.keypoint_noise_px 0.5
mkdir -p "$SYN/sparse" "$SYN/images"
rm -rf "$SYN/sparse/"*
colmap mapper --database_path "$SYN/database.db" --image_path "$SYN/images" \
  --output_path "$SYN/sparse" --Mapper.ba_refine_focal_length 0 \
  --Mapper.ba_refine_extra_params 0 > "$SYN/reports/colmap_mapper.log" 2>&1
"$DCSLAM" model_comparer --input_path "$SYN/sparse/0" \
  --reference_path "$SYN/groundtruth/sparse" \
  --output_path "$SYN/reports/model_comparer.json" > /dev/null
echo "Main job done."
echo "  survey:        $DATASET (report: $DATASET/reports/simulate_survey.json)"
echo "  localization:  $WS/localization/trajectory.txt (report: $WS/reports/localization_mapper.json, accuracy: $WS/reports/localization_accuracy.json)"
echo "  documentation: $WS/fragments/ (report: $WS/reports/documentation_mapper.json)"
echo "  unified model: $WS/sparse/0 (report: $WS/reports/dual_mapper.json, accuracy: $WS/reports/unified_accuracy.json)"
echo "  GCP accuracy:  $WS/reports/gcp_evaluator.json (tables, mesh and plot: $WS/gcp/)"
echo "  vs COLMAP:     $WS/compare_sfm/table.md (results.json, figures/)"
echo "  interop check: $SYN/reports/model_comparer.json"
echo "Open the localization keyframes with: colmap gui --database_path $WS/database.db --image_path $DATASET --import_path $WS/localization/sparse/0"
echo "Open the unified documentation model with: colmap gui --database_path $WS/database.db --image_path $DATASET --import_path $WS/sparse/0"
RUN="$WS/compare_sfm/runs/$(basename "$DATASET")/colmap_exhaustive"
echo "Open COLMAP's model with: colmap gui --database_path $RUN/database.db --image_path $DATASET --import_path $RUN/sparse/0"
echo
cat "$WS/compare_sfm/table.md"
