// Readers and writers for the plain-text files of the dataset layout:
// data.csv (EuRoC image lists), gcp.csv (ground control points) and TUM
// trajectories. Errors name the file and line.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "colmap_ext/geometry/trajectory.h"

namespace dcslam {

struct ImageEntry {
  int64_t timestamp_ns = 0;
  std::string filename;  // Inside camN/data/.
};

// "#timestamp [ns],filename" with one row per image. Throws on malformed
// rows, duplicate or decreasing timestamps and duplicate file names.
std::vector<ImageEntry> ReadDataCsv(const std::string& path);
void WriteDataCsv(const std::string& path,
                  const std::vector<ImageEntry>& entries);

struct GroundControlPoint {
  int tag_id = -1;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  double sigma = 0.0;  // Metres.
};

// Header row "tag_id,x,y,z,sigma", then one row per tag.
std::vector<GroundControlPoint> ReadGcpCsv(const std::string& path);
void WriteGcpCsv(const std::string& path,
                 const std::vector<GroundControlPoint>& gcps);

// TUM format: "t_s tx ty tz qx qy qz qw" (world_from_cam), seconds with 9
// decimals so the nanosecond timestamps round-trip exactly.
std::vector<TimedPose> ReadTumTrajectory(const std::string& path);
void WriteTumTrajectory(const std::string& path,
                        const std::vector<TimedPose>& poses);
std::string TumTrajectoryString(const std::vector<TimedPose>& poses);

}  // namespace dcslam
