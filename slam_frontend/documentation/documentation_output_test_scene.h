// A synthetic documentation run for the output tests (include only from
// tests): a downward camera with radial distortion over bumpy ground, two
// fragments of several keyframes (private sub-maps with their own
// landmarks), a single-image fragment, an untracked image with features and
// an unreadable one, plus a database that already holds localization rows.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/util/file.h"
#include "importers/dataset/dataset.h"
#include "slam_frontend/documentation/doc_frame_builder.h"
#include "slam_frontend/documentation/documentation_mapper.h"

namespace dcslam {
namespace doc_output_test {

struct Scene {
  Dataset dataset;
  DocumentationRun run;
  Camera camera;                 // cam2 as COLMAP sees it.
  std::vector<int> fragment_of;  // Per image index; -1 untracked.
};

inline constexpr int kWidth = 640, kHeight = 480;
inline constexpr int kNumNoiseFeatures = 25;
inline constexpr uint64_t kUnreadableIndex = 7;
inline constexpr uint64_t kUntrackedIndex = 6;

inline std::string ImageName(uint64_t index) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "cam2/data/DOC_%05llu.png",
                static_cast<unsigned long long>(index));
  return buffer;
}

// A distinct flat colour (BGR) per image, for the point colour test.
inline cv::Vec3b ImageColor(uint64_t index) {
  return cv::Vec3b(static_cast<uint8_t>(10 * index + 5), 100,
                   static_cast<uint8_t>(200 - 10 * index));
}

inline SensorConfig Cam2Sensor() {
  SensorConfig sensor;
  sensor.width = kWidth;
  sensor.height = kHeight;
  sensor.intrinsics = {500, 505, 319.5, 239.5};
  sensor.distortion_model = "radial-tangential";
  sensor.distortion_coefficients = {-0.15, 0.02, 0.001, -0.001};
  sensor.body_from_sensor = Rigid3d(
      Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(0.1, -0.3, 0.05));
  sensor.time_offset_prior_s = 0.02;
  return sensor;
}

// Looking straight down from `center`, image x along world x.
inline Rigid3d DownwardPose(const Eigen::Vector3d& center, double yaw) {
  const Eigen::Matrix3d down = Eigen::Vector3d(1, -1, -1).asDiagonal();
  const Eigen::Quaterniond rotation(
      down *
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix());
  return Rigid3d(rotation, -(rotation * center));
}

inline std::vector<Eigen::Vector3d> GroundPoints(double x0, double x1, int n,
                                                 std::mt19937_64* rng) {
  std::uniform_real_distribution<double> ux(x0, x1), uy(-0.9, 0.9),
      uz(-0.02, 0.02);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) {
    const double x = ux(*rng), y = uy(*rng);
    points.emplace_back(x, y,
                        0.05 * std::sin(3 * x) * std::cos(2 * y) + uz(*rng));
  }
  return points;
}

inline OrbDescriptor RandomDescriptor(std::mt19937_64* rng) {
  return {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
}

// Features of one view: the visible ground points (raw = distorted pixel,
// undistorted = pinhole) plus noise corners, shuffled. `visible` gets the
// ground point of each feature (-1 for noise).
inline std::shared_ptr<FrameFeatures> ViewFeatures(
    const Camera& camera, const SlamCamera& slam, const Rigid3d& pose,
    const std::vector<Eigen::Vector3d>& ground, std::mt19937_64* rng,
    std::vector<int>* visible) {
  std::vector<int> order;
  for (size_t j = 0; j < ground.size(); ++j) {
    const Eigen::Vector3d p = pose * ground[j];
    const Eigen::Vector2d uv = slam.Project(p);
    if (p.z() > 0 && uv.x() > 10 && uv.x() < kWidth - 10 && uv.y() > 10 &&
        uv.y() < kHeight - 10) {
      order.push_back(static_cast<int>(j));
    }
  }
  for (int k = 0; k < kNumNoiseFeatures; ++k) order.push_back(-1);
  std::shuffle(order.begin(), order.end(), *rng);
  auto features = std::make_shared<FrameFeatures>();
  std::uniform_real_distribution<float> ux(12, kWidth - 12),
      uy(12, kHeight - 12), angle(0, 360);
  std::uniform_int_distribution<int> octave(0, 2);
  for (int j : order) {
    OrbKeypoint kp;
    kp.octave = octave(*rng);
    kp.size = 31.f * std::pow(1.2f, static_cast<float>(kp.octave));
    kp.angle_deg = angle(*rng);
    Eigen::Vector2f undistorted;
    if (j >= 0) {
      const Eigen::Vector3d p = pose * ground[j];
      kp.pt = camera.ImgFromCam(p).cast<float>();
      undistorted = slam.Project(p).cast<float>();
    } else {
      kp.pt = Eigen::Vector2f(ux(*rng), uy(*rng));
      undistorted = kp.pt;  // Never used in geometry.
    }
    features->keypoints.push_back(kp);
    features->points.push_back(undistorted);
    features->u_right.push_back(-1.f);
    features->depth.push_back(-1.f);
    features->descriptors.push_back(RandomDescriptor(rng));
  }
  *visible = order;
  return features;
}

// One fragment: keyframes along x at 1.5 m above its own ground points.
inline void AddFragment(int fragment_id, uint64_t first_index, int num_images,
                        double x_start, Scene* scene, std::mt19937_64* rng) {
  DocumentationRun& run = scene->run;
  const int64_t start_ns = 1000000000 + 100000000 * int64_t(first_index);
  const int submap = run.map->CreateSubMap(0, first_index, start_ns);
  const std::vector<Eigen::Vector3d> ground = GroundPoints(
      x_start - 1.2, x_start + 0.25 * (num_images - 1) + 1.2, 600, rng);
  std::vector<std::shared_ptr<Landmark>> landmarks(ground.size());
  for (int k = 0; k < num_images; ++k) {
    const uint64_t index = first_index + k;
    SlamFrame frame;
    frame.index = index;
    frame.timestamp_ns = 1000000000 + 100000000 * int64_t(index);
    frame.camera = run.camera;
    frame.cam_from_world = DownwardPose(
        Eigen::Vector3d(x_start + 0.25 * k, 0.05 * k, 1.5), 0.03 * k);
    frame.has_pose = true;
    std::vector<int> visible;
    frame.features = ViewFeatures(scene->camera, *run.camera,
                                  frame.cam_from_world, ground, rng, &visible);
    const auto keyframe = run.map->AddKeyframe(frame, submap);
    for (size_t i = 0; i < visible.size(); ++i) {
      if (visible[i] < 0) continue;
      auto& landmark = landmarks[visible[i]];
      if (landmark == nullptr) {
        landmark = run.map->AddLandmark(ground[visible[i]], keyframe.get());
      }
      Map::Associate(landmark, keyframe.get(), static_cast<uint32_t>(i));
    }
    DocImageRecord record;
    record.index = index;
    record.timestamp_ns = frame.timestamp_ns;
    record.name = ImageName(index);
    record.features = frame.features;
    record.num_features = static_cast<int>(frame.features->size());
    record.tracked = true;
    record.fragment_id = fragment_id;
    record.keyframe = keyframe;
    run.images.push_back(record);
    scene->fragment_of[index] = fragment_id;
  }
  FragmentRecord fragment;
  fragment.id = fragment_id;
  fragment.submap_id = submap;
  fragment.num_images = num_images;
  fragment.start_ns = start_ns;
  run.fragments.push_back(fragment);
}

inline DocImageRecord UntrackedRecord(uint64_t index, bool with_features,
                                      std::mt19937_64* rng) {
  DocImageRecord record;
  record.index = index;
  record.timestamp_ns = 1000000000 + 100000000 * int64_t(index);
  record.name = ImageName(index);
  if (with_features) {
    auto features = std::make_shared<FrameFeatures>();
    for (int i = 0; i < 40; ++i) {
      OrbKeypoint kp;
      kp.pt = Eigen::Vector2f(15.f + 14.f * i, 20.f + 10.f * i);
      features->keypoints.push_back(kp);
      features->points.push_back(kp.pt);
      features->u_right.push_back(-1.f);
      features->depth.push_back(-1.f);
      features->descriptors.push_back(RandomDescriptor(rng));
    }
    record.features = features;
    record.num_features = 40;
    record.untracked_reason = "lost";
  } else {
    record.untracked_reason = "unreadable";
  }
  return record;
}

// Images 0-5: fragment 0; 6: untracked; 7: unreadable; 8-11: fragment 1;
// 12: fragment 2 (one image). With `image_files`, writes a flat-coloured
// PNG per readable image under `root`.
inline Scene MakeScene(const std::string& root, bool image_files) {
  std::mt19937_64 rng(7);
  Scene scene;
  scene.dataset.root = root;
  CameraStream cam2;
  cam2.name = "cam2";
  cam2.sensor = Cam2Sensor();
  scene.camera = cam2.sensor.ToColmapCamera(1);
  scene.fragment_of.assign(13, -1);
  scene.run.map = std::make_unique<Map>();
  scene.run.camera = MakeDocumentationCamera(scene.camera, DocFeatureOptions());
  scene.run.report = Json::Object();
  // An overridden prior (--Documentation.time_offset_s), not sensor.yaml's.
  scene.run.time_offset_ns = 30000000;
  AddFragment(0, 0, 6, 0.0, &scene, &rng);
  scene.run.images.push_back(UntrackedRecord(kUntrackedIndex, true, &rng));
  scene.run.images.push_back(UntrackedRecord(kUnreadableIndex, false, &rng));
  AddFragment(1, 8, 4, 5.0, &scene, &rng);
  AddFragment(2, 12, 1, 9.0, &scene, &rng);
  for (const DocImageRecord& record : scene.run.images) {
    cam2.images.push_back(
        {record.timestamp_ns,
         record.name.substr(std::string("cam2/data/").size())});
  }
  scene.dataset.cam2 = cam2;
  if (image_files) {
    CreateDirs(JoinPaths(root, "cam2/data"));
    for (const DocImageRecord& record : scene.run.images) {
      if (record.index == kUnreadableIndex) continue;
      const cv::Mat image(kHeight, kWidth, CV_8UC3, ImageColor(record.index));
      cv::imwrite(JoinPaths(root, record.name), image);
    }
  }
  return scene;
}

// What the localization mapper would have left: its cameras and sensors,
// three cam0 keyframes with keypoints, a verified cam0 pair, tracks and a
// trajectory; and a documentation image row from an interrupted earlier
// run (so its id is below those of the images before it).
inline void WriteLocalizationRows(Database* database) {
  Camera left =
      Camera::CreateFromModelId(1, CameraModelId::kPinhole, 450, 752, 480);
  left.camera_id = database->WriteCamera(left);
  DatabaseSensor cam0;
  cam0.sensor_id = 0;
  cam0.name = "cam0";
  cam0.role = kRoleLocalizationLeft;
  cam0.camera_id = left.camera_id;
  database->WriteSensor(cam0);
  std::vector<DatabaseImageTime> times;
  std::vector<DatabaseTrackElement> tracks;
  std::vector<image_t> ids;
  for (int i = 0; i < 3; ++i) {
    DatabaseImage image;
    image.name = "cam0/data/" + std::to_string(i) + ".png";
    image.camera_id = left.camera_id;
    ids.push_back(database->WriteImage(image));
    FeatureKeypointsBlob keypoints(50, 4);
    keypoints.setConstant(static_cast<float>(i + 1));
    database->WriteKeypoints(ids.back(), keypoints);
    times.push_back({ids.back(), 0, 1000 * i});
    for (uint32_t k = 0; k < 10; ++k) tracks.push_back({k, ids.back(), k});
  }
  database->WriteImageTimes(times);
  database->WriteLandmarkTracks(tracks);
  FeatureMatchesBlob matches(20, 2);
  for (int k = 0; k < 20; ++k) matches.row(k) << k, k;
  database->WriteMatches(ids[0], ids[1], matches);
  TwoViewGeometry geometry;
  geometry.config = TwoViewGeometry::kCalibrated;
  geometry.matches = matches;
  geometry.qvec = Eigen::Vector4d(1, 0, 0, 0);
  geometry.tvec = Eigen::Vector3d(1, 0, 0);
  database->WriteTwoViewGeometry(ids[0], ids[1], geometry);
  database->WriteTrajectory("localization", {DatabaseTrajectoryPose()});
  DatabaseImage earlier;
  earlier.name = ImageName(3);
  earlier.camera_id = left.camera_id;  // Corrected by the writer.
  database->WriteImage(earlier);
}

}  // namespace doc_output_test
}  // namespace dcslam
