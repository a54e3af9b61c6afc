#include <gtest/gtest.h>

#include "mmx/map/grid.hpp"

namespace mmx {
namespace {

TEST(GridGeometry, IndexRoundTrip) {
  const GridGeometry g(Vec3(-1, -2, 0), 0.1, Vec3i(7, 5, 3));
  for (std::int64_t i = 0; i < g.numCells(); ++i) EXPECT_EQ(g.index(g.coords(i)), i);
}

TEST(Traverse, AxisAlignedSegmentVisitsEveryCellOnce) {
  const GridGeometry g(Vec3::Zero(), 1.0, Vec3i(10, 1, 1));
  std::vector<std::int64_t> cells;
  traverseSegment(g, Vec3(0.5, 0.5, 0.5), Vec3(9.5, 0.5, 0.5), [&](std::int64_t i, double, double) {
    cells.push_back(i);
    return true;
  });
  ASSERT_EQ(cells.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(cells[i], i);
}

}  // namespace
}  // namespace mmx
