#include <gtest/gtest.h>

#include <vector>

#include "mmx/common/random.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {
namespace {

struct Visit {
  std::int64_t index;
  double t0, t1;
};

std::vector<Visit> traverse(const GridGeometry& g, const Vec3& a, const Vec3& b) {
  std::vector<Visit> out;
  traverseSegment(g, a, b, [&](std::int64_t i, double t0, double t1) {
    out.push_back({i, t0, t1});
    return true;
  });
  return out;
}

TEST(GridGeometry, IndexRoundTrip) {
  const GridGeometry g(Vec3(-1, -2, 0), 0.1, Vec3i(7, 5, 3));
  for (std::int64_t i = 0; i < g.numCells(); ++i) EXPECT_EQ(g.index(g.coords(i)), i);
  EXPECT_EQ(g.index(1, 0, 0), 1);  // x fastest
  EXPECT_EQ(g.index(0, 1, 0), 7);
  EXPECT_EQ(g.index(0, 0, 1), 35);
}

TEST(Traverse, AxisAlignedSegmentVisitsEveryCellOnce) {
  const GridGeometry g(Vec3::Zero(), 1.0, Vec3i(10, 1, 1));
  const std::vector<Visit> cells = traverse(g, Vec3(0.5, 0.5, 0.5), Vec3(9.5, 0.5, 0.5));
  ASSERT_EQ(cells.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cells[i].index, i);
  EXPECT_DOUBLE_EQ(cells[0].t0, 0.0);
  EXPECT_DOUBLE_EQ(cells[0].t1, 0.5);
  EXPECT_DOUBLE_EQ(cells[9].t1, 9.0);
}

TEST(Traverse, StopsWhenFnReturnsFalse) {
  const GridGeometry g(Vec3::Zero(), 1.0, Vec3i(10, 1, 1));
  int n = 0;
  traverseSegment(g, Vec3(0.5, 0.5, 0.5), Vec3(9.5, 0.5, 0.5), [&](std::int64_t i, double, double) {
    ++n;
    return i < 3;
  });
  EXPECT_EQ(n, 4);
}

TEST(Traverse, ClipsToTheGridAndSkipsMisses) {
  const GridGeometry g(Vec3::Zero(), 1.0, Vec3i(4, 4, 4));
  // Starts and ends outside: only the cells inside, distances still from a.
  const std::vector<Visit> v = traverse(g, Vec3(-2.0, 0.5, 0.5), Vec3(6.0, 0.5, 0.5));
  ASSERT_EQ(v.size(), 4u);
  EXPECT_NEAR(v[0].t0, 2.0, 1e-12);
  EXPECT_NEAR(v[3].t1, 6.0, 1e-12);
  EXPECT_TRUE(traverse(g, Vec3(-2.0, 5.0, 0.5), Vec3(6.0, 5.0, 0.5)).empty());
  EXPECT_TRUE(traverse(g, Vec3(-2.0, -1.0, 0.5), Vec3(-1.0, 2.0, 0.5)).empty());
  // Zero-length segment: the cell holding the point.
  const std::vector<Visit> p = traverse(g, Vec3(1.5, 2.5, 3.5), Vec3(1.5, 2.5, 3.5));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].index, g.index(1, 2, 3));
}

TEST(Traverse, EndsInTheCellOfTheEndPoint) {
  // A segment ending exactly on a cell boundary ends in the cell cellOf(b) (the one beyond
  // the boundary), which the map uses as the hit cell.
  const GridGeometry g(Vec3::Zero(), 0.5, Vec3i(8, 8, 8));
  const std::vector<Visit> v = traverse(g, Vec3(0.25, 0.25, 0.25), Vec3(2.0, 0.25, 0.25));
  ASSERT_FALSE(v.empty());
  EXPECT_EQ(v.back().index, g.index(g.cellOf(Vec3(2.0, 0.25, 0.25))));
}

// The traversal against dense sampling of random segments: the cells must be the distinct
// cells met by sampling, in the same order, each entered where the previous one is left and
// neighbouring it through a face; sampling may only miss cells crossed for less than two
// sample spacings (corner cuts).
class TraverseDense : public ::testing::TestWithParam<double> {};

TEST_P(TraverseDense, MatchesDenseSampling) {
  const double res = GetParam();
  const GridGeometry g(Vec3(-1.3, 0.7, -0.2), res, Vec3i(23, 17, 11));
  const Vec3 lo = g.origin - Vec3::Constant(0.5 * res * 5);
  const Vec3 span = g.maxCorner() - g.origin + Vec3::Constant(res * 5);
  Rng rng(streamSeed(7, 1, static_cast<std::uint64_t>(res * 1000)));
  int total_cells = 0;
  for (int trial = 0; trial < 300; ++trial) {
    Vec3 a, b;
    for (int k = 0; k < 3; ++k) {
      a[k] = lo[k] + span[k] * rng.uniform();
      b[k] = lo[k] + span[k] * rng.uniform();
    }
    if (trial % 10 == 0) b[trial / 10 % 3] = a[trial / 10 % 3];  // axis-parallel cases
    const std::vector<Visit> v = traverse(g, a, b);
    const double length = (b - a).norm();

    // Dense sampling: the sequence of distinct cells.
    const int n = 20000;
    const double spacing = length / n;
    std::vector<std::int64_t> sampled;
    for (int s = 0; s <= n; ++s) {
      const Vec3 p = a + (b - a) * (static_cast<double>(s) / n);
      const Vec3i c = g.cellOf(p);
      if (!g.inside(c)) continue;
      const std::int64_t i = g.index(c);
      if (sampled.empty() || sampled.back() != i) sampled.push_back(i);
    }

    // Same cells in order: sampled is v with only short visits removed.
    std::size_t si = 0;
    for (const Visit& x : v) {
      if (si < sampled.size() && sampled[si] == x.index) {
        ++si;
      } else {
        EXPECT_LT(x.t1 - x.t0, 2.0 * spacing + 1e-12) << "trial " << trial << " cell " << x.index;
      }
    }
    EXPECT_EQ(si, sampled.size()) << "trial " << trial;
    total_cells += static_cast<int>(v.size());

    for (std::size_t k = 0; k < v.size(); ++k) {
      EXPECT_LE(v[k].t0, v[k].t1);
      EXPECT_GE(v[k].t0, 0.0);
      EXPECT_LE(v[k].t1, length * (1 + 1e-12));
      // The midpoint of the visit lies in the cell (up to rounding at its faces).
      const Vec3 mid = a + (b - a) * (0.5 * (v[k].t0 + v[k].t1) / length);
      const Vec3 c = g.center(g.coords(v[k].index));
      EXPECT_LE(((mid - c).cwiseAbs().array() - 0.5 * res).maxCoeff(), 1e-9);
      if (k == 0) continue;
      EXPECT_DOUBLE_EQ(v[k].t0, v[k - 1].t1);
      const Vec3i d = g.coords(v[k].index) - g.coords(v[k - 1].index);
      EXPECT_EQ(d.cwiseAbs().sum(), 1) << "trial " << trial;
    }
    // The visits cover the clipped segment, and end in the end point's cell when inside.
    if (!v.empty() && g.inside(g.cellOf(b))) {
      EXPECT_EQ(v.back().index, g.index(g.cellOf(b)));
    }
    if (!v.empty() && g.inside(g.cellOf(a))) {
      EXPECT_EQ(v.front().index, g.index(g.cellOf(a)));
      EXPECT_DOUBLE_EQ(v.front().t0, 0.0);
    }
  }
  EXPECT_GT(total_cells, 1000);  // the segments did cross the grid
}

INSTANTIATE_TEST_SUITE_P(Resolutions, TraverseDense, ::testing::Values(0.05, 0.1, 0.25, 1.0));

}  // namespace
}  // namespace mmx
