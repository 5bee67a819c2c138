// The mapper's core: beam classes (REP 117), ray insertion with free-space clearing, growth of
// the grid, change boxes, scans in any sensor orientation, map_server and OctoMap files.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "sar_mapping/map_io.h"
#include "sar_mapping/occupancy_mapper.h"
#include "synthetic_world.h"

namespace sm = sar::mapping;
using sm::testing::planarPose;
using sm::testing::scanOf;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

int8_t cellAt(const sm::Grid2D& g, double x, double y) {
  int cx, cy;
  if (!g.worldToCell(x, y, &cx, &cy)) return sm::kUnknown;
  return g.at(cx, cy);
}

// A hit on a face that lies on a cell boundary may fall in the cell on either side.
bool occupiedWithinCell(const sm::Grid2D& g, double x, double y) {
  for (double dx : {-0.05, 0.0, 0.05})
    for (double dy : {-0.05, 0.0, 0.05})
      if (cellAt(g, x + dx, y + dy) == sm::kOccupied) return true;
  return false;
}

sm::Scan oneBeam(float r, double range_min = 0.1, double range_max = 10.0) {
  sm::Scan s;
  s.angle_min = 0.0;
  s.angle_increment = 0.01;
  s.range_min = range_min;
  s.range_max = range_max;
  s.ranges = {r};
  return s;
}

}  // namespace

TEST(MapperBeams, ClassifiesAsRep117) {
  using sm::BeamKind;
  EXPECT_EQ(sm::classifyBeam(1.0f, 0.1, 10, 80), BeamKind::kHit);
  EXPECT_EQ(sm::classifyBeam(kInf, 0.1, 10, 80), BeamKind::kNoReturn);
  EXPECT_EQ(sm::classifyBeam(-kInf, 0.1, 10, 80), BeamKind::kDropped);
  EXPECT_EQ(sm::classifyBeam(kNaN, 0.1, 10, 80), BeamKind::kDropped);
  EXPECT_EQ(sm::classifyBeam(0.05f, 0.1, 10, 80), BeamKind::kDropped);    // below range_min
  EXPECT_EQ(sm::classifyBeam(10.0f, 0.1, 10, 80), BeamKind::kNoReturn);   // at range_max
  EXPECT_EQ(sm::classifyBeam(12.0f, 0.1, 10, 80), BeamKind::kNoReturn);   // beyond range_max
  EXPECT_EQ(sm::classifyBeam(85.0f, 0.1, 100, 80), BeamKind::kNoReturn);  // beyond max_range_m
  EXPECT_EQ(sm::classifyBeam(79.0f, 0.1, 100, 80), BeamKind::kHit);
}

TEST(MapperInsert, HitMarksEndAndClearsRay) {
  sm::OccupancyMapper m(sm::MapperConfig{});
  const auto st = m.insertScan(oneBeam(2.0f), planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(st.hits, 1);
  const auto& g = m.grid();
  EXPECT_EQ(cellAt(g, 2.02, 0.02), sm::kOccupied);
  for (double x = 0.1; x < 1.9; x += 0.05) EXPECT_EQ(cellAt(g, x, 0.02), sm::kFree) << x;
  EXPECT_EQ(cellAt(g, 2.2, 0.02), sm::kUnknown);  // behind the hit
  EXPECT_EQ(cellAt(g, 1.0, 0.5), sm::kUnknown);   // beside the beam
}

TEST(MapperInsert, NoReturnClearsToLimitAndNeverMarks) {
  sm::MapperConfig cfg;
  cfg.no_return_clear_m = 3.0;
  sm::OccupancyMapper m(cfg);
  const auto st = m.insertScan(oneBeam(kInf), planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(st.no_return, 1);
  const auto& g = m.grid();
  for (double x = 0.1; x < 2.9; x += 0.05) EXPECT_EQ(cellAt(g, x, 0.02), sm::kFree) << x;
  EXPECT_EQ(cellAt(g, 3.3, 0.02), sm::kUnknown);
  for (int8_t v : g.data()) EXPECT_NE(v, sm::kOccupied);
}

TEST(MapperInsert, OutOfRangeReadingsAreNoReturnsNaNAndTooCloseAreIgnored) {
  sm::OccupancyMapper m(sm::MapperConfig{});
  sm::Scan s = oneBeam(0.0f, 0.1, 4.0);
  s.ranges = {kNaN, -kInf, 0.05f, 4.0f, 7.5f};  // beams at 0..0.04 rad
  const auto st = m.insertScan(s, planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(st.dropped, 3);
  EXPECT_EQ(st.no_return, 2);
  EXPECT_EQ(st.hits, 0);
  // The two no-return beams (3.0 and 4.0 centi-radians) cleared up to range_max = 4 m.
  EXPECT_EQ(cellAt(m.grid(), 0.02 + 3.5 * std::cos(0.035), 0.02 + 3.5 * std::sin(0.035)),
            sm::kFree);
  for (int8_t v : m.grid().data()) EXPECT_NE(v, sm::kOccupied);
  // A scan of NaNs only leaves the map as it was.
  sm::OccupancyMapper m2(sm::MapperConfig{});
  sm::Scan nan = oneBeam(kNaN);
  nan.ranges.assign(100, kNaN);
  m2.insertScan(nan, planarPose(0, 0, 0.2, 0));
  EXPECT_TRUE(m2.grid().emptyGrid());
}

TEST(MapperInsert, RoomScanMapsWallsAndInterior) {
  const auto world = sm::testing::defaultArena();
  sm::OccupancyMapper m(sm::MapperConfig{});
  for (int k = 0; k < 5; ++k)
    m.insertScan(scanOf(world, 1.0 + k * 0.5, 1.0, 0.3 * k),
                 planarPose(1.0 + k * 0.5, 1.0, 0.2, 0.3 * k));
  const auto& g = m.grid();
  EXPECT_TRUE(occupiedWithinCell(g, 1.52, 0.0));  // south wall (its face at y = 0)
  EXPECT_TRUE(occupiedWithinCell(g, 0.0, 2.02));  // west wall
  EXPECT_EQ(cellAt(g, 2.0, 2.0), sm::kFree);
  EXPECT_EQ(cellAt(g, 4.0, 2.5), sm::kUnknown);   // inside a box: never seen
  EXPECT_TRUE(occupiedWithinCell(g, 3.7, 2.52));  // its west face (x = 3.7)
  // The grid covers the arena's walls and no more than a growth chunk beyond.
  EXPECT_LE(g.originX(), -0.0);
  EXPECT_GE(g.originX() + g.width() * g.resolution(), 10.0);
  EXPECT_LE(g.width() * g.resolution(), 10.0 + 2 * 2.0 + 0.05);
}

TEST(MapperInsert, LongRangeScans) {
  // Four beams of 60 m: the scan's key box (2400 x 2400 cells) is deduplicated by hashing
  // instead of stamps; the result is the same as for short beams.
  sm::OccupancyMapper m(sm::MapperConfig{});
  sm::Scan s = oneBeam(60.0f, 0.1, 100.0);
  s.angle_increment = M_PI / 2;
  s.ranges = {60.0f, 60.0f, 60.0f, 60.0f};
  const auto st = m.insertScan(s, planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(st.hits, 4);
  const auto& g = m.grid();
  for (const auto& [x, y] : {std::pair{60.02, 0.02}, {0.02, 60.02}, {-59.98, 0.02}, {0.02, -59.98}})
    EXPECT_TRUE(occupiedWithinCell(g, x, y)) << x << " " << y;
  for (const auto& [x, y] : {std::pair{30.02, 0.02}, {0.02, 30.02}, {-29.98, 0.02}, {0.02, -29.98}})
    EXPECT_EQ(cellAt(g, x, y), sm::kFree) << x << " " << y;
  EXPECT_EQ(cellAt(g, 30.0, 30.0), sm::kUnknown);
}

TEST(MapperInsert, SensorInAnyOrientation) {
  // A laser mounted upside down (rolled by pi) sees its beams mirrored: beam angle +a points to
  // -a in the map. The mapper must use the full 3D pose, not only the yaw.
  sm::OccupancyMapper m(sm::MapperConfig{});
  sm::Scan s = oneBeam(2.0f);
  s.angle_min = M_PI / 2;  // +90 deg in the sensor frame
  Eigen::Isometry3d t = planarPose(0.02, 0.02, 0.2, 0.0);
  t.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  m.insertScan(s, t);
  EXPECT_EQ(cellAt(m.grid(), 0.02, -1.98), sm::kOccupied);
  EXPECT_EQ(cellAt(m.grid(), 0.02, 2.02), sm::kUnknown);
}

TEST(MapperGrid, GrowsWithTheExploredAreaAndKeepsCells) {
  sm::MapperConfig cfg;
  cfg.growth_chunk_cells = 20;
  sm::OccupancyMapper m(cfg);
  m.insertScan(oneBeam(2.0f), planarPose(0.02, 0.02, 0.2, 0.0));
  auto c1 = m.takeChanges();
  EXPECT_TRUE(c1.geometry_changed);
  EXPECT_FALSE(c1.cells.empty());
  const sm::Grid2D before = m.grid();
  EXPECT_EQ(before.width() % 20, 0);
  // Far away in -x, -y: the grid grows in both directions, old cells stay where they were.
  m.insertScan(oneBeam(2.0f), planarPose(-14.98, -9.98, 0.2, M_PI / 2));
  auto c2 = m.takeChanges();
  EXPECT_TRUE(c2.geometry_changed);
  const auto& g = m.grid();
  EXPECT_GT(g.width(), before.width());
  EXPECT_GT(g.height(), before.height());
  EXPECT_LE(g.originX(), -15.0);
  EXPECT_LE(g.originY(), -10.0);
  for (int y = 0; y < before.height(); ++y)
    for (int x = 0; x < before.width(); ++x)
      ASSERT_EQ(g.atAbs(before.originCellX() + x, before.originCellY() + y), before.at(x, y));
  EXPECT_EQ(cellAt(g, -14.98, -7.98), sm::kOccupied);
  // Rescanning the same beam changes nothing new in the grid's geometry.
  m.insertScan(oneBeam(2.0f), planarPose(-14.98, -9.98, 0.2, M_PI / 2));
  EXPECT_FALSE(m.takeChanges().geometry_changed);
  // The change box holds the changed cells.
  EXPECT_LE(c2.cells.min_y, -200);  // cell of y = -9.98 at 5 cm: -200
  EXPECT_GE(c2.cells.max_y, -160);  // the hit at y = -7.98: -160
}

TEST(MapperGrid, OccupiedCellIsClearedByLaterRaysThroughIt) {
  sm::OccupancyMapper m(sm::MapperConfig{});
  for (int i = 0; i < 3; ++i) m.insertScan(oneBeam(1.0f), planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(cellAt(m.grid(), 1.02, 0.02), sm::kOccupied);
  for (int i = 0; i < 10; ++i) m.insertScan(oneBeam(3.0f), planarPose(0.02, 0.02, 0.2, 0.0));
  EXPECT_EQ(cellAt(m.grid(), 1.02, 0.02), sm::kFree);  // the obstacle moved away
  EXPECT_EQ(cellAt(m.grid(), 3.02, 0.02), sm::kOccupied);
}

// The clamped-key shortcut of insertScan against OctoMap's own update of the same scans
// (insertPointCloud: each voxel once per scan, hits not also cleared): every leaf the same.
// A box appears, stays long enough for its faces to clamp occupied and goes again, so voxels
// go clamped free -> occupied -> clamped occupied -> free; the Rover drives and turns.
TEST(MapperInsert, ClampedKeysLeaveTheMapAsOctomapMakesIt) {
  const auto without_box = sm::testing::defaultArena();
  sm::MapperConfig cfg;
  sm::OccupancyMapper m(cfg);
  octomap::OcTree ref(cfg.resolution_m);
  ref.setProbHit(cfg.prob_hit);
  ref.setProbMiss(cfg.prob_miss);
  ref.setClampingThresMin(cfg.clamp_min);
  ref.setClampingThresMax(cfg.clamp_max);
  ref.setOccupancyThres(cfg.occupancy_threshold);
  auto box_world = without_box;
  box_world.addBox(2.0, 3.0, 0.6, 0.6);
  for (int k = 0; k < 60; ++k) {
    const auto& w = (k >= 15 && k < 40) ? box_world : without_box;
    const double x = 1.0 + 0.05 * k, y = 1.2 + 0.02 * k, yaw = 0.11 * k;
    const sm::Scan scan = scanOf(w, x, y, yaw);
    const Eigen::Isometry3d pose = planarPose(x, y, 0.2, yaw);
    m.insertScan(scan, pose);
    octomap::Pointcloud cloud;  // the end points as insertScan computes them, to the bit
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      const double r = scan.ranges[i];
      ASSERT_TRUE(std::isfinite(r));  // the arena is closed: every beam hits
      const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
      const Eigen::Vector3d e =
          pose.translation() +
          pose.linear() * Eigen::Vector3d(std::cos(a) * r, std::sin(a) * r, 0.0);
      cloud.push_back(static_cast<float>(e.x()), static_cast<float>(e.y()),
                      static_cast<float>(e.z()));
    }
    const Eigen::Vector3d o = pose.translation();
    ref.insertPointCloud(cloud,
                         octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                          static_cast<float>(o.z())),
                         -1.0, true);
    if (k == 39) {
      EXPECT_TRUE(occupiedWithinCell(m.grid(), 2.0, 2.7));  // the box's south face
    }
  }
  size_t leaves = 0, clamped = 0;
  for (auto it = ref.begin_leafs(); it != ref.end_leafs(); ++it) {
    const octomap::OcTreeNode* n = m.tree().search(it.getKey());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->getLogOdds(), it->getLogOdds());
    ++leaves;
    clamped += it->getLogOdds() <= ref.getClampingThresMinLog() ||
               it->getLogOdds() >= ref.getClampingThresMaxLog();
  }
  size_t mine = 0;
  for (auto it = m.tree().begin_leafs(); it != m.tree().end_leafs(); ++it) ++mine;
  EXPECT_EQ(mine, leaves);
  EXPECT_GT(leaves, 10000u);
  EXPECT_GT(clamped, leaves / 2);                        // the shortcut was taken
  EXPECT_FALSE(occupiedWithinCell(m.grid(), 2.0, 2.7));  // the box went: cleared again
}

TEST(MapIo, SaveLoadRoundTripIsIdentical) {
  const auto world = sm::testing::defaultArena();
  sm::OccupancyMapper m(sm::MapperConfig{});
  m.insertScan(scanOf(world, 2.0, 2.0, 0.0), planarPose(2.0, 2.0, 0.2, 0.0));
  m.insertScan(scanOf(world, 7.0, 6.0, 1.0), planarPose(7.0, 6.0, 0.2, 1.0));
  const auto dir =
      std::filesystem::temp_directory_path() / ("sar_map_io_" + std::to_string(::getpid()));
  const std::string yaml = sm::saveMapServer(m.grid(), (dir / "run" / "map").string());
  const sm::Grid2D loaded = sm::loadMapServer(yaml);
  EXPECT_TRUE(loaded.sameGeometry(m.grid()));
  EXPECT_EQ(loaded.data(), m.grid().data());
  int occupied = 0;
  for (int8_t v : loaded.data()) occupied += v == sm::kOccupied;
  EXPECT_GT(occupied, 100);
  // The OctoMap file holds the same occupied voxels.
  const std::string bt = (dir / "run" / "map.bt").string();
  ASSERT_TRUE(m.writeOctomap(bt));
  octomap::OcTree tree(0.05);
  ASSERT_TRUE(tree.readBinary(bt));
  int occ_voxels = 0, matched = 0;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    ++occ_voxels;
    matched += cellAt(m.grid(), it.getX(), it.getY()) == sm::kOccupied;
  }
  EXPECT_GT(occ_voxels, 100);
  EXPECT_EQ(matched, occ_voxels);
  std::filesystem::remove_all(dir);
}

TEST(MapIo, ReadsMapServerImagesWithThresholdsAndNegate) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sar_map_io2_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {  // 3 x 2 image: row 0 (top) = 0, 128, 254; row 1 = 205, 255, 10
    std::ofstream f(dir / "m.pgm", std::ios::binary);
    f << "P5\n3 2\n255\n";
    const unsigned char px[6] = {0, 128, 254, 205, 255, 10};
    f.write(reinterpret_cast<const char*>(px), 6);
    std::ofstream y(dir / "m.yaml");
    y << "image: m.pgm\nresolution: 0.1\norigin: [-1.5, 2.0, 0.0]\nnegate: 0\n"
         "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
    std::ofstream y2(dir / "n.yaml");
    y2 << "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 1\n"
          "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  const auto g = sm::loadMapServer((dir / "m.yaml").string());
  EXPECT_EQ(g.width(), 3);
  EXPECT_EQ(g.height(), 2);
  EXPECT_NEAR(g.originX(), -1.5, 1e-12);
  EXPECT_NEAR(g.originY(), 2.0, 1e-12);
  // grid row 1 = image row 0
  EXPECT_EQ(g.at(0, 1), sm::kOccupied);  // p = 1
  EXPECT_EQ(g.at(1, 1), sm::kUnknown);   // p = 0.498
  EXPECT_EQ(g.at(2, 1), sm::kFree);      // p = 0.004
  EXPECT_EQ(g.at(0, 0), sm::kUnknown);   // 205: p = 0.196 is not below free_thresh
  EXPECT_EQ(g.at(1, 0), sm::kFree);
  EXPECT_EQ(g.at(2, 0), sm::kOccupied);  // p = 0.96
  int cx, cy;
  ASSERT_TRUE(g.worldToCell(-1.45, 2.15, &cx, &cy));
  EXPECT_EQ(cx, 0);
  EXPECT_EQ(cy, 1);
  const auto n = sm::loadMapServer((dir / "n.yaml").string());
  EXPECT_EQ(n.at(0, 1), sm::kFree);
  EXPECT_EQ(n.at(1, 0), sm::kOccupied);
  EXPECT_THROW(sm::loadMapServer((dir / "missing.yaml").string()), sm::MapIoError);
  std::filesystem::remove_all(dir);
}
