// Trains a bag-of-words vocabulary from images (dcslam vocabulary_builder):
// ORB features with the SLAM's own extractor, then hierarchical k-medians.
#pragma once

#include <string>
#include <vector>

#include "colmap_ext/util/json.h"
#include "slam_frontend/bow/vocabulary.h"
#include "slam_frontend/features/orb_extractor.h"

namespace dcslam {

struct VocabularyTrainingOptions {
  // Images are subsampled evenly down to this count.
  int max_num_images = 400;
  OrbExtractorOptions extractor;
  VocabularyOptions vocabulary;
  int num_threads = 2;  // Extraction; results do not depend on it.
  void Check() const;
};

// Image files (.png, .jpg, .jpeg, .tif, .tiff) under `folder`, recursively,
// sorted by path. Throws if the folder does not exist.
std::vector<std::string> FindImageFiles(const std::string& folder);

// Unreadable images are skipped and listed in report["skipped_images"].
Vocabulary TrainVocabularyFromImages(const std::vector<std::string>& images,
                                     const VocabularyTrainingOptions& options,
                                     Json* report);

// The vocabulary shipped with DC-SLAM ($DCSLAM_VOCABULARY overrides).
std::string DefaultVocabularyPath();

}  // namespace dcslam
