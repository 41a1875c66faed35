#include "colmap_ext/scene/reconstruction.h"

#include <cmath>

#include "colmap_ext/util/check.h"

namespace dcslam {

size_t Image::NumPoints3D() const {
  size_t n = 0;
  for (const Point2D& p : points2D) n += p.HasPoint3D() ? 1 : 0;
  return n;
}

point3D_t Reconstruction::AddPoint3D(
    const Eigen::Vector3d& xyz, const std::vector<TrackElement>& track,
    const Eigen::Matrix<uint8_t, 3, 1>& color) {
  const point3D_t id = points3D.empty() ? 1 : points3D.rbegin()->first + 1;
  for (const TrackElement& el : track) {
    auto it = images.find(el.image_id);
    DCSLAM_CHECK(it != images.end(),
                 "track of new point references unknown image " << el.image_id);
    DCSLAM_CHECK(el.point2D_idx < it->second.points2D.size(),
                 "track references point2D " << el.point2D_idx << " of image "
                                             << el.image_id << ", which has "
                                             << it->second.points2D.size());
    DCSLAM_CHECK(!it->second.points2D[el.point2D_idx].HasPoint3D(),
                 "point2D " << el.point2D_idx << " of image " << el.image_id
                            << " already observes a 3D point");
  }
  for (const TrackElement& el : track) {
    images[el.image_id].points2D[el.point2D_idx].point3D_id = id;
  }
  Point3D& point = points3D[id];
  point.xyz = xyz;
  point.color = color;
  point.track = track;
  return id;
}

void Reconstruction::DeletePoint3D(point3D_t point3D_id) {
  auto it = points3D.find(point3D_id);
  if (it == points3D.end()) return;
  for (const TrackElement& el : it->second.track) {
    auto img = images.find(el.image_id);
    if (img != images.end() && el.point2D_idx < img->second.points2D.size()) {
      img->second.points2D[el.point2D_idx].point3D_id = kInvalidPoint3DId;
    }
  }
  points3D.erase(it);
}

size_t Reconstruction::NumObservations() const {
  size_t n = 0;
  for (const auto& kv : points3D) n += kv.second.track.size();
  return n;
}

double Reconstruction::MeanTrackLength() const {
  return points3D.empty() ? 0.0
                          : static_cast<double>(NumObservations()) /
                                static_cast<double>(points3D.size());
}

double Reconstruction::MeanObservationsPerImage() const {
  return images.empty() ? 0.0
                        : static_cast<double>(NumObservations()) /
                              static_cast<double>(images.size());
}

const Point2D& Reconstruction::ObservedPoint(const TrackElement& el) const {
  const auto it = images.find(el.image_id);
  DCSLAM_CHECK(it != images.end(), "unknown image " << el.image_id);
  DCSLAM_CHECK(el.point2D_idx < it->second.points2D.size(),
               "image " << el.image_id << " has no point2D " << el.point2D_idx);
  return it->second.points2D[el.point2D_idx];
}

double Reconstruction::UpdateReprojectionErrors() {
  double sum = 0.0;
  size_t count = 0;
  for (auto& kv : points3D) {
    Point3D& point = kv.second;
    double point_sum = 0.0;
    for (const TrackElement& el : point.track) {
      const Image& image = images.at(el.image_id);
      const Camera& camera = cameras.at(image.camera_id);
      const Eigen::Vector3d in_cam = image.cam_from_world * point.xyz;
      const Eigen::Vector2d proj = camera.ImgFromCam(in_cam);
      point_sum += (proj - ObservedPoint(el).xy).norm();
    }
    point.error = point.track.empty() ? -1.0 : point_sum / point.track.size();
    sum += point_sum;
    count += point.track.size();
  }
  return count == 0 ? 0.0 : sum / count;
}

void Reconstruction::Transform(const Sim3d& new_from_old) {
  for (auto& kv : points3D) kv.second.xyz = new_from_old * kv.second.xyz;
  for (auto& kv : images) {
    kv.second.cam_from_world =
        TransformCamFromWorld(new_from_old, kv.second.cam_from_world);
  }
  for (auto& kv : frames) {
    kv.second.rig_from_world =
        TransformCamFromWorld(new_from_old, kv.second.rig_from_world);
  }
}

void Reconstruction::Validate() const {
  for (const auto& kv : images) {
    const Image& image = kv.second;
    DCSLAM_CHECK(kv.first == image.image_id, "image map key "
                                                 << kv.first << " != image id "
                                                 << image.image_id);
    DCSLAM_CHECK(cameras.count(image.camera_id),
                 "image " << image.image_id << " (" << image.name
                          << ") uses unknown camera " << image.camera_id);
    for (size_t i = 0; i < image.points2D.size(); ++i) {
      const point3D_t pid = image.points2D[i].point3D_id;
      if (pid == kInvalidPoint3DId) continue;
      const auto p = points3D.find(pid);
      DCSLAM_CHECK(p != points3D.end(),
                   "image " << image.image_id << " point2D " << i
                            << " references missing 3D point " << pid);
      bool listed = false;
      for (const TrackElement& el : p->second.track) {
        listed |= el.image_id == image.image_id && el.point2D_idx == i;
      }
      DCSLAM_CHECK(listed, "3D point " << pid << " track does not list image "
                                       << image.image_id << " point2D " << i);
    }
  }
  for (const auto& kv : points3D) {
    for (const TrackElement& el : kv.second.track) {
      const auto it = images.find(el.image_id);
      DCSLAM_CHECK(it != images.end(),
                   "3D point " << kv.first << " observed by missing image "
                               << el.image_id);
      DCSLAM_CHECK(
          el.point2D_idx < it->second.points2D.size() &&
              it->second.points2D[el.point2D_idx].point3D_id == kv.first,
          "3D point " << kv.first << " track element (image " << el.image_id
                      << ", point2D " << el.point2D_idx
                      << ") does not point back to it");
    }
  }
}

}  // namespace dcslam
