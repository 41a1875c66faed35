#include "slam_frontend/linking/point_grid.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

std::vector<uint64_t> BruteForce(const std::vector<Eigen::Vector3d>& points,
                                 const Eigen::Vector3d& lo,
                                 const Eigen::Vector3d& hi) {
  std::vector<uint64_t> ids;
  for (size_t i = 0; i < points.size(); ++i) {
    if ((points[i].array() >= lo.array()).all() &&
        (points[i].array() <= hi.array()).all()) {
      ids.push_back(i);
    }
  }
  return ids;
}

TEST(PointGrid, BoxQueriesMatchBruteForce) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> coord(-3.0, 3.0);
  std::vector<Eigen::Vector3d> points;
  PointGrid grid(0.25);
  for (int i = 0; i < 5000; ++i) {
    points.emplace_back(coord(rng), coord(rng), 0.1 * coord(rng));
    grid.Insert(i, points.back());
  }
  EXPECT_EQ(grid.size(), 5000u);
  size_t total = 0;
  for (int q = 0; q < 300; ++q) {
    Eigen::Vector3d a(coord(rng), coord(rng), coord(rng));
    Eigen::Vector3d b(coord(rng), coord(rng), coord(rng));
    const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    const std::vector<uint64_t> found = grid.QueryBox(lo, hi);
    EXPECT_EQ(found, BruteForce(points, lo, hi)) << "query " << q;
    total += found.size();
  }
  EXPECT_GT(total, 10000u);  // The boxes were not all empty.
}

TEST(PointGrid, HugeBoxVisitsOnlyOccupiedCells) {
  PointGrid grid(0.1);
  std::vector<Eigen::Vector3d> points = {
      {0, 0, 0}, {-5, 2, 1}, {100, -200, 3}, {0.05, 0.05, 0.05}};
  for (size_t i = 0; i < points.size(); ++i) grid.Insert(10 - i, points[i]);
  const double big = 1e5;
  EXPECT_EQ(grid.QueryBox(Eigen::Vector3d::Constant(-big),
                          Eigen::Vector3d::Constant(big)),
            (std::vector<uint64_t>{7, 8, 9, 10}));
  EXPECT_EQ(grid.NumCells(), 3u);
}

TEST(PointGrid, ClosedBoxesNegativeCellsAndDuplicates) {
  PointGrid grid(0.25);
  grid.Insert(1, {-0.25, -0.25, 0});
  grid.Insert(2, {0.25, 0.5, 0});
  grid.Insert(2, {0.25, 0.5, 0});  // Same id twice: kept twice.
  grid.Insert(3, {-0.26, 0, 0});
  EXPECT_EQ(grid.QueryBox({-0.25, -0.25, 0}, {0.25, 0.5, 0}),
            (std::vector<uint64_t>{1, 2, 2}));
  EXPECT_EQ(grid.QueryBox({-0.3, -0.1, -1}, {-0.255, 0.1, 1}),
            (std::vector<uint64_t>{3}));
}

TEST(PointGrid, EmptyOrInvalidBoxesFindNothing) {
  PointGrid grid(0.5);
  grid.Insert(1, {0, 0, 0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(grid.QueryBox({1, 1, 1}, {-1, -1, -1}).empty());
  EXPECT_TRUE(grid.QueryBox({nan, -1, -1}, {1, 1, 1}).empty());
  EXPECT_EQ(grid.QueryBox({-1, -1, -1}, {1, 1, 1}).size(), 1u);
}

TEST(PointGrid, RejectsBadInput) {
  EXPECT_THROW(PointGrid(0.0), Error);
  EXPECT_THROW(PointGrid(std::numeric_limits<double>::quiet_NaN()), Error);
  PointGrid grid(0.25);
  EXPECT_THROW(grid.Insert(1, {std::numeric_limits<double>::infinity(), 0, 0}),
               Error);
  EXPECT_EQ(grid.size(), 0u);
  grid.Insert(1, {0, 0, 0});
  EXPECT_THROW(grid.Insert(2, {1e9, 0, 0}), Error);
  EXPECT_EQ(grid.size(), 1u);
}

// A diverged point (kilometres away) must not become the origin: with an
// explicit origin it is out of range and the others index normally.
TEST(PointGrid, ExplicitOriginKeepsFarPointsOut) {
  PointGrid grid(0.25, Eigen::Vector3d(1, 1, 0));
  EXPECT_FALSE(grid.InRange({3.7e5, 1.0e6, 6.1e5}));
  EXPECT_FALSE(grid.InRange({std::numeric_limits<double>::quiet_NaN(), 0, 0}));
  EXPECT_TRUE(grid.InRange({0, 0, 0}));
  EXPECT_THROW(grid.Insert(1, {3.7e5, 1.0e6, 6.1e5}), Error);
  grid.Insert(2, {0, 0, 0});
  grid.Insert(3, {2, 2, 0});
  EXPECT_EQ(grid.QueryBox({-1, -1, -1}, {3, 3, 1}),
            (std::vector<uint64_t>{2, 3}));
  EXPECT_THROW(PointGrid(0.25, Eigen::Vector3d(1e300 * 1e300, 0, 0)), Error);
}

TEST(PointGrid, LargeCoordinates) {
  const Eigen::Vector3d utm(512345.5, 5123456.25, 310.0);
  PointGrid grid(0.25);
  for (int i = 0; i < 100; ++i) {
    grid.Insert(i, utm + Eigen::Vector3d(0.1 * i, -0.05 * i, 0.01 * i));
  }
  EXPECT_EQ(
      grid.QueryBox(utm + Eigen::Vector3d(0.95, -5, -1),
                    utm + Eigen::Vector3d(2.05, 5, 1)),
      (std::vector<uint64_t>{10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20}));
}

}  // namespace
}  // namespace dcslam
