// Checked errors. Every user-facing failure is a dcslam::Error whose message
// names the file (or option) and the problem; the CLI prints it as one line.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace dcslam {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

[[noreturn]] inline void ThrowError(const std::string& message) {
  throw Error(message);
}

}  // namespace dcslam

// DCSLAM_CHECK(cond, "stream" << expression): throws dcslam::Error if !cond.
#define DCSLAM_CHECK(cond, msg)                         \
  do {                                                  \
    if (!(cond)) {                                      \
      std::ostringstream dcslam_check_stream_;          \
      dcslam_check_stream_ << msg;                      \
      ::dcslam::ThrowError(dcslam_check_stream_.str()); \
    }                                                   \
  } while (false)

#define DCSLAM_THROW(msg)                             \
  do {                                                \
    std::ostringstream dcslam_check_stream_;          \
    dcslam_check_stream_ << msg;                      \
    ::dcslam::ThrowError(dcslam_check_stream_.str()); \
  } while (false)
