// The localization camera's input from a dataset: stereo pairs matched by
// timestamp, the rig, and the frame rate.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "importers/dataset/dataset.h"
#include "slam_frontend/localization/frame_builder.h"

namespace dcslam {

// Pairs cam0 and cam1 images whose timestamps differ by at most
// `max_difference_ns`. A left image without a partner is kept (tracked as
// monocular) with a warning; an unpaired right image only warns.
std::vector<StereoImagePair> PairStereoImages(
    const Dataset& dataset, int64_t max_difference_ns,
    std::vector<std::string>* warnings);

// sensor.yaml rate_hz if set, else the median frame interval.
double LocalizationFrameRate(const Dataset& dataset);

// cam0_from_cam1 from the two sensor.yaml T_BS.
Rigid3d LeftFromRight(const Dataset& dataset);

}  // namespace dcslam
