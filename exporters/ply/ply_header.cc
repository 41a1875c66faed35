#include "exporters/ply/ply_header.h"

#include <sstream>
#include <utility>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/string.h"

namespace dcslam {

size_t PlyTypeSize(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

int PlyElement::Find(const std::string& property_name) const {
  for (size_t i = 0; i < properties.size(); ++i) {
    if (properties[i].name == property_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

bool ParseType(const std::string& name, PlyType* type) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},
      {"uchar", PlyType::kUint8},    {"uint8", PlyType::kUint8},
      {"short", PlyType::kInt16},    {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},
      {"int", PlyType::kInt32},      {"int32", PlyType::kInt32},
      {"uint", PlyType::kUint32},    {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32},
      {"double", PlyType::kFloat64}, {"float64", PlyType::kFloat64}};
  for (const auto& [text, value] : kNames) {
    if (name == text) {
      *type = value;
      return true;
    }
  }
  return false;
}

std::vector<std::string> SplitWords(const std::string& line) {
  std::istringstream stream(line);
  std::vector<std::string> words;
  std::string word;
  while (stream >> word) words.push_back(word);
  return words;
}

void ParseHeaderLine(const std::string& path, int line_number,
                     const std::vector<std::string>& w, bool* has_format,
                     PlyHeader* header) {
  const std::string where =
      path + ": PLY header line " + std::to_string(line_number) + ": ";
  if (w[0] == "comment" || w[0] == "obj_info") return;
  if (w[0] == "format") {
    DCSLAM_CHECK(w.size() == 3, where << "expected 'format <type> <version>'");
    DCSLAM_CHECK(w[1] != "binary_big_endian",
                 where << "binary_big_endian PLY is not supported");
    DCSLAM_CHECK(w[1] == "ascii" || w[1] == "binary_little_endian",
                 where << "unknown format '" << w[1] << "'");
    header->binary = w[1] == "binary_little_endian";
    *has_format = true;
  } else if (w[0] == "element") {
    DCSLAM_CHECK(*has_format, where << "element before the format line");
    int64_t count = -1;
    DCSLAM_CHECK(w.size() == 3 && ParseInt64(w[2], &count) && count >= 0,
                 where << "expected 'element <name> <count>'");
    header->elements.push_back({w[1], static_cast<uint64_t>(count), {}});
  } else if (w[0] == "property") {
    DCSLAM_CHECK(!header->elements.empty(),
                 where << "property before any element");
    PlyProperty property;
    bool ok;
    if (w.size() == 5 && w[1] == "list") {
      property.is_list = true;
      ok = ParseType(w[2], &property.count_type) &&
           ParseType(w[3], &property.type);
      DCSLAM_CHECK(ok && property.count_type != PlyType::kFloat32 &&
                       property.count_type != PlyType::kFloat64,
                   where << "bad list property types");
    } else {
      ok = w.size() == 3 && ParseType(w[1], &property.type);
      DCSLAM_CHECK(ok, where << "expected 'property <type> <name>' with a "
                             << "known type");
    }
    property.name = w.back();
    header->elements.back().properties.push_back(property);
  } else {
    DCSLAM_THROW(where << "unknown keyword '" << w[0] << "'");
  }
}

}  // namespace

PlyHeader ParsePlyHeader(const std::string& path, const std::string& data) {
  DCSLAM_CHECK(StartsWith(data, "ply\n") || StartsWith(data, "ply\r\n"),
               path << ": not a PLY file (missing 'ply' magic line)");
  PlyHeader header;
  bool has_format = false;
  size_t pos = 0;
  for (int line_number = 1; pos < data.size(); ++line_number) {
    const size_t newline = data.find('\n', pos);
    const size_t end = newline == std::string::npos ? data.size() : newline;
    const std::vector<std::string> words =
        SplitWords(data.substr(pos, end - pos));
    pos = newline == std::string::npos ? data.size() : newline + 1;
    if (line_number == 1 || words.empty()) continue;
    if (words[0] == "end_header") {
      DCSLAM_CHECK(has_format, path << ": PLY header has no format line");
      header.data_offset = pos;
      return header;
    }
    ParseHeaderLine(path, line_number, words, &has_format, &header);
  }
  DCSLAM_THROW(path << ": PLY header has no end_header line");
}

}  // namespace dcslam
