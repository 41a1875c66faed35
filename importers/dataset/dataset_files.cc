#include "importers/dataset/dataset_files.h"

#include <iomanip>
#include <set>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"
#include "colmap_ext/util/timestamp.h"

namespace dcslam {
namespace {

// Calls fn(fields, line_number) for each non-empty, non-comment line.
template <typename Fn>
void ForEachRow(const std::string& path, char delimiter, Fn fn) {
  ForEachDataLine(path, [&](const std::string& line, int number) {
    std::vector<std::string> fields;
    if (delimiter == ' ') {
      std::istringstream ls(line);
      std::string f;
      while (ls >> f) fields.push_back(f);
    } else {
      for (const std::string& f : Split(line, delimiter)) {
        fields.push_back(Trim(f));
      }
    }
    fn(fields, number);
  });
}

}  // namespace

std::vector<ImageEntry> ReadDataCsv(const std::string& path) {
  std::vector<ImageEntry> entries;
  std::set<std::string> names;
  ForEachRow(path, ',', [&](const std::vector<std::string>& f, int n) {
    DCSLAM_CHECK(f.size() == 2, path << ":" << n
                                     << ": expected 'timestamp_ns,filename', "
                                        "got "
                                     << f.size() << " fields");
    ImageEntry e;
    DCSLAM_CHECK(ParseInt64(f[0], &e.timestamp_ns) && e.timestamp_ns >= 0,
                 path << ":" << n << ": bad timestamp '" << f[0]
                      << "' (integer nanoseconds expected)");
    e.filename = f[1];
    DCSLAM_CHECK(
        !e.filename.empty() && e.filename.find('/') == std::string::npos,
        path << ":" << n << ": bad file name '" << e.filename << "'");
    if (!entries.empty()) {
      DCSLAM_CHECK(
          e.timestamp_ns != entries.back().timestamp_ns,
          path << ":" << n << ": duplicate timestamp " << e.timestamp_ns);
      DCSLAM_CHECK(e.timestamp_ns > entries.back().timestamp_ns,
                   path << ":" << n << ": timestamp " << e.timestamp_ns
                        << " is earlier than the previous row's "
                        << entries.back().timestamp_ns);
    }
    DCSLAM_CHECK(names.insert(e.filename).second, path << ":" << n << ": file "
                                                       << e.filename
                                                       << " is listed twice");
    entries.push_back(e);
  });
  return entries;
}

void WriteDataCsv(const std::string& path,
                  const std::vector<ImageEntry>& entries) {
  std::ostringstream ss;
  ss << "#timestamp [ns],filename\n";
  for (const ImageEntry& e : entries) {
    ss << e.timestamp_ns << "," << e.filename << "\n";
  }
  WriteFileAtomic(path, ss.str());
}

std::vector<GroundControlPoint> ReadGcpCsv(const std::string& path) {
  std::vector<GroundControlPoint> gcps;
  bool header_seen = false;
  std::set<int> ids;
  ForEachRow(path, ',', [&](const std::vector<std::string>& f, int n) {
    if (!header_seen) {
      header_seen = true;
      DCSLAM_CHECK(
          f.size() == 5 && f[0] == "tag_id" && f[1] == "x" && f[2] == "y" &&
              f[3] == "z" && f[4] == "sigma",
          path << ":" << n << ": expected the header 'tag_id,x,y,z,sigma'");
      return;
    }
    DCSLAM_CHECK(f.size() == 5,
                 path << ":" << n << ": expected 5 fields, got " << f.size());
    GroundControlPoint g;
    int64_t id = 0;
    DCSLAM_CHECK(ParseInt64(f[0], &id) && id >= 0,
                 path << ":" << n << ": bad tag_id '" << f[0] << "'");
    g.tag_id = static_cast<int>(id);
    for (int k = 0; k < 3; ++k) {
      DCSLAM_CHECK(ParseDouble(f[1 + k], &g.xyz[k]),
                   path << ":" << n << ": bad coordinate '" << f[1 + k] << "'");
    }
    DCSLAM_CHECK(ParseDouble(f[4], &g.sigma) && g.sigma >= 0,
                 path << ":" << n << ": bad sigma '" << f[4] << "'");
    DCSLAM_CHECK(ids.insert(g.tag_id).second,
                 path << ":" << n << ": tag " << g.tag_id << " listed twice");
    gcps.push_back(g);
  });
  DCSLAM_CHECK(header_seen, path << ": empty file (no header row)");
  return gcps;
}

void WriteGcpCsv(const std::string& path,
                 const std::vector<GroundControlPoint>& gcps) {
  std::ostringstream ss;
  ss << std::setprecision(12) << "tag_id,x,y,z,sigma\n";
  for (const GroundControlPoint& g : gcps) {
    ss << g.tag_id << "," << g.xyz.x() << "," << g.xyz.y() << "," << g.xyz.z()
       << "," << g.sigma << "\n";
  }
  WriteFileAtomic(path, ss.str());
}

std::vector<TimedPose> ReadTumTrajectory(const std::string& path) {
  std::vector<TimedPose> poses;
  ForEachRow(path, ' ', [&](const std::vector<std::string>& f, int n) {
    DCSLAM_CHECK(f.size() == 8, path << ":" << n
                                     << ": expected 8 fields "
                                        "(t tx ty tz qx qy qz qw), got "
                                     << f.size());
    TimedPose p;
    DCSLAM_CHECK(ParseSecondsExact(f[0], &p.timestamp_ns),
                 path << ":" << n << ": bad timestamp '" << f[0] << "'");
    double v[7];
    for (int k = 0; k < 7; ++k) {
      DCSLAM_CHECK(ParseDouble(f[1 + k], &v[k]),
                   path << ":" << n << ": bad number '" << f[1 + k] << "'");
    }
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    DCSLAM_CHECK(std::abs(q.norm() - 1.0) < 1e-3,
                 path << ":" << n << ": quaternion is not unit length");
    p.world_from_cam =
        Rigid3d(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
    DCSLAM_CHECK(poses.empty() || p.timestamp_ns > poses.back().timestamp_ns,
                 path << ":" << n << ": timestamps must strictly increase");
    poses.push_back(p);
  });
  return poses;
}

std::string TumTrajectoryString(const std::vector<TimedPose>& poses) {
  std::ostringstream ss;
  ss << "# timestamp tx ty tz qx qy qz qw (world_from_cam)\n";
  ss << std::setprecision(12);
  for (const TimedPose& p : poses) {
    const Eigen::Quaterniond& q = p.world_from_cam.rotation;
    const Eigen::Vector3d& t = p.world_from_cam.translation;
    ss << FormatSecondsExact(p.timestamp_ns) << " " << t.x() << " " << t.y()
       << " " << t.z() << " " << q.x() << " " << q.y() << " " << q.z() << " "
       << q.w() << "\n";
  }
  return ss.str();
}

void WriteTumTrajectory(const std::string& path,
                        const std::vector<TimedPose>& poses) {
  WriteFileAtomic(path, TumTrajectoryString(poses));
}

}  // namespace dcslam
