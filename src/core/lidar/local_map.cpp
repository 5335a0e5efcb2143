#include "dynamic_fusion_slam/core/lidar/local_map.h"

#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/lidar/preprocessing.h"

#include <pcl/common/transforms.h>

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

namespace dynamic_fusion_slam {
namespace core {
namespace lidar {

/// nanoflann adaptor and tree over one PCL cloud.
struct FeatureMap::Index {
  struct Adaptor {
    const Cloud* cloud;
    std::size_t kdtree_get_point_count() const { return cloud->size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*cloud)[i].data[dim]; }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>, Adaptor, 3,
                                                   std::uint32_t>;
  explicit Index(const Cloud* c) : adaptor{c}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
  int knn(const PointT& p, int k, std::vector<int>* idx, std::vector<float>* d2) const {
    std::uint32_t out[32];
    float dist[32];
    k = std::min(k, 32);
    const float q[3] = {p.x, p.y, p.z};
    const std::size_t n = tree.knnSearch(q, static_cast<std::size_t>(k), out, dist);
    idx->resize(n);
    d2->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      (*idx)[i] = static_cast<int>(out[i]);
      (*d2)[i] = dist[i];
    }
    return static_cast<int>(n);
  }
  Adaptor adaptor;
  Tree tree;
};

FeatureMap::FeatureMap() : edges_(new Cloud), planes_(new Cloud) {}
FeatureMap::~FeatureMap() = default;

void FeatureMap::build(Cloud::ConstPtr edges, Cloud::ConstPtr planes) {
  edges_ = edges ? edges : Cloud::ConstPtr(new Cloud);
  planes_ = planes ? planes : Cloud::ConstPtr(new Cloud);
  edge_index_.reset(edges_->empty() ? nullptr : new Index(edges_.get()));
  plane_index_.reset(planes_->empty() ? nullptr : new Index(planes_.get()));
}

int FeatureMap::nearestEdges(const PointT& p, int k, std::vector<int>* idx, std::vector<float>* d2) const {
  if (!edge_index_ || static_cast<int>(edges_->size()) < k) return 0;
  return edge_index_->knn(p, k, idx, d2);
}

int FeatureMap::nearestPlanes(const PointT& p, int k, std::vector<int>* idx, std::vector<float>* d2) const {
  if (!plane_index_ || static_cast<int>(planes_->size()) < k) return 0;
  return plane_index_->knn(p, k, idx, d2);
}

std::string LocalMapOptions::validate() const {
  std::ostringstream s;
  if (!(keyframe_distance > 0.0)) s << "keyframe_distance must be > 0; ";
  if (!(keyframe_angle_deg > 0.0)) s << "keyframe_angle_deg must be > 0; ";
  if (max_keyframes < 1 || max_keyframes > 1000) s << "max_keyframes must be in [1, 1000]; ";
  if (!(edge_voxel >= 0.0) || !(plane_voxel >= 0.0)) s << "voxel sizes must be >= 0; ";
  if (max_points < 100) s << "max_points must be >= 100; ";
  return s.str();
}

LocalMap::LocalMap(const LocalMapOptions& opt) : opt_(opt), map_(std::make_shared<FeatureMap>()) {}

void LocalMap::reset() {
  keyframes_.clear();
  map_ = std::make_shared<FeatureMap>();
}

bool LocalMap::needsKeyframe(const Pose3& T) const {
  if (keyframes_.empty()) return true;
  const Pose3 d = keyframes_.back().T_odom_lidar.inverse() * T;
  return d.translation().norm() > opt_.keyframe_distance ||
         logSO3(d.linear()).norm() > opt_.keyframe_angle_deg * M_PI / 180.0;
}

bool LocalMap::addKeyframe(const Pose3& T, const FeatureSet& body) {
  if (!T.matrix().allFinite()) return false;
  // The dense sets feed the map; fall back to the selected ones when they are absent.
  const Cloud::Ptr& e = (body.map_edges && !body.map_edges->empty()) ? body.map_edges : body.edges;
  const Cloud::Ptr& p = (body.map_planes && !body.map_planes->empty()) ? body.map_planes : body.planes;
  if (!e || !p || p->empty()) return false;
  auto finite = [](const Cloud& c) {
    for (const auto& q : c) {
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return false;
    }
    return true;
  };
  if (!finite(*e) || !finite(*p)) return false;
  Keyframe kf;
  kf.T_odom_lidar = T;
  kf.edges.reset(new Cloud);
  kf.planes.reset(new Cloud);
  const Eigen::Affine3f Tf(T.matrix().cast<float>());
  pcl::transformPointCloud(*voxelDownsample(*e, opt_.edge_voxel), *kf.edges, Tf);
  pcl::transformPointCloud(*voxelDownsample(*p, opt_.plane_voxel), *kf.planes, Tf);
  keyframes_.push_back(kf);
  while (static_cast<int>(keyframes_.size()) > opt_.max_keyframes) keyframes_.pop_front();
  rebuild();
  return true;
}

void LocalMap::rebuild() {
  Cloud all_e, all_p;
  for (const auto& kf : keyframes_) {
    all_e += *kf.edges;
    all_p += *kf.planes;
  }
  Cloud::Ptr e = voxelDownsample(all_e, opt_.edge_voxel);
  Cloud::Ptr p = voxelDownsample(all_p, opt_.plane_voxel);
  // Hard cap: keep an even subsample when the voxels still leave too many points.
  auto cap = [](Cloud::Ptr& c, std::size_t n) {
    if (c->size() <= n || n == 0) return;
    Cloud::Ptr s(new Cloud);
    const double stride = static_cast<double>(c->size()) / static_cast<double>(n);
    for (std::size_t i = 0; i < n; ++i) s->push_back((*c)[static_cast<std::size_t>(i * stride)]);
    c = s;
  };
  const std::size_t max_e = opt_.max_points / 5;
  cap(e, max_e);
  cap(p, opt_.max_points - e->size());
  auto m = std::make_shared<FeatureMap>();
  m->build(e, p);
  map_ = m;
}

}  // namespace lidar
}  // namespace core
}  // namespace dynamic_fusion_slam
