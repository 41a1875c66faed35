#include "slam_frontend/gcp/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagCircle21h7.h>
#include <apriltag/tagCircle49h12.h>
#include <apriltag/tagCustom48h12.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <mutex>
#include <tuple>

#include "colmap_ext/util/check.h"
#include "slam_frontend/gcp/apriltag_refine.h"

namespace dcslam {
namespace {

struct FamilyEntry {
  const char* name;
  apriltag_family_t* (*create)();
  void (*destroy)(apriltag_family_t*);
};

const FamilyEntry kFamilies[] = {
    {"tag16h5", tag16h5_create, tag16h5_destroy},
    {"tag25h9", tag25h9_create, tag25h9_destroy},
    {"tag36h10", tag36h10_create, tag36h10_destroy},
    {"tag36h11", tag36h11_create, tag36h11_destroy},
    {"tagCircle21h7", tagCircle21h7_create, tagCircle21h7_destroy},
    {"tagCircle49h12", tagCircle49h12_create, tagCircle49h12_destroy},
    {"tagCustom48h12", tagCustom48h12_create, tagCustom48h12_destroy},
    {"tagStandard41h12", tagStandard41h12_create, tagStandard41h12_destroy},
    {"tagStandard52h13", tagStandard52h13_create, tagStandard52h13_destroy},
};

// Largest quick-decode table we let libapriltag allocate; it exits or
// crashes rather than failing cleanly when the allocation does not succeed.
constexpr double kMaxDecodeTableBytes = 256.0 * 1024 * 1024;

const FamilyEntry* FindFamily(const std::string& name) {
  for (const FamilyEntry& entry : kFamilies) {
    if (name == entry.name) return &entry;
  }
  return nullptr;
}

std::string SupportedFamiliesString() {
  std::string list;
  for (const FamilyEntry& entry : kFamilies) {
    list += (list.empty() ? "" : ", ") + std::string(entry.name);
  }
  return list;
}

struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* family) const {
    if (family != nullptr) destroy(family);
  }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

FamilyPtr CreateFamily(const std::string& name) {
  const FamilyEntry* entry = FindFamily(name);
  DCSLAM_CHECK(entry != nullptr,
               "Unknown AprilTag family '"
                   << name << "'; supported: " << SupportedFamiliesString());
  FamilyPtr family(entry->create(), FamilyDeleter{entry->destroy});
  DCSLAM_CHECK(family != nullptr, "Could not create AprilTag family " << name);
  return family;
}

// Same size formula as libapriltag 3.3's quick_decode_init (3 x capacity
// entries of 16 bytes).
double DecodeTableBytes(const apriltag_family_t& family, int max_hamming) {
  const double codes = family.ncodes;
  const double bits = family.nbits;
  double capacity = codes;
  if (max_hamming >= 1) capacity += codes * bits;
  if (max_hamming >= 2) capacity += codes * bits * (bits - 1);
  return 3.0 * capacity * 16.0;
}

struct DetectorDeleter {
  void operator()(apriltag_detector_t* detector) const {
    apriltag_detector_destroy(detector);
  }
};

struct DetectionsDeleter {
  void operator()(zarray_t* detections) const {
    apriltag_detections_destroy(detections);
  }
};

// Debian's libapriltag.so exports no image_u8_* functions; this is what
// image_u8_destroy does (apriltag_to_image calloc()s the struct and buffer).
struct ImageDeleter {
  void operator()(image_u8_t* image) const {
    if (image == nullptr) return;
    std::free(image->buf);
    std::free(image);
  }
};

// Side of libapriltag's decimated quad image (image_u8_decimate).
int QuadImageSide(int side, double quad_decimate) {
  if (quad_decimate == 1.5) return side / 3 * 2;
  return 1 + (side - 1) / static_cast<int>(quad_decimate);
}

// libapriltag 3.3 crashes in apriltag_quad_thresh when the quad image is
// at most 2 pixels high or 1 wide (probed on all sizes up to 40x40 and
// 1000x40); from 3x3 on it never did. Such images cannot hold a tag.
constexpr int kMinQuadImageSide = 4;

// First bitmap cell of the detection square, rounded as apriltag_to_image
// rounds its border_start.
int BorderStart(const AprilTagFamilyInfo& info) {
  return (info.total_width - info.width_at_border) / 2;
}

Eigen::Vector2d ToColmap(const double p[2]) {
  return Eigen::Vector2d(p[0] + kColmapFromAprilTagPixelOffset,
                         p[1] + kColmapFromAprilTagPixelOffset);
}

}  // namespace

std::vector<std::string> SupportedAprilTagFamilies() {
  std::vector<std::string> names;
  for (const FamilyEntry& entry : kFamilies) names.push_back(entry.name);
  return names;
}

void AprilTagDetectorOptions::Check() const {
  DCSLAM_CHECK(FindFamily(family) != nullptr,
               "Unknown AprilTag family '"
                   << family << "'; supported: " << SupportedFamiliesString());
  DCSLAM_CHECK(quad_decimate == 1.0 || quad_decimate == 1.5 ||
                   (quad_decimate >= 2.0 && quad_decimate <= 64.0 &&
                    quad_decimate == std::floor(quad_decimate)),
               "AprilTag quad_decimate must be 1, 1.5 or an integer in "
               "[2, 64] (libapriltag truncates other values), got "
                   << quad_decimate);
  DCSLAM_CHECK(std::isfinite(quad_sigma) && std::abs(quad_sigma) <= 10.0,
               "AprilTag quad_sigma must be in [-10, 10], got " << quad_sigma);
  DCSLAM_CHECK(num_threads >= 1 && num_threads <= 256,
               "AprilTag num_threads must be in [1, 256], got " << num_threads);
  DCSLAM_CHECK(
      std::isfinite(decode_sharpening) && decode_sharpening >= 0.0,
      "AprilTag decode_sharpening must be >= 0, got " << decode_sharpening);
  DCSLAM_CHECK(max_hamming >= 0 && max_hamming <= 2,
               "AprilTag max_hamming must be in [0, 2], got " << max_hamming);
  DCSLAM_CHECK(
      std::isfinite(min_decision_margin) && min_decision_margin >= 0,
      "AprilTag min_decision_margin must be >= 0, got " << min_decision_margin);
}

struct AprilTagDetector::Impl {
  AprilTagDetectorOptions options;
  // Declared before detector: the detector frees the family's decode table
  // and must go first.
  FamilyPtr family;
  std::unique_ptr<apriltag_detector_t, DetectorDeleter> detector;
  std::mutex mutex;  // libapriltag's detector is not reentrant.
};

AprilTagDetector::AprilTagDetector(const AprilTagDetectorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  impl_->options = options;
  impl_->family = CreateFamily(options.family);
  const double table_bytes =
      DecodeTableBytes(*impl_->family, options.max_hamming);
  DCSLAM_CHECK(table_bytes <= kMaxDecodeTableBytes,
               "AprilTag family " << options.family << " with max_hamming "
                                  << options.max_hamming << " needs a "
                                  << table_bytes / (1024 * 1024)
                                  << " MiB decode table; lower max_hamming");
  impl_->detector.reset(apriltag_detector_create());
  DCSLAM_CHECK(impl_->detector != nullptr,
               "Could not create the AprilTag detector");
  apriltag_detector_t* td = impl_->detector.get();
  td->quad_decimate = static_cast<float>(options.quad_decimate);
  td->quad_sigma = static_cast<float>(options.quad_sigma);
  td->nthreads = options.num_threads;
  td->refine_edges = options.refine_edges;
  td->decode_sharpening = options.decode_sharpening;
  td->debug = false;
  apriltag_detector_add_family_bits(td, impl_->family.get(),
                                    options.max_hamming);
  // libapriltag only reports a failed table allocation through impl.
  DCSLAM_CHECK(
      impl_->family->impl != nullptr,
      "Could not allocate the AprilTag decode table for " << options.family);
}

AprilTagDetector::~AprilTagDetector() = default;
AprilTagDetector::AprilTagDetector(AprilTagDetector&&) noexcept = default;
AprilTagDetector& AprilTagDetector::operator=(AprilTagDetector&&) noexcept =
    default;

const AprilTagDetectorOptions& AprilTagDetector::options() const {
  DCSLAM_CHECK(impl_ != nullptr, "AprilTagDetector used after being moved");
  return impl_->options;
}

std::vector<AprilTagDetection> AprilTagDetector::Detect(
    const cv::Mat& gray8) const {
  DCSLAM_CHECK(impl_ != nullptr, "AprilTagDetector used after being moved");
  DCSLAM_CHECK(!gray8.empty(), "AprilTag detection needs a non-empty image");
  DCSLAM_CHECK(gray8.type() == CV_8UC1,
               "AprilTag detection needs an 8-bit grayscale (CV_8UC1) image, "
               "got type "
                   << cv::typeToString(gray8.type()));
  if (QuadImageSide(gray8.cols, impl_->options.quad_decimate) <
          kMinQuadImageSide ||
      QuadImageSide(gray8.rows, impl_->options.quad_decimate) <
          kMinQuadImageSide) {
    return {};
  }
  // With quad_decimate 1 and quad_sigma != 0, libapriltag blurs the input
  // buffer in place; work on a copy then so that gray8 stays untouched
  // (the edge re-fit below reads the unblurred gray8).
  const bool blurs_in_place =
      impl_->options.quad_decimate == 1.0 && impl_->options.quad_sigma != 0.0;
  const cv::Mat input = blurs_in_place ? gray8.clone() : gray8;
  image_u8_t image = {input.cols, input.rows, static_cast<int32_t>(input.step),
                      const_cast<uint8_t*>(input.ptr<uint8_t>())};

  std::vector<AprilTagDetection> result;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    std::unique_ptr<zarray_t, DetectionsDeleter> detections(
        apriltag_detector_detect(impl_->detector.get(), &image));
    DCSLAM_CHECK(detections != nullptr, "AprilTag detection failed");
    for (int i = 0; i < zarray_size(detections.get()); ++i) {
      apriltag_detection_t* det = nullptr;
      zarray_get(detections.get(), i, &det);
      if (det->decision_margin < impl_->options.min_decision_margin) continue;
      AprilTagDetection detection;
      detection.id = det->id;
      detection.hamming = det->hamming;
      detection.decision_margin = det->decision_margin;
      detection.center = ToColmap(det->c);
      for (int k = 0; k < 4; ++k) detection.corners[k] = ToColmap(det->p[k]);
      if (impl_->options.subpixel_refine &&
          RefineAprilTagCorners(
              gray8, impl_->family->width_at_border,
              impl_->family->reversed_border, &detection.corners,
              impl_->options.srgb_input ? &SrgbToLinearTable() : nullptr)) {
        detection.subpixel_refined = true;
        detection.center = QuadCenter(detection.corners);
      }
      result.push_back(detection);
    }
  }
  std::sort(result.begin(), result.end(),
            [](const AprilTagDetection& a, const AprilTagDetection& b) {
              return std::make_tuple(a.id, a.center.x(), a.center.y()) <
                     std::make_tuple(b.id, b.center.x(), b.center.y());
            });
  return result;
}

AprilTagFamilyInfo GetFamilyInfo(const std::string& family) {
  const FamilyPtr fam = CreateFamily(family);
  AprilTagFamilyInfo info;
  info.total_width = fam->total_width;
  info.width_at_border = fam->width_at_border;
  info.reversed_border = fam->reversed_border;
  info.num_codes = static_cast<int>(fam->ncodes);
  return info;
}

cv::Mat AprilTagBitmap(const std::string& family, int id) {
  const FamilyPtr fam = CreateFamily(family);
  DCSLAM_CHECK(id >= 0 && id < static_cast<int>(fam->ncodes),
               "AprilTag id " << id << " out of range for " << family
                              << " (ids 0.." << fam->ncodes - 1 << ")");
  const std::unique_ptr<image_u8_t, ImageDeleter> image(
      apriltag_to_image(fam.get(), id));
  DCSLAM_CHECK(image != nullptr, "Could not render AprilTag " << id);
  cv::Mat bitmap(image->height, image->width, CV_8UC1);
  for (int r = 0; r < image->height; ++r) {
    std::copy_n(image->buf + r * image->stride, image->width,
                bitmap.ptr<uint8_t>(r));
  }
  return bitmap;
}

std::array<Eigen::Vector2d, 4> AprilTagCornersInBitmap(
    const std::string& family) {
  const AprilTagFamilyInfo info = GetFamilyInfo(family);
  const double lo = BorderStart(info);
  const double hi = lo + info.width_at_border;
  return {Eigen::Vector2d(lo, hi), Eigen::Vector2d(hi, hi),
          Eigen::Vector2d(hi, lo), Eigen::Vector2d(lo, lo)};
}

std::array<Eigen::Vector3d, 4> AprilTagCornersInTagFrame(double tag_size_m) {
  DCSLAM_CHECK(tag_size_m > 0, "AprilTag size must be > 0, got " << tag_size_m);
  const double h = 0.5 * tag_size_m;
  return {Eigen::Vector3d(-h, h, 0), Eigen::Vector3d(h, h, 0),
          Eigen::Vector3d(h, -h, 0), Eigen::Vector3d(-h, -h, 0)};
}

Eigen::Vector2d TagPlaneToBitmap(const AprilTagFamilyInfo& info,
                                 double tag_size_m,
                                 const Eigen::Vector2d& tag_xy) {
  DCSLAM_CHECK(tag_size_m > 0, "AprilTag size must be > 0, got " << tag_size_m);
  DCSLAM_CHECK(
      info.width_at_border > 0 && info.total_width >= info.width_at_border,
      "Invalid AprilTagFamilyInfo");
  const double cells_per_m = info.width_at_border / tag_size_m;
  const double center = BorderStart(info) + 0.5 * info.width_at_border;
  return Eigen::Vector2d::Constant(center) + cells_per_m * tag_xy;
}

}  // namespace dcslam
