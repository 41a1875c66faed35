#include "slam_frontend/documentation/documentation_output.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <utility>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "slam_frontend/localization/slam_database_rows.h"
#include "slam_frontend/solvers/two_view.h"
#include "slam_frontend/solvers/two_view_rows.h"

namespace dcslam {
namespace {

using Records = std::vector<const DocImageRecord*>;
using FeaturePairs = std::vector<std::pair<point2D_t, point2D_t>>;

const Eigen::Matrix<uint8_t, 3, 1> kGrey =
    Eigen::Matrix<uint8_t, 3, 1>::Constant(160);

// The features of an image: its record's, else its keyframe's.
const FrameFeatures* ImageFeatures(const DocImageRecord& record) {
  if (record.features != nullptr) return record.features.get();
  if (record.keyframe != nullptr) return &record.keyframe->features();
  return nullptr;
}

// Calls fn(feature, landmark) for the keyframe's non-bad landmarks whose
// association holds both ways, so each (image, feature) and each
// (image, landmark) appears at most once.
template <typename Fn>
void ForEachObservation(const Keyframe& keyframe, Fn&& fn) {
  for (size_t i = 0; i < keyframe.size(); ++i) {
    const std::shared_ptr<Landmark>& landmark = keyframe.landmark(i);
    if (landmark == nullptr || landmark->bad) continue;
    if (landmark->FeatureIn(&keyframe) != static_cast<int>(i)) continue;
    fn(static_cast<point2D_t>(i), *landmark);
  }
}

void CheckRecords(const DocumentationRun& run) {
  std::set<uint64_t> indices;
  std::set<std::string> names;
  for (const DocImageRecord& record : run.images) {
    DCSLAM_CHECK(indices.insert(record.index).second,
                 "documentation image index " << record.index << " repeats");
    DCSLAM_CHECK(!record.name.empty() && names.insert(record.name).second,
                 "documentation image " << record.index
                                        << ": empty or repeated name '"
                                        << record.name << "'");
    const FrameFeatures* features = ImageFeatures(record);
    DCSLAM_CHECK(features == nullptr ||
                     features->descriptors.size() == features->keypoints.size(),
                 record.name << ": " << features->keypoints.size()
                             << " keypoints but "
                             << features->descriptors.size() << " descriptors");
    if (!record.tracked) continue;
    DCSLAM_CHECK(record.keyframe != nullptr && record.fragment_id >= 0,
                 record.name << ": tracked without a keyframe or fragment");
    DCSLAM_CHECK(record.keyframe->size() == features->size(),
                 record.name << ": the keyframe has " << record.keyframe->size()
                             << " features, the record " << features->size());
  }
}

// Tracked images per fragment, in run order.
std::map<int, Records> TrackedByFragment(const DocumentationRun& run) {
  std::map<int, Records> fragments;
  for (const DocImageRecord& record : run.images) {
    if (record.tracked) fragments[record.fragment_id].push_back(&record);
  }
  return fragments;
}

struct ImagePair {
  size_t first = 0, second = 0;  // Positions in the fragment's Records.
  FeaturePairs matches;          // (feature in first, feature in second).
};

// The pairs of a fragment's images sharing >= min_landmarks landmarks; the
// matches are the feature pairs observing the same landmark.
std::vector<ImagePair> SharedLandmarkPairs(const Records& images,
                                           int min_landmarks) {
  std::map<uint64_t, std::vector<std::pair<size_t, point2D_t>>> observers;
  for (size_t k = 0; k < images.size(); ++k) {
    ForEachObservation(*images[k]->keyframe,
                       [&](point2D_t feature, const Landmark& landmark) {
                         observers[landmark.id()].push_back({k, feature});
                       });
  }
  std::map<std::pair<size_t, size_t>, FeaturePairs> shared;
  for (const auto& [id, views] : observers) {
    for (size_t a = 0; a < views.size(); ++a) {
      for (size_t b = a + 1; b < views.size(); ++b) {
        shared[{views[a].first, views[b].first}].push_back(
            {views[a].second, views[b].second});
      }
    }
  }
  std::vector<ImagePair> pairs;
  for (auto& [key, matches] : shared) {
    if (static_cast<int>(matches.size()) < min_landmarks) continue;
    std::sort(matches.begin(), matches.end());
    pairs.push_back({key.first, key.second, std::move(matches)});
  }
  return pairs;
}

TwoViewCamera PinholeOf(const Keyframe& keyframe) {
  const StereoCamera& pinhole = keyframe.camera().pinhole;
  return {pinhole.fx, pinhole.fy, pinhole.cx, pinhole.cy};
}

// COLMAP's row for the pair from the two SLAM poses: CALIBRATED with the
// inlier matches, or DEGENERATE without matches when too few agree (or the
// centres coincide), as COLMAP's verification would store it.
TwoViewGeometry PairGeometry(const Keyframe& keyframe1,
                             const Keyframe& keyframe2,
                             const FeaturePairs& matches,
                             const DocumentationOutputOptions& options) {
  const Rigid3d pose1 = keyframe1.CurrentCamFromWorld();
  const Rigid3d pose2 = keyframe2.CurrentCamFromWorld();
  if (!((pose2 * pose1.Inverse()).translation.norm() > 1e-9)) {
    return DegenerateGeometryRow();
  }
  std::vector<Eigen::Vector2d> points1, points2;
  for (const auto& [f1, f2] : matches) {
    points1.push_back(keyframe1.features().points[f1].cast<double>());
    points2.push_back(keyframe2.features().points[f2].cast<double>());
  }
  const RelativeGeometry relative =
      GeometryFromPoses(PinholeOf(keyframe1), PinholeOf(keyframe2), pose1,
                        pose2, points1, points2, options.max_epipolar_error_px);
  return CalibratedGeometryRow(relative, matches, options.min_pair_inliers);
}

// ---------------------------------------------------------------------------
// Database steps.

camera_t WriteCameraAndSensor(Database* database, const SensorConfig& sensor,
                              int64_t time_offset_ns) {
  const camera_t camera_id =
      FindOrWriteCamera(database, sensor.ToColmapCamera(1));
  DatabaseSensor row =
      SensorRow(kDocumentationSensorId, "cam2", kRoleDocumentation, camera_id,
                sensor.body_from_sensor);
  row.time_offset_ns = time_offset_ns;
  database->WriteSensor(row);
  return camera_id;
}

std::set<image_t> ImagesOfSensor(const Database& database, sensor_t sensor) {
  std::set<image_t> ids;
  for (const DatabaseImageTime& time : database.ReadAllImageTimes()) {
    if (time.sensor_id == sensor) ids.insert(time.image_id);
  }
  return ids;
}

struct WrittenImages {
  std::map<uint64_t, image_t> ids;  // Image index -> database id.
  int64_t num_with_features = 0;
  int64_t num_keypoints = 0;
};

// Image rows (an existing row of the same name is reused and keeps its
// priors), features replacing any earlier ones, and image times.
WrittenImages WriteImages(Database* database, const DocumentationRun& run,
                          camera_t camera_id) {
  WrittenImages written;
  std::vector<DatabaseImageTime> times;
  for (const DocImageRecord& record : run.images) {
    image_t image_id;
    if (database->ExistsImageWithName(record.name)) {
      DatabaseImage row = database->ReadImageWithName(record.name);
      row.camera_id = camera_id;
      database->UpdateImage(row);
      image_id = row.image_id;
    } else {
      DatabaseImage row;
      row.name = record.name;
      row.camera_id = camera_id;
      image_id = database->WriteImage(row);
    }
    database->DeleteKeypoints(image_id);
    database->DeleteDescriptors(image_id);
    if (const FrameFeatures* features = ImageFeatures(record)) {
      database->WriteKeypoints(image_id, KeypointsBlob(*features));
      database->WriteDescriptors(image_id, DescriptorsBlob(*features));
      ++written.num_with_features;
      written.num_keypoints += static_cast<int64_t>(features->size());
    }
    written.ids[record.index] = image_id;
    times.push_back({image_id, kDocumentationSensorId, record.timestamp_ns});
  }
  database->WriteImageTimes(times);
  return written;
}

// Removes matches and geometries between two documentation images (this
// command's rows from an earlier run); pairs with other images stay.
void DeletePairsAmong(Database* database, const std::set<image_t>& ids) {
  std::set<image_pair_t> pair_ids;
  for (const auto& [pair_id, matches] : database->ReadAllMatches()) {
    pair_ids.insert(pair_id);
  }
  for (const auto& [pair_id, geometry] : database->ReadAllTwoViewGeometries()) {
    pair_ids.insert(pair_id);
  }
  for (image_pair_t pair_id : pair_ids) {
    image_t id1, id2;
    PairIdToImagePair(pair_id, &id1, &id2);
    if (ids.count(id1) == 0 || ids.count(id2) == 0) continue;
    database->DeleteMatches(id1, id2);
    database->DeleteTwoViewGeometry(id1, id2);
  }
}

// Replaces every track element on a documentation image with `tracks`.
void ReplaceLandmarkTracks(Database* database, const std::set<image_t>& ids,
                           const std::vector<DatabaseTrackElement>& tracks) {
  std::vector<DatabaseTrackElement> kept;
  for (const DatabaseTrackElement& element :
       database->ReadAllLandmarkTracks()) {
    if (ids.count(element.image_id) == 0) kept.push_back(element);
  }
  database->ClearLandmarkTracks();
  database->WriteLandmarkTracks(kept);
  database->WriteLandmarkTracks(tracks);
}

// Fragment rows of the tracked images; an earlier run's row of an image
// not tracked now becomes kNoFragment. Returns the number of those.
int64_t WriteFragmentRows(Database* database, const DocumentationRun& run,
                          const std::map<uint64_t, image_t>& image_ids,
                          const std::set<image_t>& documentation_ids) {
  std::vector<DatabaseFragment> rows;
  std::set<image_t> tracked;
  for (const DocImageRecord& record : run.images) {
    if (!record.tracked) continue;
    const image_t id = image_ids.at(record.index);
    rows.push_back({id, record.fragment_id, true});
    tracked.insert(id);
  }
  int64_t num_stale = 0;
  for (const DatabaseFragment& old : database->ReadAllFragments()) {
    if (documentation_ids.count(old.image_id) == 0 ||
        tracked.count(old.image_id) > 0 || old.fragment_id == kNoFragment) {
      continue;
    }
    rows.push_back({old.image_id, kNoFragment, false});
    ++num_stale;
  }
  database->WriteFragments(rows);
  return num_stale;
}

std::vector<DatabaseTrackElement> LandmarkTracks(
    const DocumentationRun& run, const std::map<uint64_t, image_t>& image_ids) {
  std::vector<DatabaseTrackElement> tracks;
  for (const DocImageRecord& record : run.images) {
    if (!record.tracked) continue;
    const image_t id = image_ids.at(record.index);
    ForEachObservation(
        *record.keyframe, [&](point2D_t feature, const Landmark& landmark) {
          tracks.push_back(
              {landmark.id() + kDocumentationLandmarkIdOffset, id, feature});
        });
  }
  return tracks;
}

struct PairCounts {
  int64_t matched = 0;
  int64_t verified = 0;
};

PairCounts WriteFragmentPairs(Database* database, const Records& images,
                              const std::map<uint64_t, image_t>& image_ids,
                              const DocumentationOutputOptions& options) {
  PairCounts counts;
  for (const ImagePair& pair :
       SharedLandmarkPairs(images, options.min_pair_landmarks)) {
    const DocImageRecord& first = *images[pair.first];
    const DocImageRecord& second = *images[pair.second];
    const image_t id1 = image_ids.at(first.index);
    const image_t id2 = image_ids.at(second.index);
    FeatureMatchesBlob matches(pair.matches.size(), 2);
    for (size_t i = 0; i < pair.matches.size(); ++i) {
      matches(i, 0) = pair.matches[i].first;
      matches(i, 1) = pair.matches[i].second;
    }
    // The database stores both with the smaller id first (swapping the
    // columns and inverting the geometry when id1 > id2).
    database->WriteMatches(id1, id2, matches);
    const TwoViewGeometry geometry =
        PairGeometry(*first.keyframe, *second.keyframe, pair.matches, options);
    database->WriteTwoViewGeometry(id1, id2, geometry);
    ++counts.matched;
    if (geometry.config == TwoViewGeometry::kCalibrated) ++counts.verified;
  }
  return counts;
}

// Cheap colour decoding: JPEG decodes directly at 1/2, 1/4 or 1/8 size.
int ColorReduction(const Camera& camera) {
  const size_t long_side = std::max(camera.width, camera.height);
  int factor = 1;
  while (factor < 8 && long_side / factor > 2000) factor *= 2;
  return factor;
}

int ReducedReadFlag(int factor) {
  switch (factor) {
    case 2:
      return cv::IMREAD_REDUCED_COLOR_2;
    case 4:
      return cv::IMREAD_REDUCED_COLOR_4;
    case 8:
      return cv::IMREAD_REDUCED_COLOR_8;
    default:
      return cv::IMREAD_COLOR;
  }
}

}  // namespace

void DocumentationOutputOptions::Check() const {
  DCSLAM_CHECK(min_pair_landmarks >= 1,
               "min_pair_landmarks must be >= 1, got " << min_pair_landmarks);
  DCSLAM_CHECK(
      std::isfinite(max_epipolar_error_px) && max_epipolar_error_px > 0,
      "max_epipolar_error_px must be > 0, got " << max_epipolar_error_px);
  DCSLAM_CHECK(min_pair_inliers >= 1,
               "min_pair_inliers must be >= 1, got " << min_pair_inliers);
}

std::vector<std::string> DocumentationOutputs() {
  return {"fragments", "reports/documentation_mapper.json"};
}

Reconstruction FragmentModel(const DocumentationRun& run, int fragment_id,
                             const Camera& camera,
                             const std::map<uint64_t, image_t>& image_ids) {
  Reconstruction model;
  model.cameras[camera.camera_id] = camera;
  // Landmark id -> (position, track); by id so point ids are deterministic.
  std::map<uint64_t, std::pair<Eigen::Vector3d, std::vector<TrackElement>>>
      tracks;
  for (const DocImageRecord& record : run.images) {
    if (!record.tracked || record.fragment_id != fragment_id) continue;
    DCSLAM_CHECK(record.keyframe != nullptr,
                 record.name << ": tracked without a keyframe");
    const auto id = image_ids.find(record.index);
    DCSLAM_CHECK(id != image_ids.end(),
                 record.name << ": no database image id");
    Image image;
    image.image_id = id->second;
    image.name = record.name;
    image.camera_id = camera.camera_id;
    image.cam_from_world = record.keyframe->CurrentCamFromWorld();
    const FrameFeatures& features = *ImageFeatures(record);
    image.points2D.resize(features.size());
    for (size_t i = 0; i < features.size(); ++i) {
      image.points2D[i].xy = features.keypoints[i].pt.cast<double>();
    }
    ForEachObservation(*record.keyframe,
                       [&](point2D_t feature, const Landmark& landmark) {
                         auto& entry = tracks[landmark.id()];
                         entry.first = landmark.position;
                         entry.second.push_back({image.image_id, feature});
                       });
    model.images[image.image_id] = std::move(image);
  }
  DCSLAM_CHECK(!model.images.empty(),
               "fragment " << fragment_id << " has no tracked images");
  for (const auto& [landmark_id, entry] : tracks) {
    if (entry.second.size() < 2) continue;
    model.AddPoint3D(entry.first, entry.second, kGrey);
  }
  model.UpdateReprojectionErrors();
  return model;
}

std::vector<std::string> ColorPointsFromImages(const std::string& image_root,
                                               Reconstruction* model) {
  std::vector<std::string> unreadable;
  std::set<point3D_t> colored;
  for (const auto& [image_id, image] : model->images) {
    const Camera& camera = model->cameras.at(image.camera_id);
    const int factor = ColorReduction(camera);
    const cv::Mat bgr =
        cv::imread(JoinPaths(image_root, image.name), ReducedReadFlag(factor));
    if (bgr.empty() || bgr.type() != CV_8UC3) {
      unreadable.push_back(image.name);
      continue;
    }
    for (const Point2D& point : image.points2D) {
      if (!point.HasPoint3D() || !colored.insert(point.point3D_id).second) {
        continue;
      }
      // COLMAP pixel i spans [i, i + 1).
      const int x =
          std::clamp(static_cast<int>(point.xy.x() / factor), 0, bgr.cols - 1);
      const int y =
          std::clamp(static_cast<int>(point.xy.y() / factor), 0, bgr.rows - 1);
      const cv::Vec3b& c = bgr.at<cv::Vec3b>(y, x);
      model->points3D.at(point.point3D_id).color << c[2], c[1], c[0];
    }
  }
  return unreadable;
}

Json WriteDocumentationOutputs(const Workspace& workspace,
                               const Dataset& dataset,
                               const DocumentationRun& run,
                               const DocumentationOutputOptions& options) {
  options.Check();
  DCSLAM_CHECK(dataset.cam2.has_value(),
               dataset.root << ": no documentation camera (cam2)");
  std::unique_lock<std::mutex> lock;
  if (run.map != nullptr) lock = std::unique_lock<std::mutex>(run.map->mutex());
  CheckRecords(run);
  const std::map<int, Records> fragments = TrackedByFragment(run);

  Database database(workspace.DatabasePath());
  DatabaseTransaction transaction(&database);
  Camera camera = dataset.cam2->sensor.ToColmapCamera(1);
  camera.camera_id =
      WriteCameraAndSensor(&database, dataset.cam2->sensor, run.time_offset_ns);
  // Documentation images of earlier runs and of this one.
  std::set<image_t> documentation_ids =
      ImagesOfSensor(database, kDocumentationSensorId);
  const WrittenImages written = WriteImages(&database, run, camera.camera_id);
  for (const auto& [index, id] : written.ids) documentation_ids.insert(id);
  DeletePairsAmong(&database, documentation_ids);
  std::map<int, PairCounts> pair_counts;
  for (const auto& [fragment_id, images] : fragments) {
    pair_counts[fragment_id] =
        WriteFragmentPairs(&database, images, written.ids, options);
  }
  const int64_t num_stale =
      WriteFragmentRows(&database, run, written.ids, documentation_ids);
  const std::vector<DatabaseTrackElement> tracks =
      LandmarkTracks(run, written.ids);
  ReplaceLandmarkTracks(&database, documentation_ids, tracks);
  transaction.Commit();

  // fragments/ belongs to this command: an earlier run's models go.
  std::filesystem::remove_all(workspace.FragmentsDir());
  CreateDirs(workspace.FragmentsDir());
  Json models = Json::Array();
  int64_t num_pairs = 0, num_verified = 0, num_uncolored = 0;
  for (const auto& [fragment_id, images] : fragments) {
    const PairCounts& counts = pair_counts.at(fragment_id);
    num_pairs += counts.matched;
    num_verified += counts.verified;
    Json entry = Json::Object();
    entry["fragment_id"] = fragment_id;
    entry["num_images"] = static_cast<int64_t>(images.size());
    entry["num_pairs"] = counts.matched;
    entry["num_verified_pairs"] = counts.verified;
    if (images.size() >= 2) {
      Reconstruction model =
          FragmentModel(run, fragment_id, camera, written.ids);
      if (options.sample_colors) {
        num_uncolored += static_cast<int64_t>(
            ColorPointsFromImages(dataset.root, &model).size());
      }
      const std::string path = workspace.FragmentDir(fragment_id);
      CreateDirs(path);
      WriteModel(model, path);
      entry["path"] = path;
      entry["num_points3D"] = static_cast<int64_t>(model.points3D.size());
      entry["mean_reprojection_error_px"] =
          model.points3D.empty() ? 0.0 : model.UpdateReprojectionErrors();
    }
    models.push_back(entry);
  }

  Json report = run.report.is_null() ? Json::Object() : run.report;
  report["database_path"] = workspace.DatabasePath();
  report["fragments_dir"] = workspace.FragmentsDir();
  report["fragment_models"] = models;
  report["num_images_written"] = static_cast<int64_t>(written.ids.size());
  report["num_images_with_features"] = written.num_with_features;
  report["num_keypoints_written"] = written.num_keypoints;
  report["num_matched_pairs"] = num_pairs;
  report["num_verified_pairs"] = num_verified;
  report["num_landmark_track_elements"] = static_cast<int64_t>(tracks.size());
  report["landmark_id_offset"] = kDocumentationLandmarkIdOffset;
  report["num_stale_fragment_rows"] = num_stale;
  report["num_images_without_colors"] = num_uncolored;
  return report;
}

}  // namespace dcslam
