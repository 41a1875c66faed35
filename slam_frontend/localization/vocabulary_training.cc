#include "slam_frontend/localization/vocabulary_training.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <thread>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"

namespace dcslam {

void VocabularyTrainingOptions::Check() const {
  DCSLAM_CHECK(max_num_images > 0, "Vocabulary.max_num_images must be > 0");
  DCSLAM_CHECK(num_threads > 0, "Vocabulary.num_threads must be > 0");
  extractor.Check();
  vocabulary.Check();
}

std::vector<std::string> FindImageFiles(const std::string& folder) {
  namespace fs = std::filesystem;
  DCSLAM_CHECK(fs::is_directory(folder), folder << ": not a folder of images");
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" ||
        ext == ".tiff") {
      files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

Vocabulary TrainVocabularyFromImages(const std::vector<std::string>& images,
                                     const VocabularyTrainingOptions& options,
                                     Json* report) {
  options.Check();
  DCSLAM_CHECK(!images.empty(), "vocabulary_builder: no images given");
  std::vector<std::string> selected;
  const size_t n =
      std::min(images.size(), static_cast<size_t>(options.max_num_images));
  for (size_t i = 0; i < n; ++i)
    selected.push_back(images[i * images.size() / n]);

  const OrbExtractor extractor(options.extractor);
  std::vector<std::vector<OrbDescriptor>> descriptors(selected.size());
  std::vector<char> skipped(selected.size(), 0);
  ProgressReporter progress("vocabulary: extracting", selected.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < selected.size(); i = next++) {
      const cv::Mat image = cv::imread(selected[i], cv::IMREAD_GRAYSCALE);
      if (image.empty()) {
        skipped[i] = 1;
      } else {
        descriptors[i] = extractor.Extract(image).descriptors;
      }
      progress.Increment();
    }
  };
  Timer extraction;
  std::vector<std::thread> threads;
  for (int t = 1; t < options.num_threads; ++t) threads.emplace_back(worker);
  worker();
  for (auto& thread : threads) thread.join();
  progress.Finish();

  Json skipped_json = Json::Array();
  size_t num_descriptors = 0;
  for (size_t i = 0; i < selected.size(); ++i) {
    if (skipped[i]) skipped_json.push_back(selected[i]);
    num_descriptors += descriptors[i].size();
  }
  DCSLAM_CHECK(num_descriptors > 0,
               "vocabulary_builder: no features in any of the "
                   << selected.size() << " images");
  Timer training;
  Vocabulary vocabulary = Vocabulary::Train(descriptors, options.vocabulary);
  if (report != nullptr) {
    (*report)["num_images_found"] = static_cast<int64_t>(images.size());
    (*report)["num_images_used"] = static_cast<int64_t>(selected.size());
    (*report)["num_descriptors"] = static_cast<int64_t>(num_descriptors);
    (*report)["skipped_images"] = skipped_json;
    (*report)["extraction_s"] =
        extraction.ElapsedSeconds() - training.ElapsedSeconds();
    (*report)["training_s"] = training.ElapsedSeconds();
    (*report)["num_words"] = static_cast<int64_t>(vocabulary.NumWords());
    (*report)["summary"] = vocabulary.Summary();
  }
  return vocabulary;
}

std::string DefaultVocabularyPath() {
  if (const char* path = std::getenv("DCSLAM_VOCABULARY")) return path;
  return DCSLAM_DEFAULT_VOCABULARY_PATH;
}

}  // namespace dcslam
