#!/usr/bin/env bash
# Rebuilds the shipped bag-of-words vocabulary
# (slam_frontend/bow/data/default.dcvoc) from simulated surveys of all three
# scenes, with seeds that no test or benchmark uses. Deterministic: the same
# build gives the same file. Takes about two minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR="${DCSLAM_BUILD_DIR:-build}"
DCSLAM="$BUILD_DIR/dcslam"
WORK="${1:-workspace/vocabulary_training}"
mkdir -p "$WORK"
for scene in lawn marsh random; do
  if [ ! -f "$WORK/tiny_${scene}_101/groundtruth/truth.yaml" ]; then
    "$DCSLAM" simulate_survey --output_path "$WORK/tiny_${scene}_101" \
      --preset tiny --scene "$scene" --seed 101 --overwrite 1
  fi
done
"$DCSLAM" vocabulary_builder --image_path "$WORK" \
  --output_path slam_frontend/bow/data/default.dcvoc --overwrite 1 \
  --Vocabulary.max_num_images 600
