// RectifyStereoDataset: the dataset-level half of stereo_rectifier.h.
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/geometry/geometry_json.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timer.h"
#include "importers/calibration/stereo_rectifier.h"
#include "importers/dataset/dataset.h"

namespace dcslam {
namespace {

namespace fs = std::filesystem;

// What an earlier run wrote and this one might not (a raw dataset without
// GCPs or ground truth), so that none of it survives as if it were new.
// Files the rectifier never writes are kept.
void RemovePreviousOutput(const std::string& out_path) {
  const fs::path out(out_path);
  std::error_code ec;
  for (const fs::path& p :
       {out / "cam0", out / "cam1", out / "cam2", out / "gcp.csv",
        out / "groundtruth" / "cam0.txt", out / "groundtruth" / "cam2.txt",
        out / "reports" / "stereo_rectifier.json",
        out / "reports" / "stereo_rectifier.ini"}) {
    fs::remove_all(p, ec);
    DCSLAM_CHECK(!ec, p.string() << ": cannot remove (" << ec.message() << ")");
  }
  const fs::path groundtruth = out / "groundtruth";
  if (fs::is_directory(groundtruth, ec) && fs::is_empty(groundtruth, ec)) {
    fs::remove(groundtruth, ec);
  }
}

void PrepareOutput(const std::string& raw_path, const std::string& out_path,
                   bool overwrite) {
  DCSLAM_CHECK(
      !IsSameOrInsidePath(raw_path, out_path),
      out_path << ": the output would contain the input dataset " << raw_path);
  if (ExistsDir(out_path) && !fs::is_empty(out_path)) {
    DCSLAM_CHECK(overwrite, out_path << ": exists and is not empty (pass "
                                        "--overwrite 1 to replace it)");
    RemovePreviousOutput(out_path);
  }
  CreateDirs(JoinPaths(out_path, "reports"));
}

void WriteImage(const std::string& path, const cv::Mat& image,
                const StereoRectifierOptions& options) {
  std::vector<int> params;
  const std::string lower = ToLower(path);
  if (EndsWith(lower, ".jpg") || EndsWith(lower, ".jpeg")) {
    params = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, image, params);
  } catch (const cv::Exception& e) {
    DCSLAM_THROW(path << ": cannot write image (" << e.err << ")");
  }
  DCSLAM_CHECK(ok, path << ": cannot write image");
}

void RectifyCamera(const Dataset& raw, const CameraStream& stream,
                   const SensorConfig& rectified, const cv::Mat& map_x,
                   const cv::Mat& map_y, const std::string& out_path,
                   const StereoRectifierOptions& options,
                   ProgressReporter* progress) {
  const std::string dir = JoinPaths(out_path, stream.name);
  CreateDirs(JoinPaths(dir, "data"));
  for (size_t i = 0; i < stream.images.size(); ++i) {
    const std::string in = raw.AbsolutePath(stream.ImageName(i));
    const cv::Mat image = cv::imread(in, cv::IMREAD_UNCHANGED);
    DCSLAM_CHECK(!image.empty(), in << ": cannot read image");
    DCSLAM_CHECK(
        image.cols == stream.sensor.width && image.rows == stream.sensor.height,
        in << ": image is " << image.cols << "x" << image.rows
           << " but sensor.yaml says " << stream.sensor.width << "x"
           << stream.sensor.height);
    cv::Mat out;
    cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
    WriteImage(JoinPaths(dir, "data", stream.images[i].filename), out, options);
    progress->Increment();
  }
  WriteDataCsv(JoinPaths(dir, "data.csv"), stream.images);
  WriteSensorYaml(JoinPaths(dir, "sensor.yaml"), rectified);
}

void CopyCamera(const Dataset& raw, const CameraStream& stream,
                const SensorConfig& sensor, const std::string& out_path,
                ProgressReporter* progress) {
  const std::string dir = JoinPaths(out_path, stream.name);
  CreateDirs(JoinPaths(dir, "data"));
  for (size_t i = 0; i < stream.images.size(); ++i) {
    const std::string in = raw.AbsolutePath(stream.ImageName(i));
    std::error_code ec;
    fs::copy_file(in, JoinPaths(dir, "data", stream.images[i].filename),
                  fs::copy_options::overwrite_existing, ec);
    DCSLAM_CHECK(!ec, in << ": cannot copy (" << ec.message() << ")");
    progress->Increment();
  }
  WriteDataCsv(JoinPaths(dir, "data.csv"), stream.images);
  WriteSensorYaml(JoinPaths(dir, "sensor.yaml"), sensor);
}

// gcp.csv unchanged; groundtruth/cam0.txt becomes world_from_rect0;
// groundtruth/cam2.txt is unchanged (cam2 itself did not move).
void CopyReferenceFiles(const Dataset& raw, const Rigid3d& raw0_from_rect0,
                        const std::string& out_path) {
  if (!raw.gcps.empty()) {
    WriteGcpCsv(JoinPaths(out_path, "gcp.csv"), raw.gcps);
  }
  if (!raw.groundtruth_cam0.empty() || !raw.groundtruth_cam2.empty()) {
    CreateDirs(JoinPaths(out_path, "groundtruth"));
  }
  if (!raw.groundtruth_cam0.empty()) {
    std::vector<TimedPose> poses = raw.groundtruth_cam0;
    for (TimedPose& p : poses)
      p.world_from_cam = p.world_from_cam * raw0_from_rect0;
    WriteTumTrajectory(JoinPaths(out_path, "groundtruth", "cam0.txt"), poses);
  }
  if (!raw.groundtruth_cam2.empty()) {
    WriteTumTrajectory(JoinPaths(out_path, "groundtruth", "cam2.txt"),
                       raw.groundtruth_cam2);
  }
}

Json RectificationJson(const StereoRectification& rect) {
  Json j = Json::Object();
  j["intrinsics"] = Json::ArrayOf(rect.cam0.intrinsics);
  j["baseline_m"] = rect.baseline_m;
  j["rect0_from_raw0_deg"] = RotationAngleDeg(rect.rect0_from_raw0.rotation);
  j["rect1_from_raw1_deg"] = RotationAngleDeg(rect.rect1_from_raw1.rotation);
  j["residual_rotation_deg"] = rect.residual_rotation_deg;
  j["residual_offset_m"] = rect.residual_offset_m;
  for (const auto& [key, roi] :
       {std::pair<const char*, cv::Rect>{"valid_roi0", rect.valid_roi0},
        {"valid_roi1", rect.valid_roi1}}) {
    j[key] =
        Json::ArrayOf(std::vector<int>{roi.x, roi.y, roi.width, roi.height});
  }
  return j;
}

}  // namespace

Json RectifyStereoDataset(const std::string& raw_path,
                          const std::string& output_path,
                          const StereoRectifierOptions& options,
                          bool overwrite) {
  options.Check();
  const Timer timer;
  DatasetOptions load;
  load.require_stereo = true;
  const Dataset raw = LoadDataset(raw_path, load);
  const StereoRectification rect = ComputeStereoRectification(
      raw.cam0->sensor, raw.cam1->sensor, options, raw_path);
  PrepareOutput(raw_path, output_path, overwrite);

  const int64_t total =
      static_cast<int64_t>(raw.cam0->images.size() + raw.cam1->images.size() +
                           (raw.cam2 ? raw.cam2->images.size() : 0));
  ProgressReporter progress("stereo_rectifier", total);
  RectifyCamera(raw, *raw.cam0, rect.cam0, rect.map0_x, rect.map0_y,
                output_path, options, &progress);
  RectifyCamera(raw, *raw.cam1, rect.cam1, rect.map1_x, rect.map1_y,
                output_path, options, &progress);
  // The body changes from the raw body to the rectified cam0.
  const Rigid3d rect0_from_body =
      rect.rect0_from_raw0 * raw.cam0->sensor.body_from_sensor.Inverse();
  Json report = Json::Object();
  report["dataset_path"] = raw_path;
  report["output_path"] = output_path;
  report["alpha"] = options.alpha;
  report["image_size"] =
      Json::ArrayOf(std::vector<int>{rect.cam0.width, rect.cam0.height});
  report["rectification"] = RectificationJson(rect);
  Json counts = Json::Object();
  counts["cam0"] = static_cast<int64_t>(raw.cam0->images.size());
  counts["cam1"] = static_cast<int64_t>(raw.cam1->images.size());
  if (raw.cam2) {
    SensorConfig cam2 = raw.cam2->sensor;
    cam2.body_from_sensor = rect0_from_body * cam2.body_from_sensor;
    CopyCamera(raw, *raw.cam2, cam2, output_path, &progress);
    counts["cam2"] = static_cast<int64_t>(raw.cam2->images.size());
    report["cam2_body_from_sensor_translation"] =
        Vector3Json(cam2.body_from_sensor.translation);
  }
  progress.Finish();
  CopyReferenceFiles(raw, rect.rect0_from_raw0.Inverse(), output_path);
  report["num_images"] = counts;
  report["warnings"] = Json::ArrayOf(raw.warnings);
  report["elapsed_s"] = timer.ElapsedSeconds();
  WriteFileAtomic(JoinPaths(output_path, "reports", "stereo_rectifier.json"),
                  report.Dump() + "\n");
  return report;
}

}  // namespace dcslam
