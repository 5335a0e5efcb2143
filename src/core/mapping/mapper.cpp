#include "dynamic_fusion_slam/core/mapping/mapper.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace mapping {

namespace {
const MapperOptions& checked(const MapperOptions& o) {
  const std::string err = o.validate();
  if (!err.empty()) throw std::invalid_argument("MapperOptions: " + err);
  return o;
}
}  // namespace

std::string MapperOptions::validate() const {
  std::string err;
  const std::string o = octomap.validate(), p = points.validate(), g = grid.validate();
  if (!o.empty()) err += "octomap: " + o;
  if (!p.empty()) err += "points: " + p;
  if (!g.empty()) err += "grid: " + g;
  if (insert_every_n < 1 || insert_every_n > 1000) err += "insert_every_n must be in [1, 1000]; ";
  return err;
}

Mapper::Mapper(const MapperOptions& options)
    : options_(checked(options)), octomap_(options.octomap), points_(options.points), grid_(options.grid) {}

MapperInsertResult Mapper::insert(double stamp, const MapScan& scan) {
  MapperInsertResult r;
  auto drop = [&r](const char* key, const std::string& why) {
    r.drop_key = key;
    r.reason = why;
    return r;
  };
  if (!std::isfinite(stamp)) return drop("timestamp_invalid", "non-finite stamp");
  if (have_stamp_ && stamp == last_stamp_) return drop("timestamp_duplicate", "stamp equal to the previous sweep's");
  if (have_stamp_ && stamp < last_stamp_) return drop("timestamp_backwards", "stamp older than the previous sweep's");
  if (!scan.origin.allFinite()) return drop("non_finite_pose", "sensor pose is not finite");
  if (scan.input_points == 0 && scan.points.empty()) return drop("empty", "sweep without points");
  if (scan.points.empty()) return drop("all_nan", "every point is NaN/Inf");
  r.accepted = true;
  have_stamp_ = true;
  last_stamp_ = stamp;
  const bool turn = accepted_ % static_cast<std::size_t>(options_.insert_every_n) == 0;
  ++accepted_;
  if (!turn) return r;
  const auto t0 = std::chrono::steady_clock::now();
  r.octomap = octomap_.insert(scan);
  r.points = points_.insert(scan);
  r.grid = grid_.insert(scan);
  r.insert_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  r.inserted = true;
  ++inserted_;
  return r;
}

MapSaveResult Mapper::save(const std::string& prefix) {
  MapSaveResult out;
  if (prefix.empty()) {
    out.message = "empty path prefix";
    return out;
  }
  std::ostringstream msg;
  int failed = 0;
  auto attempt = [&](const std::string& path, const std::string& err) {
    if (err.empty()) {
      out.files.push_back(path);
    } else {
      ++failed;
      msg << err << "; ";
    }
  };
  attempt(prefix + ".bt", octomap_.writeBinary(prefix + ".bt"));
  attempt(prefix + ".ot", octomap_.writeFull(prefix + ".ot"));
  attempt(prefix + "_grid.png", grid_.savePng(prefix + "_grid.png"));
  attempt(prefix + "_points.txt", points_.saveText(prefix + "_points.txt"));
  out.success = failed == 0;
  if (out.success) {
    const OccupancyArray a = grid_.toArray();
    std::ostringstream ok;
    ok << "wrote 4 files: " << octomap_.occupiedCount() << " occupied voxels, " << points_.size()
       << " points, grid " << a.width << "x" << a.height << " cells";
    out.message = ok.str();
  } else {
    out.message = msg.str();
  }
  return out;
}

}  // namespace mapping
}  // namespace core
}  // namespace dynamic_fusion_slam
