// PCL before any MRPT header (MRPT's CPointsMap.h needs pcl::io declared when PCL is present).
#include <pcl/io/pcd_io.h>

#include "dynamic_fusion_slam/core/mapping/occupancy_grid_2d.h"

#include <mrpt/maps/COccupancyGridMap2D.h>
#include <mrpt/obs/CObservation2DRangeScan.h>
#include <mrpt/poses/CPose3D.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

struct OccupancyGrid2D::Impl {
  mrpt::maps::COccupancyGridMap2D grid;
};

std::string OccupancyGrid2DOptions::validate() const {
  std::ostringstream err;
  if (!(resolution >= 0.01 && resolution <= 5.0)) err << "resolution must be in [0.01, 5] m; ";
  if (!(x_min < x_max && y_min < y_max)) err << "need x_min < x_max and y_min < y_max; ";
  if (!(std::abs(x_min) < 1e5 && std::abs(x_max) < 1e5 && std::abs(y_min) < 1e5 && std::abs(y_max) < 1e5))
    err << "initial extent beyond 1e5 m; ";
  if (!std::isfinite(floor_z)) err << "floor_z must be finite; ";
  if (!(std::isfinite(slice_min) && std::isfinite(slice_max) && slice_min < slice_max))
    err << "need finite slice_min < slice_max; ";
  if (!(min_range >= 0.0)) err << "min_range must be >= 0; ";
  if (!(max_range > min_range && max_range <= 200.0)) err << "need min_range < max_range <= 200 m; ";
  if (angular_bins < 8 || angular_bins > 36000) err << "angular_bins must be in [8, 36000]; ";
  if (!(update_certainty > 0.5 && update_certainty < 1.0)) err << "update_certainty must be in (0.5, 1); ";
  return err.str();
}

OccupancyGrid2D::OccupancyGrid2D(const OccupancyGrid2DOptions& options)
    : options_(options), impl_(new Impl) {
  const std::string err = options_.validate();
  if (!err.empty()) throw std::invalid_argument("OccupancyGrid2DOptions: " + err);
  clear();
}

OccupancyGrid2D::~OccupancyGrid2D() = default;

void OccupancyGrid2D::clear() {
  auto& g = impl_->grid;
  g.setSize(static_cast<float>(options_.x_min), static_cast<float>(options_.x_max),
            static_cast<float>(options_.y_min), static_cast<float>(options_.y_max),
            static_cast<float>(options_.resolution), 0.5f);
  auto& io = g.insertionOptions;
  io.maxDistanceInsertion = static_cast<float>(options_.max_range);
  io.maxOccupancyUpdateCertainty = static_cast<float>(options_.update_certainty);
  io.maxFreenessUpdateCertainty = 0.f;  // same as the occupancy certainty
  io.considerInvalidRangesAsFreeSpace = false;  // empty bins: nothing known
  io.useMapAltitude = false;
  io.wideningBeamsWithDistance = false;
  io.decimation = 1;
  scans_ = 0;
}

GridInsertStats OccupancyGrid2D::insert(const MapScan& scan) {
  GridInsertStats st;
  if (!scan.origin.allFinite()) return st;
  const int n = options_.angular_bins;
  std::vector<float> range(static_cast<std::size_t>(n), std::numeric_limits<float>::infinity());
  const double z_lo = options_.floor_z + options_.slice_min, z_hi = options_.floor_z + options_.slice_max;
  const double ox = scan.origin.x(), oy = scan.origin.y();
  const double two_pi = 2.0 * M_PI;
  for (const Eigen::Vector3f& p : scan.points) {
    if (!p.allFinite() || p.z() < z_lo || p.z() > z_hi) continue;
    const double dx = p.x() - ox, dy = p.y() - oy;
    const double r = std::hypot(dx, dy);
    if (!(r >= options_.min_range && r <= options_.max_range)) continue;
    ++st.slice_points;
    // MRPT's beam i points at -pi + i * 2 pi / (n - 1) (aperture 2 pi, right to left).
    const long i = std::lround((std::atan2(dy, dx) + M_PI) / two_pi * (n - 1));
    float& slot = range[static_cast<std::size_t>(std::min<long>(std::max<long>(i, 0), n - 1))];
    slot = std::min(slot, static_cast<float>(r));
  }
  if (st.slice_points == 0) return st;

  mrpt::obs::CObservation2DRangeScan obs;
  obs.aperture = static_cast<float>(two_pi);
  obs.rightToLeft = true;
  obs.maxRange = static_cast<float>(options_.max_range);
  obs.stdError = static_cast<float>(options_.resolution);
  obs.sensorPose = mrpt::poses::CPose3D(ox, oy, 0.0, 0.0, 0.0, 0.0);
  obs.resizeScan(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const bool ok = std::isfinite(range[static_cast<std::size_t>(i)]);
    obs.setScanRange(static_cast<std::size_t>(i), ok ? range[static_cast<std::size_t>(i)] : 0.f);
    obs.setScanRangeValidity(static_cast<std::size_t>(i), ok);
    st.valid_beams += ok ? 1 : 0;
  }
  auto& g = impl_->grid;
  const float r = static_cast<float>(options_.max_range + options_.resolution);
  g.resizeGrid(std::min(g.getXMin(), static_cast<float>(ox) - r), std::max(g.getXMax(), static_cast<float>(ox) + r),
               std::min(g.getYMin(), static_cast<float>(oy) - r), std::max(g.getYMax(), static_cast<float>(oy) + r),
               0.5f, false);
  st.inserted = g.insertObservation(obs);
  if (st.inserted) ++scans_;
  return st;
}

namespace {
/// MRPT cells hold the probability of being FREE (1 white, 0 black); unknown is 0.5.
int percent(float p_free) {
  if (std::abs(p_free - 0.5f) < 0.01f) return -1;
  return std::min(100, std::max(0, static_cast<int>(std::lround(100.0f * (1.0f - p_free)))));
}
}  // namespace

int OccupancyGrid2D::occupancyAt(double x, double y) const {
  const auto& g = impl_->grid;
  if (!(x >= g.getXMin() && x < g.getXMax() && y >= g.getYMin() && y < g.getYMax())) return -1;
  const int cx = g.x2idx(x), cy = g.y2idx(y);
  if (cx < 0 || cy < 0 || cx >= static_cast<int>(g.getSizeX()) || cy >= static_cast<int>(g.getSizeY())) return -1;
  return percent(g.getCell(cx, cy));
}

OccupancyArray OccupancyGrid2D::toArray() const {
  const auto& g = impl_->grid;
  OccupancyArray a;
  a.width = static_cast<int>(g.getSizeX());
  a.height = static_cast<int>(g.getSizeY());
  a.resolution = g.getResolution();
  a.origin_x = g.getXMin();
  a.origin_y = g.getYMin();
  a.data.resize(static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height));
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      a.data[static_cast<std::size_t>(y) * a.width + x] = static_cast<std::int8_t>(percent(g.getCell(x, y)));
  return a;
}

std::string OccupancyGrid2D::savePng(const std::string& path) const {
  try {
    if (!impl_->grid.saveAsBitmapFile(path)) return "cannot write " + path;
  } catch (const std::exception& e) {
    return "cannot write " + path + ": " + e.what();
  }
  return "";
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
