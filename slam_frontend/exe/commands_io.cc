// Commands over COLMAP databases and models.
#include <iostream>

#include "colmap_ext/scene/database.h"
#include "colmap_ext/scene/model_comparison.h"
#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/json.h"
#include "colmap_ext/util/option_manager.h"
#include "exporters/plot/plot_spec.h"
#include "slam_frontend/exe/commands.h"

namespace dcslam {

int RunDatabaseCreator(int argc, char** argv) {
  std::string database_path;
  OptionManager options(
      "database_creator",
      "Creates a COLMAP 3.8 database (plus dcslam_* tables).");
  options.AddRequiredOption("database_path", &database_path);
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  // Opening an existing COLMAP database only adds missing dcslam_* tables.
  Database database(database_path, OpenMode::kReadWrite);
  std::cout << database_path << ": " << database.NumImages() << " images, "
            << database.NumCameras() << " cameras\n";
  return EXIT_SUCCESS;
}

namespace {

Json ModelStatistics(const Reconstruction& rec) {
  Json j;
  j["num_cameras"] = static_cast<int64_t>(rec.cameras.size());
  j["num_images"] = static_cast<int64_t>(rec.images.size());
  j["num_points3D"] = static_cast<int64_t>(rec.points3D.size());
  j["num_observations"] = static_cast<int64_t>(rec.NumObservations());
  j["mean_track_length"] = rec.MeanTrackLength();
  j["mean_observations_per_image"] = rec.MeanObservationsPerImage();
  double error_sum = 0.0;
  size_t error_count = 0;
  for (const auto& [id, point] : rec.points3D) {
    if (point.error >= 0) {
      error_sum += point.error;
      ++error_count;
    }
  }
  j["mean_reprojection_error_px"] = error_count ? error_sum / error_count : 0.0;
  j["num_rigs"] = static_cast<int64_t>(rec.rigs.size());
  j["num_frames"] = static_cast<int64_t>(rec.frames.size());
  return j;
}

}  // namespace

int RunModelAnalyzer(int argc, char** argv) {
  std::string path;
  std::string output_path;
  OptionManager options("model_analyzer",
                        "Prints model statistics; --output_path writes JSON.");
  options.AddRequiredOption("path", &path);
  options.AddDefaultOption("output_path", &output_path, "optional JSON file");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  const Json stats = ModelStatistics(ReadModel(path));
  std::cout << "Cameras: " << stats.at("num_cameras").AsInt() << "\n"
            << "Images: " << stats.at("num_images").AsInt() << "\n"
            << "Registered images: " << stats.at("num_images").AsInt() << "\n"
            << "Points: " << stats.at("num_points3D").AsInt() << "\n"
            << "Observations: " << stats.at("num_observations").AsInt() << "\n"
            << "Mean track length: " << stats.at("mean_track_length").AsDouble()
            << "\n"
            << "Mean observations per image: "
            << stats.at("mean_observations_per_image").AsDouble() << "\n"
            << "Mean reprojection error: "
            << stats.at("mean_reprojection_error_px").AsDouble() << "px\n";
  if (!output_path.empty()) WriteFileAtomic(output_path, stats.Dump());
  return EXIT_SUCCESS;
}

int RunModelComparer(int argc, char** argv) {
  std::string input_path, reference_path, output_path, positions_path;
  ModelComparisonOptions compare;
  bool estimate_scale = true;
  OptionManager options(
      "model_comparer",
      "Aligns --input_path to --reference_path (images matched by name) with "
      "a robust Sim3 on camera centres and reports position/rotation errors.");
  options.AddRequiredOption("input_path", &input_path);
  options.AddRequiredOption("reference_path", &reference_path);
  options.AddDefaultOption("output_path", &output_path, "optional JSON file");
  options.AddDefaultOption("positions_path", &positions_path,
                           "optional CSV: each common image's aligned and "
                           "reference centre");
  options.AddDefaultOption("Comparison.estimate_scale", &estimate_scale);
  options.AddDefaultOption("Comparison.max_error_fraction",
                           &compare.max_error_fraction,
                           "RANSAC inlier threshold / reference extent");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  compare.alignment =
      estimate_scale ? AlignmentModel::kSim3 : AlignmentModel::kRigid3;
  const ModelComparison result =
      CompareModels(ReadModel(input_path), ReadModel(reference_path), compare);
  const Json json = result.ToJson();
  std::cout << json.Dump();
  if (!output_path.empty()) WriteFileAtomic(output_path, json.Dump());
  if (!positions_path.empty()) {
    WriteFileAtomic(positions_path, result.ImagesCsv());
  }
  return EXIT_SUCCESS;
}

int RunModelConverter(int argc, char** argv) {
  std::string input_path, output_path, output_type = "BIN";
  bool overwrite = false;
  OptionManager options("model_converter",
                        "Converts a sparse model between BIN and TXT.");
  options.AddRequiredOption("input_path", &input_path);
  options.AddRequiredOption("output_path", &output_path);
  options.AddDefaultOption("output_type", &output_type, "BIN or TXT");
  options.AddDefaultOption("overwrite", &overwrite,
                           "replace an existing model in output_path");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  ModelWriteOptions write;
  if (output_type == "BIN" || output_type == "bin") {
    write.format = ModelFormat::kBinary;
  } else if (output_type == "TXT" || output_type == "txt") {
    write.format = ModelFormat::kText;
  } else {
    DCSLAM_THROW("--output_type must be BIN or TXT, not '" << output_type
                                                           << "'");
  }
  const Reconstruction rec = ReadModel(input_path);
  CreateDirs(output_path);
  const std::string ext =
      write.format == ModelFormat::kBinary ? ".bin" : ".txt";
  DCSLAM_CHECK(overwrite || !ExistsFile(JoinPaths(output_path, "images" + ext)),
               output_path << ": already holds a model; pass --overwrite 1 to "
                              "replace it");
  WriteModel(rec, output_path, write);
  return EXIT_SUCCESS;
}

int RunPlotFigure(int argc, char** argv) {
  std::string input_path, output_path;
  OptionManager options(
      "plot_figure",
      "Renders a figure described by a JSON spec (exporters/plot/plot_spec.h: "
      "series of points, lines or bars, labels, ranges) as a PNG, for "
      "benchmark scripts without a plotting library.");
  options.AddRequiredOption("input_path", &input_path, "the JSON spec");
  options.AddDefaultOption("output_path", &output_path,
                           "PNG to write (default: the spec's \"output\")");
  if (!options.Parse(argc, argv)) return EXIT_SUCCESS;
  const PlotSpec spec = ReadPlotSpecFile(input_path);
  const std::string path = output_path.empty() ? spec.output_path : output_path;
  DCSLAM_CHECK(!path.empty(), input_path << ": no \"output\" in the spec and "
                                            "no --output_path");
  WritePlotPng(path, spec.series, spec.options);
  std::cout << "wrote " << path << "\n";
  return EXIT_SUCCESS;
}

}  // namespace dcslam
