#include "importers/video/video_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <string>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/testing.h"

namespace dcslam {
namespace {

constexpr int kFrames = 12;
constexpr double kFps = 10.0;

int Level(int i) { return 20 + 18 * i; }

// Frame i is uniformly Level(i), at kFps (MJPEG in AVI through OpenCV's
// FFmpeg backend).
std::string WriteVideo(const std::string& dir) {
  const std::string path = dir + "/levels.avi";
  cv::VideoWriter writer(path, cv::CAP_FFMPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), kFps,
                         cv::Size(64, 48));
  if (!writer.isOpened()) return "";
  for (int i = 0; i < kFrames; ++i) {
    writer.write(cv::Mat(48, 64, CV_8UC3, cv::Scalar::all(Level(i))));
  }
  return path;
}

int FrameIndex(const cv::Mat& image) {
  return static_cast<int>(std::lround((cv::mean(image)[0] - 20) / 18));
}

TEST(VideoReader, ReadsEveryFrameAtItsContainerTime) {
  const std::string path = WriteVideo(CreateTestDir());
  if (path.empty()) GTEST_SKIP() << "OpenCV cannot write MJPEG AVI here";
  VideoReader reader(path);
  EXPECT_EQ(reader.Info()["width"].AsInt(), 64);
  EXPECT_EQ(reader.Info()["height"].AsInt(), 48);
  cv::Mat image;
  int64_t pts_ns = -1;
  int count = 0;
  while (reader.Read(&image, &pts_ns)) {
    EXPECT_EQ(FrameIndex(image), count);
    EXPECT_NEAR(pts_ns, count * 1e8, 1e3) << "frame " << count;
    ++count;
  }
  EXPECT_EQ(count, kFrames);
  EXPECT_EQ(reader.num_timed_by_interval(), 0);
}

// A resumed import seeks to the last frame it wrote; landing anywhere else
// would duplicate or skip frames.
TEST(VideoReader, ReadThroughLandsOnTheExactFrame) {
  const std::string path = WriteVideo(CreateTestDir());
  if (path.empty()) GTEST_SKIP() << "OpenCV cannot write MJPEG AVI here";
  VideoReader reader(path);
  cv::Mat image;
  int64_t pts_ns = -1;
  for (const int target : {7, 0, 11, 3}) {
    reader.ReadThrough(target * 100000000LL, &image, &pts_ns);
    EXPECT_EQ(pts_ns, target * 100000000LL);
    EXPECT_EQ(FrameIndex(image), target);
  }
}

TEST(VideoReader, ErrorsNameTheVideo) {
  const std::string dir = CreateTestDir();
  const std::string path = WriteVideo(dir);
  if (path.empty()) GTEST_SKIP() << "OpenCV cannot write MJPEG AVI here";
  VideoReader reader(path);
  cv::Mat image;
  int64_t pts_ns = -1;
  try {
    reader.ReadThrough(750000000, &image, &pts_ns);  // between frames
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": has no frame at 750000000"),
              std::string::npos)
        << e.what();
  }
  try {
    reader.ReadThrough(5000000000, &image, &pts_ns);  // past the end
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": ends before"),
              std::string::npos)
        << e.what();
  }
  const std::string text = dir + "/notes.txt";
  WriteFileAtomic(text, "not a video\n");
  try {
    VideoReader bad(text);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text + ": cannot open as a video"),
              std::string::npos)
        << e.what();
  }
}

TEST(VideoFingerprint, SameBytesSameFingerprint) {
  const std::string dir = CreateTestDir();
  const std::string path = WriteVideo(dir);
  if (path.empty()) GTEST_SKIP() << "OpenCV cannot write MJPEG AVI here";
  const std::string copy = dir + "/copy.avi";
  std::filesystem::copy_file(path, copy);
  EXPECT_EQ(VideoFingerprint(path), VideoFingerprint(copy));
  {
    std::fstream f(copy, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-3, std::ios::end);
    f.put('\x5a');
  }
  EXPECT_NE(VideoFingerprint(path), VideoFingerprint(copy));
  EXPECT_THROW(VideoFingerprint(dir + "/missing.avi"), Error);
}

}  // namespace
}  // namespace dcslam
