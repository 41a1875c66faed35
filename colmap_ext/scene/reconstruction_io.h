// COLMAP sparse model files: cameras/images/points3D in .bin and .txt, and
// the optional rigs/frames files of COLMAP >= 3.12 (COLMAP 3.8 ignores
// them). Layouts are byte-identical to COLMAP 3.8's writer.
#pragma once

#include <string>

#include "colmap_ext/scene/reconstruction.h"

namespace dcslam {

enum class ModelFormat { kBinary, kText };

struct ModelWriteOptions {
  ModelFormat format = ModelFormat::kBinary;
  // Write rigs.* and frames.* when the reconstruction has rigs.
  bool write_rigs_and_frames = true;
};

// Reads a model folder, preferring .bin over .txt as COLMAP does. Throws
// dcslam::Error naming the file and the problem (missing, truncated, bad
// counts or ids, inconsistent tracks).
Reconstruction ReadModel(const std::string& path);
Reconstruction ReadModelBinary(const std::string& path);
Reconstruction ReadModelText(const std::string& path);

// Writes into an existing folder; each file is replaced atomically.
void WriteModel(const Reconstruction& reconstruction, const std::string& path,
                const ModelWriteOptions& options = ModelWriteOptions());

// True if the folder holds cameras, images and points3D in one format.
bool IsModelDir(const std::string& path);

}  // namespace dcslam
