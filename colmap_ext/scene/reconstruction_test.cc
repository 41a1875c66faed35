#include "colmap_ext/scene/reconstruction.h"

#include <gtest/gtest.h>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

Reconstruction TwoViewScene() {
  Reconstruction rec;
  Camera cam =
      Camera::CreateFromModelId(1, CameraModelId::kPinhole, 500, 640, 480);
  rec.cameras[1] = cam;
  for (image_t id : {1u, 2u}) {
    Image image;
    image.image_id = id;
    image.name = "img" + std::to_string(id) + ".png";
    image.camera_id = 1;
    image.cam_from_world.translation = Eigen::Vector3d(id == 1 ? 0 : -1, 0, 0);
    rec.images[id] = image;
  }
  const Eigen::Vector3d x(0.5, 0.2, 4.0);
  for (auto& [id, image] : rec.images) {
    Point2D p;
    p.xy = cam.ImgFromCam(image.cam_from_world * x);
    image.points2D.push_back(p);
  }
  rec.AddPoint3D(x, {{1, 0}, {2, 0}});
  return rec;
}

TEST(Reconstruction, AddPointLinksObservations) {
  Reconstruction rec = TwoViewScene();
  ASSERT_EQ(rec.points3D.size(), 1u);
  const point3D_t id = rec.points3D.begin()->first;
  EXPECT_EQ(rec.images[1].points2D[0].point3D_id, id);
  EXPECT_EQ(rec.NumObservations(), 2u);
  EXPECT_DOUBLE_EQ(rec.MeanTrackLength(), 2.0);
  EXPECT_NO_THROW(rec.Validate());
  EXPECT_NEAR(rec.UpdateReprojectionErrors(), 0.0, 1e-9);
  // A 2D point cannot observe two points.
  EXPECT_THROW(rec.AddPoint3D(Eigen::Vector3d::Zero(), {{1, 0}}), Error);
  EXPECT_THROW(rec.AddPoint3D(Eigen::Vector3d::Zero(), {{9, 0}}), Error);
  rec.DeletePoint3D(id);
  EXPECT_FALSE(rec.images[1].points2D[0].HasPoint3D());
  EXPECT_NO_THROW(rec.Validate());
}

TEST(Reconstruction, ValidateFindsBrokenTracks) {
  Reconstruction rec = TwoViewScene();
  rec.points3D.begin()->second.track.push_back({2, 5});
  EXPECT_THROW(rec.Validate(), Error);
  rec = TwoViewScene();
  rec.images[2].camera_id = 7;
  EXPECT_THROW(rec.Validate(), Error);
}

TEST(Reconstruction, TransformKeepsProjections) {
  Reconstruction rec = TwoViewScene();
  const Sim3d t(3.0, ExpSO3<double>(Eigen::Vector3d(0.3, 0.1, -0.2)),
                Eigen::Vector3d(5, -2, 1));
  rec.Transform(t);
  EXPECT_NEAR(rec.UpdateReprojectionErrors(), 0.0, 1e-9);
  EXPECT_LT(
      (rec.images[2].ProjectionCenter() - t * Eigen::Vector3d(1, 0, 0)).norm(),
      1e-12);
}

}  // namespace
}  // namespace dcslam
