#include "colmap_ext/scene/reconstruction_io.h"

#include <fstream>
#include <functional>
#include <locale>
#include <sstream>

#include "colmap_ext/scene/reconstruction_io_text.h"
#include "colmap_ext/util/binary_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"

namespace dcslam {
namespace {

// ---------------------------------------------------------------- binary --

void ReadPoseWxyz(BinaryReader* r, Rigid3d* pose) {
  const double qw = r->Read<double>();
  const double qx = r->Read<double>();
  const double qy = r->Read<double>();
  const double qz = r->Read<double>();
  pose->rotation = Eigen::Quaterniond(qw, qx, qy, qz);
  DCSLAM_CHECK(std::abs(pose->rotation.norm() - 1.0) < 1e-3,
               r->path() << ": quaternion is not unit length (norm "
                         << pose->rotation.norm() << ")");
  pose->rotation.normalize();
  for (int k = 0; k < 3; ++k) pose->translation[k] = r->Read<double>();
}

void WritePoseWxyz(std::ostream* s, const Rigid3d& pose) {
  WriteBinary<double>(s, pose.rotation.w());
  WriteBinary<double>(s, pose.rotation.x());
  WriteBinary<double>(s, pose.rotation.y());
  WriteBinary<double>(s, pose.rotation.z());
  for (int k = 0; k < 3; ++k) WriteBinary<double>(s, pose.translation[k]);
}

template <typename Fn>
void WithInput(const std::string& path, Fn fn) {
  std::ifstream file(path, std::ios::binary);
  DCSLAM_CHECK(file.is_open(), path << ": cannot open file");
  BinaryReader reader(&file, path);
  fn(&reader);
  DCSLAM_CHECK(reader.AtEnd(), path << ": unexpected trailing bytes");
}

void ReadCamerasBinary(const std::string& path, Reconstruction* rec) {
  WithInput(path, [&](BinaryReader* r) {
    const uint64_t n = r->Read<uint64_t>();
    r->CheckCount(n, 24, "camera");
    for (uint64_t i = 0; i < n; ++i) {
      Camera camera;
      camera.camera_id = r->Read<uint32_t>();
      const int model = r->Read<int32_t>();
      camera.model_id = static_cast<CameraModelId>(model);
      DCSLAM_CHECK(ExistsCameraModelWithId(camera.model_id),
                   path << ": camera " << camera.camera_id
                        << " has unknown model id " << model);
      const int num_params = CameraModelNumParams(camera.model_id);
      camera.width = r->Read<uint64_t>();
      camera.height = r->Read<uint64_t>();
      camera.params.resize(num_params);
      for (double& p : camera.params) p = r->Read<double>();
      DCSLAM_CHECK(rec->cameras.emplace(camera.camera_id, camera).second,
                   path << ": duplicate camera id " << camera.camera_id);
    }
  });
}

void ReadImagesBinary(const std::string& path, Reconstruction* rec) {
  WithInput(path, [&](BinaryReader* r) {
    const uint64_t n = r->Read<uint64_t>();
    r->CheckCount(n, 73, "image");
    for (uint64_t i = 0; i < n; ++i) {
      Image image;
      image.image_id = r->Read<uint32_t>();
      ReadPoseWxyz(r, &image.cam_from_world);
      image.camera_id = r->Read<uint32_t>();
      image.name = r->ReadCString();
      const uint64_t num_points = r->Read<uint64_t>();
      r->CheckCount(num_points, 24, "point2D");
      image.points2D.resize(num_points);
      for (Point2D& p : image.points2D) {
        p.xy.x() = r->Read<double>();
        p.xy.y() = r->Read<double>();
        p.point3D_id = r->Read<uint64_t>();
      }
      DCSLAM_CHECK(rec->images.emplace(image.image_id, std::move(image)).second,
                   path << ": duplicate image id");
    }
  });
}

void ReadPoints3DBinary(const std::string& path, Reconstruction* rec) {
  WithInput(path, [&](BinaryReader* r) {
    const uint64_t n = r->Read<uint64_t>();
    r->CheckCount(n, 51, "point3D");
    for (uint64_t i = 0; i < n; ++i) {
      const uint64_t id = r->Read<uint64_t>();
      Point3D point;
      for (int k = 0; k < 3; ++k) point.xyz[k] = r->Read<double>();
      for (int k = 0; k < 3; ++k) point.color[k] = r->Read<uint8_t>();
      point.error = r->Read<double>();
      const uint64_t track_length = r->Read<uint64_t>();
      r->CheckCount(track_length, 8, "track");
      point.track.resize(track_length);
      for (TrackElement& el : point.track) {
        el.image_id = r->Read<uint32_t>();
        el.point2D_idx = r->Read<uint32_t>();
      }
      DCSLAM_CHECK(rec->points3D.emplace(id, std::move(point)).second,
                   path << ": duplicate 3D point id " << id);
    }
  });
}

void ReadRigsBinary(const std::string& path, Reconstruction* rec) {
  WithInput(path, [&](BinaryReader* r) {
    const uint64_t n = r->Read<uint64_t>();
    r->CheckCount(n, 8, "rig");
    for (uint64_t i = 0; i < n; ++i) {
      Rig rig;
      rig.rig_id = r->Read<uint32_t>();
      const uint32_t num_sensors = r->Read<uint32_t>();
      r->CheckCount(num_sensors, 8, "rig sensor");
      if (num_sensors > 0) {
        rig.ref_sensor.type = static_cast<SensorType>(r->Read<int32_t>());
        rig.ref_sensor.id = r->Read<uint32_t>();
      }
      for (uint32_t k = 1; k < num_sensors; ++k) {
        RigSensor sensor;
        sensor.type = static_cast<SensorType>(r->Read<int32_t>());
        sensor.id = r->Read<uint32_t>();
        sensor.has_pose = r->Read<uint8_t>() != 0;
        if (sensor.has_pose) ReadPoseWxyz(r, &sensor.sensor_from_rig);
        rig.sensors.push_back(sensor);
      }
      rec->rigs[rig.rig_id] = rig;
    }
  });
}

void ReadFramesBinary(const std::string& path, Reconstruction* rec) {
  WithInput(path, [&](BinaryReader* r) {
    const uint64_t n = r->Read<uint64_t>();
    r->CheckCount(n, 64, "frame");
    for (uint64_t i = 0; i < n; ++i) {
      Frame frame;
      frame.frame_id = r->Read<uint32_t>();
      frame.rig_id = r->Read<uint32_t>();
      ReadPoseWxyz(r, &frame.rig_from_world);
      const uint32_t num_data = r->Read<uint32_t>();
      r->CheckCount(num_data, 16, "frame data");
      for (uint32_t k = 0; k < num_data; ++k) {
        FrameData d;
        d.sensor_type = static_cast<SensorType>(r->Read<int32_t>());
        d.sensor_id = r->Read<uint32_t>();
        d.data_id = r->Read<uint64_t>();
        frame.data.push_back(d);
      }
      rec->frames[frame.frame_id] = frame;
    }
  });
}

std::string CamerasBinary(const Reconstruction& rec) {
  std::ostringstream s;
  WriteBinary<uint64_t>(&s, rec.cameras.size());
  for (const auto& [id, camera] : rec.cameras) {
    WriteBinary<uint32_t>(&s, id);
    WriteBinary<int32_t>(&s, static_cast<int32_t>(camera.model_id));
    WriteBinary<uint64_t>(&s, camera.width);
    WriteBinary<uint64_t>(&s, camera.height);
    for (double p : camera.params) WriteBinary<double>(&s, p);
  }
  return s.str();
}

std::string ImagesBinary(const Reconstruction& rec) {
  std::ostringstream s;
  WriteBinary<uint64_t>(&s, rec.images.size());
  for (const auto& [id, image] : rec.images) {
    WriteBinary<uint32_t>(&s, id);
    WritePoseWxyz(&s, image.cam_from_world);
    WriteBinary<uint32_t>(&s, image.camera_id);
    s.write(image.name.c_str(), image.name.size() + 1);
    WriteBinary<uint64_t>(&s, image.points2D.size());
    for (const Point2D& p : image.points2D) {
      WriteBinary<double>(&s, p.xy.x());
      WriteBinary<double>(&s, p.xy.y());
      WriteBinary<uint64_t>(&s, p.point3D_id);
    }
  }
  return s.str();
}

std::string Points3DBinary(const Reconstruction& rec) {
  std::ostringstream s;
  WriteBinary<uint64_t>(&s, rec.points3D.size());
  for (const auto& [id, point] : rec.points3D) {
    WriteBinary<uint64_t>(&s, id);
    for (int k = 0; k < 3; ++k) WriteBinary<double>(&s, point.xyz[k]);
    for (int k = 0; k < 3; ++k) WriteBinary<uint8_t>(&s, point.color[k]);
    WriteBinary<double>(&s, point.error);
    WriteBinary<uint64_t>(&s, point.track.size());
    for (const TrackElement& el : point.track) {
      WriteBinary<uint32_t>(&s, el.image_id);
      WriteBinary<uint32_t>(&s, el.point2D_idx);
    }
  }
  return s.str();
}

std::string RigsBinary(const Reconstruction& rec) {
  std::ostringstream s;
  WriteBinary<uint64_t>(&s, rec.rigs.size());
  for (const auto& [id, rig] : rec.rigs) {
    WriteBinary<uint32_t>(&s, id);
    WriteBinary<uint32_t>(&s, static_cast<uint32_t>(rig.sensors.size() + 1));
    WriteBinary<int32_t>(&s, static_cast<int32_t>(rig.ref_sensor.type));
    WriteBinary<uint32_t>(&s, rig.ref_sensor.id);
    for (const RigSensor& sensor : rig.sensors) {
      WriteBinary<int32_t>(&s, static_cast<int32_t>(sensor.type));
      WriteBinary<uint32_t>(&s, sensor.id);
      WriteBinary<uint8_t>(&s, sensor.has_pose ? 1 : 0);
      if (sensor.has_pose) WritePoseWxyz(&s, sensor.sensor_from_rig);
    }
  }
  return s.str();
}

std::string FramesBinary(const Reconstruction& rec) {
  std::ostringstream s;
  WriteBinary<uint64_t>(&s, rec.frames.size());
  for (const auto& [id, frame] : rec.frames) {
    WriteBinary<uint32_t>(&s, id);
    WriteBinary<uint32_t>(&s, frame.rig_id);
    WritePoseWxyz(&s, frame.rig_from_world);
    WriteBinary<uint32_t>(&s, static_cast<uint32_t>(frame.data.size()));
    for (const FrameData& d : frame.data) {
      WriteBinary<int32_t>(&s, static_cast<int32_t>(d.sensor_type));
      WriteBinary<uint32_t>(&s, d.sensor_id);
      WriteBinary<uint64_t>(&s, d.data_id);
    }
  }
  return s.str();
}

}  // namespace

using internal::CamerasText;
using internal::FramesText;
using internal::ImagesText;
using internal::Points3DText;
using internal::ReadModelTextInto;
using internal::RigsText;

Reconstruction ReadModelBinary(const std::string& path) {
  Reconstruction rec;
  ReadCamerasBinary(JoinPaths(path, "cameras.bin"), &rec);
  ReadImagesBinary(JoinPaths(path, "images.bin"), &rec);
  ReadPoints3DBinary(JoinPaths(path, "points3D.bin"), &rec);
  if (ExistsFile(JoinPaths(path, "rigs.bin"))) {
    ReadRigsBinary(JoinPaths(path, "rigs.bin"), &rec);
  }
  if (ExistsFile(JoinPaths(path, "frames.bin"))) {
    ReadFramesBinary(JoinPaths(path, "frames.bin"), &rec);
  }
  try {
    rec.Validate();
  } catch (const Error& e) {
    DCSLAM_THROW(path << ": inconsistent model: " << e.what());
  }
  return rec;
}

Reconstruction ReadModelText(const std::string& path) {
  Reconstruction rec;
  ReadModelTextInto(path, &rec);
  try {
    rec.Validate();
  } catch (const Error& e) {
    DCSLAM_THROW(path << ": inconsistent model: " << e.what());
  }
  return rec;
}

namespace {
bool HasAll(const std::string& path, const std::string& ext) {
  return ExistsFile(JoinPaths(path, "cameras" + ext)) &&
         ExistsFile(JoinPaths(path, "images" + ext)) &&
         ExistsFile(JoinPaths(path, "points3D" + ext));
}
}  // namespace

bool IsModelDir(const std::string& path) {
  return HasAll(path, ".bin") || HasAll(path, ".txt");
}

Reconstruction ReadModel(const std::string& path) {
  DCSLAM_CHECK(ExistsDir(path), path << ": model folder does not exist");
  if (HasAll(path, ".bin")) return ReadModelBinary(path);
  if (HasAll(path, ".txt")) return ReadModelText(path);
  DCSLAM_THROW(path << ": not a COLMAP model (needs cameras, images and "
                       "points3D as .bin or .txt)");
}

void WriteModel(const Reconstruction& rec, const std::string& path,
                const ModelWriteOptions& options) {
  DCSLAM_CHECK(ExistsDir(path), path << ": output folder does not exist");
  const bool rigs = options.write_rigs_and_frames && !rec.rigs.empty();
  if (options.format == ModelFormat::kBinary) {
    WriteFileAtomic(JoinPaths(path, "cameras.bin"), CamerasBinary(rec));
    WriteFileAtomic(JoinPaths(path, "images.bin"), ImagesBinary(rec));
    WriteFileAtomic(JoinPaths(path, "points3D.bin"), Points3DBinary(rec));
    if (rigs) {
      WriteFileAtomic(JoinPaths(path, "rigs.bin"), RigsBinary(rec));
      WriteFileAtomic(JoinPaths(path, "frames.bin"), FramesBinary(rec));
    }
  } else {
    WriteFileAtomic(JoinPaths(path, "cameras.txt"), CamerasText(rec));
    WriteFileAtomic(JoinPaths(path, "images.txt"), ImagesText(rec));
    WriteFileAtomic(JoinPaths(path, "points3D.txt"), Points3DText(rec));
    if (rigs) {
      WriteFileAtomic(JoinPaths(path, "rigs.txt"), RigsText(rec));
      WriteFileAtomic(JoinPaths(path, "frames.txt"), FramesText(rec));
    }
  }
}

}  // namespace dcslam
