#include "importers/video/video_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/videoio.hpp>
#include <vector>

#include "colmap_ext/util/check.h"

namespace dcslam {

VideoReader::VideoReader(std::string path) : path_(std::move(path)) { Open(); }

VideoReader::~VideoReader() = default;

void VideoReader::Open() {
  capture_ = std::make_unique<cv::VideoCapture>(path_, cv::CAP_FFMPEG);
  DCSLAM_CHECK(capture_->isOpened(),
               path_ << ": cannot open as a video (OpenCV's FFmpeg "
                        "backend does not read it)");
  last_ns_.reset();
}

bool VideoReader::Read(cv::Mat* image, int64_t* pts_ns) {
  if (!capture_->read(*image) || image->empty()) return false;
  const double msec = capture_->get(cv::CAP_PROP_POS_MSEC);
  if (msec == 0.0 && last_ns_ && *last_ns_ > 0) {
    *pts_ns = *last_ns_ + (interval_ns_ > 0 ? interval_ns_ : NominalNs());
    ++num_timed_by_interval_;
  } else {
    *pts_ns = std::llround(msec * 1e6);
    if (last_ns_ && *pts_ns > *last_ns_) interval_ns_ = *pts_ns - *last_ns_;
  }
  last_ns_ = *pts_ns;
  return true;
}

// OpenCV seeks by frame number derived from the nominal rate, which
// variable-rate video breaks, so the frame landed on is checked and the
// seek backed off until it is early.
void VideoReader::ReadThrough(int64_t target_ns, cv::Mat* image,
                              int64_t* pts_ns) {
  double margin_ms = 1000.0;
  for (;;) {
    const double seek_ms = 1e-6 * static_cast<double>(target_ns) - margin_ms;
    bool landed = false;
    if (seek_ms <= 0.0) {
      Open();
      landed = Read(image, pts_ns);
    } else if (capture_->set(cv::CAP_PROP_POS_MSEC, seek_ms)) {
      last_ns_.reset();  // A 0 right after a seek is taken as given.
      landed = Read(image, pts_ns);
    }
    if (landed && *pts_ns <= target_ns) break;
    DCSLAM_CHECK(seek_ms > 0.0, path_ << ": cannot find the frame at "
                                      << target_ns << " ns to resume from");
    margin_ms *= 4.0;
  }
  while (*pts_ns < target_ns) {
    DCSLAM_CHECK(Read(image, pts_ns),
                 path_ << ": ends before the frame at " << target_ns
                       << " ns the output was resumed from");
  }
  DCSLAM_CHECK(*pts_ns == target_ns,
               path_ << ": has no frame at " << target_ns
                     << " ns, the last one in the output: the output was "
                        "written from another video (--overwrite 1 starts "
                        "over)");
}

Json VideoReader::Info() const {
  const cv::VideoCapture& c = *capture_;
  Json info = Json::Object();
  info["width"] = static_cast<int64_t>(c.get(cv::CAP_PROP_FRAME_WIDTH));
  info["height"] = static_cast<int64_t>(c.get(cv::CAP_PROP_FRAME_HEIGHT));
  info["container_fps"] = c.get(cv::CAP_PROP_FPS);
  info["frame_count_estimate"] = FrameCountEstimate();
  const int fourcc = static_cast<int>(c.get(cv::CAP_PROP_FOURCC));
  std::string codec;
  for (int i = 0; i < 4; ++i) {
    const char ch = static_cast<char>((fourcc >> (8 * i)) & 0xFF);
    if (ch >= 32 && ch < 127) codec += ch;
  }
  info["codec"] = codec;
  info["orientation_deg"] =
      static_cast<int64_t>(c.get(cv::CAP_PROP_ORIENTATION_META));
  return info;
}

int64_t VideoReader::FrameCountEstimate() const {
  return std::max<int64_t>(
      0, static_cast<int64_t>(capture_->get(cv::CAP_PROP_FRAME_COUNT)));
}

int64_t VideoReader::NominalNs() const {
  const double fps = capture_->get(cv::CAP_PROP_FPS);
  return fps > 0 ? std::llround(1e9 / fps) : 1;
}

std::string VideoFingerprint(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  DCSLAM_CHECK(file.is_open(), path << ": cannot open video");
  file.seekg(0, std::ios::end);
  const int64_t size = file.tellg();
  constexpr int64_t kChunk = 1 << 20;
  uint64_t hash = 14695981039346656037ull;
  std::vector<char> buffer(kChunk);
  for (const int64_t offset :
       {int64_t{0}, std::max<int64_t>(0, size - kChunk)}) {
    file.clear();
    file.seekg(offset);
    file.read(buffer.data(), kChunk);
    for (std::streamsize i = 0; i < file.gcount(); ++i) {
      hash = (hash ^ static_cast<unsigned char>(buffer[i])) * 1099511628211ull;
    }
  }
  char out[64];
  std::snprintf(out, sizeof(out), "%lld:%016llx", static_cast<long long>(size),
                static_cast<unsigned long long>(hash));
  return out;
}

}  // namespace dcslam
