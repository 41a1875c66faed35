#include "slam_frontend/gcp/gcp_outputs.h"

#include <algorithm>
#include <iomanip>
#include <map>
#include <sstream>

#include "colmap_ext/scene/reconstruction_io.h"
#include "colmap_ext/util/file.h"
#include "colmap_ext/util/string.h"
#include "exporters/plot/plot.h"
#include "exporters/ply/ply.h"

namespace dcslam {
namespace {

std::string Num(double v) { return FormatDouble(v); }

void AppendVector(std::ostringstream* ss, const Eigen::Vector3d& v) {
  *ss << "," << Num(v.x()) << "," << Num(v.y()) << "," << Num(v.z());
}

}  // namespace

void WriteDetectionsCsv(const std::string& path, const Reconstruction& model,
                        const ImageDetections& detections) {
  std::ostringstream ss;
  ss << "image_name,tag_id,center_x,center_y";
  for (int k = 0; k < 4; ++k) ss << ",corner" << k << "_x,corner" << k << "_y";
  ss << ",decision_margin,hamming\n";
  for (const auto& [image_id, list] : detections) {
    const std::string& name = model.images.at(image_id).name;
    for (const AprilTagDetection& d : list) {
      ss << name << "," << d.id << "," << Num(d.center.x()) << ","
         << Num(d.center.y());
      for (const Eigen::Vector2d& c : d.corners) {
        ss << "," << Num(c.x()) << "," << Num(c.y());
      }
      ss << "," << Num(d.decision_margin) << "," << d.hamming << "\n";
    }
  }
  WriteFileAtomic(path, ss.str());
}

void WriteTagsCsv(const std::string& path, const std::vector<TagEstimate>& tags,
                  const std::optional<GcpComparison>& comparison) {
  std::map<int, const HelmertResidual*> residuals;
  if (comparison && comparison->helmert) {
    for (const HelmertResidual& r : comparison->helmert->residuals) {
      residuals[r.tag_id] = &r;
    }
  }
  std::ostringstream ss;
  ss << "tag_id,source,x,y,z,num_detections,num_views,num_inliers,usable,"
        "spread_rms_m,spread_max_m,side_length_m,mesh_x,mesh_y,mesh_z,"
        "triangulated_x,"
        "triangulated_y,triangulated_z,mesh_minus_triangulated_m,"
        "helmert_dx,helmert_dy,helmert_dz,loo_dx,loo_dy,loo_dz\n";
  for (const TagEstimate& t : tags) {
    ss << t.tag_id << "," << t.source;
    if (t.views.empty()) {
      ss << ",,,";
    } else {
      AppendVector(&ss, t.center);
    }
    ss << "," << t.num_detections << "," << t.views.size() << ","
       << t.num_inliers << "," << (t.usable ? 1 : 0) << "," << Num(t.spread_rms)
       << "," << Num(t.spread_max) << ","
       << (t.has_corners ? Num(t.side_length) : "");
    if (t.views.empty()) {
      ss << ",,,";
    } else {
      AppendVector(&ss, t.mesh_center);
    }
    if (t.triangulated) {
      AppendVector(&ss, t.triangulated_center);
      ss << "," << Num(t.mesh_minus_triangulated);
    } else {
      ss << ",,,,";
    }
    const auto r = residuals.find(t.tag_id);
    if (r != residuals.end()) {
      AppendVector(&ss, r->second->residual);
    } else {
      ss << ",,,";
    }
    if (r != residuals.end() && r->second->leave_one_out) {
      AppendVector(&ss, *r->second->leave_one_out);
    } else {
      ss << ",,,";
    }
    ss << "\n";
  }
  WriteFileAtomic(path, ss.str());
}

void WriteDistancesCsv(const std::string& path,
                       const GcpComparison& comparison) {
  std::ostringstream ss;
  ss << "tag_a,tag_b,estimated_m,reference_m,error_m,relative_error,"
        "reference_sigma_m\n";
  for (const TagPairDistance& p : comparison.pairs) {
    ss << p.tag_a << "," << p.tag_b << "," << Num(p.estimated) << ","
       << Num(p.reference) << "," << Num(p.error) << ","
       << Num(p.relative_error) << "," << Num(p.reference_sigma) << "\n";
  }
  WriteFileAtomic(path, ss.str());
}

void WriteDistancePlot(const std::string& path,
                       const GcpComparison& comparison) {
  PlotSeries points;
  points.label = "tag pairs";
  points.style = PlotSeries::Style::kPoints;
  points.color = cv::Scalar(180, 90, 20);
  double max_d = 0.0;
  for (const TagPairDistance& p : comparison.pairs) {
    points.xy.emplace_back(p.reference, p.estimated);
    max_d = std::max({max_d, p.reference, p.estimated});
  }
  const double end = max_d > 0.0 ? 1.05 * max_d : 1.0;
  PlotSeries identity;
  identity.label = "1:1";
  identity.style = PlotSeries::Style::kLine;
  identity.color = cv::Scalar(120, 120, 120);
  identity.line_width_px = 1;
  identity.xy = {Eigen::Vector2d(0, 0), Eigen::Vector2d(end, end)};
  std::vector<PlotSeries> series = {identity};
  PlotOptions options;
  if (comparison.regression) {
    const OriginRegression& r = *comparison.regression;
    PlotSeries fit;
    std::ostringstream label;
    label << std::fixed << std::setprecision(5) << "fit: y = " << r.slope
          << " x, R^2 = " << std::setprecision(6) << r.r2;
    fit.label = label.str();
    fit.style = PlotSeries::Style::kLine;
    fit.color = cv::Scalar(40, 40, 200);
    fit.xy = {Eigen::Vector2d(0, 0), Eigen::Vector2d(end, r.slope * end)};
    series.push_back(fit);
    std::ostringstream title;
    title.precision(3);
    title << "Inter-tag distances: mean |error| "
          << 100.0 * comparison.mean_abs_relative_error << "%, max "
          << 100.0 * comparison.max_abs_relative_error << "%";
    options.title = title.str();
  }
  series.push_back(points);
  options.x_label = "reference distance (m)";
  options.y_label = "estimated distance (m)";
  options.width_px = 800;
  options.height_px = 760;
  options.x_range = Eigen::Vector2d(0.0, end);
  options.y_range = Eigen::Vector2d(0.0, end);
  WritePlotPng(path, series, options);
}

void WriteDistanceErrorPlot(const std::string& path,
                            const GcpComparison& comparison) {
  PlotSeries zero;
  zero.style = PlotSeries::Style::kLine;
  zero.color = cv::Scalar(120, 120, 120);
  zero.line_width_px = 1;
  PlotSeries errors;
  errors.label = "estimated - reference";
  errors.color = cv::Scalar(180, 90, 20);
  PlotSeries sigma;
  sigma.label = "+/- reference sigma";
  sigma.color = cv::Scalar(40, 160, 40);
  sigma.marker_size_px = 3;
  double max_d = 0.0;
  for (const TagPairDistance& p : comparison.pairs) {
    errors.xy.emplace_back(p.reference, 1e3 * p.error);
    if (p.reference_sigma > 0.0) {
      sigma.xy.emplace_back(p.reference, 1e3 * p.reference_sigma);
      sigma.xy.emplace_back(p.reference, -1e3 * p.reference_sigma);
    }
    max_d = std::max(max_d, p.reference);
  }
  zero.xy = {Eigen::Vector2d(0, 0), Eigen::Vector2d(1.05 * max_d, 0)};
  std::vector<PlotSeries> series = {zero, errors};
  if (!sigma.xy.empty()) series.push_back(sigma);
  PlotOptions options;
  options.title = "Inter-tag distance errors";
  options.x_label = "reference distance (m)";
  options.y_label = "error (mm)";
  options.x_range = Eigen::Vector2d(0.0, 1.05 * max_d);
  WritePlotPng(path, series, options);
}

void WriteMeshPly(const std::string& path, const SurfaceMesh& mesh) {
  PlyMesh ply;
  mesh.Triangulate(&ply.vertices, &ply.faces);
  WritePlyMesh(path, ply);
}

void WriteGeoreferencedModel(const Reconstruction& model,
                             const Sim3d& reference_from_model,
                             const std::string& dir) {
  Reconstruction aligned = model;
  aligned.Transform(reference_from_model);
  CreateDirs(dir);
  WriteModel(aligned, dir);
}

}  // namespace dcslam
