// Occupancy mapping from planar range scans into an OctoMap (Hornung et al., "OctoMap: an
// efficient probabilistic 3D mapping framework based on octrees", Autonomous Robots 2013): each
// beam updates the voxels along its ray as free and its end voxel as occupied (log-odds, clamped),
// and the octree is projected into a 2D grid over a slab around the scan height: a column is
// occupied if a voxel of the slab is, free if one is free and none occupied, unknown otherwise.
// The grid grows with the explored area. No ROS here; the node feeds scans and poses.
#pragma once

#include <octomap/OcTree.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "sar_mapping/grid.h"

namespace sar::mapping {

struct MapperConfig {
  double resolution_m = 0.05;       // voxel and grid cell size
  double max_range_m = 80.0;        // beams are cut here (a longer reading counts as no return)
  double no_return_clear_m = 80.0;  // a beam with no return clears free space up to this (0 = not)
  double prob_hit = 0.7, prob_miss = 0.4;  // OctoMap's defaults (Hornung et al. 2013)
  double clamp_min = 0.12, clamp_max = 0.97;
  double occupancy_threshold = 0.5;
  double slab_half_height_m = 0.25;  // the 2D grid covers the scan height +- this
  int growth_chunk_cells = 40;       // the grid grows by whole chunks (2 m at 5 cm)
};

// A planar scan as sensor_msgs/LaserScan describes it (REP 117 readings: +inf no return,
// -inf too close, NaN no measurement), in the sensor's frame (beams in its x-y plane).
struct Scan {
  double angle_min = 0, angle_increment = 0;
  double range_min = 0, range_max = 0;
  std::vector<float> ranges;
};

struct ScanStats {
  int hits = 0;       // beams with an end point (occupied)
  int no_return = 0;  // +inf or at/beyond range_max (or max_range_m): free space only
  int dropped = 0;    // NaN, -inf, below range_min: no information
};

// Beam classification shared by the mapper and the costmap's marking and clearing.
enum class BeamKind { kHit, kNoReturn, kDropped };
BeamKind classifyBeam(float r, double range_min, double range_max, double max_range_m);

class OccupancyMapper {
 public:
  explicit OccupancyMapper(const MapperConfig& cfg);

  // Inserts a scan taken with the sensor at `map_T_sensor`.
  ScanStats insertScan(const Scan& scan, const Eigen::Isometry3d& map_T_sensor);

  const Grid2D& grid() const { return grid_; }
  const MapperConfig& config() const { return cfg_; }
  const octomap::OcTree& tree() const { return *tree_; }

  // Cells changed (absolute lattice box) since the last call, and whether the grid's geometry
  // changed (then a client needs the whole grid); resets both.
  struct Changes {
    CellBox cells;
    bool geometry_changed = false;
  };
  Changes takeChanges();

  // OctoMap binary file (.bt, max-likelihood); false if it cannot be written.
  bool writeOctomap(const std::string& path);

  size_t memoryBytes() const { return tree_->memoryUsage() + grid_.data().size(); }

 private:
  void projectColumn(const octomap::OcTreeKey& key, uint16_t kz_lo, uint16_t kz_hi);

  MapperConfig cfg_;
  std::unique_ptr<octomap::OcTree> tree_;
  Grid2D grid_;
  CellBox dirty_;
  bool geometry_changed_ = false;
  struct End {
    octomap::point3d point;
    octomap::OcTreeKey key;
    bool hit;
  };
  std::vector<End> ends_;  // per-scan buffers, kept to spare allocations
  std::vector<octomap::OcTreeKey> free_list_, occ_list_;
  std::vector<uint32_t> stamps_;
  uint32_t stamp_ = 0;
  octomap::KeySet seen_;
  octomap::KeyRay ray_;
  // voxels whose log-odds sit at a clamping bound: true the upper (occupied), false the lower
  // (free); an update towards that bound leaves them as they are (insertScan skips it)
  octomap::KeyBoolMap clamped_;
};

}  // namespace sar::mapping
