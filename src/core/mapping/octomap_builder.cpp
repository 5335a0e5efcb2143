#include "dynamic_fusion_slam/core/mapping/octomap_builder.h"

#include "dynamic_fusion_slam/core/mapping/octree_batch_update.h"
#include "dynamic_fusion_slam/core/mapping/sweep_ray_keys.h"

#include <octomap/OcTree.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

std::string OctomapOptions::validate() const {
  std::ostringstream err;
  if (!(resolution >= 0.01 && resolution <= 10.0)) err << "resolution must be in [0.01, 10] m; ";
  if (!(min_range >= 0.0)) err << "min_range must be >= 0; ";
  if (!(max_range > min_range && max_range <= 1000.0)) err << "need min_range < max_range <= 1000 m; ";
  if (!(prob_hit > 0.5 && prob_hit < 1.0)) err << "prob_hit must be in (0.5, 1); ";
  if (!(prob_miss > 0.0 && prob_miss < 0.5)) err << "prob_miss must be in (0, 0.5); ";
  if (!(clamping_min > 0.0 && clamping_min < prob_miss)) err << "clamping_min must be in (0, prob_miss); ";
  if (!(clamping_max > prob_hit && clamping_max < 1.0)) err << "clamping_max must be in (prob_hit, 1); ";
  if (!(occupancy_threshold > clamping_min && occupancy_threshold < clamping_max))
    err << "occupancy_threshold must be in (clamping_min, clamping_max); ";
  if (height_filter && !(min_z < max_z)) err << "height filter needs min_z < max_z; ";
  if (!std::isfinite(min_z) || !std::isfinite(max_z)) err << "min_z/max_z must be finite; ";
  return err.str();
}

OctomapBuilder::OctomapBuilder(const OctomapOptions& options) : options_(options) {
  const std::string err = options_.validate();
  if (!err.empty()) throw std::invalid_argument("OctomapOptions: " + err);
  tree_ = std::make_unique<BatchOcTree>(options_.resolution);
  keys_ = std::make_unique<SweepRayKeys>();
  tree_->setProbHit(options_.prob_hit);
  tree_->setProbMiss(options_.prob_miss);
  tree_->setClampingThresMin(options_.clamping_min);
  tree_->setClampingThresMax(options_.clamping_max);
  tree_->setOccupancyThres(options_.occupancy_threshold);
}

OctomapBuilder::~OctomapBuilder() = default;

OctomapInsertStats OctomapBuilder::insert(const std::vector<Eigen::Vector3f>& points_sensor,
                                          const Pose3& T_map_sensor) {
  return insert(makeMapScan(points_sensor, T_map_sensor));
}

OctomapInsertStats OctomapBuilder::insert(const MapScan& scan) {
  OctomapInsertStats st;
  st.non_finite = scan.non_finite;
  if (!scan.origin.allFinite()) return st;
  const Eigen::Vector3f o = scan.origin.cast<float>();
  const float min_r2 = static_cast<float>(options_.min_range * options_.min_range);
  used_.clear();
  used_.reserve(scan.points.size());
  for (const Eigen::Vector3f& p : scan.points) {
    if (!p.allFinite()) {
      ++st.non_finite;
      continue;
    }
    if ((p - o).squaredNorm() < min_r2) {
      ++st.too_close;
      continue;
    }
    if (options_.height_filter && (p.z() < options_.min_z || p.z() > options_.max_z)) {
      ++st.height_filtered;
      continue;
    }
    used_.push_back(p);
  }
  st.used = used_.size();
  if (used_.empty()) return st;
  if (options_.batch_insertion) {
    const SweepKeyCounts c = keys_->compute(*tree_, o, used_, options_.max_range, options_.discretize, &updates_);
    tree_->applySorted(updates_);
    st.free_voxels = c.free;
    st.occupied_voxels = c.occupied;
  } else {
    octomap::Pointcloud cloud;
    cloud.reserve(used_.size());
    for (const Eigen::Vector3f& p : used_) cloud.push_back(p.x(), p.y(), p.z());
    tree_->insertPointCloud(cloud, octomap::point3d(o.x(), o.y(), o.z()), options_.max_range,
                            options_.lazy_eval, options_.discretize);
    if (options_.lazy_eval) {
      tree_->updateInnerOccupancy();
      tree_->prune();
    }
  }
  st.inserted = true;
  ++scans_;
  return st;
}

const octomap::OcTree& OctomapBuilder::tree() const { return *tree_; }

std::vector<OccupiedVoxel> OctomapBuilder::occupiedVoxels() const {
  std::vector<OccupiedVoxel> out;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    out.push_back({Eigen::Vector3f(c.x(), c.y(), c.z()), static_cast<float>(it.getSize()),
                   static_cast<float>(it->getOccupancy())});
  }
  return out;
}

VoxelState OctomapBuilder::query(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return VoxelState::Unknown;
  const octomap::OcTreeNode* n = tree_->search(p.x(), p.y(), p.z());
  if (!n) return VoxelState::Unknown;
  return tree_->isNodeOccupied(n) ? VoxelState::Occupied : VoxelState::Free;
}

bool OctomapBuilder::occupiedBoundingBox(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = Eigen::Vector3d::Constant(-kInf);
  bool any = false;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    const double h = 0.5 * it.getSize();
    const Eigen::Vector3d v(c.x(), c.y(), c.z());
    lo = lo.cwiseMin(v - Eigen::Vector3d::Constant(h));
    hi = hi.cwiseMax(v + Eigen::Vector3d::Constant(h));
    any = true;
  }
  if (any) {
    *min = lo;
    *max = hi;
  }
  return any;
}

std::size_t OctomapBuilder::leafCount() const { return tree_->getNumLeafNodes(); }

std::size_t OctomapBuilder::occupiedCount() const {
  std::size_t n = 0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it)
    if (tree_->isNodeOccupied(*it)) ++n;
  return n;
}

std::size_t OctomapBuilder::freeCount() const { return leafCount() - occupiedCount(); }

std::size_t OctomapBuilder::memoryBytes() const { return tree_->memoryUsage(); }

std::string OctomapBuilder::writeBinary(const std::string& path) {
  tree_->prune();
  std::ofstream f(path.c_str(), std::ios_base::out | std::ios_base::binary);
  if (!f.is_open()) return "cannot open " + path + " for writing";
  if (!tree_->writeBinaryConst(f) || !f.good()) return "writing " + path + " failed";
  return "";
}

std::string OctomapBuilder::writeFull(const std::string& path) {
  tree_->prune();
  std::ofstream f(path.c_str(), std::ios_base::out | std::ios_base::binary);
  if (!f.is_open()) return "cannot open " + path + " for writing";
  if (!tree_->write(f) || !f.good()) return "writing " + path + " failed";
  return "";
}

void OctomapBuilder::clear() {
  tree_->clear();
  scans_ = 0;
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
