// The planner on costmaps inflated by the costmap's code: valid paths that keep
// the inscribed radius (checked by brute force along the path), headings, every
// OMPL planner, goal adjustment, start escape and each failure's reason.
#include <gtest/gtest.h>

#include <cmath>

#include "planning_test_maps.h"
#include "sar_planning/grid_astar.h"
#include "sar_planning/planner.h"

namespace sp = sar::planning;
using sp::testing::inflatedMap;
using sp::testing::kInscribed;

namespace {

// A 6 x 4 m room (walls one cell thick) split at x = 3 m by a wall with a 0.8 m
// door at y in [2.8, 3.6]; a closed 1 x 1 m box room in the lower right corner
// (x 4.5..5.5, y 0.5..1.5).
bool roomObstacles(double x, double y) {
  if (x < 0.1 || y < 0.1 || x > 5.9 || y > 3.9) return true;
  if (x > 3.0 && x < 3.1 && !(y > 2.8 && y < 3.6)) return true;
  const bool in_box_x = x > 4.5 && x<5.6, in_box_y = y> 0.5 && y < 1.6;
  const bool box_wall = in_box_x && in_box_y && !(x > 4.6 && x < 5.5 && y > 0.6 && y < 1.5);
  return box_wall;
}

sp::PlannerConfig config(const std::string& name = "rrtconnect") {
  sp::PlannerConfig c;
  c.traversability.inscribed_radius_m = kInscribed;
  c.ompl_planner = name;
  c.time_budget_s = 0.1;
  return c;
}

sp::PlanRequest request(double sx, double sy, double gx, double gy) {
  sp::PlanRequest r;
  r.start = {sx, sy, 0.3};
  r.goal = {gx, gy, 0};
  return r;
}

// Every 1 cm of the path keeps the inscribed radius from the lethal cells'
// centres.
double minClearance(const sp::CostmapView& m, const std::vector<sp::Pose2>& path, size_t from = 0) {
  double best = 1e9;
  for (size_t i = from; i + 1 < path.size(); ++i) {
    const double len = std::hypot(path[i + 1].x - path[i].x, path[i + 1].y - path[i].y);
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.01)));
    for (int k = 0; k <= n; ++k) {
      const double s = static_cast<double>(k) / n;
      best = std::min(best,
                      sp::testing::lethalClearance(m, path[i].x + s * (path[i + 1].x - path[i].x),
                                                   path[i].y + s * (path[i + 1].y - path[i].y)));
    }
  }
  return best;
}

class PlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { map_ = new sp::CostmapView(inflatedMap(60, 40, roomObstacles)); }
  static void TearDownTestSuite() { delete map_; }
  static sp::CostmapView* map_;
};
sp::CostmapView* PlannerTest::map_ = nullptr;

}  // namespace

TEST_F(PlannerTest, EveryOmplPlannerGivesAValidPathThroughTheDoor) {
  for (const std::string& name : sp::omplPlannerNames()) {
    sp::Planner planner(config(name));
    planner.setCostmap(*map_);
    const auto r = planner.plan(request(1.0, 1.0, 5.0, 2.5));
    ASSERT_TRUE(r.success()) << name << ": " << r.message;
    EXPECT_EQ(r.message, "ok");
    EXPECT_NEAR(r.path.front().x, 1.0, 1e-9);
    EXPECT_NEAR(r.path.back().y, 2.5, 1e-9);
    EXPECT_GE(minClearance(*map_, r.path), kInscribed - 1e-9) << name;
    bool through_door = false;
    for (size_t i = 1; i < r.path.size(); ++i) {
      if ((r.path[i - 1].x - 3.05) * (r.path[i].x - 3.05) <= 0) {
        through_door = r.path[i].y > 2.8 && r.path[i].y < 3.6;
      }
      EXPECT_LE(std::hypot(r.path[i].x - r.path[i - 1].x, r.path[i].y - r.path[i - 1].y),
                0.1 + 1e-9);  // pose_spacing_m
    }
    EXPECT_TRUE(through_door) << name;
    // The shortest 8-connected grid path is within a few per cent of the
    // optimum in the plane; a simplified path should not be much longer than
    // it.
    const auto a = sp::gridAstar(*map_, {10, 10}, {50, 25}, config().traversability, 0.0);
    ASSERT_TRUE(a.found);
    EXPECT_LT(r.length_m, 1.25 * a.length_m) << name;
    EXPECT_NEAR(r.length_m, sp::pathLength(r.path), 1e-9);
  }
}

TEST_F(PlannerTest, HeadingsFaceTheNextPoseAndTheGoalHeadingIsKept) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  auto req = request(1.0, 1.0, 5.0, 2.5);
  req.goal.yaw = 2.0;
  req.goal_has_heading = true;
  const auto r = planner.plan(req);
  ASSERT_TRUE(r.success()) << r.message;
  for (size_t i = 0; i + 1 < r.path.size(); ++i) {
    const double want = std::atan2(r.path[i + 1].y - r.path[i].y, r.path[i + 1].x - r.path[i].x);
    EXPECT_NEAR(std::remainder(r.path[i].yaw - want, 2 * M_PI), 0.0, 1e-9);
  }
  EXPECT_NEAR(r.path.back().yaw, 2.0, 1e-12);
}

TEST_F(PlannerTest, AstarAlgorithmThroughFreeCells) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  auto req = request(1.0, 1.0, 5.0, 2.5);
  req.algorithm = sp::Algorithm::kAstar;
  const auto r = planner.plan(req);
  ASSERT_TRUE(r.success()) << r.message;
  for (const auto& p : r.path) {
    sp::Cell c;
    ASSERT_TRUE(map_->worldToCell(p.x, p.y, &c));
    EXPECT_LT(map_->value(c.x, c.y), sp::kInscribedValue);
  }
}

TEST_F(PlannerTest, GoalInAWallIsMovedToTheNearestReachableFreeCell) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  // On the outer wall (x = 5.95): the nearest free cell is ~0.25 m inside.
  const auto r = planner.plan(request(1.0, 1.0, 5.95, 2.0));
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_TRUE(r.goal_adjusted);
  EXPECT_NE(r.message.find("goal moved"), std::string::npos) << r.message;
  const double moved = std::hypot(r.goal.x - 5.95, r.goal.y - 2.0);
  EXPECT_LE(moved, 0.5);
  EXPECT_TRUE(sp::pointValid(*map_, r.goal.x, r.goal.y, config().traversability));
  EXPECT_NEAR(r.path.back().x, r.goal.x, 1e-9);
  EXPECT_NEAR(r.path.back().y, r.goal.y, 1e-9);
  // No free cell is nearer the requested goal than the one chosen (cell
  // centres).
  for (int cy = 0; cy < map_->height(); ++cy)
    for (int cx = 0; cx < map_->width(); ++cx) {
      if (!sp::cellFree(*map_, cx, cy, config().traversability)) continue;
      double x, y;
      map_->cellCenter({cx, cy}, &x, &y);
      EXPECT_GE(std::hypot(x - 5.95, y - 2.0), moved - 1e-9);
    }
  EXPECT_GE(minClearance(*map_, r.path), kInscribed - 1e-9);
}

TEST_F(PlannerTest, GoalBeyondTheToleranceIsRefused) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  auto req = request(1.0, 1.0, 5.95, 2.0);
  req.tolerance_m = 0.1;
  const auto r = planner.plan(req);
  EXPECT_EQ(r.status, sp::Status::kGoalInObstacle);
  EXPECT_EQ(r.message.rfind("goal in obstacle", 0), 0u) << r.message;
  EXPECT_TRUE(r.path.empty());
}

TEST_F(PlannerTest, GoalInAClosedRoomIsUnreachable) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  const auto r = planner.plan(request(1.0, 1.0, 5.05, 1.05));
  EXPECT_EQ(r.status, sp::Status::kGoalUnreachable) << r.message;
  EXPECT_EQ(r.message.rfind("goal unreachable", 0), 0u) << r.message;
  // The goal on the closed room's wall: free cells near it lie only inside or
  // outside; outside is reachable, so it is moved there.
  const auto moved = planner.plan(request(1.0, 1.0, 4.55, 1.0));
  ASSERT_TRUE(moved.success()) << moved.message;
  EXPECT_LT(moved.goal.x, 4.55);
}

TEST_F(PlannerTest, StartFailures) {
  sp::Planner planner(config());
  EXPECT_EQ(planner.plan(request(1, 1, 2, 2)).status, sp::Status::kNoCostmap);
  planner.setCostmap(*map_);
  EXPECT_EQ(planner.plan(request(-1, 1, 2, 2)).status, sp::Status::kStartOutside);
  EXPECT_EQ(planner.plan(request(1, 1, 7, 2)).status, sp::Status::kGoalOutside);
  // In the 1-cell wall at x = 3.05 with the nearest free cell 0.2 m away,
  // beyond 0.1 m.
  auto cfg = config();
  cfg.start_tolerance_m = 0.1;
  sp::Planner strict(cfg);
  strict.setCostmap(*map_);
  const auto r = strict.plan(request(3.05, 1.5, 1.0, 1.0));
  EXPECT_EQ(r.status, sp::Status::kStartInObstacle);
  EXPECT_EQ(r.message.rfind("start in obstacle", 0), 0u) << r.message;
}

TEST_F(PlannerTest, StartInInflationIsLeftFirst) {
  sp::Planner planner(config());
  planner.setCostmap(*map_);
  const auto r = planner.plan(request(2.92, 1.5, 1.0, 1.0));  // 0.12 m from the wall's centre
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_TRUE(r.start_escaped);
  EXPECT_NEAR(r.path.front().x, 2.92, 1e-9);
  // After the escape point (within start_tolerance_m) the path keeps the
  // radius.
  size_t first_valid = 0;
  while (
      first_valid < r.path.size() &&
      !sp::pointValid(*map_, r.path[first_valid].x, r.path[first_valid].y, config().traversability))
    ++first_valid;
  ASSERT_LT(first_valid, r.path.size());
  EXPECT_LE(std::hypot(r.path[first_valid].x - 2.92, r.path[first_valid].y - 1.5), 0.3 + 1e-9);
  EXPECT_GE(minClearance(*map_, r.path, first_valid), kInscribed - 1e-9);
}

TEST_F(PlannerTest, TimeoutIsReported) {
  auto cfg = config();
  cfg.time_budget_s = 1e-7;
  sp::Planner planner(cfg);
  planner.setCostmap(*map_);
  const auto r = planner.plan(request(1.0, 1.0, 5.0, 2.5));
  EXPECT_EQ(r.status, sp::Status::kTimeout);
  EXPECT_EQ(r.message.rfind("timeout", 0), 0u) << r.message;
}

TEST(Planner, UnknownSpace) {
  // The right half unknown: a goal there is refused without allow_unknown,
  // planned with it.
  const auto map = inflatedMap(
      40, 20, [](double x, double y) { return x < 0.1 || y < 0.1 || x > 3.9 || y > 1.9; },
      [](double x, double) { return x > 2.0; });
  auto cfg = config();
  sp::Planner strict(cfg);
  strict.setCostmap(map);
  const auto refused = strict.plan(request(0.5, 1.0, 3.5, 1.0));
  EXPECT_EQ(refused.status, sp::Status::kGoalInObstacle) << refused.message;
  EXPECT_NE(refused.message.find("unknown"), std::string::npos) << refused.message;
  cfg.traversability.allow_unknown = true;
  sp::Planner open(cfg);
  open.setCostmap(map);
  const auto r = open.plan(request(0.5, 1.0, 3.5, 1.0));
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_NEAR(r.length_m, 3.0, 1e-9);  // in line of sight
}

TEST(Planner, StraightLineWhenInSight) {
  const auto map = inflatedMap(30, 30, [](double, double) { return false; });
  sp::Planner planner(config());
  planner.setCostmap(map);
  const auto r = planner.plan(request(0.5, 0.5, 2.5, 2.0));
  ASSERT_TRUE(r.success());
  EXPECT_NEAR(r.length_m, std::hypot(2.0, 1.5), 1e-9);
}
