// gcp_evaluator: model accuracy from AprilTag ground control points.
#include <cstdlib>
#include <iomanip>
#include <iostream>

#include "colmap_ext/util/option_manager.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/exe/commands.h"
#include "slam_frontend/gcp/gcp_evaluator.h"

namespace dcslam {
namespace {

void AddGcpOptions(OptionManager* m, GcpEvaluatorOptions* o) {
  const std::string g = "GcpEvaluator.";
  m->AddDefaultOption("input_path", &o->input_path,
                      "model to evaluate (default WORKSPACE/sparse/0)");
  m->AddDefaultOption("image_path", &o->image_path,
                      "root of the model's image names (default DATASET)");
  m->AddDefaultOption(g + "reference_path", &o->reference_path,
                      "tag_id,x,y,z,sigma (default DATASET/gcp.csv)");
  m->AddDefaultOption(g + "min_views", &o->localizer.min_views,
                      "consistent views a tag needs to be compared");
  m->AddDefaultOption(g + "position_source", &o->localizer.position_source,
                      "mesh (the paper's back-projection) or triangulation "
                      "(of the views' rays; the mesh where it cannot)");
  m->AddDefaultOption(g + "min_triangulation_angle_deg",
                      &o->localizer.min_triangulation_angle_deg);
  m->AddDefaultOption(g + "outlier_mad_factor",
                      &o->localizer.outlier_mad_factor);
  m->AddDefaultOption(g + "min_outlier_distance",
                      &o->localizer.min_outlier_distance,
                      "views closer than this to the median are inliers");
  m->AddDefaultOption(g + "min_border_distance_px",
                      &o->localizer.min_border_distance_px);
  m->AddDefaultOption(g + "min_track_length", &o->min_track_length,
                      "of the 3D points the mesh is fitted to");
  m->AddDefaultOption(g + "max_point_error_px", &o->max_point_error_px);
  m->AddDefaultOption(g + "tag_size_m", &o->tag_size_m,
                      "printed black-border side, to check the tag sizes "
                      "(0: unknown)");
  m->AddDefaultOption(g + "write_georeferenced", &o->write_georeferenced,
                      "write the Helmert-aligned model to gcp/georeferenced");
  m->AddDefaultOption(g + "num_threads", &o->num_threads);
  const std::string a = "AprilTag.";
  m->AddDefaultOption(a + "family", &o->detector.family);
  m->AddDefaultOption(a + "quad_decimate", &o->detector.quad_decimate);
  m->AddDefaultOption(a + "quad_sigma", &o->detector.quad_sigma);
  m->AddDefaultOption(a + "refine_edges", &o->detector.refine_edges);
  m->AddDefaultOption(a + "subpixel_refine", &o->detector.subpixel_refine,
                      "DC-SLAM's edge re-fit after libapriltag's");
  m->AddDefaultOption(a + "srgb_input", &o->detector.srgb_input,
                      "images are sRGB-encoded: locate edges in linear light");
  m->AddDefaultOption(a + "decode_sharpening", &o->detector.decode_sharpening);
  m->AddDefaultOption(a + "max_hamming", &o->detector.max_hamming);
  m->AddDefaultOption(a + "min_decision_margin",
                      &o->detector.min_decision_margin);
  const std::string s = "Mesh.";
  m->AddDefaultOption(s + "cell_size", &o->mesh.cell_size,
                      "grid spacing in model units (0: from the density)");
  m->AddDefaultOption(s + "points_per_cell", &o->mesh.points_per_cell);
  m->AddDefaultOption(s + "support_radius_cells",
                      &o->mesh.support_radius_cells);
  m->AddDefaultOption(s + "min_support_points", &o->mesh.min_support_points);
  m->AddDefaultOption(s + "max_hole_fill_cells", &o->mesh.max_hole_fill_cells);
}

void PrintGcpSummary(const Json& report) {
  std::cout << "gcp_evaluator: " << report.at("num_tags_detected").AsInt()
            << " tag(s) detected in "
            << report.at("num_images_with_tags").AsInt() << " of "
            << report.at("num_images").AsInt() << " images, "
            << report.at("num_tags_matched").AsInt() << " compared\n";
  if (!report.at("slope").is_null()) {
    std::cout << std::setprecision(4) << "  inter-tag distances ("
              << report.at("num_pairs").AsInt() << " pairs): mean |error| "
              << 100.0 * report.at("mean_abs_relative_error").AsDouble()
              << "%, max "
              << 100.0 * report.at("max_abs_relative_error").AsDouble() << "%; "
              << std::setprecision(3)
              << 1e3 * report.at("mean_abs_distance_error_m").AsDouble()
              << " mm mean |error| (reference sigma "
              << 1e3 * report.at("mean_reference_sigma_m").AsDouble()
              << " mm); slope " << std::setprecision(6)
              << report.at("slope").AsDouble() << ", R^2 "
              << report.at("r2").AsDouble() << "\n";
  }
  if (!report.at("helmert").is_null()) {
    const Json& h = report.at("helmert");
    std::cout << std::setprecision(4) << "  Helmert fit: scale "
              << h.at("scale").AsDouble() << ", residual RMS "
              << 1000.0 * h.at("rms_m").AsDouble() << " mm\n";
  }
  for (size_t k = 0; k < report.at("warnings").size(); ++k) {
    std::cout << "  warning: " << report.at("warnings")[k].AsString() << "\n";
  }
}

}  // namespace

int RunGcpEvaluatorCommand(int argc, char** argv) {
  std::string dataset_path, workspace_path;
  bool overwrite = false;
  GcpEvaluatorOptions gcp;
  OptionManager options(
      "gcp_evaluator",
      "Accuracy of a sparse model from AprilTag ground control points: "
      "detects the tags in its images, back-projects them onto a mesh "
      "fitted to its points and compares inter-tag distances with the "
      "reference. Writes WORKSPACE/gcp/ and reports/gcp_evaluator.json.");
  options.AddRequiredOption("dataset_path", &dataset_path);
  options.AddRequiredOption("workspace_path", &workspace_path);
  options.AddDefaultOption("overwrite", &overwrite);
  AddGcpOptions(&options, &gcp);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  gcp.Check();
  const Workspace workspace(workspace_path, overwrite);
  workspace.CheckOutsideDataset(dataset_path);
  const Json report = RunGcpEvaluator(workspace, dataset_path, gcp);
  workspace.WriteReport("gcp_evaluator", report, &options);
  PrintGcpSummary(report);
  return EXIT_SUCCESS;
}

}  // namespace dcslam
