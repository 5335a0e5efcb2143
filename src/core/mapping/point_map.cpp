// PCL before any MRPT header (MRPT's CPointsMap.h needs pcl::io declared when PCL is present).
#include <pcl/io/pcd_io.h>

#include "dynamic_fusion_slam/core/mapping/point_map.h"

#include <mrpt/maps/CSimplePointsMap.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

namespace {
constexpr std::int64_t kKeyHalf = 1 << 20;  ///< 21 bits per axis: +-2^20 cubes

/// Packs the cube index of @p p into 63 bits; false when beyond the key range.
bool voxelKey(const Eigen::Vector3f& p, double edge, std::uint64_t* key) {
  std::uint64_t k = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::floor(static_cast<double>(p[a]) / edge);
    if (!(c >= -kKeyHalf && c < kKeyHalf)) return false;
    k = (k << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + kKeyHalf);
  }
  *key = k;
  return true;
}
}  // namespace

struct PointMap::Impl {
  mrpt::maps::CSimplePointsMap map;
};

std::string PointMapOptions::validate() const {
  std::ostringstream err;
  if (!(min_distance >= 0.001 && min_distance <= 10.0)) err << "min_distance must be in [0.001, 10] m; ";
  if (max_points < 1 || max_points > 100000000) err << "max_points must be in [1, 1e8]; ";
  if (!(min_range >= 0.0)) err << "min_range must be >= 0; ";
  if (!(max_range > min_range && max_range <= 1000.0)) err << "need min_range < max_range <= 1000 m; ";
  return err.str();
}

PointMap::PointMap(const PointMapOptions& options) : options_(options), impl_(new Impl) {
  const std::string err = options_.validate();
  if (!err.empty()) throw std::invalid_argument("PointMapOptions: " + err);
}

PointMap::~PointMap() = default;

PointMapInsertStats PointMap::insert(const MapScan& scan) {
  PointMapInsertStats st;
  st.non_finite = scan.non_finite;
  if (!scan.origin.allFinite()) return st;
  const Eigen::Vector3f o = scan.origin.cast<float>();
  const float r2_min = static_cast<float>(options_.min_range * options_.min_range);
  const float r2_max = static_cast<float>(options_.max_range * options_.max_range);
  for (const Eigen::Vector3f& p : scan.points) {
    if (!p.allFinite()) {
      ++st.non_finite;
      continue;
    }
    const float r2 = (p - o).squaredNorm();
    std::uint64_t key = 0;
    if (r2 < r2_min || r2 > r2_max || !voxelKey(p, options_.min_distance, &key)) {
      ++st.out_of_range;
      continue;
    }
    if (voxels_.count(key)) {
      ++st.duplicates;
      continue;
    }
    if (impl_->map.size() >= options_.max_points) {
      ++st.refused_full;
      continue;
    }
    voxels_.insert(key);
    impl_->map.insertPointFast(p.x(), p.y(), p.z());
    ++st.added;
  }
  if (st.added > 0) impl_->map.mark_as_modified();
  return st;
}

std::size_t PointMap::size() const { return impl_->map.size(); }

std::vector<Eigen::Vector3f> PointMap::points() const {
  std::vector<Eigen::Vector3f> out(impl_->map.size());
  const auto& xs = impl_->map.getPointsBufferRef_x();
  const auto& ys = impl_->map.getPointsBufferRef_y();
  const auto& zs = impl_->map.getPointsBufferRef_z();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Eigen::Vector3f(xs[i], ys[i], zs[i]);
  return out;
}

std::string PointMap::saveText(const std::string& path) const {
  if (!impl_->map.save3D_to_text_file(path)) return "cannot write " + path;
  return "";
}

void PointMap::clear() {
  impl_->map.clear();
  voxels_.clear();
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
