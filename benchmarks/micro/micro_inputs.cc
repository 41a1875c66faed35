#include "benchmarks/micro/micro_inputs.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "colmap_ext/util/check.h"

namespace dcslam {

void MicroInputsOptions::Check() const {
  DCSLAM_CHECK(start_time_s >= 0.0,
               "MicroInputs.start_time_s must be >= 0, got " << start_time_s);
  DCSLAM_CHECK(num_stereo_frames >= 1 && num_stereo_frames <= 100,
               "MicroInputs.num_stereo_frames must be in [1, 100], got "
                   << num_stereo_frames);
}

MicroInputs::MicroInputs(const MicroInputsOptions& options)
    : options_(options) {
  options_.Check();
}

MicroInputs::SiteData& MicroInputs::site() {
  if (site_) return *site_;
  SurveyOptions survey;
  ApplySurveyPreset("small", survey.scene.scene, &survey);
  survey.seed = static_cast<int>(options_.seed);
  auto site = std::make_unique<SiteData>();
  site->options = ResolveSurveyOptions(survey);
  site->scene = Scene::Create(site->options.scene, options_.seed);
  site->path = std::make_unique<SurveyPath>(site->options.path, options_.seed);
  site->rig = CreateSurveyRig(site->options.rig, options_.seed);
  const double last_s =
      options_.start_time_s +
      options_.num_stereo_frames / site->rig.options.loc_rate_hz;
  DCSLAM_CHECK(last_s <= site->path->DurationS(),
               "MicroInputs: frames up to t = "
                   << last_s << " s run past the survey path ("
                   << site->path->DurationS() << " s)");
  site_ = std::move(site);
  return *site_;
}

cv::Mat MicroInputs::Render(const CameraRays& rays, const RenderOptions& render,
                            const Rigid3d& walker_from_cam, double t_s,
                            uint64_t noise) {
  const SiteData& s = site();
  const Rigid3d cam_from_world =
      (s.path->WorldFromWalker(t_s) * walker_from_cam).Inverse();
  return RenderImage(*s.scene, rays, {cam_from_world}, render, 1.0, noise)
      .image;
}

const StereoSequence& MicroInputs::Stereo() {
  if (stereo_) return *stereo_;
  const SiteData& s = site();
  const CameraRays rays(s.rig.loc_camera);
  RenderOptions render = s.options.loc_render;
  render.grayscale = true;
  auto stereo = std::make_unique<StereoSequence>();
  for (int k = 0; k < options_.num_stereo_frames; ++k) {
    const double t_s = options_.start_time_s + k / s.rig.options.loc_rate_hz;
    stereo->timestamps_ns.push_back(s.options.start_time_ns +
                                    std::llround(t_s * 1e9));
    stereo->left.push_back(
        Render(rays, render, s.rig.walker_from_cam0, t_s, 2 * k + 1));
    stereo->right.push_back(
        Render(rays, render, s.rig.WalkerFromCam1(), t_s, 2 * k + 2));
  }
  stereo_ = std::move(stereo);
  return *stereo_;
}

const cv::Mat& MicroInputs::DocumentationImage() {
  if (!documentation_.empty()) return documentation_;
  const SiteData& s = site();
  const CameraRays rays(s.rig.doc_camera);
  const cv::Mat colour =
      Render(rays, s.options.doc_render, s.rig.WalkerFromCam2(),
             options_.start_time_s, 1000);
  if (colour.channels() == 3) {
    cv::cvtColor(colour, documentation_, cv::COLOR_BGR2GRAY);
  } else {
    documentation_ = colour;
  }
  return documentation_;
}

}  // namespace dcslam
