// COLMAP's id types and invalid sentinels (src/colmap/util/types.h).
#pragma once

#include <cstdint>
#include <limits>

namespace dcslam {

using camera_t = uint32_t;
using image_t = uint32_t;
using point2D_t = uint32_t;
using point3D_t = uint64_t;
using image_pair_t = uint64_t;

constexpr camera_t kInvalidCameraId = std::numeric_limits<camera_t>::max();
constexpr image_t kInvalidImageId = std::numeric_limits<image_t>::max();
constexpr point2D_t kInvalidPoint2DIdx = std::numeric_limits<point2D_t>::max();
constexpr point3D_t kInvalidPoint3DId = std::numeric_limits<point3D_t>::max();

// COLMAP's pair id: smaller image id first, identical in 3.8 and 4.x.
constexpr uint64_t kMaxNumImages = 2147483647;
inline image_pair_t ImagePairToPairId(image_t id1, image_t id2) {
  if (id1 > id2) {
    const image_t tmp = id1;
    id1 = id2;
    id2 = tmp;
  }
  return kMaxNumImages * id1 + id2;
}
inline void PairIdToImagePair(image_pair_t pair_id, image_t* id1,
                              image_t* id2) {
  *id2 = static_cast<image_t>(pair_id % kMaxNumImages);
  *id1 = static_cast<image_t>((pair_id - *id2) / kMaxNumImages);
}
inline bool SwapImagePair(image_t id1, image_t id2) { return id1 > id2; }

}  // namespace dcslam
