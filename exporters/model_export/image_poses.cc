#include "exporters/model_export/image_poses.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/math.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timestamp.h"

namespace dcslam {
namespace {

bool IsDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](char c) { return c >= '0' && c <= '9'; });
}

std::string CameraCounts(const std::map<camera_t, size_t>& counts) {
  std::ostringstream ss;
  for (const auto& [id, n] : counts) {
    ss << (ss.tellp() > 0 ? ", " : "") << "camera " << id << ": " << n;
  }
  return ss.str();
}

std::vector<image_t> ImagesOfCamera(const Reconstruction& rec, camera_t id) {
  std::vector<image_t> out;
  for (const auto& [image_id, image] : rec.images) {
    if (image.camera_id == id) out.push_back(image_id);
  }
  return out;
}

// The camera with the most images; throws if two cameras tie for it.
camera_t LargestCamera(const std::map<camera_t, size_t>& counts,
                       const std::string& model_path) {
  camera_t best = kInvalidCameraId;
  size_t best_n = 0;
  bool tie = false;
  for (const auto& [id, n] : counts) {
    if (n > best_n) {
      best = id, best_n = n, tie = false;
    } else if (n == best_n) {
      tie = true;
    }
  }
  DCSLAM_CHECK(!tie, model_path << ": cameras tie for the most images ("
                                << CameraCounts(counts)
                                << "); choose one with --camera ID or an "
                                   "image name prefix such as cam2/");
  return best;
}

}  // namespace

std::vector<image_t> SelectImages(const Reconstruction& rec,
                                  const std::string& selector,
                                  bool all_if_empty,
                                  const std::string& model_path,
                                  std::string* description) {
  DCSLAM_CHECK(!rec.images.empty(),
               model_path << ": the model has no registered images");
  std::map<camera_t, size_t> counts;
  for (const auto& [id, image] : rec.images) ++counts[image.camera_id];
  std::vector<image_t> out;
  std::string what;
  if (selector.empty() && all_if_empty) {
    for (const auto& [id, image] : rec.images) out.push_back(id);
    what = "every image";
  } else if (selector.empty() || IsDigits(selector)) {
    camera_t id = kInvalidCameraId;
    if (selector.empty()) {
      id = LargestCamera(counts, model_path);
    } else {
      int64_t value = 0;
      DCSLAM_CHECK(ParseInt64(selector, &value) && value <= 0xffffffffLL &&
                       counts.count(static_cast<camera_t>(value)) > 0,
                   model_path << ": no images of camera " << selector << " ("
                              << CameraCounts(counts) << ")");
      id = static_cast<camera_t>(value);
    }
    out = ImagesOfCamera(rec, id);
    what = "camera " + std::to_string(id);
  } else {
    for (const auto& [id, image] : rec.images) {
      if (StartsWith(image.name, selector)) out.push_back(id);
    }
    DCSLAM_CHECK(!out.empty(), model_path << ": no image name starts with '"
                                          << selector << "'");
    what = "names starting with '" + selector + "'";
  }
  if (description != nullptr) {
    *description = what + " (" + std::to_string(out.size()) + " images)";
  }
  return out;
}

std::optional<int64_t> TimestampFromImageName(const std::string& name) {
  const size_t slash = name.find_last_of("/\\");
  std::string stem = slash == std::string::npos ? name : name.substr(slash + 1);
  // Only the last extension: "1700000000.25.png" is decimal seconds.
  const size_t dot = stem.rfind('.');
  if (dot != std::string::npos && dot > 0) stem.resize(dot);
  return TimestampFromFileStem(stem);
}

std::string TimeSourceName(TimeSource source) {
  switch (source) {
    case TimeSource::kDatabase:
      return "database";
    case TimeSource::kFileName:
      return "file_name";
    case TimeSource::kNone:
      break;
  }
  return "none";
}

ImageTimes ResolveImageTimes(const Reconstruction& rec,
                             const std::vector<image_t>& images,
                             const std::string& database_path) {
  ImageTimes times;
  if (!database_path.empty()) {
    const Database db(database_path, OpenMode::kReadOnly);
    for (const image_t id : images) {
      const std::string& name = rec.images.at(id).name;
      DCSLAM_CHECK(db.ExistsImageWithName(name),
                   database_path << ": no image named '" << name << "'");
      const image_t db_id = db.ReadImageWithName(name).image_id;
      const std::optional<DatabaseImageTime> t = db.ReadImageTime(db_id);
      DCSLAM_CHECK(t.has_value(),
                   database_path << ": no dcslam_image_times row for '" << name
                                 << "' (image_id " << db_id << ")");
      times.timestamp_ns[id] = t->timestamp_ns;
    }
    times.source = TimeSource::kDatabase;
    return times;
  }
  std::vector<int64_t> sorted;
  for (const image_t id : images) {
    const std::optional<int64_t> t =
        TimestampFromImageName(rec.images.at(id).name);
    if (!t) return ImageTimes();  // kNone: one name without a time.
    times.timestamp_ns[id] = *t;
    sorted.push_back(*t);
  }
  // Frame counters ("0001.png", "0002.png") are numbers too. Read as
  // nanoseconds they would give a camera running at 1 GHz; a median frame
  // interval under 1 us means the names are not times.
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> intervals;
  for (size_t k = 1; k < sorted.size(); ++k) {
    intervals.push_back(static_cast<double>(sorted[k] - sorted[k - 1]));
  }
  if (!intervals.empty() &&
      Median(std::move(intervals)) < kMinNameFrameIntervalNs) {
    return ImageTimes();
  }
  times.source = TimeSource::kFileName;
  return times;
}

std::vector<TimedPose> ImageTrajectory(const Reconstruction& rec,
                                       const std::vector<image_t>& images,
                                       const ImageTimes& times,
                                       const std::string& model_path) {
  if (times.source == TimeSource::kNone && !images.empty()) {
    DCSLAM_THROW(model_path
                 << ": no image times: image names such as '"
                 << rec.images.at(images.front()).name
                 << "' are not <timestamp_ns>.<ext> (or are frame "
                    "counters, less than 1 us apart as nanoseconds); pass "
                    "--database_path WORKSPACE/database.db for the "
                    "dcslam_image_times");
  }
  std::vector<std::pair<int64_t, image_t>> order;
  for (const image_t id : images) {
    order.emplace_back(times.timestamp_ns.at(id), id);
  }
  std::sort(order.begin(), order.end());
  std::vector<TimedPose> poses;
  for (size_t k = 0; k < order.size(); ++k) {
    DCSLAM_CHECK(k == 0 || order[k].first != order[k - 1].first,
                 model_path << ": images '"
                            << rec.images.at(order[k - 1].second).name
                            << "' and '" << rec.images.at(order[k].second).name
                            << "' share timestamp " << order[k].first
                            << " ns; choose one camera with --camera");
    TimedPose pose;
    pose.timestamp_ns = order[k].first;
    pose.world_from_cam =
        rec.images.at(order[k].second).cam_from_world.Inverse();
    poses.push_back(pose);
  }
  return poses;
}

std::string TrajectoryCsvString(const std::vector<TimedPose>& poses) {
  std::string out = "timestamp_ns,tx,ty,tz,qw,qx,qy,qz\n";
  for (const TimedPose& p : poses) {
    const Eigen::Vector3d& t = p.world_from_cam.translation;
    const Eigen::Quaterniond& q = p.world_from_cam.rotation;
    out += std::to_string(p.timestamp_ns);
    for (const double v : {t.x(), t.y(), t.z(), q.w(), q.x(), q.y(), q.z()}) {
      out += "," + FormatDouble(v);
    }
    out += "\n";
  }
  return out;
}

namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

// COLMAP's camera (x right, y down, z forward) to the photo frame (x right,
// y up, z backward): a half turn about x, its own inverse.
Eigen::Matrix3d PhotoFromCam() {
  return Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
}

}  // namespace

OmegaPhiKappa OmegaPhiKappaFromWorldFromCam(const Eigen::Matrix3d& rotation) {
  const Eigen::Matrix3d r = rotation * PhotoFromCam();  // world_from_photo
  OmegaPhiKappa a;
  // Rx*Ry*Rz has r(0,2) = sin(phi), r(1,2) = -sin(omega) cos(phi),
  // r(2,2) = cos(omega) cos(phi), r(0,1) = -cos(phi) sin(kappa),
  // r(0,0) = cos(phi) cos(kappa).
  const double s = std::clamp(r(0, 2), -1.0, 1.0);
  a.phi_deg = std::asin(s) * kDegPerRad;
  if (std::abs(s) < 1.0 - 1e-12) {
    a.omega_deg = std::atan2(-r(1, 2), r(2, 2)) * kDegPerRad;
    a.kappa_deg = std::atan2(-r(0, 1), r(0, 0)) * kDegPerRad;
  } else {
    // Gimbal lock (optical axis horizontal along x): only omega + kappa is
    // defined; put it all in kappa.
    a.omega_deg = 0.0;
    a.kappa_deg = std::atan2(r(1, 0), r(1, 1)) * kDegPerRad;
  }
  return a;
}

Eigen::Matrix3d WorldFromCamFromOmegaPhiKappa(const OmegaPhiKappa& angles) {
  const double w = angles.omega_deg / kDegPerRad;
  const double p = angles.phi_deg / kDegPerRad;
  const double k = angles.kappa_deg / kDegPerRad;
  const Eigen::Matrix3d world_from_photo =
      (Eigen::AngleAxisd(w, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(k, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  return world_from_photo * PhotoFromCam();
}

std::string PoseTableString(const Reconstruction& rec,
                            const std::vector<image_t>& images,
                            const ImageTimes& times) {
  const bool timed = times.source != TimeSource::kNone;
  std::vector<image_t> order = images;
  std::sort(order.begin(), order.end(), [&](image_t a, image_t b) {
    const std::string& na = rec.images.at(a).name;
    const std::string& nb = rec.images.at(b).name;
    if (!timed) return na < nb;
    const int64_t ta = times.timestamp_ns.at(a), tb = times.timestamp_ns.at(b);
    return ta != tb ? ta < tb : na < nb;
  });
  std::string out =
      "name,timestamp_ns,time_utc,x,y,z,qw,qx,qy,qz,omega_deg,phi_deg,"
      "kappa_deg,num_points3D\n";
  for (const image_t id : order) {
    const Image& image = rec.images.at(id);
    const Rigid3d world_from_cam = image.cam_from_world.Inverse();
    const Eigen::Vector3d& c = world_from_cam.translation;
    const Eigen::Quaterniond& q = world_from_cam.rotation;
    const OmegaPhiKappa a = OmegaPhiKappaFromWorldFromCam(q.toRotationMatrix());
    // Names with commas or quotes are quoted, as RFC 4180 says.
    std::string name = image.name;
    if (name.find_first_of(",\"") != std::string::npos) {
      std::string quoted = "\"";
      for (const char ch : name)
        quoted += ch == '"' ? "\"\"" : std::string(1, ch);
      name = quoted + "\"";
    }
    out += name + ",";
    if (timed) {
      const int64_t t = times.timestamp_ns.at(id);
      out += std::to_string(t) + "," + FormatIso8601Ns(t);
    } else {
      out += ",";
    }
    // Fixed decimals GIS tools read as they are: micrometres, 1e-12 for
    // the quaternion, 1e-9 degrees.
    char values[256];
    std::snprintf(
        values, sizeof(values),
        ",%.6f,%.6f,%.6f,%.12f,%.12f,%.12f,%.12f,%.9f,%.9f,%.9f,%zu\n", c.x(),
        c.y(), c.z(), q.w(), q.x(), q.y(), q.z(), a.omega_deg, a.phi_deg,
        a.kappa_deg, image.NumPoints3D());
    out += values;
  }
  return out;
}

}  // namespace dcslam
