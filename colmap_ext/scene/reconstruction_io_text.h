// Text model formatting shared by reconstruction_io.cc; not a public API.
#pragma once

#include <string>

#include "colmap_ext/scene/reconstruction.h"

namespace dcslam {
namespace internal {

std::string CamerasText(const Reconstruction& rec);
std::string ImagesText(const Reconstruction& rec);
std::string Points3DText(const Reconstruction& rec);
std::string RigsText(const Reconstruction& rec);
std::string FramesText(const Reconstruction& rec);
void ReadModelTextInto(const std::string& path, Reconstruction* rec);

}  // namespace internal
}  // namespace dcslam
