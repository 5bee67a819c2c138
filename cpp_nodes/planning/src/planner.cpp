#include "sar_planning/planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/objectives/StateCostIntegralObjective.h>
#include <ompl/base/spaces/SE2StateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <stdexcept>

#include "sar_planning/grid_astar.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace sar::planning {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fmt(const char* f, double a) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

const ob::SE2StateSpace::StateType* se2(const ob::State* s) {
  return s->as<ob::SE2StateSpace::StateType>();
}

// Motions are straight in x, y (SE(2)'s interpolation is linear in position);
// the heading does not matter for validity. Checked every `step_m`.
class XyMotionValidator : public ob::MotionValidator {
 public:
  XyMotionValidator(const ob::SpaceInformationPtr& si, const CostmapView* map, Traversability t,
                    double step_m)
      : ob::MotionValidator(si), map_(map), t_(t), step_m_(step_m) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const auto *a = se2(s1), *b = se2(s2);
    const bool ok = segmentValid(*map_, a->getX(), a->getY(), b->getX(), b->getY(), step_m_, t_);
    (ok ? valid_ : invalid_)++;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    const auto *a = se2(s1), *b = se2(s2);
    const double len = std::hypot(b->getX() - a->getX(), b->getY() - a->getY());
    const int n = std::max(1, static_cast<int>(std::ceil(len / step_m_)));
    for (int i = 1; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      if (!pointValid(*map_, a->getX() + s * (b->getX() - a->getX()),
                      a->getY() + s * (b->getY() - a->getY()), t_)) {
        last_valid.second = static_cast<double>(i - 1) / n;
        if (last_valid.first != nullptr)
          si_->getStateSpace()->interpolate(s1, s2, last_valid.second, last_valid.first);
        invalid_++;
        return false;
      }
    }
    valid_++;
    return true;
  }

 private:
  const CostmapView* map_;
  Traversability t_;
  double step_m_;
};

// The costmap's cost along the path, v / 98 per metre (inscribed and lethal: 1;
// unknown: 0).
class CostmapCostObjective : public ob::StateCostIntegralObjective {
 public:
  CostmapCostObjective(const ob::SpaceInformationPtr& si, const CostmapView* map)
      : ob::StateCostIntegralObjective(si, true), map_(map) {}
  ob::Cost stateCost(const ob::State* s) const override {
    Cell c;
    if (!map_->worldToCell(se2(s)->getX(), se2(s)->getY(), &c)) return ob::Cost(1.0);
    const int8_t v = map_->value(c.x, c.y);
    return ob::Cost(v <= 0 ? 0.0 : std::min(1.0, static_cast<double>(v) / kMaxInflationValue));
  }

 private:
  const CostmapView* map_;
};

// Poses from positions: each faces the next; the last takes `final_yaw` or
// keeps its heading.
std::vector<Pose2> withHeadings(const std::vector<std::pair<double, double>>& pts,
                                const Pose2& start, bool has_final_yaw, double final_yaw) {
  std::vector<Pose2> out;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    Pose2 p{pts[i].first, pts[i].second, 0};
    if (i + 1 < pts.size())
      p.yaw = std::atan2(pts[i + 1].second - p.y, pts[i + 1].first - p.x);
    else
      p.yaw = out.empty() ? start.yaw : out.back().yaw;
    out.push_back(p);
  }
  if (has_final_yaw && !out.empty()) out.back().yaw = final_yaw;
  return out;
}

// Drops coincident points, then inserts points so that none is more than
// `spacing` from the next.
std::vector<std::pair<double, double>> densify(const std::vector<std::pair<double, double>>& pts,
                                               double spacing) {
  std::vector<std::pair<double, double>> out;
  for (const auto& p : pts) {
    if (!out.empty() && std::hypot(p.first - out.back().first, p.second - out.back().second) < 1e-6)
      continue;
    if (!out.empty() && spacing > 0) {
      const auto q = out.back();
      const double len = std::hypot(p.first - q.first, p.second - q.second);
      const int n = static_cast<int>(std::ceil(len / spacing - 1e-9));
      for (int i = 1; i < n; ++i) {
        const double s = static_cast<double>(i) / n;
        out.push_back({q.first + s * (p.first - q.first), q.second + s * (p.second - q.second)});
      }
    }
    out.push_back(p);
  }
  if (out.size() == 1) out.push_back(out.front());  // start == goal: a path of two equal poses
  return out;
}

// Keeps the corners of a polyline of cell centres (drops points on a straight
// run).
std::vector<std::pair<double, double>> corners(const std::vector<std::pair<double, double>>& pts) {
  if (pts.size() < 3) return pts;
  std::vector<std::pair<double, double>> out{pts.front()};
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
    const double ax = pts[i].first - out.back().first, ay = pts[i].second - out.back().second;
    const double bx = pts[i + 1].first - pts[i].first, by = pts[i + 1].second - pts[i].second;
    if (std::abs(ax * by - ay * bx) > 1e-9 * (std::hypot(ax, ay) * std::hypot(bx, by) + 1e-12))
      out.push_back(pts[i]);
  }
  out.push_back(pts.back());
  return out;
}

}  // namespace

const char* statusName(Status s) {
  switch (s) {
    case Status::kOk:
      return "ok";
    case Status::kNoCostmap:
      return "no costmap";
    case Status::kStartOutside:
      return "start outside the costmap";
    case Status::kStartInObstacle:
      return "start in obstacle";
    case Status::kGoalOutside:
      return "goal outside the costmap";
    case Status::kGoalInObstacle:
      return "goal in obstacle";
    case Status::kGoalUnreachable:
      return "goal unreachable";
    case Status::kTimeout:
      return "timeout";
    case Status::kBadRequest:
      return "bad request";
  }
  return "?";
}

const std::vector<std::string>& omplPlannerNames() {
  static const std::vector<std::string> names{"rrtconnect", "rrtstar", "informed_rrtstar",
                                              "bitstar",    "prmstar", "grid_seed"};
  return names;
}

void seedRandom(unsigned seed) {
  if (seed != 0) ompl::RNG::setSeed(seed);
}

double pathLength(const std::vector<Pose2>& path) {
  double len = 0;
  for (std::size_t i = 1; i < path.size(); ++i)
    len += std::hypot(path[i].x - path[i - 1].x, path[i].y - path[i - 1].y);
  return len;
}

// OMPL's objects for the current costmap.
struct Planner::Ompl {
  ob::StateSpacePtr space;
  ob::SpaceInformationPtr si;
  ob::OptimizationObjectivePtr objective;
};

Planner::Planner(PlannerConfig cfg) : cfg_(std::move(cfg)) {
  const auto& names = omplPlannerNames();
  if (std::find(names.begin(), names.end(), cfg_.ompl_planner) == names.end())
    throw std::invalid_argument("unknown OMPL planner '" + cfg_.ompl_planner + "'");
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // no "Info: ... Created N states" per plan
}

Planner::~Planner() = default;

void Planner::setCostmap(CostmapView map) {
  map_ = std::move(map);
  ompl_.reset();
  if (map_.empty()) return;
  auto o = std::make_unique<Ompl>();
  auto space = std::make_shared<ob::SE2StateSpace>();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, map_.originX());
  bounds.setHigh(0, map_.originX() + map_.width() * map_.resolution());
  bounds.setLow(1, map_.originY());
  bounds.setHigh(1, map_.originY() + map_.height() * map_.resolution());
  space->setBounds(bounds);
  space->setSubspaceWeight(1, cfg_.heading_weight);
  o->space = space;
  o->si = std::make_shared<ob::SpaceInformation>(space);
  const CostmapView* m = &map_;
  const Traversability t = cfg_.traversability;
  o->si->setStateValidityChecker(
      [m, t](const ob::State* s) { return pointValid(*m, se2(s)->getX(), se2(s)->getY(), t); });
  o->si->setMotionValidator(
      std::make_shared<XyMotionValidator>(o->si, m, t, 0.25 * map_.resolution()));
  // The resolution also sets how finely the cost integral is sampled: about one
  // cell.
  o->si->setStateValidityCheckingResolution(map_.resolution() / space->getMaximumExtent());
  o->si->setup();
  auto multi = std::make_shared<ob::MultiOptimizationObjective>(o->si);
  multi->addObjective(std::make_shared<ob::PathLengthOptimizationObjective>(o->si), 1.0);
  if (cfg_.clearance_weight > 0)
    multi->addObjective(std::make_shared<CostmapCostObjective>(o->si, m), cfg_.clearance_weight);
  o->objective = multi;
  ompl_ = std::move(o);
}

PlanResult Planner::plan(const PlanRequest& req) {
  const auto t0 = Clock::now();
  PlanResult r;
  auto done = [&](Status s, std::string msg) {
    r.status = s;
    r.message = std::string(statusName(s)) + (msg.empty() ? "" : ": " + msg);
    r.plan_time_ms = secondsSince(t0) * 1e3;
    if (s != Status::kOk) r.path.clear();
    return r;
  };
  r.goal = req.goal;
  if (map_.empty()) return done(Status::kNoCostmap, "no costmap received yet");
  for (double v : {req.start.x, req.start.y, req.start.yaw, req.goal.x, req.goal.y, req.goal.yaw})
    if (!std::isfinite(v)) return done(Status::kBadRequest, "start or goal not finite");
  const double budget_s = req.time_budget_s > 0 ? req.time_budget_s : cfg_.time_budget_s;
  const double tol = req.tolerance_m >= 0 ? req.tolerance_m : cfg_.goal_tolerance_m;
  const Traversability& t = cfg_.traversability;
  const double res = map_.resolution();

  // The nearest cell centre within `radius` of (x, y) that `ok` accepts.
  auto nearestCell = [&](double x, double y, double radius, auto ok, Cell* best) {
    const int n = static_cast<int>(std::ceil(radius / res)) + 1;
    const int cx0 = static_cast<int>(std::floor((x - map_.originX()) / res));
    const int cy0 = static_cast<int>(std::floor((y - map_.originY()) / res));
    double best_d = std::numeric_limits<double>::infinity();
    for (int cy = cy0 - n; cy <= cy0 + n; ++cy) {
      for (int cx = cx0 - n; cx <= cx0 + n; ++cx) {
        if (!map_.contains(cx, cy) || !ok(cx, cy)) continue;
        double px, py;
        map_.cellCenter({cx, cy}, &px, &py);
        const double d = std::hypot(px - x, py - y);
        if (d <= radius && d < best_d) {
          best_d = d;
          *best = {cx, cy};
        }
      }
    }
    return std::isfinite(best_d);
  };

  // Start: a start in inflation is left towards the nearest free cell within
  // start_tolerance_m.
  Cell sc;
  if (!map_.worldToCell(req.start.x, req.start.y, &sc))
    return done(Status::kStartOutside, fmt("(%.2f", req.start.x) + fmt(", %.2f)", req.start.y));
  double psx = req.start.x, psy = req.start.y;
  std::string notes;
  if (!pointValid(map_, psx, psy, t)) {
    Cell free_cell;
    if (!nearestCell(
            req.start.x, req.start.y, cfg_.start_tolerance_m,
            [&](int cx, int cy) { return cellFree(map_, cx, cy, t); }, &free_cell))
      return done(Status::kStartInObstacle,
                  fmt("value %.0f", map_.value(sc.x, sc.y)) +
                      fmt(", no free cell within %.2f m", cfg_.start_tolerance_m));
    map_.cellCenter(free_cell, &psx, &psy);
    sc = free_cell;
    r.start_escaped = true;
    notes += fmt("start in inflation, left by %.2f m; ",
                 std::hypot(psx - req.start.x, psy - req.start.y));
  }
  const std::vector<uint8_t> reach = reachableMask(map_, sc, t);

  // Goal: kept if free and reachable; moved if in an obstacle or inflation;
  // else refused.
  Cell gc;
  if (!map_.worldToCell(req.goal.x, req.goal.y, &gc))
    return done(Status::kGoalOutside, fmt("(%.2f", req.goal.x) + fmt(", %.2f)", req.goal.y));
  double gx = req.goal.x, gy = req.goal.y;
  if (pointValid(map_, gx, gy, t)) {
    if (!reach[map_.index(gc.x, gc.y)])
      return done(Status::kGoalUnreachable, "no free path connects it to the start");
  } else {
    Cell moved;
    if (!nearestCell(
            gx, gy, tol, [&](int cx, int cy) { return reach[map_.index(cx, cy)] != 0; }, &moved)) {
      Cell any;
      const bool free_near = nearestCell(
          gx, gy, tol, [&](int cx, int cy) { return cellFree(map_, cx, cy, t); }, &any);
      if (free_near)
        return done(Status::kGoalUnreachable,
                    fmt("in an obstacle or inflation; the free cells within "
                        "%.2f m are not "
                        "reachable from the start",
                        tol));
      const int8_t v = map_.value(gc.x, gc.y);
      return done(Status::kGoalInObstacle,
                  std::string(v < 0 ? "unknown space" : fmt("value %.0f", v)) +
                      fmt(", no free cell within %.2f m", tol));
    }
    map_.cellCenter(moved, &gx, &gy);
    gc = moved;
    r.goal_adjusted = true;
    notes += fmt("goal moved %.2f m out of an obstacle or inflation; ",
                 std::hypot(gx - req.goal.x, gy - req.goal.y));
  }
  r.goal = {gx, gy, req.goal.yaw};

  std::vector<std::pair<double, double>> pts;
  const double step = 0.25 * res;
  if (segmentValid(map_, psx, psy, gx, gy, step, t)) {
    pts = {{psx, psy}, {gx, gy}};  // in line of sight: the straight segment is optimal
    r.line_of_sight = true;
  } else if (req.algorithm == Algorithm::kAstar) {
    const AstarResult a = gridAstar(map_, sc, gc, t, cfg_.astar_cost_weight, step);
    if (!a.found) return done(Status::kGoalUnreachable, "A* found no path");
    pts.push_back({psx, psy});
    for (std::size_t i = 1; i + 1 < a.cells.size(); ++i) {
      double x, y;
      map_.cellCenter(a.cells[i], &x, &y);
      pts.push_back({x, y});
    }
    pts.push_back({gx, gy});
    pts = corners(pts);
  } else {
    const auto deadline =
        t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget_s));
    auto remaining = [&] { return std::chrono::duration<double>(deadline - Clock::now()).count(); };
    const ob::SpaceInformationPtr& si = ompl_->si;
    ob::ScopedState<ob::SE2StateSpace> s(ompl_->space), g(ompl_->space);
    s->setXY(psx, psy);
    // Turning in place, the heading affects neither validity nor length: the states keep a
    // constant heading (so that no interpolation lands on SO(2)'s bound at pi, which Debian's
    // OMPL build asserts), and the path's headings are set afterwards.
    s->setYaw(0);
    g->setXY(gx, gy);
    g->setYaw(0);
    ompl_->space->enforceBounds(s.get());
    ompl_->space->enforceBounds(g.get());
    auto pdef = std::make_shared<ob::ProblemDefinition>(si);
    pdef->setStartAndGoalStates(s, g, 0.5 * res);
    pdef->setOptimizationObjective(ompl_->objective);
    og::PathSimplifier simplifier(si, pdef->getGoal(), ompl_->objective);
    auto refine = [&](og::PathGeometric& path) {
      // Simplification: corners first (validity), then shortcuts judged by the
      // objective.
      simplifier.reduceVertices(path);
      simplifier.shortcutPath(path);
      simplifier.reduceVertices(path);
      if (cfg_.smooth && remaining() > 0) {
        og::PathGeometric smooth(path);
        simplifier.smoothBSpline(smooth, 3, res / 10);
        bool ok = true;
        const auto& st = smooth.getStates();
        for (std::size_t i = 0; ok && i + 1 < st.size(); ++i)
          ok = segmentValid(map_, se2(st[i])->getX(), se2(st[i])->getY(), se2(st[i + 1])->getX(),
                            se2(st[i + 1])->getY(), step, t);
        if (ok) path = smooth;  // else keep the unsmoothed (checked) path
      }
    };
    std::optional<og::PathGeometric> best;
    double best_cost = std::numeric_limits<double>::infinity();
    auto consider = [&](og::PathGeometric& path) {
      refine(path);
      const double c = path.cost(ompl_->objective).value();
      if (c < best_cost) {
        best_cost = c;
        best = path;
      }
    };
    if (cfg_.ompl_planner == "grid_seed" && remaining() > 0) {
      // Every step of this A* path is a valid segment, and the simplifier keeps it valid. If
      // the checked steps do not connect what the reachability flood fill connected (a passage
      // about as wide as the clearance), the sampling planner below takes over.
      const AstarResult a = gridAstar(map_, sc, gc, t, cfg_.grid_seed_cost_weight, step);
      if (a.found) {
        std::vector<std::pair<double, double>> seed{{psx, psy}};
        for (std::size_t i = 1; i + 1 < a.cells.size(); ++i) {
          double x, y;
          map_.cellCenter(a.cells[i], &x, &y);
          seed.push_back({x, y});
        }
        seed.push_back({gx, gy});
        seed = corners(seed);
        og::PathGeometric path(si, s.get());
        ob::ScopedState<ob::SE2StateSpace> c(ompl_->space);
        for (std::size_t i = 1; i + 1 < seed.size(); ++i) {
          // a zero-length segment would make the shortcutting's interpolation NaN
          if (std::hypot(seed[i].first - seed[i - 1].first, seed[i].second - seed[i - 1].second) <
              1e-9)
            continue;
          c->setXY(seed[i].first, seed[i].second);
          c->setYaw(0);
          ompl_->space->enforceBounds(c.get());  // SO(2) is [-pi, pi): atan2 may give pi
          path.append(c.get());
        }
        path.append(g.get());
        consider(path);
      }
    }
    for (int attempt = 0; !best || attempt < cfg_.ompl_attempts; ++attempt) {
      if (remaining() <= 0) break;
      ob::PlannerPtr planner;
      const std::string& name = cfg_.ompl_planner;
      if (name == "rrtstar")
        planner = std::make_shared<og::RRTstar>(si);
      else if (name == "informed_rrtstar")
        planner = std::make_shared<og::InformedRRTstar>(si);
      else if (name == "bitstar")
        planner = std::make_shared<og::BITstar>(si);
      else if (name == "prmstar")
        planner = std::make_shared<og::PRMstar>(si);
      else
        planner = std::make_shared<og::RRTConnect>(si);
      pdef->clearSolutionPaths();
      planner->setProblemDefinition(pdef);
      planner->setup();
      const ob::PlannerStatus st =
          planner->solve(ob::timedPlannerTerminationCondition(remaining()));
      if (st != ob::PlannerStatus::EXACT_SOLUTION) continue;
      og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
      consider(path);
    }
    if (!best) return done(Status::kTimeout, fmt("no path found within %.0f ms", budget_s * 1e3));
    for (const ob::State* st : best->getStates()) pts.push_back({se2(st)->getX(), se2(st)->getY()});
  }
  if (r.start_escaped) pts.insert(pts.begin(), {req.start.x, req.start.y});
  r.path = withHeadings(densify(pts, cfg_.pose_spacing_m), req.start, req.goal_has_heading,
                        req.goal.yaw);
  r.length_m = pathLength(r.path);
  if (!notes.empty()) notes.resize(notes.size() - 2);
  done(Status::kOk, notes);
  if (notes.empty()) r.message = "ok";
  return r;
}

}  // namespace sar::planning
