#include "importers/simulator/survey_output.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"
#include "importers/dataset/dataset_files.h"
#include "importers/dataset/sensor_config.h"
#include "importers/simulator/procedural.h"

namespace dcslam {
namespace {

namespace fs = std::filesystem;

// What the simulator owns inside the output folder.
const std::vector<std::string>& OwnedEntries() {
  static const std::vector<std::string> entries = {
      "cam0",
      "cam1",
      "cam2",
      "groundtruth",
      "gcp.csv",
      "reports/simulate_survey.json",
      "reports/simulate_survey.ini"};
  return entries;
}

std::string CamDir(const std::string& root, int camera) {
  return JoinPaths(root, "cam" + std::to_string(camera));
}

std::string Num(double v) { return FormatDouble(v); }

std::vector<TimedPose> Poses(const std::vector<int64_t>& stamps,
                             const std::vector<int64_t>& true_times,
                             int64_t start_ns, const SurveyPath& path,
                             const Rigid3d& walker_from_cam) {
  std::vector<TimedPose> poses;
  for (size_t i = 0; i < stamps.size(); ++i) {
    const double t_s = (true_times[i] - start_ns) * 1e-9;
    poses.push_back({stamps[i], path.WorldFromWalker(t_s) * walker_from_cam});
  }
  return poses;
}

std::string TruthYaml(const SurveyOptions& o, const SurveyTruth& truth) {
  const SurveyRig& rig = *truth.rig;
  std::ostringstream y;
  y << "# Simulator ground truth. Mappers never read this file.\n"
    << "scene: " << o.scene.scene << "\n"
    << "preset: " << o.preset << "\n"
    << "seed: " << o.seed << "\n"
    << "# documentation timestamp + time_offset_s = localization time\n"
    << "time_offset_s: " << Num(rig.time_offset_s) << "\n"
    << "time_offset_prior_s: " << Num(rig.time_offset_prior_s) << "\n"
    << "# true cam0_from_cam2 (loc_from_doc)\n"
    << "T_BS_cam2:\n"
    << EurocMatrixYaml(rig.cam0_from_cam2.ToMatrix4(), 2)
    << "path_length_m: " << Num(truth.path->LengthM()) << "\n"
    << "duration_s: " << Num(truth.duration_s) << "\n"
    << "patch_size_m: [" << Num(o.scene.patch_size_x_m) << ", "
    << Num(o.scene.patch_size_y_m) << "]\n"
    << "tag_family: " << o.scene.tags.family << "\n"
    << "tag_size_m: " << Num(o.scene.tags.tag_size_m) << "\n"
    << "tags:\n";
  for (const TagPlacement& t : truth.scene->tags()) {
    y << "  - {id: " << t.id << ", x: " << Num(t.center.x())
      << ", y: " << Num(t.center.y()) << ", z: " << Num(t.center.z())
      << ", yaw: " << Num(t.yaw_rad) << ", corners: [";
    for (int k = 0; k < 4; ++k) {
      y << (k ? ", " : "") << "[" << Num(t.corners[k].x()) << ", "
        << Num(t.corners[k].y()) << ", " << Num(t.corners[k].z()) << "]";
    }
    y << "]}\n";
  }
  // Failure spans (path seconds) on `failure_camera`; the key keeps its
  // name from when only the localization camera could fail.
  y << "localization_failures_s: [";
  for (size_t i = 0; i < truth.failures.size(); ++i) {
    y << (i ? ", " : "") << "[" << Num(truth.failures[i].first) << ", "
      << Num(truth.failures[i].second) << "]";
  }
  y << "]\n"
    << "failure_camera: " << o.failures.camera << "\n";
  return y.str();
}

}  // namespace

SurveyOutput::SurveyOutput(std::string path, bool overwrite)
    : path_(std::move(path)) {
  DCSLAM_CHECK(!ExistsFile(path_),
               path_ << ": exists and is a file, not a dataset folder");
  std::vector<std::string> existing;
  for (const std::string& entry : OwnedEntries()) {
    if (fs::exists(JoinPaths(path_, entry))) existing.push_back(entry);
  }
  if (!existing.empty()) {
    DCSLAM_CHECK(overwrite, path_ << ": already holds a survey ("
                                  << existing.front()
                                  << "); pass --overwrite 1 to replace it");
    for (const std::string& entry : existing) {
      fs::remove_all(JoinPaths(path_, entry));
    }
  }
  for (int cam = 0; cam < 3; ++cam) {
    CreateDirs(JoinPaths(CamDir(path_, cam), "data"));
  }
  CreateDirs(JoinPaths(path_, "groundtruth"));
  CreateDirs(JoinPaths(path_, "reports"));
}

int64_t SurveyOutput::WriteImage(int camera, const std::string& filename,
                                 const cv::Mat& image, int jpeg_quality) const {
  const std::string file =
      JoinPaths(JoinPaths(CamDir(path_, camera), "data"), filename);
  std::vector<int> params;
  if (jpeg_quality > 0) params = {cv::IMWRITE_JPEG_QUALITY, jpeg_quality};
  std::vector<uint8_t> bytes;
  DCSLAM_CHECK(cv::imencode(fs::path(filename).extension().string(), image,
                            bytes, params),
               file << ": cannot encode the image");
  WriteFileAtomic(file, std::string(bytes.begin(), bytes.end()));
  return static_cast<int64_t>(bytes.size());
}

void SurveyOutput::WriteTruth(const SurveyOptions& o,
                              const SurveyTruth& truth) const {
  const SurveyRig& rig = *truth.rig;
  const SurveyPath& path = *truth.path;
  std::vector<int64_t> doc_stamps, doc_true;
  for (const auto& d : truth.doc_times) {
    doc_stamps.push_back(d.timestamp_ns);
    doc_true.push_back(d.true_localization_time_ns);
  }
  // Image lists and calibrations.
  const SensorConfig configs[3] = {rig.cam0_config, rig.cam1_config,
                                   rig.cam2_config};
  for (int cam = 0; cam < 3; ++cam) {
    const auto& stamps = cam == 2 ? doc_stamps : truth.loc_times;
    const std::string ext = cam == 2 ? truth.doc_ext : ".png";
    std::vector<ImageEntry> entries;
    for (const int64_t t : stamps)
      entries.push_back({t, std::to_string(t) + ext});
    WriteDataCsv(JoinPaths(CamDir(path_, cam), "data.csv"), entries);
    WriteSensorYaml(JoinPaths(CamDir(path_, cam), "sensor.yaml"), configs[cam]);
  }
  // Poses at exactly each data.csv timestamp (cam2: at its true time).
  const std::string gt = JoinPaths(path_, "groundtruth");
  const Rigid3d walker_from_cam[3] = {
      rig.walker_from_cam0, rig.WalkerFromCam1(), rig.WalkerFromCam2()};
  std::vector<TimedPose> poses[3];
  for (int cam = 0; cam < 3; ++cam) {
    poses[cam] = cam == 2 ? Poses(doc_stamps, doc_true, o.start_time_ns, path,
                                  walker_from_cam[2])
                          : Poses(truth.loc_times, truth.loc_times,
                                  o.start_time_ns, path, walker_from_cam[cam]);
    WriteTumTrajectory(JoinPaths(gt, "cam" + std::to_string(cam) + ".txt"),
                       poses[cam]);
  }
  std::ostringstream times;
  times << "#timestamp [ns],true_localization_time [ns]\n";
  for (size_t i = 0; i < doc_stamps.size(); ++i) {
    times << doc_stamps[i] << "," << doc_true[i] << "\n";
  }
  WriteFileAtomic(JoinPaths(gt, "cam2_times.csv"), times.str());
  // The true documentation poses as a COLMAP model, for model_comparer and
  // colmap model_aligner; names are relative to the dataset folder.
  Reconstruction model;
  Camera camera = rig.doc_camera;
  camera.camera_id = 1;
  model.cameras[1] = camera;
  for (size_t i = 0; i < poses[2].size(); ++i) {
    Image image;
    image.image_id = static_cast<image_t>(i + 1);
    image.name = "cam2/data/" + std::to_string(doc_stamps[i]) + truth.doc_ext;
    image.camera_id = 1;
    image.cam_from_world = poses[2][i].world_from_cam.Inverse();
    model.images[image.image_id] = image;
  }
  const std::string model_dir = JoinPaths(gt, "sparse_cam2");
  CreateDirs(model_dir);
  ModelWriteOptions write;
  write.format = ModelFormat::kText;
  WriteModel(model, model_dir, write);
  // Surveyed tag centres with total-station noise.
  std::mt19937_64 rng(HashCombine(static_cast<uint64_t>(o.seed), 0x6c9));
  std::normal_distribution<double> noise(0.0, o.scene.tags.gcp_sigma_m);
  std::vector<GroundControlPoint> gcps;
  for (const TagPlacement& t : truth.scene->tags()) {
    GroundControlPoint g;
    g.tag_id = t.id;
    g.xyz = t.center + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    g.sigma = o.scene.tags.gcp_sigma_m;
    gcps.push_back(g);
  }
  if (!gcps.empty()) {
    WriteGcpCsv(JoinPaths(path_, "gcp.csv"), gcps);
    // The exact centres in the same format, to evaluate without the
    // survey noise.
    std::vector<GroundControlPoint> exact = gcps;
    for (size_t k = 0; k < exact.size(); ++k) {
      exact[k].xyz = truth.scene->tags()[k].center;
      exact[k].sigma = 0.0;
    }
    WriteGcpCsv(JoinPaths(gt, "gcp_true.csv"), exact);
  }
  WriteFileAtomic(JoinPaths(gt, "truth.yaml"), TruthYaml(o, truth));
}

void SurveyOutput::WriteReport(const Json& report) const {
  WriteFileAtomic(JoinPaths(path_, "reports/simulate_survey.json"),
                  report.Dump());
}

Json FailureSpansJson(const std::vector<std::pair<double, double>>& spans) {
  Json j = Json::Array();
  for (const auto& [t0, t1] : spans) {
    Json span = Json::Array();
    span.push_back(Json(t0));
    span.push_back(Json(t1));
    j.push_back(span);
  }
  return j;
}

Json CameraStatsJson(const std::vector<FrameJob>& jobs,
                     const std::vector<FrameResult>& results,
                     const SurveyRig& rig) {
  Json cameras = Json::Object();
  for (const int cam : {0, 2}) {
    const Camera& camera = cam == 0 ? rig.loc_camera : rig.doc_camera;
    const int images_per_job = cam == 0 ? 2 : 1;
    int64_t frames = 0, bytes = 0, orb_n = 0, orb_sum = 0;
    int orb_min = 1 << 30, orb_max = 0;
    double render_s = 0.0;
    for (size_t i = 0; i < jobs.size(); ++i) {
      if (jobs[i].camera != cam) continue;
      ++frames;
      bytes += results[i].bytes;
      render_s += results[i].render_s;
      if (results[i].orb_keypoints >= 0) {
        ++orb_n;
        orb_sum += results[i].orb_keypoints;
        orb_min = std::min(orb_min, results[i].orb_keypoints);
        orb_max = std::max(orb_max, results[i].orb_keypoints);
      }
    }
    Json c;
    c["num_images"] = frames * images_per_job;
    c["width"] = static_cast<int64_t>(camera.width);
    c["height"] = static_cast<int64_t>(camera.height);
    c["bytes"] = bytes;
    const double pixels = static_cast<double>(frames * images_per_job) *
                          camera.width * camera.height;
    c["render_s_per_frame"] = frames ? render_s / frames : 0.0;
    c["render_mpixel_per_s_per_thread"] =
        render_s > 0 ? pixels / render_s * 1e-6 : 0.0;
    Json orb;
    orb["num_sampled"] = orb_n;
    orb["mean"] = orb_n ? static_cast<double>(orb_sum) / orb_n : 0.0;
    orb["min"] = static_cast<int64_t>(orb_n ? orb_min : 0);
    orb["max"] = static_cast<int64_t>(orb_max);
    c["orb_keypoints"] = orb;
    cameras[cam == 0 ? "localization" : "documentation"] = c;
  }
  return cameras;
}

}  // namespace dcslam
