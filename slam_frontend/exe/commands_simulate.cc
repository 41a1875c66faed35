// dcslam simulate_survey: thin CLI over importers/simulator.
#include <cstring>
#include <iostream>

#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/option_manager.h"
#include "importers/simulator/survey.h"
#include "slam_frontend/exe/commands.h"

namespace dcslam {
namespace {

// --preset and --scene choose the defaults of every other option, so they
// are read before the options are registered.
std::string PeekOption(int argc, char** argv, const std::string& name,
                       const std::string& fallback) {
  const std::string flag = "--" + name;
  for (int i = 1; i + 1 < argc; ++i) {
    if (flag == argv[i]) return argv[i + 1];
  }
  return fallback;
}

void AddSceneOptions(OptionManager* m, SceneOptions* s) {
  m->AddDefaultOption("Scene.patch_size_x_m", &s->patch_size_x_m);
  m->AddDefaultOption("Scene.patch_size_y_m", &s->patch_size_y_m);
  TerrainOptions& t = s->terrain;
  m->AddDefaultOption("Terrain.relief_m", &t.relief_m, "std of undulation");
  m->AddDefaultOption("Terrain.relief_wavelength_m", &t.relief_wavelength_m);
  m->AddDefaultOption("Terrain.bump_m", &t.bump_m, "std of small bumps");
  m->AddDefaultOption("Terrain.bump_wavelength_m", &t.bump_wavelength_m);
  m->AddDefaultOption("Terrain.far_hills_m", &t.far_hills_m);
  m->AddDefaultOption("Terrain.near_spacing_m", &t.near_spacing_m);
  ObjectOptions& o = s->objects;
  m->AddDefaultOption("Objects.num_trees", &o.num_trees);
  m->AddDefaultOption("Objects.num_bushes", &o.num_bushes);
  m->AddDefaultOption("Objects.num_posts", &o.num_posts);
  m->AddDefaultOption("Objects.clearance_m", &o.clearance_m);
  m->AddDefaultOption("Objects.max_distance_m", &o.max_distance_m);
  TagOptions& g = s->tags;
  m->AddDefaultOption("Tags.num_tags", &g.num_tags, "0, 1, 5 or 9");
  m->AddDefaultOption("Tags.tag_size_m", &g.tag_size_m,
                      "side of the black border square");
  m->AddDefaultOption("Tags.family", &g.family);
  m->AddDefaultOption("Tags.first_id", &g.first_id);
  m->AddDefaultOption("Tags.gcp_sigma_m", &g.gcp_sigma_m,
                      "survey noise on gcp.csv");
  LightingOptions& l = s->lighting;
  m->AddDefaultOption("Lighting.sun_elevation_deg", &l.sun_elevation_deg);
  m->AddDefaultOption("Lighting.sun_azimuth_deg", &l.sun_azimuth_deg);
  m->AddDefaultOption("Lighting.sun_irradiance", &l.sun_irradiance);
  m->AddDefaultOption("Lighting.sky_irradiance", &l.sky_irradiance);
  GroundTextureOptions& gt = s->ground;
  m->AddDefaultOption("Ground.texel_size_m", &gt.texel_size_m);
  m->AddDefaultOption("Ground.tile_size_m", &gt.tile_size_m,
                      "period of the lawn tile");
  m->AddDefaultOption("Ground.variation", &gt.variation,
                      "slow non-periodic modulation");
}

void AddPathRigOptions(OptionManager* m, SurveyPathOptions* p,
                       SurveyRigOptions* r) {
  m->AddDefaultOption("Path.pass_spacing_m", &p->pass_spacing_m);
  m->AddDefaultOption("Path.lead_m", &p->lead_m);
  m->AddDefaultOption("Path.speed_mps", &p->speed_mps);
  m->AddDefaultOption("Path.turn_speed_mps", &p->turn_speed_mps);
  m->AddDefaultOption("Path.start_still_s", &p->start_still_s);
  m->AddDefaultOption("Path.height_m", &p->height_m, "cam0 above ground");
  m->AddDefaultOption("Path.height_wobble_m", &p->height_wobble_m);
  m->AddDefaultOption("Path.sway_m", &p->sway_m);
  m->AddDefaultOption("Path.roll_wobble_deg", &p->roll_wobble_deg);
  m->AddDefaultOption("Path.pitch_wobble_deg", &p->pitch_wobble_deg);
  m->AddDefaultOption("Path.yaw_wobble_deg", &p->yaw_wobble_deg);
  m->AddDefaultOption("Rig.loc_width", &r->loc_width);
  m->AddDefaultOption("Rig.loc_height", &r->loc_height);
  m->AddDefaultOption("Rig.loc_hfov_deg", &r->loc_hfov_deg);
  m->AddDefaultOption("Rig.baseline_m", &r->baseline_m);
  m->AddDefaultOption("Rig.loc_rate_hz", &r->loc_rate_hz);
  m->AddDefaultOption("Rig.loc_tilt_deg", &r->loc_tilt_deg);
  m->AddDefaultOption("Rig.doc_width", &r->doc_width);
  m->AddDefaultOption("Rig.doc_height", &r->doc_height);
  m->AddDefaultOption("Rig.doc_hfov_deg", &r->doc_hfov_deg);
  m->AddDefaultOption("Rig.doc_k1", &r->doc_k1);
  m->AddDefaultOption("Rig.doc_k2", &r->doc_k2);
  m->AddDefaultOption("Rig.doc_p1", &r->doc_p1);
  m->AddDefaultOption("Rig.doc_p2", &r->doc_p2);
  m->AddDefaultOption("Rig.doc_rate_hz", &r->doc_rate_hz);
  m->AddDefaultOption("Rig.doc_forward_m", &r->doc_forward_m);
  m->AddDefaultOption("Rig.doc_below_m", &r->doc_below_m);
  m->AddDefaultOption("Rig.doc_roll_deg", &r->doc_roll_deg);
  m->AddDefaultOption("Rig.doc_pitch_deg", &r->doc_pitch_deg);
  m->AddDefaultOption("Rig.doc_yaw_deg", &r->doc_yaw_deg);
  m->AddDefaultOption("Rig.time_offset_s", &r->time_offset_s,
                      "true: doc timestamp + offset = loc time");
  m->AddDefaultOption("Rig.time_jitter_sigma_s", &r->time_jitter_sigma_s);
  m->AddDefaultOption("Rig.time_offset_sigma_s", &r->time_offset_sigma_s);
  m->AddDefaultOption("Rig.extrinsic_sigma_m", &r->extrinsic_sigma_m);
  m->AddDefaultOption("Rig.extrinsic_sigma_deg", &r->extrinsic_sigma_deg);
}

void AddRenderOptions(OptionManager* m, const std::string& section,
                      RenderOptions* r) {
  m->AddDefaultOption(section + ".supersampling", &r->supersampling);
  m->AddDefaultOption(section + ".exposure", &r->exposure);
  m->AddDefaultOption(section + ".vignetting", &r->vignetting);
  m->AddDefaultOption(section + ".optical_blur_px", &r->optical_blur_px);
  m->AddDefaultOption(section + ".full_well_e", &r->full_well_e);
  m->AddDefaultOption(section + ".read_noise_e", &r->read_noise_e);
  m->AddDefaultOption(section + ".motion_blur_samples", &r->motion_blur_samples,
                      "1: no motion blur");
  m->AddDefaultOption(section + ".exposure_time_s", &r->exposure_time_s);
}

}  // namespace

int RunSimulateSurvey(int argc, char** argv) {
  SurveyOptions o;
  ApplySurveyPreset(PeekOption(argc, argv, "preset", "tiny"),
                    PeekOption(argc, argv, "scene", "lawn"), &o);
  std::string preset = o.preset, scene = o.scene.scene;
  OptionManager m(
      "simulate_survey",
      "Renders a dual-camera survey (stereo localization + downward "
      "documentation camera) of a simulated lawn, marsh or random site into "
      "the dataset layout, with exact ground truth in groundtruth/.");
  m.AddRequiredOption("output_path", &o.output_path, "dataset folder");
  m.AddDefaultOption("preset", &preset, "tiny | small | paper");
  m.AddDefaultOption("scene", &scene, "lawn | marsh | random");
  m.AddDefaultOption("seed", &o.seed);
  m.AddDefaultOption("overwrite", &o.overwrite, "replace an existing survey");
  m.AddDefaultOption("num_threads", &o.num_threads);
  m.AddDefaultOption("max_duration_s", &o.max_duration_s,
                     "stop early (0: the whole path)");
  m.AddDefaultOption("start_time_ns", &o.start_time_ns);
  AddSceneOptions(&m, &o.scene);
  AddPathRigOptions(&m, &o.path, &o.rig);
  AddRenderOptions(&m, "LocRender", &o.loc_render);
  AddRenderOptions(&m, "DocRender", &o.doc_render);
  m.AddDefaultOption("Render.exposure_variation", &o.exposure_variation);
  m.AddDefaultOption("Render.exposure_period_s", &o.exposure_period_s);
  m.AddDefaultOption("Render.doc_image_format", &o.doc_image_format,
                     "jpg | png");
  m.AddDefaultOption("Render.jpeg_quality", &o.jpeg_quality);
  m.AddDefaultOption("Failures.num_failures", &o.failures.num_failures,
                     "localization failure spans");
  m.AddDefaultOption("Failures.duration_s", &o.failures.duration_s);
  m.AddDefaultOption("Failures.kind", &o.failures.kind, "dark | occluded");
  m.AddDefaultOption("Failures.camera", &o.failures.camera,
                     "localization | documentation | both");
  m.AddDefaultOption("Report.orb_stats_every", &o.orb_stats_every);
  if (!m.Parse(argc, argv)) return EXIT_SUCCESS;
  DCSLAM_CHECK(preset == o.preset && scene == o.scene.scene,
               "--preset and --scene must be given on the command line (they "
               "set the other options' defaults)");
  const Json report = SimulateSurvey(o);
  m.WriteIni(JoinPaths(o.output_path, "reports/simulate_survey.ini"));
  std::cout << report.Dump();
  return EXIT_SUCCESS;
}

}  // namespace dcslam
