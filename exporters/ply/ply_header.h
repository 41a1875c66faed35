// Internal to dcslam_ply: the parsed PLY header, shared by the readers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace dcslam {

enum class PlyType {
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kFloat32,
  kFloat64
};

size_t PlyTypeSize(PlyType type);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;  // of the items, for lists
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;

  // Index of the named property, or -1.
  int Find(const std::string& property_name) const;
};

struct PlyHeader {
  bool binary = false;  // binary_little_endian, else ascii
  std::vector<PlyElement> elements;
  size_t data_offset = 0;  // first byte after end_header's newline
};

// Parses the header of a whole file's contents. Throws dcslam::Error naming
// `path` and the header line for anything malformed or unsupported.
PlyHeader ParsePlyHeader(const std::string& path, const std::string& data);

}  // namespace dcslam
