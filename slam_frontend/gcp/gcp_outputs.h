// The files gcp_evaluator writes into WORKSPACE/gcp/: CSV tables, the mesh
// as PLY, the distance plot and the georeferenced model.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "colmap_ext/scene/reconstruction.h"
#include "slam_frontend/gcp/gcp_comparison.h"
#include "slam_frontend/gcp/gcp_evaluator.h"
#include "slam_frontend/gcp/surface_mesh.h"
#include "slam_frontend/gcp/tag_localizer.h"

namespace dcslam {

// image_name,tag_id,center_x,center_y,corner0_x,...,corner3_y,
// decision_margin,hamming (COLMAP pixels).
void WriteDetectionsCsv(const std::string& path, const Reconstruction& model,
                        const ImageDetections& detections);

// One row per detected tag: position, views, spread, side length,
// triangulation cross-check and, when compared, the Helmert residuals.
void WriteTagsCsv(const std::string& path, const std::vector<TagEstimate>& tags,
                  const std::optional<GcpComparison>& comparison);

// tag_a,tag_b,estimated_m,reference_m,error_m,relative_error,
// reference_sigma_m.
void WriteDistancesCsv(const std::string& path,
                       const GcpComparison& comparison);

// Estimated against reference distances with the 1:1 line and the fit
// through the origin, as the paper's accuracy figure.
void WriteDistancePlot(const std::string& path,
                       const GcpComparison& comparison);

// Distance errors (mm) against the reference distance, with the
// reference's own uncertainty.
void WriteDistanceErrorPlot(const std::string& path,
                            const GcpComparison& comparison);

void WriteMeshPly(const std::string& path, const SurfaceMesh& mesh);

// The model in the reference frame (points, poses and frames transformed).
void WriteGeoreferencedModel(const Reconstruction& model,
                             const Sim3d& reference_from_model,
                             const std::string& dir);

}  // namespace dcslam
