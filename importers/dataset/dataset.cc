#include "importers/dataset/dataset.h"

#include <opencv2/imgcodecs.hpp>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"

namespace dcslam {

std::string CameraStream::ImageName(size_t index) const {
  return name + "/data/" + images.at(index).filename;
}

std::string Dataset::AbsolutePath(const std::string& image_name) const {
  return JoinPaths(root, image_name);
}

CameraStream LoadCameraStream(const std::string& root, const std::string& name,
                              const DatasetOptions& options,
                              std::vector<std::string>* warnings) {
  const std::string dir = JoinPaths(root, name);
  CameraStream stream;
  stream.name = name;
  stream.sensor = ReadSensorYaml(JoinPaths(dir, "sensor.yaml"));
  const std::string csv = JoinPaths(dir, "data.csv");
  DCSLAM_CHECK(ExistsFile(csv), csv << ": file not found");
  std::vector<ImageEntry> entries = ReadDataCsv(csv);
  if (options.check_image_files) {
    std::vector<ImageEntry> present;
    for (const ImageEntry& e : entries) {
      const std::string path = JoinPaths(dir, "data", e.filename);
      if (ExistsFile(path)) {
        present.push_back(e);
      } else {
        warnings->push_back(csv + ": image " + e.filename +
                            " is listed but missing; skipped");
      }
    }
    entries.swap(present);
  }
  DCSLAM_CHECK(!entries.empty(), csv << ": no usable images");
  if (options.check_image_size) {
    const std::string first = JoinPaths(dir, "data", entries.front().filename);
    const cv::Mat image = cv::imread(first, cv::IMREAD_UNCHANGED);
    DCSLAM_CHECK(!image.empty(), first << ": cannot decode image");
    DCSLAM_CHECK(
        image.cols == stream.sensor.width && image.rows == stream.sensor.height,
        first << ": image is " << image.cols << "x" << image.rows << " but "
              << JoinPaths(dir, "sensor.yaml") << " says "
              << stream.sensor.width << "x" << stream.sensor.height);
  }
  stream.images = std::move(entries);
  return stream;
}

namespace {

// Ground truth must have one row per image at that image's timestamp.
void CheckGroundTruth(const std::string& path, const CameraStream* stream,
                      const std::vector<TimedPose>& poses,
                      std::vector<std::string>* warnings) {
  if (stream == nullptr || poses.empty()) return;
  size_t matched = 0;
  size_t j = 0;
  for (const ImageEntry& e : stream->images) {
    while (j < poses.size() && poses[j].timestamp_ns < e.timestamp_ns) ++j;
    if (j < poses.size() && poses[j].timestamp_ns == e.timestamp_ns) ++matched;
  }
  if (matched != stream->images.size()) {
    warnings->push_back(path + ": only " + std::to_string(matched) + " of " +
                        std::to_string(stream->images.size()) +
                        " images have a ground-truth row at their timestamp");
  }
}

}  // namespace

Dataset LoadDataset(const std::string& root, const DatasetOptions& options) {
  DCSLAM_CHECK(ExistsDir(root), root << ": dataset folder does not exist");
  Dataset d;
  d.root = root;
  auto load = [&](const char* name, bool required,
                  std::optional<CameraStream>* out) {
    const std::string dir = JoinPaths(root, name);
    if (!ExistsDir(dir)) {
      DCSLAM_CHECK(!required, dir << ": required camera folder is missing");
      return;
    }
    *out = LoadCameraStream(root, name, options, &d.warnings);
  };
  load("cam0", options.require_stereo, &d.cam0);
  load("cam1", options.require_stereo, &d.cam1);
  load("cam2", options.require_documentation, &d.cam2);
  DCSLAM_CHECK(d.cam0 || d.cam2,
               root << ": no camera folders (expected cam0/, cam1/, cam2/)");
  if (d.cam0 && d.cam1) {
    DCSLAM_CHECK(d.cam0->sensor.width == d.cam1->sensor.width &&
                     d.cam0->sensor.height == d.cam1->sensor.height,
                 root << ": cam0 and cam1 resolutions differ");
    if (d.cam0->images.size() != d.cam1->images.size()) {
      d.warnings.push_back(
          root + ": cam0 has " + std::to_string(d.cam0->images.size()) +
          " images but cam1 has " + std::to_string(d.cam1->images.size()) +
          "; frames without a partner are skipped");
    }
  }
  const std::string gcp = JoinPaths(root, "gcp.csv");
  if (ExistsFile(gcp)) d.gcps = ReadGcpCsv(gcp);
  const std::string gt0 = JoinPaths(root, "groundtruth", "cam0.txt");
  if (ExistsFile(gt0)) {
    d.groundtruth_cam0 = ReadTumTrajectory(gt0);
    CheckGroundTruth(gt0, d.cam0 ? &*d.cam0 : nullptr, d.groundtruth_cam0,
                     &d.warnings);
  }
  const std::string gt2 = JoinPaths(root, "groundtruth", "cam2.txt");
  if (ExistsFile(gt2)) {
    d.groundtruth_cam2 = ReadTumTrajectory(gt2);
    CheckGroundTruth(gt2, d.cam2 ? &*d.cam2 : nullptr, d.groundtruth_cam2,
                     &d.warnings);
  }
  for (const std::string& w : d.warnings) DCSLAM_LOG(WARNING) << w;
  return d;
}

Json Dataset::Summary() const {
  Json j;
  j["root"] = root;
  for (const auto* cam : {&cam0, &cam1, &cam2}) {
    if (!*cam) continue;
    const CameraStream& s = **cam;
    Json c;
    c["num_images"] = static_cast<int64_t>(s.images.size());
    c["resolution"] =
        Json::ArrayOf(std::vector<int>{s.sensor.width, s.sensor.height});
    c["rate_hz"] = s.sensor.rate_hz;
    c["rectified"] = s.sensor.IsRectified();
    c["first_timestamp_ns"] = s.images.front().timestamp_ns;
    c["last_timestamp_ns"] = s.images.back().timestamp_ns;
    c["duration_s"] =
        (s.images.back().timestamp_ns - s.images.front().timestamp_ns) * 1e-9;
    j["cameras"][s.name] = c;
  }
  j["num_gcps"] = static_cast<int64_t>(gcps.size());
  j["has_groundtruth_cam0"] = !groundtruth_cam0.empty();
  j["has_groundtruth_cam2"] = !groundtruth_cam2.empty();
  j["warnings"] = Json::ArrayOf(warnings);
  return j;
}

}  // namespace dcslam
