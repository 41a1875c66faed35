// `dcslam gcp_evaluator`: accuracy of a sparse model from AprilTag ground
// control points. Detects the tags in the model's images, fits a surface
// mesh to its points, back-projects each detection onto the mesh, averages
// the views per tag and compares the tags with a surveyed reference file
// (inter-tag distances, regression, Helmert fit). Outputs in WORKSPACE/gcp/
// and WORKSPACE/reports/gcp_evaluator.json (docs/gcp.md).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "colmap_ext/util/json.h"
#include "exporters/workspace/workspace.h"
#include "slam_frontend/gcp/apriltag_detector.h"
#include "slam_frontend/gcp/gcp_comparison.h"
#include "slam_frontend/gcp/surface_mesh.h"
#include "slam_frontend/gcp/tag_localizer.h"

namespace dcslam {

struct GcpEvaluatorOptions {
  // Empty: WORKSPACE/sparse/0.
  std::string input_path;
  // Root the model's image names are relative to; empty: DATASET.
  std::string image_path;
  // tag_id,x,y,z,sigma with a header row; empty: DATASET/gcp.csv if it
  // exists (else tags are located but not compared).
  std::string reference_path;
  AprilTagDetectorOptions detector;
  SurfaceMeshOptions mesh;
  TagLocalizerOptions localizer;
  // 3D points used for the mesh.
  int min_track_length = 2;
  double max_point_error_px = 4.0;
  // Images detected in parallel; <= 0: all cores.
  int num_threads = -1;
  // Printed tag size (black-border side), if known: the estimated side
  // lengths are compared with it.
  double tag_size_m = 0.0;
  // With >= 3 matched tags, write the model transformed by the Helmert fit
  // to WORKSPACE/gcp/georeferenced/.
  bool write_georeferenced = true;
  void Check() const;
};

using ImageDetections = std::map<image_t, std::vector<AprilTagDetection>>;

// Detects tags in every image of `model` (files under image_path). Images
// that cannot be read or whose size differs from their camera's are
// skipped with a warning. Shows progress.
ImageDetections DetectTagsInModel(const Reconstruction& model,
                                  const std::string& image_path,
                                  const AprilTagDetectorOptions& options,
                                  int num_threads,
                                  std::vector<std::string>* warnings);

// The mesh fitted to the model's 3D points with track length and error
// within bounds. Throws dcslam::Error naming `model_path` for an empty map.
SurfaceMesh FitModelSurface(const Reconstruction& model,
                            const std::string& model_path,
                            const GcpEvaluatorOptions& options);

// The whole command; returns the report (also written).
Json RunGcpEvaluator(const Workspace& workspace,
                     const std::string& dataset_path,
                     const GcpEvaluatorOptions& options);

// Workspace paths the command claims.
std::vector<std::string> GcpEvaluatorOutputs();

}  // namespace dcslam
