#!/usr/bin/env bash
# The README's main job on the embedded default. The full dual-camera
# pipeline is being built stage by stage (see docs/status.md); this runs the
# furthest stage that works today, end to end against stock COLMAP:
#   1. dcslam writes a synthetic survey as a COLMAP database + true model,
#   2. stock `colmap mapper` reconstructs from that database,
#   3. dcslam compares the result with the truth and reports JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
BUILD_DIR="${DCSLAM_BUILD_DIR:-build}"
WS="${1:-workspace/main_job}"
DCSLAM="$BUILD_DIR/dcslam"

mkdir -p "$WS"
"$DCSLAM" synthetic_database --workspace_path "$WS" --overwrite 1 \
  --Synthetic.keypoint_noise_px 0.5
mkdir -p "$WS/sparse" "$WS/images"
rm -rf "$WS/sparse/"*
# The camera is calibrated (prior focal length): keep intrinsics fixed, as
# refining them on a near-planar downward survey trades focal length
# against height.
colmap mapper --database_path "$WS/database.db" --image_path "$WS/images" \
  --output_path "$WS/sparse" --Mapper.ba_refine_focal_length 0 \
  --Mapper.ba_refine_extra_params 0 > "$WS/reports/colmap_mapper.log" 2>&1
"$DCSLAM" model_analyzer --path "$WS/sparse/0" \
  --output_path "$WS/reports/model_analyzer.json"
"$DCSLAM" model_comparer --input_path "$WS/sparse/0" \
  --reference_path "$WS/groundtruth/sparse" \
  --output_path "$WS/reports/model_comparer.json"
echo "Main job done: reports in $WS/reports/, model in $WS/sparse/0"
echo "Open it with: colmap gui --database_path $WS/database.db --image_path $WS/images --import_path $WS/sparse/0"
