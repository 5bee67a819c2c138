// Grid A*: optimal against an independent Dijkstra on seeded random grids and
// against closed forms on hand-made grids, no corner cutting, unknown space,
// the cost weight.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "planning_test_maps.h"
#include "sar_planning/grid_astar.h"

namespace sp = sar::planning;
using sp::Cell;
using sp::CostmapView;

namespace {

CostmapView rawMap(int w, int h, std::vector<int8_t> data) {
  return CostmapView(0.1, 0, 0, w, h, std::move(data));
}

// Dijkstra by repeated relaxation (Bellman-Ford) with the same step rule,
// written separately.
double referenceCost(const CostmapView& m, Cell s, Cell g, const sp::Traversability& t, double w) {
  const int W = m.width(), H = m.height();
  std::vector<double> d(static_cast<size_t>(W) * H, std::numeric_limits<double>::infinity());
  auto ok = [&](int x, int y) { return m.contains(x, y) && sp::cellFree(m, x, y, t); };
  if (!ok(s.x, s.y) || !ok(g.x, g.y)) return d[0];
  d[m.index(s.x, s.y)] = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (!ok(x, y) || !std::isfinite(d[m.index(x, y)])) continue;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            if ((dx == 0 && dy == 0) || !ok(x + dx, y + dy)) continue;
            if (dx != 0 && dy != 0 && !(ok(x + dx, y) && ok(x, y + dy))) continue;
            const int8_t v = m.value(x + dx, y + dy);
            const double c = 0.1 * std::hypot(dx, dy) * (1 + w * (v > 0 ? v / 98.0 : 0.0));
            double& dn = d[m.index(x + dx, y + dy)];
            if (d[m.index(x, y)] + c < dn - 1e-12) {
              dn = d[m.index(x, y)] + c;
              changed = true;
            }
          }
      }
  }
  return d[m.index(g.x, g.y)];
}

}  // namespace

TEST(GridAstar, FreeGridIsOctileDistance) {
  const CostmapView m = rawMap(20, 10, std::vector<int8_t>(200, 0));
  sp::Traversability t;
  t.inscribed_radius_m = 0;
  const auto r = sp::gridAstar(m, {1, 1}, {16, 7}, t, 0.0);
  ASSERT_TRUE(r.found);
  // 6 diagonal and 9 straight steps of 0.1 m.
  EXPECT_NEAR(r.length_m, 0.1 * (6 * std::sqrt(2.0) + 9), 1e-9);
  EXPECT_NEAR(r.cost, r.length_m, 1e-9);
  EXPECT_EQ(r.cells.front(), (Cell{1, 1}));
  EXPECT_EQ(r.cells.back(), (Cell{16, 7}));
  for (size_t i = 1; i < r.cells.size(); ++i) {
    EXPECT_LE(std::abs(r.cells[i].x - r.cells[i - 1].x), 1);
    EXPECT_LE(std::abs(r.cells[i].y - r.cells[i - 1].y), 1);
  }
}

TEST(GridAstar, WallWithGapGoesThroughTheGap) {
  // A wall at x = 5 from y = 0 to 8 (of 10 rows): the path must pass above it
  // at y = 9.
  std::vector<int8_t> d(100, 0);
  for (int y = 0; y <= 8; ++y) d[static_cast<size_t>(y) * 10 + 5] = 100;
  const CostmapView m = rawMap(10, 10, d);
  sp::Traversability t;
  t.inscribed_radius_m = 0;
  const auto r = sp::gridAstar(m, {2, 0}, {8, 0}, t, 0.0);
  ASSERT_TRUE(r.found);
  bool crossed_at_top = false;
  for (const Cell& c : r.cells) {
    EXPECT_NE(m.value(c.x, c.y), 100);
    if (c.x == 5) crossed_at_top = c.y == 9;
  }
  EXPECT_TRUE(crossed_at_top);
  EXPECT_NEAR(r.cost, referenceCost(m, {2, 0}, {8, 0}, t, 0.0), 1e-9);
}

TEST(GridAstar, NoCornerCutting) {
  // Two blocked cells touching at a corner: the diagonal between the free ones
  // is forbidden.
  std::vector<int8_t> d(9, 0);
  d[1] = 100;  // (1, 0)
  d[3] = 100;  // (0, 1)
  const CostmapView m = rawMap(3, 3, d);
  sp::Traversability t;
  t.inscribed_radius_m = 0;
  EXPECT_FALSE(sp::gridAstar(m, {0, 0}, {2, 2}, t, 0.0).found);
}

TEST(GridAstar, OptimalOnSeededRandomGrids) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 25, h = 18;
    std::vector<int8_t> d(static_cast<size_t>(w) * h);
    for (auto& v : d) {
      const double p = u(rng);
      v = p < 0.22 ? 100 : p < 0.3 ? 99 : p < 0.35 ? -1 : static_cast<int8_t>(u(rng) * 98);
    }
    const CostmapView m = rawMap(w, h, d);
    sp::Traversability t;
    t.inscribed_radius_m = 0;
    t.allow_unknown = trial % 2 == 0;
    const double weight = (trial % 3) * 2.0;
    const Cell s{static_cast<int>(u(rng) * w), static_cast<int>(u(rng) * h)};
    const Cell g{static_cast<int>(u(rng) * w), static_cast<int>(u(rng) * h)};
    const double ref = referenceCost(m, s, g, t, weight);
    const auto r = sp::gridAstar(m, s, g, t, weight);
    ASSERT_EQ(r.found, std::isfinite(ref)) << "trial " << trial;
    if (!r.found) continue;
    ++compared;
    EXPECT_NEAR(r.cost, ref, 1e-9) << "trial " << trial;
  }
  EXPECT_GE(compared, 10);  // enough solvable cases to mean something
}

TEST(GridAstar, UnknownSpace) {
  // A short way through unknown cells and a long way round through known free
  // space.
  std::vector<int8_t> d(15 * 9, 100);
  auto set = [&](int x, int y, int8_t v) { d[static_cast<size_t>(y) * 15 + x] = v; };
  for (int x = 1; x < 14; ++x) set(x, 1, 0), set(x, 7, 0);
  for (int y = 1; y < 8; ++y) set(1, y, 0), set(13, y, 0);
  for (int x = 2; x < 13; ++x) set(x, 4, -1);
  for (int y = 2; y < 7; ++y) set(1, y, 0), set(13, y, 0);
  set(1, 4, 0), set(13, 4, 0);
  const CostmapView m = rawMap(15, 9, d);
  sp::Traversability t;
  t.inscribed_radius_m = 0;
  const auto known = sp::gridAstar(m, {1, 4}, {13, 4}, t, 0.0);
  ASSERT_TRUE(known.found);
  for (const Cell& c : known.cells) EXPECT_GE(m.value(c.x, c.y), 0);
  t.allow_unknown = true;
  const auto through = sp::gridAstar(m, {1, 4}, {13, 4}, t, 0.0);
  ASSERT_TRUE(through.found);
  EXPECT_NEAR(through.length_m, 1.2, 1e-9);  // straight along y = 4
  EXPECT_LT(through.length_m, known.length_m);
}

TEST(GridAstar, CostWeightKeepsAwayFromInflation) {
  // A wall along y = 1.0 m; start and goal 0.3 m from it: with weight the path
  // moves away.
  const CostmapView m =
      sp::testing::inflatedMap(60, 30, [](double, double y) { return y > 0.0 && y < 0.1; });
  sp::Traversability t;
  const auto plain = sp::gridAstar(m, {5, 3}, {55, 3}, t, 0.0);
  const auto weighted = sp::gridAstar(m, {5, 3}, {55, 3}, t, 5.0);
  ASSERT_TRUE(plain.found && weighted.found);
  int max_y = 0;
  for (const Cell& c : weighted.cells) max_y = std::max(max_y, c.y);
  EXPECT_GT(max_y, 4);  // left the 0.3 m line for lower costs
  EXPECT_GT(weighted.length_m, plain.length_m);
  double plain_cost_under_weight = 0;
  for (size_t i = 1; i < plain.cells.size(); ++i) {
    const Cell& a = plain.cells[i - 1];
    const Cell& b = plain.cells[i];
    plain_cost_under_weight +=
        0.1 * std::hypot(b.x - a.x, b.y - a.y) * (1 + 5.0 * m.value(b.x, b.y) / 98.0);
  }
  EXPECT_LT(weighted.cost, plain_cost_under_weight);
}

TEST(GridAstar, StartOrGoalBlocked) {
  std::vector<int8_t> d(25, 0);
  d[12] = 99;
  const CostmapView m = rawMap(5, 5, d);
  sp::Traversability t;
  t.inscribed_radius_m = 0;
  EXPECT_FALSE(sp::gridAstar(m, {2, 2}, {0, 0}, t, 0).found);
  EXPECT_FALSE(sp::gridAstar(m, {0, 0}, {2, 2}, t, 0).found);
  EXPECT_TRUE(sp::gridAstar(m, {0, 0}, {4, 4}, t, 0).found);
}
