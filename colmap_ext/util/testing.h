// Test helpers (include only from *_test.cc).
#pragma once

#include <gtest/gtest.h>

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
