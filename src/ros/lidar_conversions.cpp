#include "dynamic_fusion_slam/ros/lidar_conversions.h"

#include <cmath>
#include <cstring>
#include <limits>

namespace dynamic_fusion_slam {
namespace conversions {

namespace {
using sensor_msgs::PointField;

/// One field's location and type, or absent.
struct Field {
  int offset = -1;
  std::uint8_t type = 0;
  bool present() const { return offset >= 0; }
};

int typeSize(std::uint8_t t) {
  switch (t) {
    case PointField::INT8: case PointField::UINT8: return 1;
    case PointField::INT16: case PointField::UINT16: return 2;
    case PointField::INT32: case PointField::UINT32: case PointField::FLOAT32: return 4;
    case PointField::FLOAT64: return 8;
    default: return 0;
  }
}

template <typename T>
T load(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// Reads a numeric field as double (types checked by the caller).
double read(const std::uint8_t* pt, const Field& f) {
  const std::uint8_t* p = pt + f.offset;
  switch (f.type) {
    case PointField::INT8: return load<std::int8_t>(p);
    case PointField::UINT8: return load<std::uint8_t>(p);
    case PointField::INT16: return load<std::int16_t>(p);
    case PointField::UINT16: return load<std::uint16_t>(p);
    case PointField::INT32: return load<std::int32_t>(p);
    case PointField::UINT32: return load<std::uint32_t>(p);
    case PointField::FLOAT32: return load<float>(p);
    case PointField::FLOAT64: return load<double>(p);
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

bool oneOf(std::uint8_t t, std::initializer_list<std::uint8_t> ok) {
  for (std::uint8_t o : ok)
    if (t == o) return true;
  return false;
}

PointField field(const std::string& name, std::uint32_t offset, std::uint8_t type) {
  PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}
}  // namespace

std::string sweepFromMsg(const sensor_msgs::PointCloud2& msg, core::lidar::LidarSweep* out,
                         CloudFields* info) {
  CloudFields local;
  CloudFields& fi = info ? *info : local;
  fi = CloudFields();
  out->points.clear();
  out->has_ring = out->has_time = false;
  out->stamp = msg.header.stamp.toSec();
  if (msg.is_bigendian) return "malformed: big-endian clouds are not supported";
  Field x, y, z, intensity, ring, time;
  enum class TimeKind { None, Seconds, Nanoseconds, Absolute } time_kind = TimeKind::None;
  for (const PointField& f : msg.fields) {
    const int size = typeSize(f.datatype);
    if (size == 0 || f.count == 0 || f.offset + static_cast<std::uint32_t>(size) > msg.point_step) {
      if (f.name == "x" || f.name == "y" || f.name == "z")
        return "malformed: field " + f.name + " has an unknown type or lies outside point_step";
      continue;
    }
    const Field here{static_cast<int>(f.offset), f.datatype};
    const bool is_float = oneOf(f.datatype, {PointField::FLOAT32, PointField::FLOAT64});
    if (f.name == "x" || f.name == "y" || f.name == "z") {
      if (!is_float) return "field_type: " + f.name + " must be FLOAT32 or FLOAT64";
      (f.name == "x" ? x : f.name == "y" ? y : z) = here;
    } else if (f.name == "intensity" || (f.name == "reflectivity" && !intensity.present())) {
      if (is_float || oneOf(f.datatype, {PointField::UINT8, PointField::UINT16})) intensity = here;
      else fi.note += f.name + " of unexpected type ignored; ";
    } else if (f.name == "ring" || (f.name == "line" && !ring.present())) {
      if (oneOf(f.datatype, {PointField::UINT8, PointField::UINT16, PointField::INT16,
                             PointField::INT32, PointField::UINT32}))
        ring = here;
      else fi.note += f.name + " of unexpected type ignored (rings from elevation); ";
    } else if (f.name == "time" || f.name == "t_offset" || f.name == "t" || f.name == "timestamp") {
      if (time_kind != TimeKind::None) continue;
      TimeKind k = TimeKind::None;
      if ((f.name == "time" || f.name == "t_offset") && is_float) k = TimeKind::Seconds;
      else if (f.name == "t" && f.datatype == PointField::UINT32) k = TimeKind::Nanoseconds;
      else if (f.name == "timestamp" && f.datatype == PointField::FLOAT64) k = TimeKind::Absolute;
      if (k == TimeKind::None) {
        fi.note += f.name + " of unexpected type ignored (times from azimuth); ";
        continue;
      }
      time = here;
      time_kind = k;
      fi.time_field = f.name;
    }
  }
  if (!x.present() || !y.present() || !z.present()) return "missing_fields: no x, y and z fields";
  const std::size_t n = static_cast<std::size_t>(msg.width) * msg.height;
  fi.points = n;
  if (n == 0) return "";
  if (msg.point_step == 0 || msg.row_step < msg.width * msg.point_step ||
      msg.data.size() < static_cast<std::size_t>(msg.row_step) * msg.height)
    return "malformed: data size does not match width, height, point_step and row_step";
  fi.intensity = intensity.present();
  fi.ring = ring.present();
  fi.time = time.present();
  out->has_ring = fi.ring;
  out->has_time = fi.time;
  out->points.resize(n);
  const double stamp = out->stamp;
  std::size_t k = 0;
  for (std::uint32_t r = 0; r < msg.height; ++r) {
    const std::uint8_t* row = msg.data.data() + static_cast<std::size_t>(r) * msg.row_step;
    for (std::uint32_t c = 0; c < msg.width; ++c, ++k) {
      const std::uint8_t* pt = row + static_cast<std::size_t>(c) * msg.point_step;
      core::lidar::LidarPoint& p = out->points[k];
      p.x = static_cast<float>(read(pt, x));
      p.y = static_cast<float>(read(pt, y));
      p.z = static_cast<float>(read(pt, z));
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) ++fi.non_finite;
      if (fi.intensity) p.intensity = static_cast<float>(read(pt, intensity));
      if (fi.ring) {
        const double rv = read(pt, ring);
        p.ring = rv >= 0.0 && rv <= 65535.0 ? static_cast<std::uint16_t>(rv) : 65535;
      }
      if (fi.time) {
        const double tv = read(pt, time);
        switch (time_kind) {
          case TimeKind::Seconds: p.time = static_cast<float>(tv); break;
          case TimeKind::Nanoseconds: p.time = static_cast<float>(tv * 1e-9); break;
          case TimeKind::Absolute: p.time = static_cast<float>(tv - stamp); break;
          case TimeKind::None: break;
        }
      }
    }
  }
  return "";
}

sensor_msgs::PointCloud2 sweepToMsg(const core::lidar::LidarSweep& sweep, const std::string& frame) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp.fromSec(sweep.stamp);
  m.header.frame_id = frame;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(sweep.points.size());
  m.fields = {field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
              field("z", 8, PointField::FLOAT32), field("intensity", 12, PointField::FLOAT32)};
  if (sweep.has_ring) m.fields.push_back(field("ring", 16, PointField::UINT16));
  if (sweep.has_time) m.fields.push_back(field("time", 20, PointField::FLOAT32));
  m.is_bigendian = false;
  m.point_step = 24;
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.assign(m.row_step, 0);
  std::uint8_t* d = m.data.data();
  for (const core::lidar::LidarPoint& p : sweep.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) m.is_dense = false;
    std::memcpy(d + 0, &p.x, 4);
    std::memcpy(d + 4, &p.y, 4);
    std::memcpy(d + 8, &p.z, 4);
    std::memcpy(d + 12, &p.intensity, 4);
    std::memcpy(d + 16, &p.ring, 2);
    std::memcpy(d + 20, &p.time, 4);
    d += m.point_step;
  }
  return m;
}

void cloudToMsg(const core::lidar::Cloud& cloud, sensor_msgs::PointCloud2* m) {
  m->height = 1;
  m->width = static_cast<std::uint32_t>(cloud.size());
  m->fields = {field("x", 0, PointField::FLOAT32), field("y", 4, PointField::FLOAT32),
               field("z", 8, PointField::FLOAT32), field("intensity", 12, PointField::FLOAT32)};
  m->is_bigendian = false;
  m->point_step = 16;
  m->row_step = m->point_step * m->width;
  m->is_dense = true;
  m->data.resize(m->row_step);
  std::uint8_t* d = m->data.data();
  for (const core::lidar::PointT& p : cloud.points) {
    std::memcpy(d + 0, &p.x, 4);
    std::memcpy(d + 4, &p.y, 4);
    std::memcpy(d + 8, &p.z, 4);
    std::memcpy(d + 12, &p.intensity, 4);
    d += m->point_step;
  }
}

}  // namespace conversions
}  // namespace dynamic_fusion_slam
