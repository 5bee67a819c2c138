#include "sar_mapping/occupancy_mapper.h"

#include <algorithm>
#include <cmath>

namespace sar::mapping {

namespace {
// OctoMap's key of coordinate 0 is 2^(depth-1); key k covers [(k - 2^15) res, (k - 2^15 + 1) res).
constexpr int64_t kKeyCenter = 32768;
// Largest key box deduplicated with stamps (16 MB): a 360-degree scan of 50 m range at 5 cm.
constexpr size_t kMaxDenseCells = size_t{4} << 20;
}  // namespace

BeamKind classifyBeam(float r, double range_min, double range_max, double max_range_m) {
  if (std::isnan(r)) return BeamKind::kDropped;
  if (std::isinf(r)) return r > 0 ? BeamKind::kNoReturn : BeamKind::kDropped;
  if (r < range_min) return BeamKind::kDropped;
  // Many drivers report range_max for no return; at or beyond the limit is no return.
  if (r >= range_max || r > max_range_m) return BeamKind::kNoReturn;
  return BeamKind::kHit;
}

OccupancyMapper::OccupancyMapper(const MapperConfig& cfg)
    : cfg_(cfg), tree_(std::make_unique<octomap::OcTree>(cfg.resolution_m)) {
  tree_->setProbHit(cfg_.prob_hit);
  tree_->setProbMiss(cfg_.prob_miss);
  tree_->setClampingThresMin(cfg_.clamp_min);
  tree_->setClampingThresMax(cfg_.clamp_max);
  tree_->setOccupancyThres(cfg_.occupancy_threshold);
  tree_->enableChangeDetection(true);
  grid_ = Grid2D(cfg_.resolution_m, 0, 0, 0, 0);
}

ScanStats OccupancyMapper::insertScan(const Scan& scan, const Eigen::Isometry3d& map_T_sensor) {
  ScanStats stats;
  const Eigen::Vector3d o = map_T_sensor.translation();
  const octomap::point3d origin(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                static_cast<float>(o.z()));
  octomap::OcTreeKey origin_key;
  if (!tree_->coordToKeyChecked(origin, origin_key)) return stats;
  const Eigen::Matrix3d rot = map_T_sensor.linear();
  const double clear_m = std::min({cfg_.no_return_clear_m, scan.range_max, cfg_.max_range_m});
  // End points first: their key box bounds every ray (a voxel traversal is monotonic per axis).
  ends_.clear();
  octomap::OcTreeKey lo = origin_key, hi = origin_key;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    const BeamKind kind = classifyBeam(r, scan.range_min, scan.range_max, cfg_.max_range_m);
    if (kind == BeamKind::kDropped || (kind == BeamKind::kNoReturn && clear_m <= 0)) {
      ++stats.dropped;
      continue;
    }
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const double len = kind == BeamKind::kHit ? static_cast<double>(r) : clear_m;
    const Eigen::Vector3d e = o + rot * Eigen::Vector3d(std::cos(a) * len, std::sin(a) * len, 0.0);
    const octomap::point3d end(static_cast<float>(e.x()), static_cast<float>(e.y()),
                               static_cast<float>(e.z()));
    octomap::OcTreeKey k;
    if (!tree_->coordToKeyChecked(end, k)) {
      ++stats.dropped;  // beyond the octree's extent (+-1638 m at 5 cm)
      continue;
    }
    ends_.push_back({end, k, kind == BeamKind::kHit});
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], k[d]);
      hi[d] = std::max(hi[d], k[d]);
    }
    ++(kind == BeamKind::kHit ? stats.hits : stats.no_return);
  }
  // Each voxel once per scan, a voxel hit in this scan not also cleared by it (as
  // OcTree::insertPointCloud). Deduplicated with per-scan stamps over the scans' key box, or a
  // hash set when that box is too large (long ranges).
  const size_t nx = static_cast<size_t>(hi[0] - lo[0]) + 1,
               ny = static_cast<size_t>(hi[1] - lo[1]) + 1;
  const size_t nz = static_cast<size_t>(hi[2] - lo[2]) + 1;
  const bool dense = nx * ny * nz <= kMaxDenseCells;
  if (dense) {
    if (stamps_.size() < nx * ny * nz) stamps_.assign(nx * ny * nz, 0);
    if (++stamp_ == 0) {  // wrapped: restart the stamps
      std::fill(stamps_.begin(), stamps_.end(), 0);
      stamp_ = 1;
    }
  } else {
    seen_.clear();
  }
  auto first_time = [&](const octomap::OcTreeKey& k) {
    if (!dense) return seen_.insert(k).second;
    const size_t idx =
        (static_cast<size_t>(k[2] - lo[2]) * ny + static_cast<size_t>(k[1] - lo[1])) * nx +
        static_cast<size_t>(k[0] - lo[0]);
    if (stamps_[idx] == stamp_) return false;
    stamps_[idx] = stamp_;
    return true;
  };
  occ_list_.clear();
  free_list_.clear();
  for (const auto& e : ends_)
    if (e.hit && first_time(e.key)) occ_list_.push_back(e.key);
  for (const auto& e : ends_) {
    if (tree_->computeRayKeys(origin, e.point, ray_))
      for (const auto& k : ray_)
        if (first_time(k)) free_list_.push_back(k);
    if (!e.hit && first_time(e.key)) free_list_.push_back(e.key);  // the beam went through it
  }
  // Most voxels of a scan are already clamped the way the scan pushes them (the free space
  // around the Rover, the walls it sees again): OctoMap's updateNode then only searches the tree
  // to find that and changes nothing. The keys known to be clamped skip that search; the map is
  // the same voxel for voxel (test_mapper: ClampedKeysLeaveTheMapAsOctomapMakesIt).
  const float min_log = tree_->getClampingThresMinLog(), max_log = tree_->getClampingThresMaxLog();
  auto update = [&](const octomap::OcTreeKey& k, bool occupied) {
    const auto known = clamped_.find(k);
    if (known != clamped_.end() && known->second == occupied) return;
    const octomap::OcTreeNode* n = tree_->updateNode(k, occupied, true);
    const bool at_bound =
        n != nullptr && (occupied ? n->getLogOdds() >= max_log : n->getLogOdds() <= min_log);
    if (at_bound)
      clamped_[k] = occupied;
    else if (known != clamped_.end())
      clamped_.erase(known);
  };
  for (const auto& k : free_list_) update(k, false);
  for (const auto& k : occ_list_) update(k, true);

  // Project the changed voxels' columns into the grid (slab at the sensor's height).
  const double zs = o.z();
  const uint16_t kz_lo = tree_->coordToKey(zs - cfg_.slab_half_height_m);
  const uint16_t kz_hi = tree_->coordToKey(zs + cfg_.slab_half_height_m);
  CellBox changed;
  for (auto it = tree_->changedKeysBegin(); it != tree_->changedKeysEnd(); ++it) {
    const auto& k = it->first;
    if (k[2] < kz_lo || k[2] > kz_hi) continue;
    changed.add(static_cast<int64_t>(k[0]) - kKeyCenter, static_cast<int64_t>(k[1]) - kKeyCenter);
  }
  if (!changed.empty()) {
    if (grid_.growToInclude(changed, cfg_.growth_chunk_cells)) geometry_changed_ = true;
    for (auto it = tree_->changedKeysBegin(); it != tree_->changedKeysEnd(); ++it) {
      const auto& k = it->first;
      if (k[2] < kz_lo || k[2] > kz_hi) continue;
      projectColumn(k, kz_lo, kz_hi);
    }
    dirty_.add(changed);
  }
  tree_->resetChangeDetection();
  return stats;
}

void OccupancyMapper::projectColumn(const octomap::OcTreeKey& key, uint16_t kz_lo, uint16_t kz_hi) {
  int8_t v = kUnknown;
  octomap::OcTreeKey k = key;
  for (uint32_t z = kz_lo; z <= kz_hi; ++z) {
    k[2] = static_cast<octomap::key_type>(z);
    const octomap::OcTreeNode* n = tree_->search(k);
    if (n == nullptr) continue;
    if (tree_->isNodeOccupied(n)) {
      v = kOccupied;
      break;
    }
    v = kFree;
  }
  grid_.setAbs(static_cast<int64_t>(key[0]) - kKeyCenter, static_cast<int64_t>(key[1]) - kKeyCenter,
               v);
}

OccupancyMapper::Changes OccupancyMapper::takeChanges() {
  Changes c;
  c.cells = dirty_;
  c.geometry_changed = geometry_changed_;
  dirty_ = CellBox();
  geometry_changed_ = false;
  return c;
}

bool OccupancyMapper::writeOctomap(const std::string& path) {
  tree_->updateInnerOccupancy();  // insertion is lazy: inner nodes are brought up to date here
  return tree_->writeBinaryConst(path);  // writeBinary would threshold and prune the live map
}

}  // namespace sar::mapping
