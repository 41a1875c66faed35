// Frames and their container times from a video through OpenCV's FFmpeg
// backend, with the timing repairs and the exact seek a resumed import
// needs.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "colmap_ext/util/json.h"

namespace cv {
class VideoCapture;
}

namespace dcslam {

class VideoReader {
 public:
  // Throws dcslam::Error naming the path if OpenCV cannot open it.
  explicit VideoReader(std::string path);
  ~VideoReader();

  // (Re)opens the video at its first frame.
  void Open();

  // The next frame and its container time (relative to the stream start);
  // false at the end. OpenCV reports 0 ms when FFmpeg gives a picture no
  // time, which happens to the frames a decoder with B-frames (nearly every
  // H.264/H.265 camera file) flushes at the end of the stream; they would
  // be dropped as not advancing the clock. Such a frame, after the first,
  // follows its predecessor by the last frame interval (the nominal one if
  // none yet).
  bool Read(cv::Mat* image, int64_t* pts_ns);

  // Frames Read timed by the last interval instead of the container.
  int64_t num_timed_by_interval() const { return num_timed_by_interval_; }

  // Positions before the frame at `target_ns` and reads up to it, so that
  // the last frame read is exactly that one. Throws dcslam::Error if the
  // video has no frame at that time (the output came from another video).
  void ReadThrough(int64_t target_ns, cv::Mat* image, int64_t* pts_ns);

  // width, height, container_fps, frame_count_estimate, codec (FourCC) and
  // orientation_deg, as OpenCV reports them.
  Json Info() const;
  int64_t FrameCountEstimate() const;

 private:
  int64_t NominalNs() const;

  std::string path_;
  std::unique_ptr<cv::VideoCapture> capture_;
  std::optional<int64_t> last_ns_;
  int64_t interval_ns_ = 0;
  int64_t num_timed_by_interval_ = 0;
};

// Size plus FNV-1a of the first and last MiB: recognizes the same video at
// another path without reading all of it. Throws dcslam::Error naming the
// path if it cannot be read.
std::string VideoFingerprint(const std::string& path);

}  // namespace dcslam
