// One keypoint measurement of a landmark, as the SLAM optimizers consume it.
#pragma once

#include <Eigen/Core>

namespace dcslam {

struct Observation {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // left-image pixel
                                                 // (undistorted)
  double u_right = -1.0;    // right-image u (px), or < 0 for a monocular obs
  double inv_sigma2 = 1.0;  // 1 / (scale_factor^octave)^2 (ORB-SLAM
                            // information)

  bool IsStereo() const { return u_right >= 0.0; }
};

}  // namespace dcslam
