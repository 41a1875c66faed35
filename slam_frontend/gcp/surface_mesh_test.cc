#include "slam_frontend/gcp/surface_mesh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <random>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

using HeightFn = std::function<double(double, double)>;

// Points on z = height(x, y) over [0, sx] x [0, sy] with Gaussian noise and
// a fraction of outliers up to 0.3 above the ground (plants, posts).
std::vector<Eigen::Vector3d> SamplePoints(const HeightFn& height, double sx,
                                          double sy, int n, double noise,
                                          double outlier_fraction,
                                          uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(0, sx), uy(0, sy), u01(0, 1);
  std::normal_distribution<double> gauss(0, noise);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < n; ++k) {
    const double x = ux(rng), y = uy(rng);
    double z = height(x, y) + gauss(rng);
    if (u01(rng) < outlier_fraction) z += 0.3 * u01(rng);
    points.emplace_back(x, y, z);
  }
  return points;
}

// The true intersection of a ray with z = height(x, y), by fine stepping
// and bisection.
double TrueRayParameter(const HeightFn& height, const Eigen::Vector3d& o,
                        const Eigen::Vector3d& d) {
  auto above = [&](double t) {
    const Eigen::Vector3d p = o + t * d;
    return p.z() - height(p.x(), p.y());
  };
  double t0 = 0.0, t1 = 0.0;
  for (double t = 0.0; t < 100.0; t += 1e-3) {
    if (above(t) <= 0.0) {
      t1 = t;
      break;
    }
    t0 = t;
  }
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (t0 + t1);
    (above(mid) > 0.0 ? t0 : t1) = mid;
  }
  return 0.5 * (t0 + t1);
}

const HeightFn kWavy = [](double x, double y) {
  return 0.04 * std::sin(1.3 * x) + 0.03 * std::cos(0.9 * y) + 0.01 * x;
};

TEST(SurfaceMesh, FlatGroundWithOutliers) {
  const HeightFn flat = [](double, double) { return 0.2; };
  const auto points = SamplePoints(flat, 4, 3, 20000, 0.001, 0.1, 1);
  const SurfaceMesh mesh =
      SurfaceMesh::Fit(points, {Eigen::Vector3d(2, 1.5, 1.5)}, {});
  EXPECT_GT(mesh.Up().z(), 0.9999);
  EXPECT_GT(mesh.cell_size(), 0.01);
  EXPECT_LT(mesh.cell_size(), 0.1);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> ux(0.2, 3.8), uy(0.2, 2.8);
  double base = 0.0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d x(ux(rng), uy(rng), 0.0);
    const auto h = mesh.HeightAt(x);
    ASSERT_TRUE(h.has_value());
    const auto hit = mesh.IntersectRay(Eigen::Vector3d(x.x(), x.y(), 1.7),
                                       -Eigen::Vector3d::UnitZ());
    ASSERT_TRUE(hit.has_value());
    // HeightAt is above the mesh's base plane, here z = const up to the
    // plane fit's tilt (~1e-4 rad).
    if (k == 0) base = hit->z() - *h;
    EXPECT_NEAR(hit->z() - *h, base, 3e-4);
    // Robust heights ignore the 10% of points above the ground.
    EXPECT_NEAR(hit->z(), 0.2, 0.001);
    EXPECT_NEAR(hit->x(), x.x(), 1e-9);
  }
}

TEST(SurfaceMesh, WavyTerrainRaysMatchTruth) {
  const auto points = SamplePoints(kWavy, 5, 4, 40000, 0.001, 0.05, 3);
  SurfaceMeshOptions options;
  const SurfaceMesh mesh =
      SurfaceMesh::Fit(points, {Eigen::Vector3d(2.5, 2, 1.6)}, options);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> ux(0.5, 4.5), uy(0.5, 3.5),
      tilt(-0.25, 0.25);
  double sum_sq = 0.0;
  const int n = 300;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d o(ux(rng), uy(rng), 1.6);
    const Eigen::Vector3d d =
        Eigen::Vector3d(tilt(rng), tilt(rng), -1.0).normalized();
    const auto hit = mesh.IntersectRay(o, d);
    ASSERT_TRUE(hit.has_value());
    const Eigen::Vector3d truth = o + TrueRayParameter(kWavy, o, d) * d;
    const double err = (*hit - truth).norm();
    EXPECT_LT(err, 0.004);
    sum_sq += err * err;
  }
  EXPECT_LT(std::sqrt(sum_sq / n), 0.0015);
}

// The model frame of a SLAM map is not z-up: the mesh must find the plane.
TEST(SurfaceMesh, RotatedFrame) {
  const auto points = SamplePoints(kWavy, 5, 4, 30000, 0.001, 0.0, 5);
  const Eigen::Quaterniond rot(
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 0.5).normalized()));
  const Eigen::Vector3d shift(10, -3, 7);
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : points) moved.push_back(rot * p + shift);
  const SurfaceMesh mesh =
      SurfaceMesh::Fit(moved, {rot * Eigen::Vector3d(2.5, 2, 1.6) + shift}, {});
  EXPECT_GT(mesh.Up().dot(rot * Eigen::Vector3d::UnitZ()), 0.999);
  const Eigen::Vector3d o(2.2, 1.7, 1.6);
  const Eigen::Vector3d d = Eigen::Vector3d(0.2, -0.1, -1).normalized();
  const Eigen::Vector3d truth = o + TrueRayParameter(kWavy, o, d) * d;
  const auto hit = mesh.IntersectRay(rot * o + shift, rot * d);
  ASSERT_TRUE(hit.has_value());
  EXPECT_LT((*hit - (rot * truth + shift)).norm(), 0.003);
}

TEST(SurfaceMesh, HolesAreFilledOnlyWhenSmall) {
  const HeightFn flat = [](double, double) { return 0.0; };
  std::vector<Eigen::Vector3d> points;
  for (const auto& p : SamplePoints(flat, 6, 2, 30000, 0.0005, 0.0, 6)) {
    // A 0.08 m gap (small) and a 1 m gap (large).
    if (p.x() > 1.0 && p.x() < 1.08) continue;
    if (p.x() > 3.0 && p.x() < 4.0) continue;
    points.push_back(p);
  }
  SurfaceMeshOptions options;
  options.cell_size = 0.04;
  options.max_hole_fill_cells = 2;
  const SurfaceMesh mesh =
      SurfaceMesh::Fit(points, {Eigen::Vector3d(3, 1, 2)}, options);
  EXPECT_GT(mesh.NumFilledVertices(), 0u);
  const Eigen::Vector3d down = -Eigen::Vector3d::UnitZ();
  const auto small = mesh.IntersectRay(Eigen::Vector3d(1.04, 1, 1), down);
  ASSERT_TRUE(small.has_value());
  EXPECT_NEAR(small->z(), 0.0, 1e-3);
  EXPECT_FALSE(mesh.IntersectRay(Eigen::Vector3d(3.5, 1, 1), down));
  // A ray that first crosses the large hole still hits beyond it.
  const auto far = mesh.IntersectRay(Eigen::Vector3d(3.5, 1, 0.5),
                                     Eigen::Vector3d(1, 0, -0.5).normalized());
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR(far->x(), 4.5, 0.01);
  // Rays away from the mesh or outside it miss.
  EXPECT_FALSE(
      mesh.IntersectRay(Eigen::Vector3d(2, 1, 1), Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(mesh.IntersectRay(Eigen::Vector3d(-5, 1, 1), down));
}

// The grid reaches past the points on every side, whatever the extent's
// fraction of a cell.
TEST(SurfaceMesh, CoversTheWholeExtent) {
  const HeightFn flat = [](double, double) { return 0.0; };
  for (const double cell : {0.03, 0.037, 0.049}) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i <= 100; ++i) {
      for (int j = 0; j <= 60; ++j) points.emplace_back(0.01 * i, 0.01 * j, 0);
    }
    SurfaceMeshOptions options;
    options.cell_size = cell;
    const SurfaceMesh mesh =
        SurfaceMesh::Fit(points, {Eigen::Vector3d(0.5, 0.3, 1)}, options);
    for (const Eigen::Vector2d& xy :
         {Eigen::Vector2d(0.999, 0.599), Eigen::Vector2d(0.001, 0.001),
          Eigen::Vector2d(0.999, 0.001), Eigen::Vector2d(0.001, 0.599)}) {
      const auto hit = mesh.IntersectRay(Eigen::Vector3d(xy.x(), xy.y(), 1),
                                         -Eigen::Vector3d::UnitZ());
      ASSERT_TRUE(hit.has_value())
          << "cell " << cell << " at " << xy.x() << ", " << xy.y();
      EXPECT_NEAR(hit->z(), flat(xy.x(), xy.y()), 1e-6);
    }
  }
}

TEST(SurfaceMesh, TriangulateIsConsistent) {
  const auto points = SamplePoints(kWavy, 2, 1, 5000, 0.001, 0.0, 7);
  const SurfaceMesh mesh =
      SurfaceMesh::Fit(points, {Eigen::Vector3d(1, 0.5, 1)}, {});
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> faces;
  mesh.Triangulate(&vertices, &faces);
  size_t num_steep = 0;
  EXPECT_EQ(faces.size(), mesh.NumTriangles());
  EXPECT_EQ(vertices.size(),
            mesh.NumSupportedVertices() + mesh.NumFilledVertices());
  for (const Eigen::Vector3i& f : faces) {
    for (int k = 0; k < 3; ++k) {
      ASSERT_GE(f[k], 0);
      ASSERT_LT(f[k], static_cast<int>(vertices.size()));
    }
    const Eigen::Vector3d n = (vertices[f[1]] - vertices[f[0]])
                                  .cross(vertices[f[2]] - vertices[f[0]]);
    const double up = n.normalized().dot(mesh.Up());
    EXPECT_GT(up, 0.0);  // Faces point up (winding).
    // The wavy ground slopes by < 5 degrees; the half-cell rim beyond the
    // points is extrapolated from one side and may tilt more.
    num_steep += up < 0.99;
  }
  EXPECT_LT(num_steep, faces.size() / 10);
  const Json summary = mesh.Summary();
  EXPECT_EQ(summary.at("num_triangles").AsInt(),
            static_cast<int64_t>(faces.size()));
}

TEST(SurfaceMesh, BadInput) {
  const Eigen::Vector3d view(0, 0, 1);
  EXPECT_THROW(SurfaceMesh::Fit({}, {view}, {}), Error);
  std::vector<Eigen::Vector3d> line;
  for (int k = 0; k < 100; ++k) line.emplace_back(0.01 * k, 0.02 * k, 0.0);
  try {
    SurfaceMesh::Fit(line, {view}, {});
    FAIL() << "collinear points accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("collinear"), std::string::npos);
  }
  const auto points = SamplePoints(kWavy, 1, 1, 100, 0.001, 0.0, 8);
  EXPECT_THROW(SurfaceMesh::Fit(points, {}, {}), Error);
  SurfaceMeshOptions bad;
  bad.support_radius_cells = 0.0;
  EXPECT_THROW(bad.Check(), Error);
  bad = SurfaceMeshOptions();
  bad.cell_size = -1.0;
  EXPECT_THROW(bad.Check(), Error);
  // A cell size far below the point spacing leaves no supported triangle.
  SurfaceMeshOptions sparse;
  sparse.cell_size = 0.002;
  sparse.max_hole_fill_cells = 0;
  EXPECT_THROW(SurfaceMesh::Fit(points, {view}, sparse), Error);
}

}  // namespace
}  // namespace dcslam
