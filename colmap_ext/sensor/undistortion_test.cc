#include "colmap_ext/sensor/undistortion.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace dcslam {
namespace {

namespace fs = std::filesystem;

// Smooth test pattern over COLMAP pixel coordinates; period 24 px keeps
// bilinear interpolation error well below the 0.5 px shift signal.
double Pattern(double x, double y) {
  return 128.0 +
         90.0 * std::sin(2 * M_PI * x / 32) * std::sin(2 * M_PI * y / 32);
}

// Image of `camera` whose pixels see Pattern() drawn in `pattern_camera`.
cv::Mat RenderThrough(const Camera& camera, const Camera& pattern_camera,
                      int type) {
  cv::Mat image(static_cast<int>(camera.height), static_cast<int>(camera.width),
                CV_32FC1);
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const Eigen::Vector2d p = UndistortPoint(
          Eigen::Vector2d(c + 0.5, r + 0.5), camera, pattern_camera);
      image.at<float>(r, c) = static_cast<float>(Pattern(p.x(), p.y()));
    }
  }
  cv::Mat converted;
  image.convertTo(converted, type);
  return converted;
}

Camera MakeCamera(CameraModelId model_id, std::vector<double> params,
                  uint64_t width, uint64_t height) {
  Camera camera;
  camera.camera_id = 1;
  camera.model_id = model_id;
  camera.width = width;
  camera.height = height;
  camera.params = std::move(params);
  return camera;
}

Camera OpenCVCamera() {
  return MakeCamera(CameraModelId::kOpenCV,
                    {260, 262, 161.3, 118.9, -0.28, 0.09, 0.0008, -0.0005}, 320,
                    240);
}

TEST(UndistortCameraOptions, Check) {
  UndistortCameraOptions options;
  EXPECT_NO_THROW(options.Check());
  options.blank_pixels = 1.5;
  EXPECT_THROW(options.Check(), Error);
  options = UndistortCameraOptions();
  options.max_image_size = 0;
  EXPECT_THROW(options.Check(), Error);
  options = UndistortCameraOptions();
  options.roi_min_x = 0.6;
  options.roi_max_x = 0.5;
  EXPECT_THROW(options.Check(), Error);
  options = UndistortCameraOptions();
  options.min_scale = 3;
  EXPECT_THROW(options.Check(), Error);
}

TEST(UndistortCamera, PinholeIsUnchanged) {
  const Camera pinhole =
      MakeCamera(CameraModelId::kPinhole, {100, 101, 30.5, 20.5}, 64, 48);
  const Camera undistorted = UndistortCamera(UndistortCameraOptions(), pinhole);
  EXPECT_EQ(undistorted, pinhole);
}

TEST(UndistortCamera, BlankPixelsBracketTheImage) {
  const Camera camera = OpenCVCamera();
  UndistortCameraOptions no_blank;
  UndistortCameraOptions all_pixels;
  all_pixels.blank_pixels = 1;
  const Camera cropped = UndistortCamera(no_blank, camera);
  const Camera full = UndistortCamera(all_pixels, camera);
  EXPECT_EQ(cropped.model_id, CameraModelId::kPinhole);
  // Barrel distortion: keeping every pixel needs a larger canvas.
  EXPECT_GT(full.width, cropped.width);
  EXPECT_GT(full.height, cropped.height);
  // Every distorted border pixel lands inside the "all pixels" image.
  for (double x = 0.5; x < camera.width; x += 1) {
    for (const double y : {0.5, camera.height - 0.5}) {
      const Eigen::Vector2d p = UndistortPoint({x, y}, camera, full);
      EXPECT_GE(p.x(), -1e-6);
      EXPECT_LE(p.x(), full.width + 1e-6);
      EXPECT_GE(p.y(), -1e-6);
      EXPECT_LE(p.y(), full.height + 1e-6);
    }
  }
}

TEST(UndistortPoint, InverseOfDistortPoint) {
  const Camera camera = OpenCVCamera();
  const Camera undistorted = UndistortCamera(UndistortCameraOptions(), camera);
  for (double y = 0; y <= camera.height; y += 24) {
    for (double x = 0; x <= camera.width; x += 32) {
      const Eigen::Vector2d p = UndistortPoint({x, y}, camera, undistorted);
      const Eigen::Vector2d q = DistortPoint(p, undistorted, camera);
      EXPECT_NEAR(q.x(), x, 1e-8);
      EXPECT_NEAR(q.y(), y, 1e-8);
    }
  }
}

// COLMAP pixel (c + 0.5, r + 0.5) is OpenCV pixel (c, r).
TEST(WarpImage, HalfPixelConvention) {
  const Camera source =
      MakeCamera(CameraModelId::kPinhole, {10, 10, 4, 3}, 8, 6);
  cv::Mat image(6, 8, CV_32FC1);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 8; ++c) image.at<float>(r, c) = 10.0f * c + 100.0f * r;
  }

  // Identity warp reproduces the image. As in COLMAP, the last row and column
  // lack a right / bottom neighbour for bilinear sampling and become 0.
  cv::Mat same;
  WarpImageBetweenCameras(source, source, image, &same);
  ASSERT_EQ(same.size(), image.size());
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 8; ++c) {
      const float expected = (r < 5 && c < 7) ? image.at<float>(r, c) : 0.0f;
      EXPECT_NEAR(same.at<float>(r, c), expected, 1e-4) << r << " " << c;
    }
  }

  // Principal point moved right by half a pixel: target pixel c samples the
  // source at OpenCV x = c - 0.5, i.e. the mean of columns c - 1 and c.
  Camera shifted = source;
  shifted.params[2] = 4.5;
  cv::Mat half;
  WarpImageBetweenCameras(source, shifted, image, &half);
  for (int r = 0; r < 5; ++r) {
    EXPECT_EQ(half.at<float>(r, 0), 0.0f);
    for (int c = 1; c < 8; ++c) {
      EXPECT_NEAR(half.at<float>(r, c), 10.0f * (c - 0.5f) + 100.0f * r, 1e-3)
          << r << " " << c;
    }
  }
}

TEST(WarpImage, SmallTargetIsRenderedAtSourceSize) {
  const Camera source =
      MakeCamera(CameraModelId::kPinhole, {80, 80, 40, 30}, 80, 60);
  Camera target = source;
  target.Rescale(0.25);
  const cv::Mat image = RenderThrough(source, target, CV_32FC1);
  cv::Mat warped;
  WarpImageBetweenCameras(source, target, image, &warped);
  ASSERT_EQ(warped.cols, 20);
  ASSERT_EQ(warped.rows, 15);
  // Pattern period is 32 target px here; area averaging over 4x4 source
  // pixels only damps it slightly.
  for (int r = 2; r < 13; ++r) {
    for (int c = 2; c < 18; ++c) {
      EXPECT_NEAR(warped.at<float>(r, c), Pattern(c + 0.5, r + 0.5), 8.0);
    }
  }
}

// Undistorting an image rendered through the distorted model reproduces the
// pattern rendered directly in the pinhole camera.
TEST(UndistortImage, ReproducesPinholeRendering) {
  const Camera camera = OpenCVCamera();
  const Camera pinhole = UndistortCamera(UndistortCameraOptions(), camera);
  const cv::Mat distorted = RenderThrough(camera, pinhole, CV_32FC1);

  cv::Mat undistorted;
  Camera undistorted_camera;
  UndistortImage(UndistortCameraOptions(), distorted, camera, &undistorted,
                 &undistorted_camera);
  EXPECT_EQ(undistorted_camera, pinhole);
  ASSERT_EQ(undistorted.cols, static_cast<int>(pinhole.width));
  ASSERT_EQ(undistorted.rows, static_cast<int>(pinhole.height));

  double sum = 0, sum_shifted = 0, max_error = 0;
  int count = 0;
  for (int r = 2; r + 2 < undistorted.rows; ++r) {
    for (int c = 2; c + 2 < undistorted.cols; ++c) {
      const double value = undistorted.at<float>(r, c);
      const double error = std::abs(value - Pattern(c + 0.5, r + 0.5));
      sum += error;
      sum_shifted += std::abs(value - Pattern(c + 1.0, r + 1.0));
      max_error = std::max(max_error, error);
      ++count;
    }
  }
  ASSERT_GT(count, 0);
  std::cout << "[render] mean |error| " << sum / count << ", max " << max_error
            << ", mean |error| if shifted 0.5 px " << sum_shifted / count
            << "\n";
  EXPECT_LT(sum / count, 0.5);
  EXPECT_LT(max_error, 3.0);
  // A half-pixel convention error would be an order of magnitude larger.
  EXPECT_GT(sum_shifted / count, 5.0);
  EXPECT_THROW(
      UndistortImage(UndistortCameraOptions(), cv::Mat(10, 10, CV_8UC1), camera,
                     &undistorted, &undistorted_camera),
      Error);
}

////////////////////////////////////////////////////////////////////////////////
// Against the colmap binary (COLMAP 3.8 on Debian).

bool ColmapAvailable() {
  return std::system("command -v colmap > /dev/null 2>&1") == 0;
}

fs::path MakeTempDir(const std::string& tag) {
  const auto stamp =
      std::chrono::steady_clock::now().time_since_epoch().count();
  const fs::path dir = fs::temp_directory_path() /
                       ("dcslam_" + tag + "_" + std::to_string(stamp));
  fs::create_directories(dir);
  return dir;
}

// COLMAP's cameras.bin: uint64 count, then per camera uint32 id, int32
// model, uint64 width, uint64 height, double params[].
Camera ReadSingleCameraBinary(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  EXPECT_TRUE(file.is_open()) << path;
  uint64_t count = 0;
  file.read(reinterpret_cast<char*>(&count), sizeof(count));
  EXPECT_EQ(count, 1u);
  Camera camera;
  int32_t model = -1;
  file.read(reinterpret_cast<char*>(&camera.camera_id), sizeof(uint32_t));
  file.read(reinterpret_cast<char*>(&model), sizeof(model));
  file.read(reinterpret_cast<char*>(&camera.width), sizeof(uint64_t));
  file.read(reinterpret_cast<char*>(&camera.height), sizeof(uint64_t));
  camera.model_id = static_cast<CameraModelId>(model);
  camera.params.resize(CameraModelNumParams(camera.model_id));
  file.read(reinterpret_cast<char*>(camera.params.data()),
            camera.params.size() * sizeof(double));
  EXPECT_TRUE(file.good());
  return camera;
}

struct ColmapResult {
  Camera camera;
  cv::Mat image;
};

// Runs `colmap image_undistorter` on a one-image text model.
ColmapResult RunColmapUndistorter(const Camera& camera,
                                  const UndistortCameraOptions& options,
                                  const cv::Mat& image) {
  const fs::path root = MakeTempDir("undistort");
  fs::create_directories(root / "model");
  fs::create_directories(root / "images");
  cv::imwrite((root / "images" / "img.png").string(), image);
  {
    std::ofstream cameras(root / "model" / "cameras.txt");
    cameras << std::setprecision(17) << "1 " << camera.ModelName() << " "
            << camera.width << " " << camera.height;
    for (const double p : camera.params) cameras << " " << p;
    cameras << "\n";
    std::ofstream(root / "model" / "images.txt")
        << "1 1 0 0 0 0 0 0 1 img.png\n\n";
    std::ofstream(root / "model" / "points3D.txt");
  }
  std::ostringstream command;
  command << std::setprecision(17) << "colmap image_undistorter"
          << " --image_path " << root / "images"
          << " --input_path " << root / "model"
          << " --output_path " << root / "out"
          << " --output_type COLMAP --blank_pixels " << options.blank_pixels
          << " --min_scale " << options.min_scale << " --max_scale "
          << options.max_scale << " --max_image_size " << options.max_image_size
          << " --roi_min_x " << options.roi_min_x << " --roi_min_y "
          << options.roi_min_y << " --roi_max_x " << options.roi_max_x
          << " --roi_max_y " << options.roi_max_y << " > " << root / "log.txt"
          << " 2>&1";
  const int status = std::system(command.str().c_str());
  EXPECT_EQ(status, 0) << command.str();
  ColmapResult result;
  // COLMAP 3.8 writes the undistorted model in binary.
  result.camera =
      ReadSingleCameraBinary(root / "out" / "sparse" / "cameras.bin");
  result.image = cv::imread((root / "out" / "images" / "img.png").string(),
                            cv::IMREAD_GRAYSCALE);
  fs::remove_all(root);
  return result;
}

struct ColmapCase {
  std::string label;
  Camera camera;
  UndistortCameraOptions options;
};

std::vector<ColmapCase> ColmapCases() {
  using Id = CameraModelId;
  const UndistortCameraOptions defaults;
  UndistortCameraOptions all_pixels;
  all_pixels.blank_pixels = 1;
  UndistortCameraOptions half_limited;
  half_limited.blank_pixels = 0.5;
  half_limited.max_image_size = 200;
  UndistortCameraOptions roi;
  roi.roi_min_x = 0.1;
  roi.roi_min_y = 0.2;
  roi.roi_max_x = 0.8;
  roi.roi_max_y = 0.9;
  UndistortCameraOptions roi_small = roi;
  roi_small.max_image_size = 100;
  return {
      {"OPENCV", OpenCVCamera(), defaults},
      {"OPENCV blank 1", OpenCVCamera(), all_pixels},
      {"OPENCV blank 0.5 max 200", OpenCVCamera(), half_limited},
      {"OPENCV roi", OpenCVCamera(), roi},
      {"RADIAL", MakeCamera(Id::kRadial, {250, 160, 120, -0.2, 0.05}, 320, 240),
       defaults},
      {"SIMPLE_RADIAL",
       MakeCamera(Id::kSimpleRadial, {250, 158.2, 121.7, 0.12}, 320, 240),
       all_pixels},
      {"FULL_OPENCV",
       MakeCamera(Id::kFullOpenCV,
                  {250, 252, 160, 120, -0.25, 0.07, 0.001, -0.001, 0.01, 0.02,
                   0.005, 0.001},
                  320, 240),
       defaults},
      {"OPENCV_FISHEYE",
       MakeCamera(Id::kOpenCVFisheye,
                  {180, 181, 160, 120, 0.04, -0.01, 0.002, -0.0005}, 320, 240),
       defaults},
      {"FOV", MakeCamera(Id::kFOV, {200, 201, 160, 120, 0.9}, 320, 240),
       defaults},
      {"SIMPLE_RADIAL_FISHEYE",
       MakeCamera(Id::kSimpleRadialFisheye, {190, 160, 120, 0.05}, 320, 240),
       defaults},
      {"RADIAL_FISHEYE",
       MakeCamera(Id::kRadialFisheye, {190, 160, 120, 0.05, -0.01}, 320, 240),
       all_pixels},
      {"THIN_PRISM_FISHEYE",
       MakeCamera(Id::kThinPrismFisheye,
                  {190, 191, 160, 120, 0.04, -0.01, 0.001, -0.0005, 0.002,
                   -0.0003, 0.0005, -0.0004},
                  320, 240),
       defaults},
      {"RADIAL roi max 100",
       MakeCamera(Id::kRadial, {250, 160, 120, -0.2, 0.05}, 320, 240),
       roi_small},
      // image_undistorter leaves IsUndistorted() cameras untouched, whatever
      // the options (UndistortReconstruction skips them).
      {"PINHOLE roi (kept)",
       MakeCamera(Id::kPinhole, {250, 251, 160, 120}, 320, 240), roi},
      {"SIMPLE_PINHOLE max 100 (kept)",
       MakeCamera(Id::kSimplePinhole, {250, 160, 120}, 320, 240), roi_small},
  };
}

TEST(UndistortCamera, MatchesColmapBinary) {
  if (!ColmapAvailable()) GTEST_SKIP() << "colmap not on PATH";
  const cv::Mat image = RenderThrough(OpenCVCamera(), OpenCVCamera(), CV_8UC1);
  double max_param_diff = 0;
  for (const ColmapCase& test_case : ColmapCases()) {
    SCOPED_TRACE(test_case.label);
    cv::Mat resized;
    cv::resize(image, resized,
               cv::Size(static_cast<int>(test_case.camera.width),
                        static_cast<int>(test_case.camera.height)));
    const ColmapResult colmap =
        RunColmapUndistorter(test_case.camera, test_case.options, resized);
    const Camera ours =
        test_case.camera.IsUndistorted()
            ? test_case.camera
            : UndistortCamera(test_case.options, test_case.camera);
    EXPECT_EQ(colmap.camera.model_id, ours.model_id);
    EXPECT_EQ(ours.width, colmap.camera.width);
    EXPECT_EQ(ours.height, colmap.camera.height);
    ASSERT_EQ(ours.params.size(), colmap.camera.params.size());
    double diff = 0;
    for (size_t i = 0; i < ours.params.size(); ++i) {
      diff = std::max(diff, std::abs(ours.params[i] - colmap.camera.params[i]));
    }
    EXPECT_LT(diff, 1e-6) << ours << " vs " << colmap.camera;
    max_param_diff = std::max(max_param_diff, diff);
    std::cout << "[colmap] " << test_case.label << ": " << ours.width << "x"
              << ours.height << " max |param diff| " << diff << "\n";
  }
  std::cout << "[colmap] overall max |param diff| " << max_param_diff << "\n";
}

// Our UndistortImage against the image colmap writes. COLMAP 3.8 warps at
// source size and rescales with FreeImage, so only near-equality is expected.
TEST(UndistortImage, MatchesColmapBinary) {
  if (!ColmapAvailable()) GTEST_SKIP() << "colmap not on PATH";
  const Camera camera = OpenCVCamera();
  const Camera pinhole = UndistortCamera(UndistortCameraOptions(), camera);
  const cv::Mat distorted = RenderThrough(camera, pinhole, CV_8UC1);
  const ColmapResult colmap =
      RunColmapUndistorter(camera, UndistortCameraOptions(), distorted);
  cv::Mat ours;
  Camera ours_camera;
  UndistortImage(UndistortCameraOptions(), distorted, camera, &ours,
                 &ours_camera);
  ASSERT_EQ(colmap.image.size(), ours.size());
  double sum = 0, sum_truth_colmap = 0, sum_truth_ours = 0;
  int count = 0;
  for (int r = 2; r + 2 < ours.rows; ++r) {
    for (int c = 2; c + 2 < ours.cols; ++c) {
      const double truth = Pattern(c + 0.5, r + 0.5);
      sum += std::abs(ours.at<uint8_t>(r, c) - colmap.image.at<uint8_t>(r, c));
      sum_truth_colmap += std::abs(colmap.image.at<uint8_t>(r, c) - truth);
      sum_truth_ours += std::abs(ours.at<uint8_t>(r, c) - truth);
      ++count;
    }
  }
  std::cout << "[colmap] image mean |ours - colmap| " << sum / count
            << ", mean |colmap - truth| " << sum_truth_colmap / count
            << ", mean |ours - truth| " << sum_truth_ours / count << "\n";
  EXPECT_LT(sum / count, 3.0);
  EXPECT_LT(sum_truth_ours / count, 1.0);
}

}  // namespace
}  // namespace dcslam
