#include "slam_frontend/localization/localization_input.h"

#include <algorithm>
#include <cstdlib>

#include "colmap_ext/util/check.h"

namespace dcslam {

std::vector<StereoImagePair> PairStereoImages(
    const Dataset& dataset, int64_t max_difference_ns,
    std::vector<std::string>* warnings) {
  DCSLAM_CHECK(dataset.cam0.has_value(),
               dataset.root << ": no cam0 (localization left camera)");
  const CameraStream& left = *dataset.cam0;
  std::vector<StereoImagePair> pairs;
  pairs.reserve(left.images.size());
  const std::vector<ImageEntry> empty;
  const std::vector<ImageEntry>& right =
      dataset.cam1 ? dataset.cam1->images : empty;
  std::vector<char> right_used(right.size(), 0);
  size_t j = 0;
  int num_unpaired = 0;
  for (size_t i = 0; i < left.images.size(); ++i) {
    StereoImagePair pair;
    pair.timestamp_ns = left.images[i].timestamp_ns;
    pair.left_path = dataset.AbsolutePath(left.ImageName(i));
    while (j < right.size() &&
           right[j].timestamp_ns < pair.timestamp_ns - max_difference_ns) {
      ++j;
    }
    // Nearest right image within the tolerance.
    size_t best = right.size();
    int64_t best_difference = max_difference_ns + 1;
    for (size_t k = j;
         k < right.size() &&
         right[k].timestamp_ns <= pair.timestamp_ns + max_difference_ns;
         ++k) {
      const int64_t d = std::llabs(right[k].timestamp_ns - pair.timestamp_ns);
      if (!right_used[k] && d < best_difference) {
        best_difference = d;
        best = k;
      }
    }
    if (best < right.size()) {
      right_used[best] = 1;
      pair.right_path = dataset.AbsolutePath(dataset.cam1->ImageName(best));
    } else if (dataset.cam1) {
      if (++num_unpaired <= 10) {
        warnings->push_back("cam0 image " + left.images[i].filename +
                            " has no cam1 image within " +
                            std::to_string(max_difference_ns / 1000000.0) +
                            " ms; tracked without stereo");
      }
    }
    pairs.push_back(std::move(pair));
  }
  if (num_unpaired > 10) {
    warnings->push_back(std::to_string(num_unpaired) +
                        " cam0 images in total have no cam1 partner");
  }
  const int unused_right =
      static_cast<int>(std::count(right_used.begin(), right_used.end(), 0));
  if (unused_right > 0) {
    warnings->push_back(std::to_string(unused_right) +
                        " cam1 images have no cam0 partner; ignored");
  }
  if (!dataset.cam1) {
    warnings->push_back(dataset.root +
                        ": no cam1; the localization camera runs without "
                        "stereo and cannot initialize");
  }
  return pairs;
}

double LocalizationFrameRate(const Dataset& dataset) {
  DCSLAM_CHECK(dataset.cam0.has_value(), dataset.root << ": no cam0");
  if (dataset.cam0->sensor.rate_hz > 0) return dataset.cam0->sensor.rate_hz;
  const auto& images = dataset.cam0->images;
  DCSLAM_CHECK(images.size() >= 2,
               dataset.root << "/cam0: fewer than 2 images, no frame rate");
  std::vector<int64_t> dt;
  for (size_t i = 1; i < images.size(); ++i) {
    dt.push_back(images[i].timestamp_ns - images[i - 1].timestamp_ns);
  }
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  return 1e9 / static_cast<double>(dt[dt.size() / 2]);
}

Rigid3d LeftFromRight(const Dataset& dataset) {
  DCSLAM_CHECK(dataset.cam0 && dataset.cam1,
               dataset.root << ": stereo needs cam0 and cam1");
  return dataset.cam0->sensor.body_from_sensor.Inverse() *
         dataset.cam1->sensor.body_from_sensor;
}

}  // namespace dcslam
