/**
 * @file map_nodelet.cpp
 * @brief Thin ROS shell around core::mapping::Mapper: LiDAR sweeps on `points_raw` are placed
 * with the FUSED pose map <- sensor from TF (the fusion's map->odom->base_link and the
 * extrinsics on /tf_static) at the sweep start and end (per-point deskew when the cloud has
 * per-point times), then inserted (every N-th) into the OctoMap, the MRPT point map and the
 * 2D occupancy grid. Published at a slow rate (wall clock, ~publish_period), latched, only when changed and only while
 * someone listens: `map/octomap_markers` (MarkerArray of CUBE_LISTs coloured by height),
 * `map/octomap_cloud` (occupied voxel centres), `map/points` (point map), `map/grid`
 * (nav_msgs/OccupancyGrid). Service `~save_map` (SaveMap.srv) writes <prefix>.bt, .ot,
 * _grid.png, _points.txt.
 *
 * Threads: the subscriber only checks and queues (bounded; the oldest is dropped when full);
 * one worker thread waits for TF and inserts, so the manager's queue never blocks on ray
 * casting. Bad input (empty, all-NaN, malformed, duplicate or older stamps, unknown frame,
 * TF missing past ~tf_wait) costs the sweep only: throttled warning and a diagnostics key
 * `drop_<reason>`; the maps are untouched.
 */
#include "dynamic_fusion_slam/core/mapping/mapper.h"
#include "dynamic_fusion_slam/ros/conversions.h"
#include "dynamic_fusion_slam/ros/drop_reporter.h"
#include "dynamic_fusion_slam/ros/lidar_conversions.h"
#include "dynamic_fusion_slam/ros/map_conversions.h"
#include "dynamic_fusion_slam/ros/map_parameters.h"

#include <diagnostic_updater/diagnostic_updater.h>
#include <dynamic_fusion_slam/SaveMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <boost/make_shared.hpp>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

namespace dynamic_fusion_slam {

class MapNodelet : public nodelet::Nodelet {
 public:
  MapNodelet() = default;
  ~MapNodelet() override;

 private:
  /// A sweep taken by the worker, waiting for its transforms.
  struct Current {
    sensor_msgs::PointCloud2::ConstPtr msg;
    ros::WallTime received;
    std::string frame;
    std::vector<Eigen::Vector3f> points;
    std::vector<float> times;
    double duration = 0.0;  ///< [s] last point time after the stamp (0: no per-point time)
  };
  /// One output: its publisher and the map version it last carried.
  struct Output {
    ros::Publisher pub;
    std::uint64_t sent = 0;
  };

  void onInit() override;
  void cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg);
  void workerLoop();
  bool prepare(const sensor_msgs::PointCloud2::ConstPtr& msg, Current* c);
  /// 1 inserted or dropped (done), 0 still waiting for TF.
  int tryInsert(Current* c);
  void publishTimerCb(const ros::WallTimerEvent&);
  void connectCb(Output* out);
  bool saveMapCb(dynamic_fusion_slam::SaveMap::Request& req, dynamic_fusion_slam::SaveMap::Response& res);
  void diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat);
  /// Counts a dropped sweep (takes stats_mutex_; callers may hold mutex_, never the reverse).
  void drop(const std::string& key, const std::string& why);

  MapNodeletOptions options_;
  std::unique_ptr<core::mapping::Mapper> mapper_;
  std::mutex mutex_;  ///< mapper_, counters, drops, outputs' versions

  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<std::pair<sensor_msgs::PointCloud2::ConstPtr, ros::WallTime>> queue_;
  ros::Time last_queued_;
  std::atomic<bool> running_{false};
  std::thread worker_;

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<diagnostic_updater::Updater> updater_;
  ros::Subscriber cloud_sub_;
  ros::ServiceServer save_srv_;
  ros::WallTimer timer_;
  Output markers_, voxel_cloud_, points_, grid_;

  std::uint64_t version_ = 0;  ///< bumped at every insertion
  ros::Time map_stamp_;        ///< stamp of the last inserted sweep
  // received_ and drops_ are guarded by stats_mutex_, not mutex_: the cloud callback must not
  // wait for an insertion (the worker holds mutex_ for it, up to hundreds of ms) and so hold a
  // thread of the manager the front-ends and the fusion share.
  std::mutex stats_mutex_;
  long received_ = 0, accepted_ = 0, inserted_ = 0, deskewed_ = 0, saves_ = 0;
  double insert_ms_last_ = 0.0, insert_ms_sum_ = 0.0, insert_ms_max_ = 0.0;
  std::string last_save_;
  DropReporter drops_;
};

MapNodelet::~MapNodelet() {
  running_ = false;
  queue_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void MapNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  updater_ = std::make_unique<diagnostic_updater::Updater>(nh, pnh, getName());
  updater_->setHardwareID("dynamic_fusion_slam_map");
  const std::string err = loadMapOptions(pnh, options_);
  if (!err.empty()) {
    NODELET_FATAL("map: invalid parameters, not starting: %s", err.c_str());
    updater_->add("parameters", [err](diagnostic_updater::DiagnosticStatusWrapper& s) {
      s.summary(diagnostic_msgs::DiagnosticStatus::ERROR, "invalid parameters: " + err);
    });
    timer_ = pnh.createWallTimer(ros::WallDuration(1.0),
                                 [this](const ros::WallTimerEvent&) { updater_->force_update(); });
    return;
  }
  mapper_ = std::make_unique<core::mapping::Mapper>(options_.mapper);
  tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
  tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);

  auto advertise = [&](Output* out, const std::string& topic, auto* type_tag) {
    using M = std::remove_pointer_t<decltype(type_tag)>;
    const ros::SubscriberStatusCallback cb = boost::bind(&MapNodelet::connectCb, this, out);
    out->pub = nh.advertise<M>(topic, 1, cb, ros::SubscriberStatusCallback(), ros::VoidConstPtr(), true);
  };
  advertise(&markers_, "map/octomap_markers", static_cast<visualization_msgs::MarkerArray*>(nullptr));
  advertise(&voxel_cloud_, "map/octomap_cloud", static_cast<sensor_msgs::PointCloud2*>(nullptr));
  advertise(&points_, "map/points", static_cast<sensor_msgs::PointCloud2*>(nullptr));
  advertise(&grid_, "map/grid", static_cast<nav_msgs::OccupancyGrid*>(nullptr));
  save_srv_ = pnh.advertiseService("save_map", &MapNodelet::saveMapCb, this);
  updater_->add("map", this, &MapNodelet::diagnose);

  running_ = true;
  worker_ = std::thread(&MapNodelet::workerLoop, this);
  cloud_sub_ = nh.subscribe("points_raw", options_.queue_size, &MapNodelet::cloudCb, this);
  timer_ = pnh.createWallTimer(ros::WallDuration(options_.publish_period), &MapNodelet::publishTimerCb, this);
  const auto& o = options_.mapper;
  NODELET_INFO("map: frame %s, octomap %.2f m (range %.1f-%.1f m), points every %.2f m, grid %.2f m "
               "(slice %.2f-%.2f m above %.2f), every %d-th sweep, deskew %s",
               options_.map_frame.c_str(), o.octomap.resolution, o.octomap.min_range, o.octomap.max_range,
               o.points.min_distance, o.grid.resolution, o.grid.slice_min, o.grid.slice_max, o.grid.floor_z,
               o.insert_every_n, options_.deskew ? "on" : "off");
}

void MapNodelet::drop(const std::string& key, const std::string& why) {
  std::lock_guard<std::mutex> stats(stats_mutex_);
  drops_.add(key, why);
  NODELET_WARN_THROTTLE(options_.warn_throttle, "map: sweep dropped (%s): %s", key.c_str(), why.c_str());
}

void MapNodelet::cloudCb(const sensor_msgs::PointCloud2::ConstPtr& msg) {
  std::string key, why;
  {
    std::lock_guard<std::mutex> q(queue_mutex_);
    const ros::Time stamp = msg->header.stamp;
    if (stamp.isZero()) {
      key = "timestamp_invalid", why = "zero stamp";
    } else if (!last_queued_.isZero() && stamp == last_queued_) {
      key = "timestamp_duplicate", why = "stamp equal to the previous sweep's";
    } else if (!last_queued_.isZero() && stamp < last_queued_) {
      key = "timestamp_backwards", why = "stamp older than the previous sweep's";
    } else if (options_.sensor_frame.empty() && msg->header.frame_id.empty()) {
      key = "unknown_frame", why = "cloud without frame_id (set ~sensor_frame)";
    } else if (static_cast<std::size_t>(msg->width) * msg->height == 0 || msg->data.empty()) {
      key = "empty", why = "cloud without points";
    } else {
      last_queued_ = stamp;
      queue_.emplace_back(msg, ros::WallTime::now());
      if (queue_.size() > static_cast<std::size_t>(options_.queue_size)) {
        queue_.pop_front();
        key = "busy", why = "insertion slower than the input: oldest queued sweep dropped";
      }
    }
  }
  queue_cv_.notify_one();
  {
    std::lock_guard<std::mutex> stats(stats_mutex_);
    ++received_;
  }
  if (!key.empty()) drop(key, why);
}

bool MapNodelet::prepare(const sensor_msgs::PointCloud2::ConstPtr& msg, Current* c) {
  c->msg = msg;
  c->frame = options_.sensor_frame.empty() ? msg->header.frame_id : options_.sensor_frame;
  core::lidar::LidarSweep sweep;
  conversions::CloudFields fields;
  const std::string err = conversions::sweepFromMsg(*msg, &sweep, &fields);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!err.empty()) {
    drop(err.substr(0, err.find(':')), err);
    return false;
  }
  if (sweep.points.empty()) {
    drop("empty", "cloud without points");
    return false;
  }
  if (fields.non_finite == fields.points) {
    drop("all_nan", "every point is NaN/Inf");
    return false;
  }
  c->points.clear();
  c->times.clear();
  c->points.reserve(sweep.points.size());
  c->duration = 0.0;
  const bool use_time = options_.deskew && sweep.has_time;
  if (use_time) c->times.reserve(sweep.points.size());
  for (const auto& p : sweep.points) {
    c->points.emplace_back(p.x, p.y, p.z);
    if (!use_time) continue;
    const float t = std::isfinite(p.time) ? p.time : 0.f;
    c->times.push_back(t);
    c->duration = std::max(c->duration, static_cast<double>(t));
  }
  // A per-point time beyond a second is not a sweep: no deskew (the stamp's pose for all).
  if (c->duration > 1.0) {
    c->duration = 0.0;
    c->times.clear();
  }
  return true;
}

int MapNodelet::tryInsert(Current* c) {
  const ros::Time t0 = c->msg->header.stamp;
  const ros::Time t1 = t0 + ros::Duration(c->duration);
  std::string why;
  const bool ready = tf_buffer_->canTransform(options_.map_frame, c->frame, t1, &why) &&
                     tf_buffer_->canTransform(options_.map_frame, c->frame, t0, &why);
  if (!ready) {
    const ros::Time now = ros::Time::now();
    const bool expired = (now - t1).toSec() > options_.tf_wait ||
                         (ros::WallTime::now() - c->received).toSec() > options_.tf_wait + 2.0;
    if (!expired) return 0;
    std::lock_guard<std::mutex> lock(mutex_);
    const bool unknown = why.find("does not exist") != std::string::npos;
    drop(unknown ? "unknown_frame" : "no_transform",
         "no transform " + options_.map_frame + " <- " + c->frame + " at the sweep: " + why);
    return 1;
  }
  core::Pose3 T0, T1;
  try {
    T0 = conversions::fromMsg(tf_buffer_->lookupTransform(options_.map_frame, c->frame, t0).transform);
    T1 = conversions::fromMsg(tf_buffer_->lookupTransform(options_.map_frame, c->frame, t1).transform);
  } catch (const tf2::TransformException& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    drop("no_transform", e.what());
    return 1;
  }
  const bool deskew = c->duration > 0.0 && !c->times.empty();
  const core::mapping::MapScan scan =
      deskew ? core::mapping::makeDeskewedMapScan(c->points, c->times, T0, T1, c->duration)
             : core::mapping::makeMapScan(c->points, T0);
  std::lock_guard<std::mutex> lock(mutex_);
  const core::mapping::MapperInsertResult r = mapper_->insert(t0.toSec(), scan);
  if (!r.accepted) {
    drop(r.drop_key, r.reason);
    return 1;
  }
  ++accepted_;
  if (!r.inserted) return 1;
  ++inserted_;
  deskewed_ += deskew ? 1 : 0;
  ++version_;
  map_stamp_ = t0;
  insert_ms_last_ = r.insert_ms;
  insert_ms_sum_ += r.insert_ms;
  insert_ms_max_ = std::max(insert_ms_max_, r.insert_ms);
  return 1;
}

void MapNodelet::workerLoop() {
  // Linux: the nice value is per thread; raising it needs no privilege.
  if (options_.worker_nice > 0 &&
      setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), options_.worker_nice) != 0) {
    NODELET_WARN("map: could not lower the insertion thread's priority (nice %d)", options_.worker_nice);
  }
  std::unique_ptr<Current> current;
  while (running_) {
    if (!current) {
      std::unique_lock<std::mutex> q(queue_mutex_);
      queue_cv_.wait_for(q, std::chrono::milliseconds(100), [this] { return !queue_.empty() || !running_; });
      if (!running_) break;
      if (queue_.empty()) continue;
      auto item = queue_.front();
      queue_.pop_front();
      q.unlock();
      current = std::make_unique<Current>();
      current->received = item.second;
      if (!prepare(item.first, current.get())) {
        current.reset();
        continue;
      }
    }
    if (tryInsert(current.get())) {
      current.reset();
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
}

void MapNodelet::connectCb(Output* out) {
  std::lock_guard<std::mutex> lock(mutex_);
  out->sent = 0;  // a new listener: send the current map at the next tick
}

void MapNodelet::publishTimerCb(const ros::WallTimerEvent&) {
  // During an insertion skip this tick rather than hold a manager thread until it ends.
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  updater_->force_update();  // wall clock: also after a bag's clock has stopped
  if (version_ == 0) return;
  std_msgs::Header header;
  header.stamp = map_stamp_;
  header.frame_id = options_.map_frame;
  auto wanted = [this](const Output& o) { return o.sent != version_ && o.pub.getNumSubscribers() > 0; };
  std::vector<core::mapping::OccupiedVoxel> voxels;
  if (wanted(markers_) || wanted(voxel_cloud_)) voxels = mapper_->octomap().occupiedVoxels();
  if (wanted(markers_)) {
    auto msg = boost::make_shared<visualization_msgs::MarkerArray>(
        conversions::toMarkerArray(voxels, header, options_.color_z_min, options_.color_z_max));
    markers_.pub.publish(msg);
    markers_.sent = version_;
  }
  if (wanted(voxel_cloud_)) {
    auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
    conversions::voxelsToMsg(voxels, header, msg.get());
    voxel_cloud_.pub.publish(msg);
    voxel_cloud_.sent = version_;
  }
  if (wanted(points_)) {
    auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
    conversions::pointsToMsg(mapper_->points().points(), header, msg.get());
    points_.pub.publish(msg);
    points_.sent = version_;
  }
  if (wanted(grid_)) {
    auto msg = boost::make_shared<nav_msgs::OccupancyGrid>();
    conversions::gridToMsg(mapper_->grid().toArray(), header, msg.get(), options_.mapper.grid.floor_z);
    grid_.pub.publish(msg);
    grid_.sent = version_;
  }
}

bool MapNodelet::saveMapCb(dynamic_fusion_slam::SaveMap::Request& req, dynamic_fusion_slam::SaveMap::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::string prefix = req.path_prefix.empty() ? options_.save_prefix : req.path_prefix;
  const core::mapping::MapSaveResult r = mapper_->save(prefix);
  res.success = r.success;
  res.message = r.message;
  res.files = r.files;
  ++saves_;
  last_save_ = prefix + ": " + r.message;
  if (r.success) NODELET_INFO("map: saved %s", last_save_.c_str());
  else NODELET_ERROR("map: save failed: %s", last_save_.c_str());
  return true;
}

void MapNodelet::diagnose(diagnostic_updater::DiagnosticStatusWrapper& stat) {
  if (inserted_ > 0) stat.summary(diagnostic_msgs::DiagnosticStatus::OK, "mapping");
  else stat.summary(diagnostic_msgs::DiagnosticStatus::WARN, "waiting for sweeps / TF");
  std::size_t pending = 0;
  {
    std::lock_guard<std::mutex> q(queue_mutex_);
    pending = queue_.size();
  }
  stat.add("map_frame", options_.map_frame);
  std::lock_guard<std::mutex> stats(stats_mutex_);
  stat.addf("clouds_received", "%ld", received_);
  stat.addf("accepted", "%ld", accepted_);
  stat.addf("inserted", "%ld", inserted_);
  stat.addf("deskewed", "%ld", deskewed_);
  stat.addf("pending", "%zu", pending);
  stat.addf("insert_every_n", "%d", options_.mapper.insert_every_n);
  const auto& oc = mapper_->octomap();
  stat.addf("occupied_voxels", "%zu", oc.occupiedCount());
  stat.addf("octomap_leaves", "%zu", oc.leafCount());
  stat.addf("octomap_bytes", "%zu", oc.memoryBytes());
  stat.addf("points", "%zu", mapper_->points().size());
  const auto g = mapper_->grid().toArray();
  stat.addf("grid_cells", "%d x %d", g.width, g.height);
  stat.addf("insert_ms_last", "%.1f", insert_ms_last_);
  stat.addf("insert_ms_mean", "%.1f", inserted_ > 0 ? insert_ms_sum_ / inserted_ : 0.0);
  stat.addf("insert_ms_max", "%.1f", insert_ms_max_);
  stat.addf("saves", "%ld", saves_);
  if (!last_save_.empty()) stat.add("last_save", last_save_);
  drops_.report(stat, "sweeps dropped");
}

}  // namespace dynamic_fusion_slam

PLUGINLIB_EXPORT_CLASS(dynamic_fusion_slam::MapNodelet, nodelet::Nodelet)
