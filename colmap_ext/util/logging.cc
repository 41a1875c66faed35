#include "colmap_ext/util/logging.h"

#include <atomic>
#include <cstdlib>
#include <iostream>
#include <mutex>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

LogLevel InitialLevel() {
  const char* env = std::getenv("DCSLAM_LOG_LEVEL");
  if (env == nullptr) return LogLevel::kInfo;
  try {
    return ParseLogLevel(env);
  } catch (const Error&) {
    return LogLevel::kInfo;
  }
}

std::atomic<LogLevel>& Level() {
  static std::atomic<LogLevel> level{InitialLevel()};
  return level;
}

std::mutex& OutputMutex() {
  static std::mutex mutex;
  return mutex;
}

const char* Prefix(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "D ";
    case LogLevel::kInfo:
      return "I ";
    case LogLevel::kWarning:
      return "W ";
    case LogLevel::kError:
      return "E ";
  }
  return "";
}

}  // namespace

void SetLogLevel(LogLevel level) { Level() = level; }
LogLevel GetLogLevel() { return Level(); }

LogLevel ParseLogLevel(const std::string& name) {
  if (name == "debug") return LogLevel::kDebug;
  if (name == "info") return LogLevel::kInfo;
  if (name == "warning") return LogLevel::kWarning;
  if (name == "error") return LogLevel::kError;
  DCSLAM_THROW("unknown log level '" << name
                                     << "' (use debug, info, warning, error)");
}

LogMessage::~LogMessage() {
  std::lock_guard<std::mutex> lock(OutputMutex());
  std::cerr << Prefix(level_) << stream_.str() << '\n';
}

}  // namespace dcslam
