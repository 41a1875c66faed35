// Minimal thread-safe logging to stderr: DCSLAM_LOG(INFO) << "...";
#pragma once

#include <sstream>
#include <string>

namespace dcslam {

enum class LogLevel { kDebug = 0, kInfo = 1, kWarning = 2, kError = 3 };

void SetLogLevel(LogLevel level);
LogLevel GetLogLevel();
// Accepts "debug", "info", "warning", "error"; throws dcslam::Error otherwise.
LogLevel ParseLogLevel(const std::string& name);

class LogMessage {
 public:
  explicit LogMessage(LogLevel level) : level_(level) {}
  ~LogMessage();
  LogMessage(const LogMessage&) = delete;
  LogMessage& operator=(const LogMessage&) = delete;
  std::ostringstream& stream() { return stream_; }

 private:
  LogLevel level_;
  std::ostringstream stream_;
};

}  // namespace dcslam

#define DCSLAM_LOG_LEVEL_DEBUG ::dcslam::LogLevel::kDebug
#define DCSLAM_LOG_LEVEL_INFO ::dcslam::LogLevel::kInfo
#define DCSLAM_LOG_LEVEL_WARNING ::dcslam::LogLevel::kWarning
#define DCSLAM_LOG_LEVEL_ERROR ::dcslam::LogLevel::kError

#define DCSLAM_LOG(severity)                                   \
  if (DCSLAM_LOG_LEVEL_##severity < ::dcslam::GetLogLevel()) { \
  } else                                                       \
    ::dcslam::LogMessage(DCSLAM_LOG_LEVEL_##severity).stream()
