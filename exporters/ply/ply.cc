// PLY writers. The readers are in ply_read.cc.
#include "exporters/ply/ply.h"

#include <charconv>
#include <cstring>
#include <limits>
#include <sstream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"

namespace dcslam {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "binary_little_endian PLY output assumes a little-endian host");

template <typename T>
void AppendBinary(T value, std::string* out) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

// Shortest text that reads back as the same float (normals are float).
std::string FormatFloat(float value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// What one file holds; meshes have faces, point clouds may have normals.
struct PlyContents {
  const std::vector<Eigen::Vector3d>* vertices = nullptr;
  const std::vector<PlyColor>* colors = nullptr;
  const std::vector<Eigen::Vector3d>* normals = nullptr;  // may be null
  const std::vector<Eigen::Vector3i>* faces = nullptr;    // null: no faces
};

void CheckContents(const std::string& path, const PlyContents& contents) {
  const size_t n = contents.vertices->size();
  DCSLAM_CHECK(contents.colors->empty() || contents.colors->size() == n,
               path << ": cannot write PLY: " << contents.colors->size()
                    << " colors for " << n << " vertices");
  DCSLAM_CHECK(contents.normals == nullptr || contents.normals->empty() ||
                   contents.normals->size() == n,
               path << ": cannot write PLY: " << contents.normals->size()
                    << " normals for " << n << " vertices");
  if (contents.normals != nullptr) {
    for (size_t i = 0; i < contents.normals->size(); ++i) {
      // Normals are stored as float; NaN/inf or huge values signal a bug.
      const Eigen::Vector3d& n = (*contents.normals)[i];
      DCSLAM_CHECK(
          n.allFinite() &&
              n.cwiseAbs().maxCoeff() <= std::numeric_limits<float>::max(),
          path << ": cannot write PLY: normal " << i << " is not finite");
    }
  }
  if (contents.faces == nullptr) return;
  for (size_t f = 0; f < contents.faces->size(); ++f) {
    const Eigen::Vector3i& face = (*contents.faces)[f];
    for (int k = 0; k < 3; ++k) {
      DCSLAM_CHECK(face[k] >= 0 && static_cast<size_t>(face[k]) < n,
                   path << ": cannot write PLY: face " << f << " has vertex "
                        << "index " << face[k]
                        << " out of range: there are only " << n
                        << " vertices");
    }
  }
}

std::string MakeHeader(const PlyContents& contents, bool binary) {
  const bool has_normals =
      contents.normals != nullptr && !contents.normals->empty();
  std::ostringstream header;
  header << "ply\n"
         << "format " << (binary ? "binary_little_endian" : "ascii") << " 1.0\n"
         << "comment Written by DC-SLAM\n"
         << "element vertex " << contents.vertices->size() << "\n"
         << "property double x\nproperty double y\nproperty double z\n";
  if (has_normals) {
    header << "property float nx\nproperty float ny\nproperty float nz\n";
  }
  if (!contents.colors->empty()) {
    header << "property uchar red\nproperty uchar green\n"
           << "property uchar blue\n";
  }
  if (contents.faces != nullptr) {
    header << "element face " << contents.faces->size() << "\n"
           << "property list uchar int vertex_indices\n";
  }
  header << "end_header\n";
  return header.str();
}

void AppendVertex(const PlyContents& contents, size_t i, bool binary,
                  std::string* out) {
  const bool has_normals =
      contents.normals != nullptr && !contents.normals->empty();
  const Eigen::Vector3d& p = (*contents.vertices)[i];
  if (binary) {
    for (int k = 0; k < 3; ++k) AppendBinary(p[k], out);
    if (has_normals) {
      for (int k = 0; k < 3; ++k) {
        AppendBinary(static_cast<float>((*contents.normals)[i][k]), out);
      }
    }
    if (!contents.colors->empty()) {
      for (int k = 0; k < 3; ++k) AppendBinary((*contents.colors)[i][k], out);
    }
    return;
  }
  *out += FormatDouble(p.x()) + " " + FormatDouble(p.y()) + " " +
          FormatDouble(p.z());
  if (has_normals) {
    for (int k = 0; k < 3; ++k) {
      *out += " " + FormatFloat(static_cast<float>((*contents.normals)[i][k]));
    }
  }
  if (!contents.colors->empty()) {
    for (int k = 0; k < 3; ++k) {
      *out += " " + std::to_string(static_cast<int>((*contents.colors)[i][k]));
    }
  }
  *out += "\n";
}

void AppendFace(const Eigen::Vector3i& face, bool binary, std::string* out) {
  if (binary) {
    AppendBinary(static_cast<uint8_t>(3), out);
    for (int k = 0; k < 3; ++k)
      AppendBinary(static_cast<int32_t>(face[k]), out);
    return;
  }
  *out += "3 " + std::to_string(face[0]) + " " + std::to_string(face[1]) + " " +
          std::to_string(face[2]) + "\n";
}

void WritePly(const std::string& path, const PlyContents& contents,
              bool binary) {
  CheckContents(path, contents);
  std::string out = MakeHeader(contents, binary);
  for (size_t i = 0; i < contents.vertices->size(); ++i) {
    AppendVertex(contents, i, binary, &out);
  }
  if (contents.faces != nullptr) {
    for (const Eigen::Vector3i& face : *contents.faces) {
      AppendFace(face, binary, &out);
    }
  }
  WriteFileAtomic(path, out);
}

}  // namespace

void WritePlyMesh(const std::string& path, const PlyMesh& mesh, bool binary) {
  PlyContents contents;
  contents.vertices = &mesh.vertices;
  contents.colors = &mesh.vertex_colors;
  contents.faces = &mesh.faces;
  WritePly(path, contents, binary);
}

void WritePlyPointCloud(const std::string& path, const PlyPointCloud& cloud,
                        bool binary) {
  PlyContents contents;
  contents.vertices = &cloud.points;
  contents.colors = &cloud.colors;
  contents.normals = &cloud.normals;
  WritePly(path, contents, binary);
}

}  // namespace dcslam
