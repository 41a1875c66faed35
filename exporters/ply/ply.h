// PLY point clouds and triangle meshes (http://paulbourke.net/dataformats/ply
// describes the format). Writers use double vertex coordinates, because
// georeferenced coordinates (UTM, ~1e6 m) lose millimetres as float. Readers
// accept what common tools write and treat the file as untrusted input.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace dcslam {

using PlyColor = Eigen::Matrix<uint8_t, 3, 1>;  // red, green, blue

struct PlyMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;   // indices into vertices
  std::vector<PlyColor> vertex_colors;  // empty or one per vertex
};

struct PlyPointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<PlyColor> colors;          // empty or one per point
  std::vector<Eigen::Vector3d> normals;  // empty or one per point
};

// Header written by the writers (binary = binary_little_endian 1.0):
//   element vertex N: double x y z, [float nx ny nz], [uchar red green blue]
//   element face M (meshes only): list uchar int vertex_indices
// The file is written atomically (temporary file + rename). Throws
// dcslam::Error naming the file if the input is inconsistent (colour or
// normal count differs from the vertex count, face index out of range) or
// the file cannot be written; nothing is written then.
void WritePlyMesh(const std::string& path, const PlyMesh& mesh,
                  bool binary = true);
void WritePlyPointCloud(const std::string& path, const PlyPointCloud& cloud,
                        bool binary = true);

// Read ascii and binary_little_endian files. x/y/z (and nx/ny/nz) may have
// any numeric type; colours are red/green/blue (or diffuse_*), clamped to
// 0..255. Unknown properties and elements are skipped. Faces are read from a
// vertex_indices (or vertex_index) list; polygons with more than three
// corners are split into a triangle fan. ReadPlyPointCloud ignores faces;
// ReadPlyMesh ignores normals. Throws dcslam::Error naming the file and the
// problem for malformed input (bad magic or header, unsupported format,
// truncated data, missing x/y/z, face index out of range).
PlyMesh ReadPlyMesh(const std::string& path);
PlyPointCloud ReadPlyPointCloud(const std::string& path);

}  // namespace dcslam
