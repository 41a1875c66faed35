// Little-endian binary reading/writing for COLMAP's .bin files. Reads check
// for truncation so a short file gives a clear error instead of garbage.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>

#include "colmap_ext/util/check.h"

namespace dcslam {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "COLMAP binary I/O assumes a little-endian host");

class BinaryReader {
 public:
  BinaryReader(std::istream* stream, std::string path)
      : stream_(stream), path_(std::move(path)) {}

  template <typename T>
  T Read() {
    static_assert(std::is_trivially_copyable<T>::value, "POD only");
    T value;
    stream_->read(reinterpret_cast<char*>(&value), sizeof(T));
    DCSLAM_CHECK(stream_->gcount() == static_cast<std::streamsize>(sizeof(T)),
                 path_ << ": file is truncated (unexpected end at byte "
                       << offset_ << ")");
    offset_ += sizeof(T);
    return value;
  }

  // Reads a NUL-terminated string (COLMAP image names).
  std::string ReadCString(size_t max_length = 65536) {
    std::string s;
    while (true) {
      const char c = Read<char>();
      if (c == '\0') return s;
      s.push_back(c);
      DCSLAM_CHECK(s.size() <= max_length,
                   path_ << ": unterminated string at byte " << offset_);
    }
  }

  // Checks a count read from the file against what the remaining bytes can
  // hold, so a corrupt count cannot trigger a huge allocation.
  void CheckCount(uint64_t count, uint64_t min_bytes_per_item,
                  const char* what) {
    const std::streampos here = stream_->tellg();
    stream_->seekg(0, std::ios::end);
    const std::streampos end = stream_->tellg();
    stream_->seekg(here);
    const uint64_t remaining = static_cast<uint64_t>(end - here);
    DCSLAM_CHECK(
        min_bytes_per_item == 0 || count <= remaining / min_bytes_per_item,
        path_ << ": corrupt " << what << " count " << count << " at byte "
              << offset_ << " (file has only " << remaining << " bytes left)");
  }

  bool AtEnd() { return stream_->peek() == std::char_traits<char>::eof(); }
  const std::string& path() const { return path_; }

 private:
  std::istream* stream_;
  std::string path_;
  uint64_t offset_ = 0;
};

template <typename T>
void WriteBinary(std::ostream* stream, const T& value) {
  static_assert(std::is_trivially_copyable<T>::value, "POD only");
  stream->write(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace dcslam
