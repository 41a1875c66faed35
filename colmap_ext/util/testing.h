// Test helpers (include only from *_test.cc).
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace dcslam {

// A fresh, empty folder per test: /tmp/dcslam_tests/<suite>.<test>.
inline std::string CreateTestDir() {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "dcslam_tests" /
      (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

// True if the `colmap` binary is on PATH.
inline bool HasColmap() {
  return std::system("command -v colmap > /dev/null 2>&1") == 0;
}

}  // namespace dcslam

namespace dcslam {

// Runs a shell command, capturing stdout and stderr; returns the exit code.
inline int RunShell(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    output->append(buffer.data(), n);
  }
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The dcslam executable of this build tree (set by CTest).
inline std::string DcslamBinary() {
  const char* dir = std::getenv("DCSLAM_BINARY_DIR");
  return std::string(dir ? dir : ".") + "/dcslam";
}

}  // namespace dcslam
