#include "dynamic_fusion_slam/core/mapping/sweep_ray_keys.h"

#include "dynamic_fusion_slam/core/mapping/octree_batch_update.h"

#include <algorithm>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

namespace {

/// The sweep's key box and a seen-bit per voxel in it; keys outside it (the DDA may round
/// one voxel past its end) and boxes too large for the bit set go to a hash set.
class SeenSet {
 public:
  SeenSet(const octomap::OcTreeKey& lo, const octomap::OcTreeKey& hi, std::uint64_t max_voxels,
          std::vector<std::uint64_t>* bits)
      : bits_(bits) {
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      n_[a] = static_cast<std::uint64_t>(hi[a]) - lo[a] + 1;
    }
    const std::uint64_t voxels = n_[0] * n_[1] * n_[2];
    use_bits_ = voxels <= max_voxels;
    if (use_bits_) {
      bits_->assign((voxels + 63) / 64, 0);
    } else {
      bits_->clear();
      bits_->shrink_to_fit();
    }
  }

  bool usesBits() const { return use_bits_; }

  /// Unmarks every key.
  void reset() {
    std::fill(bits_->begin(), bits_->end(), 0);
    overflow_.clear();
  }

  /// Marks @p k; true when it was not marked before.
  bool insert(const octomap::OcTreeKey& k) {
    if (use_bits_) {
      const std::uint64_t x = static_cast<std::uint64_t>(k[0] - lo_[0]);
      const std::uint64_t y = static_cast<std::uint64_t>(k[1] - lo_[1]);
      const std::uint64_t z = static_cast<std::uint64_t>(k[2] - lo_[2]);
      // Keys below lo_ wrap to huge values, so one comparison per axis checks the box.
      if (x < n_[0] && y < n_[1] && z < n_[2]) {
        const std::uint64_t i = (z * n_[1] + y) * n_[0] + x;
        std::uint64_t& word = (*bits_)[i >> 6];
        const std::uint64_t bit = 1ull << (i & 63);
        if (word & bit) return false;
        word |= bit;
        return true;
      }
    }
    return overflow_.insert(k).second;
  }

 private:
  std::vector<std::uint64_t>* bits_;
  int lo_[3] = {0, 0, 0};
  std::uint64_t n_[3] = {0, 0, 0};
  bool use_bits_ = false;
  octomap::KeySet overflow_;
};

}  // namespace

SweepKeyCounts SweepRayKeys::compute(const octomap::OcTree& tree, const Eigen::Vector3f& origin_f,
                                     const std::vector<Eigen::Vector3f>& points, double max_range,
                                     bool discretize, std::vector<std::uint64_t>* updates) {
  SweepKeyCounts c;
  updates->clear();
  const octomap::point3d origin(origin_f.x(), origin_f.y(), origin_f.z());
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(origin, origin_key)) {
    c.outside = points.size();
    return c;
  }

  // Keys of the returns and their box with the origin; a ray stays in the box of its two end
  // voxels, and a max-range ray ends between the origin and its return.
  point_keys_.clear();
  point_index_.clear();
  point_keys_.reserve(points.size());
  point_index_.reserve(points.size());
  octomap::OcTreeKey lo = origin_key, hi = origin_key;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& q = points[i];
    octomap::OcTreeKey k;
    if (!tree.coordToKeyChecked(octomap::point3d(q.x(), q.y(), q.z()), k)) {
      ++c.outside;
      continue;
    }
    point_keys_.push_back(k);
    point_index_.push_back(i);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[a]);
      hi[a] = std::max(hi[a], k[a]);
    }
  }
  SeenSet seen(lo, hi, max_bitset_voxels_, &bits_);
  c.hash_fallback = !seen.usesBits();

  // Ray ends, as computeDiscreteUpdate + computeUpdate choose them.
  ends_.clear();
  end_hit_.clear();
  end_keys_.clear();
  for (std::size_t j = 0; j < point_keys_.size(); ++j) {
    const octomap::OcTreeKey& k = point_keys_[j];
    const Eigen::Vector3f& q = points[point_index_[j]];
    octomap::point3d p(q.x(), q.y(), q.z());
    if (discretize) {
      if (!seen.insert(k)) continue;
      p = tree.keyToCoord(k);
    }
    if (max_range <= 0.0 || (p - origin).norm() <= max_range) {
      ends_.push_back(p);
      end_hit_.push_back(1);
      end_keys_.push_back(k);
      continue;
    }
    const octomap::point3d end = origin + (p - origin).normalized() * static_cast<float>(max_range);
    octomap::OcTreeKey ke;
    if (!tree.coordToKeyChecked(end, ke)) {
      ++c.outside;  // the ray is dropped (computeRayKeys would fail)
      continue;
    }
    ends_.push_back(end);
    end_hit_.push_back(0);
    end_keys_.push_back(ke);
  }
  if (discretize) seen.reset();

  // Occupied first: a voxel both crossed and hit is occupied (octomap prefers occupied).
  for (std::size_t i = 0; i < ends_.size(); ++i) {
    const octomap::OcTreeKey& k = end_keys_[i];
    if (end_hit_[i] && seen.insert(k)) {
      updates->push_back(encodeUpdate(k, true));
      ++c.occupied;
    }
  }
  for (std::size_t i = 0; i < ends_.size(); ++i) {
    ++c.rays;
    if (!tree.computeRayKeys(origin, ends_[i], ray_)) continue;
    c.ray_steps += ray_.size();
    for (const octomap::OcTreeKey& k : ray_) {
      if (seen.insert(k)) {
        updates->push_back(encodeUpdate(k, false));
        ++c.free;
      }
    }
  }
  sortUpdates(updates, &scratch_);
  return c;
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
