#include "importers/simulator/survey.h"

#include <atomic>
#include <cmath>
#include <exception>
#include <filesystem>
#include <mutex>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/progress.h"
#include "colmap_ext/util/timer.h"
#include "importers/simulator/procedural.h"
#include "importers/simulator/survey_output.h"

namespace dcslam {
namespace {

std::vector<std::pair<double, double>> FailureSpans(
    const CameraFailureOptions& o, const SurveyPath& path, double duration_s) {
  // Centred on passes spread over the survey: losses happen mid-walk.
  std::vector<std::pair<double, double>> spans;
  const auto passes = path.PassTimeSpans();
  for (int i = 0; i < o.num_failures && !passes.empty(); ++i) {
    const double f = (i + 1.0) / (o.num_failures + 1.0);
    const size_t p =
        std::min(passes.size() - 1, static_cast<size_t>(f * passes.size()));
    const double mid = 0.5 * (passes[p].first + passes[p].second) +
                       0.25 * (passes[p].second - passes[p].first) *
                           (f * passes.size() - p - 0.5);
    const double t0 = std::max(0.0, mid - 0.5 * o.duration_s);
    spans.emplace_back(t0, std::min(duration_s, t0 + o.duration_s));
  }
  return spans;
}

double Gain(uint64_t seed, double t_s, const SurveyOptions& o) {
  return 1.0 +
         o.exposure_variation * SmoothNoise1(seed, t_s / o.exposure_period_s);
}

// An object right in front of the lens: a smooth, featureless blur.
void ApplyOcclusion(cv::Mat* image, uint64_t seed) {
  cv::Mat cover(image->size(), image->type(),
                cv::Scalar::all(40 + static_cast<int>(MixBits(seed) % 40)));
  cv::Mat mask(image->size(), CV_32FC1, cv::Scalar(0));
  cv::ellipse(mask, cv::Point(image->cols / 2, image->rows / 2),
              cv::Size(image->cols * 3 / 4, image->rows * 3 / 4), 0, 0, 360,
              cv::Scalar(1.0), cv::FILLED);
  cv::GaussianBlur(mask, mask, cv::Size(0, 0), image->cols / 20.0);
  for (int r = 0; r < image->rows; ++r) {
    for (int c = 0; c < image->cols; ++c) {
      const float a = mask.at<float>(r, c);
      uint8_t* px = image->ptr<uint8_t>(r) + c * image->channels();
      const uint8_t* cv = cover.ptr<uint8_t>(r) + c * image->channels();
      for (int k = 0; k < image->channels(); ++k) {
        px[k] = static_cast<uint8_t>(std::lround((1 - a) * px[k] + a * cv[k]));
      }
    }
  }
}

int CountOrb(const cv::Mat& image) {
  cv::Mat gray = image;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  std::vector<cv::KeyPoint> keypoints;
  cv::ORB::create(2000)->detect(gray, keypoints);
  return static_cast<int>(keypoints.size());
}

// Poses over the exposure for motion blur (one pose without blur).
std::vector<Rigid3d> ExposurePoses(const SurveyPath& path,
                                   const Rigid3d& walker_from_cam, double t_s,
                                   const RenderOptions& render) {
  std::vector<Rigid3d> poses;
  const int n = render.motion_blur_samples;
  for (int k = 0; k < n; ++k) {
    const double dt =
        n == 1 ? 0.0 : render.exposure_time_s * ((k + 0.5) / n - 0.5);
    poses.push_back(
        (path.WorldFromWalker(t_s + dt) * walker_from_cam).Inverse());
  }
  return poses;
}

}  // namespace

SurveyOptions ResolveSurveyOptions(const SurveyOptions& input) {
  SurveyOptions options = input;
  // The path walks the scene's patch; one set of patch options for both.
  options.path.patch_size_x_m = options.scene.patch_size_x_m;
  options.path.patch_size_y_m = options.scene.patch_size_y_m;
  // Unique ground texture where the documentation camera looks (the path
  // plus its footprint), fine terrain where the stereo camera sees detail.
  const double reach = options.path.lead_m + 0.5 * options.path.pass_spacing_m;
  options.scene.ground.near_extent_m =
      std::max(options.scene.patch_size_x_m, options.scene.patch_size_y_m) +
      2.0 * (reach + 1.0);
  options.scene.terrain.near_extent_m =
      options.scene.ground.near_extent_m + 6.0;
  options.Check();
  return options;
}

namespace {

// Jobs in time order, so progress and partial output follow the walk.
std::vector<FrameJob> TimeOrderedJobs(
    const std::vector<int64_t>& loc_times,
    const std::vector<DocumentationFrameTime>& doc_times) {
  std::vector<FrameJob> jobs;
  size_t d = 0;
  auto add_doc = [&]() {
    jobs.push_back({2, static_cast<int>(d), doc_times[d].timestamp_ns,
                    doc_times[d].true_localization_time_ns});
    ++d;
  };
  for (size_t k = 0; k < loc_times.size(); ++k) {
    while (d < doc_times.size() &&
           doc_times[d].true_localization_time_ns <= loc_times[k]) {
      add_doc();
    }
    jobs.push_back({0, static_cast<int>(k), loc_times[k], loc_times[k]});
  }
  while (d < doc_times.size()) add_doc();
  return jobs;
}

// Renders and writes frames; a pure function of the job, so any number of
// threads gives the same bytes.
class FrameRenderer {
 public:
  FrameRenderer(const SurveyOptions& options, const Scene& scene,
                const SurveyPath& path, const SurveyRig& rig,
                const SurveyOutput& output,
                std::vector<std::pair<double, double>> failures)
      : o_(options),
        seed_(static_cast<uint64_t>(options.seed)),
        scene_(scene),
        path_(path),
        rig_(rig),
        output_(output),
        failures_(std::move(failures)),
        loc_rays_(rig.loc_camera),
        doc_rays_(rig.doc_camera) {}

  FrameResult Render(const FrameJob& job) const {
    Timer timer;
    FrameResult result;
    const double t_s = (job.true_time_ns - o_.start_time_ns) * 1e-9;
    if (job.camera == 2) {
      RenderDocumentation(job, t_s, &result);
    } else {
      RenderStereo(job, t_s, &result);
    }
    result.render_s = timer.ElapsedSeconds();
    return result;
  }

  // Renders all jobs on options.num_threads threads; rethrows the first
  // error after stopping the others.
  std::vector<FrameResult> RenderAll(const std::vector<FrameJob>& jobs) const {
    std::vector<FrameResult> results(jobs.size());
    ProgressReporter progress("simulate_survey: frames",
                              static_cast<int64_t>(jobs.size()));
    std::atomic<size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    std::mutex error_mutex;
    auto worker = [&]() {
      for (size_t i = next++; i < jobs.size() && !failed; i = next++) {
        try {
          results[i] = Render(jobs[i]);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (!error) error = std::current_exception();
          failed = true;
        }
        progress.Increment();
      }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < o_.num_threads; ++t) threads.emplace_back(worker);
    worker();
    for (std::thread& t : threads) t.join();
    if (error) std::rethrow_exception(error);
    progress.Finish();
    return results;
  }

 private:
  bool Lost(int camera, double t_s) const {
    if (!o_.failures.Affects(camera)) return false;
    for (const auto& [t0, t1] : failures_) {
      if (t_s >= t0 && t_s < t1) return true;
    }
    return false;
  }

  void RenderDocumentation(const FrameJob& job, double t_s,
                           FrameResult* result) const {
    const bool lost = Lost(2, t_s);
    double gain = Gain(HashCombine(seed_, 2), t_s, o_);
    if (lost && o_.failures.kind == "dark") gain *= 0.02;
    RenderedImage img = RenderImage(
        scene_, doc_rays_,
        ExposurePoses(path_, rig_.WalkerFromCam2(), t_s, o_.doc_render),
        o_.doc_render, gain, HashCombine(seed_, 2000000 + job.index));
    if (lost && o_.failures.kind == "occluded") {
      ApplyOcclusion(&img.image, HashCombine(seed_, 2000000 + job.index));
    }
    result->bytes += output_.WriteImage(
        2, std::to_string(job.timestamp_ns) + "." + o_.doc_image_format,
        img.image, o_.jpeg_quality);
    if (o_.orb_stats_every > 0 && job.index % o_.orb_stats_every == 0) {
      result->orb_keypoints = CountOrb(img.image);
    }
  }

  void RenderStereo(const FrameJob& job, double t_s,
                    FrameResult* result) const {
    const bool lost = Lost(0, t_s);
    double gain = Gain(HashCombine(seed_, 0), t_s, o_);
    if (lost && o_.failures.kind == "dark") gain *= 0.02;
    for (int cam = 0; cam < 2; ++cam) {
      const Rigid3d walker_from_cam =
          cam == 0 ? rig_.walker_from_cam0 : rig_.WalkerFromCam1();
      RenderedImage img =
          RenderImage(scene_, loc_rays_,
                      ExposurePoses(path_, walker_from_cam, t_s, o_.loc_render),
                      o_.loc_render, gain,
                      HashCombine(seed_, 1000000 * (cam + 1) + job.index));
      if (lost && o_.failures.kind == "occluded") {
        ApplyOcclusion(&img.image, HashCombine(seed_, job.index));
      }
      result->bytes += output_.WriteImage(
          cam, std::to_string(job.timestamp_ns) + ".png", img.image, 0);
      // Stereo frames are 10x more frequent: sample them 10x more sparsely.
      if (cam == 0 && o_.orb_stats_every > 0 &&
          job.index % (o_.orb_stats_every * 10) == 0) {
        result->orb_keypoints = CountOrb(img.image);
      }
    }
  }

  const SurveyOptions& o_;
  const uint64_t seed_;
  const Scene& scene_;
  const SurveyPath& path_;
  const SurveyRig& rig_;
  const SurveyOutput& output_;
  const std::vector<std::pair<double, double>> failures_;
  const CameraRays loc_rays_;
  const CameraRays doc_rays_;
};

}  // namespace

Json SimulateSurvey(const SurveyOptions& input) {
  const SurveyOptions options = ResolveSurveyOptions(input);
  DCSLAM_CHECK(!options.output_path.empty(), "--output_path is required");
  const uint64_t seed = static_cast<uint64_t>(options.seed);
  Timer total_timer;
  SurveyOutput output(options.output_path, options.overwrite);
  DCSLAM_LOG(INFO) << "simulate_survey: " << options.preset << " "
                   << options.scene.scene << " seed " << options.seed << " -> "
                   << options.output_path;

  // Site, motion, rig and clocks.
  Timer scene_timer;
  const std::unique_ptr<Scene> scene = Scene::Create(options.scene, seed);
  const double scene_s = scene_timer.ElapsedSeconds();
  const SurveyPath path(options.path, HashCombine(seed, 0x9a7));
  const SurveyRig rig = CreateSurveyRig(options.rig, HashCombine(seed, 0x51a));
  SurveyTruth truth;
  truth.scene = scene.get();
  truth.path = &path;
  truth.rig = &rig;
  truth.duration_s = path.DurationS();
  if (options.max_duration_s > 0.0) {
    truth.duration_s = std::min(truth.duration_s, options.max_duration_s);
  }
  truth.loc_times = LocalizationFrameTimestamps(
      options.rig, options.start_time_ns, truth.duration_s);
  truth.doc_times =
      DocumentationFrameTimes(options.rig, options.start_time_ns,
                              truth.duration_s, HashCombine(seed, 0xd0c));
  DCSLAM_CHECK(truth.loc_times.size() >= 2 && !truth.doc_times.empty(),
               "the survey is too short to render any frame ("
                   << truth.duration_s << " s)");
  truth.doc_ext = "." + options.doc_image_format;
  truth.failures = FailureSpans(options.failures, path, truth.duration_s);

  const std::vector<FrameJob> jobs =
      TimeOrderedJobs(truth.loc_times, truth.doc_times);
  Timer render_timer;
  const FrameRenderer renderer(options, *scene, path, rig, output,
                               truth.failures);
  const std::vector<FrameResult> results = renderer.RenderAll(jobs);
  const double render_s = render_timer.ElapsedSeconds();
  output.WriteTruth(options, truth);

  // Report: what was rendered, how fast, and how feature-rich it is.
  Json report;
  report["command"] = "simulate_survey";
  report["preset"] = options.preset;
  report["scene"] = options.scene.scene;
  report["seed"] = static_cast<int64_t>(options.seed);
  report["duration_s"] = truth.duration_s;
  report["path_length_m"] = path.LengthM();
  report["num_passes"] = static_cast<int64_t>(path.NumPasses());
  report["num_localization_frames"] =
      static_cast<int64_t>(truth.loc_times.size());
  report["num_documentation_frames"] =
      static_cast<int64_t>(truth.doc_times.size());
  report["num_tags"] = static_cast<int64_t>(scene->tags().size());
  report["num_objects"] = static_cast<int64_t>(scene->shapes().size());
  report["failure_spans_s"] = FailureSpansJson(truth.failures);
  report["failure_camera"] = options.failures.camera;
  report["auto_exposure"] = scene->auto_exposure();
  report["scene_build_s"] = scene_s;
  report["render_wall_s"] = render_s;
  report["total_wall_s"] = total_timer.ElapsedSeconds();
  report["num_threads"] = static_cast<int64_t>(options.num_threads);
  report["cameras"] = CameraStatsJson(jobs, results, rig);
  output.WriteReport(report);
  return report;
}

}  // namespace dcslam
