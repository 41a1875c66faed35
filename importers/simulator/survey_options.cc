// Survey options: presets, scene defaults and validation.
#include <algorithm>
#include <cmath>

#include "colmap_ext/util/check.h"
#include "importers/simulator/survey.h"

namespace dcslam {

void CameraFailureOptions::Check() const {
  DCSLAM_CHECK(
      num_failures >= 0 && num_failures <= 100,
      "Failures.num_failures must be in [0, 100], got " << num_failures);
  DCSLAM_CHECK(duration_s > 0.0 && duration_s <= 30.0,
               "Failures.duration_s must be in (0, 30], got " << duration_s);
  DCSLAM_CHECK(kind == "dark" || kind == "occluded",
               "Failures.kind must be dark or occluded, got '" << kind << "'");
  DCSLAM_CHECK(
      camera == "localization" || camera == "documentation" || camera == "both",
      "Failures.camera must be localization, documentation or both, got '"
          << camera << "'");
}

SurveyOptions::SurveyOptions() {
  loc_render.grayscale = true;
  doc_render.grayscale = false;
  ApplySurveyPreset(preset, scene.scene, this);
}

void ApplySurveyPreset(const std::string& preset, const std::string& scene,
                       SurveyOptions* o) {
  DCSLAM_CHECK(preset == "tiny" || preset == "small" || preset == "paper",
               "--preset must be tiny, small or paper, got '" << preset << "'");
  o->preset = preset;
  ApplySceneDefaults(scene, &o->scene);
  SurveyRigOptions& rig = o->rig;
  SurveyPathOptions& path = o->path;
  if (preset == "tiny") {
    // Tests: a 2 x 0.8 m patch, two passes, small images, in ~30 s.
    o->scene.patch_size_x_m = 2.0;
    o->scene.patch_size_y_m = 0.8;
    o->scene.tags.tag_size_m = 0.1;
    o->scene.objects.num_trees = 12;
    o->scene.objects.num_bushes = 16;
    o->scene.objects.num_posts = 8;
    path.pass_spacing_m = 0.8;
    path.lead_m = 0.5;
    path.turn_speed_mps = 0.4;
    rig.loc_width = 640;
    rig.loc_height = 360;
    rig.loc_rate_hz = 15.0;
    rig.doc_width = 960;
    rig.doc_height = 540;
    rig.doc_rate_hz = 4.0;
    o->orb_stats_every = 5;
  } else if (preset == "small") {
    // Benchmarks: a 6 x 6 m patch with about 200 documentation images, so
    // stock COLMAP's exhaustive matching (~0.16 s per pair measured on
    // these feature-rich images) finishes in about an hour on 2 cores.
    // A higher rig and wider passes than the paper's keep the count down.
    o->scene.patch_size_x_m = 6.0;
    o->scene.patch_size_y_m = 6.0;
    o->scene.tags.tag_size_m = 0.16;
    path.pass_spacing_m = 1.5;
    path.lead_m = 0.4;
    path.speed_mps = 1.1;
    path.turn_speed_mps = 0.8;
    path.height_m = 1.6;
    rig.loc_width = 1280;
    rig.loc_height = 720;
    rig.loc_rate_hz = 30.0;
    rig.doc_width = 1280;
    rig.doc_height = 720;
    rig.doc_rate_hz = 4.0;
  } else {
    // The paper: ~10 x 10 m, ZED-mini 1280x720 at 60 fps, GH5s 4K at 4 fps.
    o->scene.patch_size_x_m = 10.0;
    o->scene.patch_size_y_m = 10.0;
    o->scene.tags.tag_size_m = 0.2;
    path.pass_spacing_m = 0.8;
    path.lead_m = 1.0;
    path.height_m = 1.2;
    rig.loc_width = 1280;
    rig.loc_height = 720;
    rig.loc_rate_hz = 60.0;
    rig.doc_width = 4096;
    rig.doc_height = 2160;
    rig.doc_rate_hz = 4.0;
  }
}

void SurveyOptions::Check() const {
  DCSLAM_CHECK(seed >= 0, "--seed must be >= 0, got " << seed);
  DCSLAM_CHECK(num_threads >= 1 && num_threads <= 256,
               "--num_threads must be in [1, 256], got " << num_threads);
  DCSLAM_CHECK(max_duration_s >= 0.0, "--max_duration_s must be >= 0");
  DCSLAM_CHECK(start_time_ns >= 0, "--start_time_ns must be >= 0");
  DCSLAM_CHECK(exposure_variation >= 0.0 && exposure_variation < 0.9,
               "Render.exposure_variation must be in [0, 0.9)");
  DCSLAM_CHECK(exposure_period_s > 0.1,
               "Render.exposure_period_s must be > 0.1");
  DCSLAM_CHECK(doc_image_format == "jpg" || doc_image_format == "png",
               "Render.doc_image_format must be jpg or png, got '"
                   << doc_image_format << "'");
  DCSLAM_CHECK(jpeg_quality >= 50 && jpeg_quality <= 100,
               "Render.jpeg_quality must be in [50, 100]");
  DCSLAM_CHECK(orb_stats_every >= 0, "Report.orb_stats_every must be >= 0");
  scene.Check();
  path.Check();
  rig.Check();
  loc_render.Check();
  doc_render.Check();
  failures.Check();
}

}  // namespace dcslam
