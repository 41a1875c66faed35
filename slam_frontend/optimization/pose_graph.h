// SE3 pose-graph optimisation (ORB-SLAM2's essential-graph optimisation after
// a loop closure; stereo has a fixed scale, so SE3 instead of Sim3).
#pragma once

#include <cstdint>
#include <vector>

#include "colmap_ext/geometry/rigid3.h"

namespace dcslam {

// b_from_a = cam_b_from_cam_a. The residual is the relative-pose residual of
// CreateRelativePoseCost ([rotation; translation] of the SE3 log of the
// measurement error), with cost 0.5 * weight * (rotation_weight * |phi|^2 +
// translation_weight * |rho|^2): weights scale the information, not the
// residual.
struct PoseGraphEdge {
  uint32_t a = 0, b = 0;
  Rigid3d b_from_a;
  double weight = 1.0;
};

struct PoseGraphOptions {
  int max_iterations = 20;
  double rotation_weight = 1.0;     // information per rad^2
  double translation_weight = 1.0;  // information per m^2
  int num_threads = 1;
  void Check() const;
};

struct PoseGraphResult {
  double initial_cost = 0, final_cost = 0;
  int iterations = 0;
};

// Optimises the poses not marked in `fixed` (size = cam_from_world) in
// place; poses without edges stay unchanged. Fix at least one pose per
// connected component (the gauge). Throws dcslam::Error for an edge index out
// of range, a self-edge, a non-positive weight or a size mismatch.
PoseGraphResult OptimizePoseGraph(const std::vector<PoseGraphEdge>& edges,
                                  const std::vector<char>& fixed,
                                  const PoseGraphOptions& options,
                                  std::vector<Rigid3d>* cam_from_world);

}  // namespace dcslam
