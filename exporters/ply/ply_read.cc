// PLY readers. Files are untrusted: every count is checked against the bytes
// left before anything is allocated, and every read is bounds-checked.
#include <array>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <limits>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"
#include "exporters/ply/ply.h"
#include "exporters/ply/ply_header.h"

namespace dcslam {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "binary_little_endian PLY input assumes a little-endian host");

// Reads values from the body, ascii tokens or little-endian binary, and
// names the element and item in errors.
class BodyReader {
 public:
  BodyReader(const std::string& path, const std::string& data,
             const PlyHeader& header)
      : path_(path),
        data_(data),
        pos_(header.data_offset),
        binary_(header.binary) {}

  void SetItem(const PlyElement* element, uint64_t item) {
    element_ = element;
    item_ = item;
  }

  size_t Remaining() const { return data_.size() - pos_; }

  // Minimum bytes one item needs; ascii needs at least a character per value.
  size_t MinItemBytes(const PlyElement& element) const {
    size_t bytes = 0;
    for (const PlyProperty& p : element.properties) {
      bytes += binary_ ? PlyTypeSize(p.is_list ? p.count_type : p.type) : 1;
    }
    return bytes;
  }

  void CheckCount(const PlyElement& element) const {
    const size_t min_bytes = MinItemBytes(element);
    DCSLAM_CHECK(min_bytes == 0 || element.count <= Remaining() / min_bytes,
                 path_ << ": PLY element '" << element.name << "' claims "
                       << element.count << " items but only " << Remaining()
                       << " bytes are left (truncated or corrupt file)");
  }

  double Read(PlyType type) {
    if (binary_) return ReadBinary(type);
    // A float property holds a float, as it would in a binary file.
    const double value = ReadAscii();
    if (type != PlyType::kFloat32) return value;
    if (std::abs(value) > std::numeric_limits<float>::max()) {
      return value;  // out of float range; casting would be undefined
    }
    return static_cast<float>(value);
  }

  // Reads a list length and checks the items can fit in the rest of the file.
  size_t ReadListSize(const PlyProperty& property) {
    const double n = Read(property.count_type);
    const size_t item_bytes = binary_ ? PlyTypeSize(property.type) : 1;
    if (!(n >= 0 && n == std::floor(n) &&
          n <= static_cast<double>(Remaining() / item_bytes))) {
      Fail("bad list length " + FormatDouble(n));
    }
    return static_cast<size_t>(n);
  }

  void SkipProperty(const PlyProperty& property) {
    if (!property.is_list) {
      Read(property.type);
      return;
    }
    const size_t n = ReadListSize(property);
    if (binary_) {
      pos_ += n * PlyTypeSize(property.type);  // ReadListSize checked the bound
    } else {
      for (size_t i = 0; i < n; ++i) ReadAscii();
    }
  }

  // Call after CheckCount.
  void SkipElement(const PlyElement& element) {
    bool fixed_size = binary_;
    for (const PlyProperty& p : element.properties) {
      fixed_size = fixed_size && !p.is_list;
    }
    if (fixed_size || element.properties.empty()) {
      pos_ += element.count * MinItemBytes(element);
      return;
    }
    for (uint64_t i = 0; i < element.count; ++i) {
      SetItem(&element, i);
      for (const PlyProperty& p : element.properties) SkipProperty(p);
    }
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    DCSLAM_THROW(path_ << ": PLY element '"
                       << (element_ ? element_->name : std::string("?"))
                       << "' item " << item_ << ": " << problem << " (byte "
                       << pos_ << ")");
  }

 private:
  template <typename T>
  double ReadAs() {
    T value;
    std::memcpy(&value, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return static_cast<double>(value);
  }

  double ReadBinary(PlyType type) {
    if (Remaining() < PlyTypeSize(type))
      Fail("unexpected end of file (truncated)");
    switch (type) {
      case PlyType::kInt8:
        return ReadAs<int8_t>();
      case PlyType::kUint8:
        return ReadAs<uint8_t>();
      case PlyType::kInt16:
        return ReadAs<int16_t>();
      case PlyType::kUint16:
        return ReadAs<uint16_t>();
      case PlyType::kInt32:
        return ReadAs<int32_t>();
      case PlyType::kUint32:
        return ReadAs<uint32_t>();
      case PlyType::kFloat32:
        return ReadAs<float>();
      case PlyType::kFloat64:
        return ReadAs<double>();
    }
    return 0;
  }

  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n';
  }

  double ReadAscii() {
    while (pos_ < data_.size() && IsSpace(data_[pos_])) ++pos_;
    if (pos_ == data_.size()) Fail("unexpected end of file (truncated)");
    size_t end = pos_;
    while (end < data_.size() && !IsSpace(data_[end])) ++end;
    const char* first = data_.data() + pos_;
    if (*first == '+') ++first;
    double value = 0;
    const auto result = std::from_chars(first, data_.data() + end, value);
    if (result.ec != std::errc() || result.ptr != data_.data() + end) {
      Fail("bad number '" +
           data_.substr(pos_, std::min<size_t>(end - pos_, 40)) + "'");
    }
    pos_ = end;
    return value;
  }

  const std::string& path_;
  const std::string& data_;
  size_t pos_;
  bool binary_;
  const PlyElement* element_ = nullptr;
  uint64_t item_ = 0;
};

struct PlyData {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<PlyColor> colors;
  std::vector<Eigen::Vector3d> normals;
  std::vector<Eigen::Vector3i> faces;
};

uint8_t ToColor(double value) {
  if (!(value > 0)) return 0;  // also NaN
  if (value >= 255) return 255;
  return static_cast<uint8_t>(std::lround(value));
}

// Property index of the three names, all -1 if none is present.
std::array<int, 3> FindTriple(const std::string& path, const PlyElement& e,
                              const std::array<const char*, 3>& names) {
  std::array<int, 3> index;
  for (int k = 0; k < 3; ++k) {
    index[k] = e.Find(names[k]);
    DCSLAM_CHECK(
        index[k] < 0 || !e.properties[index[k]].is_list,
        path << ": PLY vertex property '" << names[k] << "' is a list");
  }
  const int found = (index[0] >= 0) + (index[1] >= 0) + (index[2] >= 0);
  DCSLAM_CHECK(found == 0 || found == 3,
               path << ": PLY vertex has only some of " << names[0] << "/"
                    << names[1] << "/" << names[2]);
  return index;
}

void ReadVertices(const std::string& path, const PlyElement& e,
                  bool want_normals, BodyReader* reader, PlyData* out) {
  // slot[p]: 0-2 position, 3-5 normal, 6-8 colour, -1 skipped.
  std::vector<int> slot(e.properties.size(), -1);
  const std::array<int, 3> xyz = FindTriple(path, e, {"x", "y", "z"});
  DCSLAM_CHECK(xyz[0] >= 0, path << ": PLY vertex element has no x/y/z");
  std::array<int, 3> nxyz = FindTriple(path, e, {"nx", "ny", "nz"});
  if (!want_normals) nxyz = {-1, -1, -1};
  std::array<int, 3> rgb = FindTriple(path, e, {"red", "green", "blue"});
  if (rgb[0] < 0) {
    rgb = FindTriple(path, e, {"diffuse_red", "diffuse_green", "diffuse_blue"});
  }
  for (int k = 0; k < 3; ++k) {
    slot[xyz[k]] = k;
    if (nxyz[k] >= 0) slot[nxyz[k]] = 3 + k;
    if (rgb[k] >= 0) slot[rgb[k]] = 6 + k;
  }
  reader->CheckCount(e);
  out->vertices.resize(e.count);
  if (nxyz[0] >= 0) out->normals.resize(e.count);
  if (rgb[0] >= 0) out->colors.resize(e.count);
  for (uint64_t i = 0; i < e.count; ++i) {
    reader->SetItem(&e, i);
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const int s = slot[p];
      if (s < 0) {
        reader->SkipProperty(e.properties[p]);
        continue;
      }
      const double value = reader->Read(e.properties[p].type);
      if (s < 3) {
        out->vertices[i][s] = value;
      } else if (s < 6) {
        out->normals[i][s - 3] = value;
      } else {
        out->colors[i][s - 6] = ToColor(value);
      }
    }
  }
}

void ReadFaces(const std::string& path, const PlyElement& e, BodyReader* reader,
               PlyData* out) {
  int list = e.Find("vertex_indices");
  if (list < 0) list = e.Find("vertex_index");
  DCSLAM_CHECK(list >= 0 && e.properties[list].is_list,
               path << ": PLY face element has no vertex_indices list");
  reader->CheckCount(e);
  out->faces.reserve(e.count);
  std::vector<int> corners;
  for (uint64_t i = 0; i < e.count; ++i) {
    reader->SetItem(&e, i);
    for (size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& property = e.properties[p];
      if (static_cast<int>(p) != list) {
        reader->SkipProperty(property);
        continue;
      }
      const size_t n = reader->ReadListSize(property);
      if (n < 3) reader->Fail("face has " + std::to_string(n) + " vertices");
      corners.resize(n);
      for (size_t k = 0; k < n; ++k) {
        const double index = reader->Read(property.type);
        if (!(index >= 0 && index <= INT_MAX && index == std::floor(index))) {
          reader->Fail("bad vertex index " + FormatDouble(index));
        }
        corners[k] = static_cast<int>(index);
      }
      for (size_t k = 1; k + 1 < n; ++k) {  // triangle fan
        out->faces.emplace_back(corners[0], corners[k], corners[k + 1]);
      }
    }
  }
}

PlyData ReadPly(const std::string& path, bool want_faces, bool want_normals) {
  const std::string data = ReadTextFile(path);
  const PlyHeader header = ParsePlyHeader(path, data);
  BodyReader reader(path, data, header);
  PlyData out;
  bool has_vertices = false;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex") {
      DCSLAM_CHECK(!has_vertices,
                   path << ": PLY file has more than one vertex element");
      has_vertices = true;
      ReadVertices(path, element, want_normals, &reader, &out);
    } else if (element.name == "face" && want_faces) {
      ReadFaces(path, element, &reader, &out);
    } else {
      reader.CheckCount(element);
      reader.SkipElement(element);
    }
  }
  DCSLAM_CHECK(has_vertices, path << ": PLY file has no vertex element");
  for (size_t f = 0; f < out.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) {
      DCSLAM_CHECK(static_cast<size_t>(out.faces[f][k]) < out.vertices.size(),
                   path << ": PLY face " << f << " has vertex index "
                        << out.faces[f][k] << " out of range: there are only "
                        << out.vertices.size() << " vertices");
    }
  }
  return out;
}

}  // namespace

PlyMesh ReadPlyMesh(const std::string& path) {
  PlyData data = ReadPly(path, /*want_faces=*/true, /*want_normals=*/false);
  PlyMesh mesh;
  mesh.vertices = std::move(data.vertices);
  mesh.faces = std::move(data.faces);
  mesh.vertex_colors = std::move(data.colors);
  return mesh;
}

PlyPointCloud ReadPlyPointCloud(const std::string& path) {
  PlyData data = ReadPly(path, /*want_faces=*/false, /*want_normals=*/true);
  PlyPointCloud cloud;
  cloud.points = std::move(data.vertices);
  cloud.colors = std::move(data.colors);
  cloud.normals = std::move(data.normals);
  return cloud;
}

}  // namespace dcslam
