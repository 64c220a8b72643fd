// The four pipeline stages as nodelets: thin shells over the ROS-free core (message conversion,
// parameters, TF, publishing). All heavy PCL/ROS templates of the package live in this one TU.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pcl_ros/point_cloud.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Header.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <turbine_matching/TurbineMatch.h>

#include <pcl/io/pcd_io.h>
#include <algorithm>
#include <boost/make_shared.hpp>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>
#include <set>
#include <thread>

#include "cloud_conversion.h"
#include "deskewed_cloud.h"
#include "params.h"
#include "turbine_matching/pipeline.h"

namespace turbine_matching {

using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;
using CloudXYZL = pcl::PointCloud<pcl::PointXYZL>;

namespace {
/// CPU time of the calling thread [ms] (not wall time: the machine may be loaded).
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
double cpuMs(double t0_ms) {
  return threadCpuMs() - t0_ms;
}

diagnostic_msgs::KeyValue kv(const std::string& k, const std::string& v) {
  diagnostic_msgs::KeyValue out;
  out.key = k;
  out.value = v;
  return out;
}
template <typename T>
diagnostic_msgs::KeyValue kv(const std::string& k, T v) {
  std::ostringstream s;
  s << v;
  return kv(k, s.str());
}

/// Message stamps (of the maps from the map builder, already validated) going back: the map
/// builder reset on a confirmed time jump.
struct StampJump {
  double last = -1e300;
  double threshold_s = 1.0;
  bool jumpedBack(double t) {
    const bool j = t < last - threshold_s;
    last = t;
    return j;
  }
};
}  // namespace

// ============================================================== stage 1 + 2: map builder
class MapBuilderNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader p(pnh, getName());
    p.get("world_frame", &world_frame_);
    p.get("body_frame", &body_frame_);
    p.get("scan_duration_s", &scan_duration_s_);
    p.get("publish_period_s", &publish_period_s_);
    p.get("tf_timeout_s", &tf_timeout_s_);
    p.get("time_jump_back_s", &guard_cfg_.time_jump_back_s);
    p.get("max_future_s", &guard_cfg_.max_future_s);
    p.get("max_past_s", &guard_cfg_.max_past_s);
    p.get("diagnostics_period_s", &diagnostics_period_s_);
    p.get("lidar_driver", &lidar_driver_);
    p.get("point_time_margin_s", &convert_.time_margin_s);
    p.get("deskew", &deskew_);
    p.get("recent_window_s", &recent_window_s_);
    p.get("recent_leaf_m", &recent_leaf_m_);
    loadFilter(p, &filter_);
    loadMap(p, &map_cfg_);
    p.check(validate(filter_));
    p.check(validate(map_cfg_));
    p.check(validate(guard_cfg_));
    p.check(!world_frame_.empty(), "world_frame must not be empty");
    p.check(scan_duration_s_ > 0.0 && scan_duration_s_ < 1.0,
            "scan_duration_s must be in (0, 1) s (deskew: false switches de-skew off)");
    p.check(parseLidarDriver(lidar_driver_, &convert_.driver),
            "lidar_driver must be auto, velodyne, ouster_example1, ouster_example2, ouster_ros or "
            "livox_ros_driver2 (got '" +
                lidar_driver_ + "')");
    p.check(convert_.time_margin_s >= 0.0 && convert_.time_margin_s < 1.0,
            "point_time_margin_s must be in [0, 1) s");
    convert_.scan_period_s = scan_duration_s_;
    p.check(publish_period_s_ > 0.0, "publish_period_s must be > 0 s");
    p.check(tf_timeout_s_ >= 0.0 && tf_timeout_s_ < 5.0, "tf_timeout_s must be in [0, 5) s");
    p.check(diagnostics_period_s_ > 0.0 && diagnostics_period_s_ <= 60.0,
            "diagnostics_period_s must be in (0, 60] s");
    p.check(recent_window_s_ > 0.0 && recent_window_s_ <= 60.0,
            "recent_window_s must be in (0, 60] s");
    p.check(recent_leaf_m_ > 0.0 && recent_leaf_m_ <= 5.0, "recent_leaf_m must be in (0, 5] m");
    if (!p.finish()) return;  // refuse to start; the manager keeps running
    guard_ = ScanGuard(guard_cfg_);
    recent_ = RecentPoints(recent_window_s_, recent_leaf_m_);
    map_ = std::make_unique<VoxelMap>(map_cfg_);
    map_->setDeskewedOutput(&deskewed_);  // for ~deskewed_out (rotor stage)
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    map_pub_ = pnh.advertise<CloudXYZ>("map_out", 1);
    scans_pub_ = pnh.advertise<std_msgs::Header>("scans_out", 10);
    recent_pub_ = pnh.advertise<CloudXYZ>("recent_out", 1);
    deskewed_pub_ = pnh.advertise<sensor_msgs::PointCloud2>("deskewed_out", 2);  // rotor stage
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", 1);
    sub_ = pnh.subscribe("points_in", 2, &MapBuilderNodelet::cloudCallback, this);
    // Wall timer: diagnostics keep coming when every scan is refused or the clock stands still.
    diag_timer_ = nh.createWallTimer(ros::WallDuration(diagnostics_period_s_),
                                     &MapBuilderNodelet::diagTimer, this);
    NODELET_INFO("map builder ready: %s -> %s", sub_.getTopic().c_str(),
                 map_pub_.getTopic().c_str());
  }

  bool lookup(const std::string& target, const std::string& source, const ros::Time& t,
              double timeout, Eigen::Isometry3f* T) {
    try {
      const auto tf = tf_buffer_->lookupTransform(target, source, t, ros::Duration(timeout));
      *T = tf2::transformToEigen(tf).cast<float>();
      return true;
    } catch (const tf2::TransformException& e) {
      last_tf_error_ = e.what();
      return false;
    }
  }

  /// Counts (unless the guard already did) and logs a refused scan; nothing else changes.
  void refuse(ScanVerdict v, const std::string& detail, bool counted = false) {
    if (!counted) guard_.countRefusal(v);
    last_refusal_detail_ = std::string(toString(v)) + (detail.empty() ? "" : ": " + detail);
    NODELET_WARN_THROTTLE(5.0, "scan on %s refused (%s); %zu refused so far, map kept",
                          sub_.getTopic().c_str(), last_refusal_detail_.c_str(), guard_.refused());
  }

  void cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg) {
    const double t0 = threadCpuMs();
    std::lock_guard<std::mutex> lock(mutex_);
    // Validation before any state changes (README "Input validation"): the clock, the stamp, the
    // layout, the points, the TF; only then the map.
    const double stamp = msg->header.stamp.toSec();
    bool time_jumped = false;
    const ScanVerdict v = guard_.check(stamp, ros::Time::now().toSec(), &time_jumped);
    if (time_jumped) {
      NODELET_WARN("ROS time jumped backwards (bag loop?): clearing the map and the TF buffer");
      map_->clear();
      recent_.clear();
      tf_buffer_->clear();
      last_publish_ = -1e300;
    }
    if (v != ScanVerdict::kAccept) {
      std::ostringstream d;
      d.precision(3);
      d << std::fixed << "stamp " << stamp << ", clock " << ros::Time::now().toSec();
      return refuse(v, d.str(), true);
    }
    // Full layout validation before anything is read; point times as lidar_driver defines them.
    const ConvertResult conv = convertMsg(*msg, convert_, &points_, &times_);
    if (!conv.error.empty()) return refuse(ScanVerdict::kBadLayout, conv.error);
    if (!conv.profile_note.empty() && profile_notes_.insert(conv.profile_note).second)
      NODELET_ERROR("point times on %s: %s", sub_.getTopic().c_str(), conv.profile_note.c_str());
    time_unit_ = conv.hasTime() ? conv.time_field + " (" + toString(conv.unit) + ")" : "none";
    time_out_of_scan_ += conv.time_out_of_scan;
    const bool has_time = conv.hasTime() && deskew_;
    // Any valid point at all (stops at the first one: no extra pass over the scan; the map's
    // insert filters each point again).
    if (std::none_of(points_.begin(), points_.end(), [](const pcl::PointXYZ& q) {
          return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
                 !(q.x == 0.f && q.y == 0.f && q.z == 0.f);
        }))
      return refuse(ScanVerdict::kNoValidPoints,
                    std::to_string(points_.size()) + " points, none valid");
    const std::string& frame = msg->header.frame_id;
    ScanInput in;
    if (!lookup(world_frame_, frame, msg->header.stamp, tf_timeout_s_, &in.T_world_sensor_start))
      return refuse(ScanVerdict::kNoTf, world_frame_ + " <- " + frame + ": " + last_tf_error_);
    // De-skew over the span of this scan's point times (either sign around the stamp).
    in.T_world_sensor_end = in.T_world_sensor_start;
    if (has_time && conv.time_max_s > conv.time_min_s &&
        lookup(world_frame_, frame, msg->header.stamp + ros::Duration(conv.time_min_s),
               tf_timeout_s_, &in.T_world_sensor_start) &&
        lookup(world_frame_, frame, msg->header.stamp + ros::Duration(conv.time_max_s),
               tf_timeout_s_, &in.T_world_sensor_end)) {
      in.time_start_s = float(conv.time_min_s);
      in.time_end_s = float(conv.time_max_s);
    } else if (has_time) {
      ++scans_not_deskewed_;  // the pose at the stamp for every point
      lookup(world_frame_, frame, msg->header.stamp, 0.0, &in.T_world_sensor_start);
      in.T_world_sensor_end = in.T_world_sensor_start;
    }
    if (!body_frame_.empty() && !lookup(body_frame_, frame, ros::Time(0), 0.0, &in.T_body_sensor)) {
      NODELET_WARN_THROTTLE(10.0, "no TF %s <- %s: self filter box applied in the sensor frame",
                            body_frame_.c_str(), frame.c_str());
      in.T_body_sensor.setIdentity();
    }
    in.points = &points_;
    in.point_time_s = conv.hasTime() ? &times_ : nullptr;  // NaN (out-of-scan) times dropped
    CloudXYZ world;
    const bool thinned = recent_.sameCells(*map_);  // the map thins the scan while inserting it
    (thinned ? in.first_in_voxel_out : in.world_points_out) = &world;
    const ScanStats st = map_->insertScan(in, filter_);
    recent_.add(stamp, std::move(world), thinned);
    guard_.accepted(stamp);
    ++scans_;
    std_msgs::Header h = msg->header;  // "a scan with this stamp reached the map"
    scans_pub_.publish(h);
    if (deskewed_pub_.getNumSubscribers() > 0)  // the rotor stage's input: this scan, de-skewed
      deskewed_pub_.publish(deskewedToMsg(deskewed_, msg->header.stamp, world_frame_));
    if (st.inserted == 0)
      NODELET_WARN_THROTTLE(
          5.0, "scan with %zu points had no valid return (%zu invalid, %zu out of range)",
          st.input_points, st.invalid_points, st.range_rejected);
    if (st.out_of_map > 0)
      NODELET_WARN_THROTTLE(10.0, "%zu points outside the map's key range dropped", st.out_of_map);
    const double ms = cpuMs(t0);
    ms_sum_ += ms;
    last_ms_ = ms;
    if (stamp - last_publish_ >= publish_period_s_) {
      last_publish_ = stamp;
      auto out = boost::make_shared<CloudXYZ>();
      map_->extract(out.get());
      out->header.frame_id = world_frame_;
      out->header.stamp = pcl_conversions::toPCL(msg->header.stamp);
      out->header.seq = std::uint32_t(map_->scans());  // documented: scans accumulated in the map
      // the recent points first: the matcher pairs them with the clusters of this map by stamp
      auto recent = boost::make_shared<CloudXYZ>();
      recent_.extract(recent.get());
      recent->header = out->header;
      recent_pub_.publish(recent);
      map_pub_.publish(out);
    }
  }

  void diagTimer(const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time::now();
    diagnostic_msgs::DiagnosticStatus s;
    s.name = getName() + ": map";
    s.hardware_id = "turbine_matching";
    const std::size_t refused = guard_.refused();
    const bool new_refusals = refused > refused_reported_;
    refused_reported_ = refused;
    const bool new_bad_times = time_out_of_scan_ > time_out_of_scan_reported_;
    time_out_of_scan_reported_ = time_out_of_scan_;
    s.level = new_refusals || new_bad_times || !profile_notes_.empty()
                  ? diagnostic_msgs::DiagnosticStatus::WARN
                  : diagnostic_msgs::DiagnosticStatus::OK;
    s.message = new_refusals    ? "scans refused: " + last_refusal_detail_
                : new_bad_times ? "point times outside the scan window (dropped, counted)"
                : !profile_notes_.empty()
                    ? "point times not as lidar_driver says: " + *profile_notes_.begin()
                    : "mapping";
    s.values = {kv("scans", scans_),
                kv("scans_refused", refused),
                kv("time_jumps", guard_.jumps()),
                kv("last_refusal", last_refusal_detail_),
                kv("newest_scan_stamp", guard_.newest() > 0 ? guard_.newest() : 0.0),
                kv("voxels", map_->size()),
                kv("memory_MiB", double(map_->memoryBytes()) / (1 << 20)),
                kv("recent_memory_MiB", double(recent_.memoryBytes()) / (1 << 20)),
                kv("last_scan_cpu_ms", last_ms_),
                kv("mean_scan_cpu_ms", scans_ ? ms_sum_ / double(scans_) : 0.0),
                kv("lidar_driver", lidar_driver_),
                kv("point_time_field", time_unit_),
                kv("point_times_out_of_scan", time_out_of_scan_),
                kv("scans_not_deskewed", scans_not_deskewed_)};
    for (std::size_t i = 1; i < std::size_t(ScanVerdict::kCount); ++i)
      s.values.push_back(
          kv(std::string("refused_") + key(ScanVerdict(i)), guard_.count(ScanVerdict(i))));
    arr.status.push_back(s);
    diag_pub_.publish(arr);
  }

  std::string world_frame_, body_frame_, last_tf_error_, last_refusal_detail_;
  std::string lidar_driver_, time_unit_ = "none";
  ConvertOptions convert_;
  bool deskew_ = true;
  std::set<std::string> profile_notes_;  // each inconsistency is logged once
  std::size_t time_out_of_scan_ = 0, time_out_of_scan_reported_ = 0, scans_not_deskewed_ = 0;
  double scan_duration_s_ = 0, publish_period_s_ = 0, tf_timeout_s_ = 0, diagnostics_period_s_ = 1,
         recent_window_s_ = 3, recent_leaf_m_ = 0.5;
  RecentPoints recent_;
  ScanFilterConfig filter_;
  VoxelMapConfig map_cfg_;
  ScanGuardConfig guard_cfg_;
  ScanGuard guard_;
  std::unique_ptr<VoxelMap> map_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber sub_;
  ros::Publisher map_pub_, scans_pub_, recent_pub_, diag_pub_;
  ros::Publisher deskewed_pub_;  // rotor stage input
  DeskewedScan deskewed_;
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  CloudXYZ points_;
  std::vector<float> times_;
  double last_publish_ = -1e300, ms_sum_ = 0, last_ms_ = 0;
  std::size_t scans_ = 0, refused_reported_ = 0;
};

// ============================================================== stage 3: ground removal
class GroundFilterNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader p(pnh, getName());
    loadGround(p, &cfg_);
    p.check(validate(cfg_));
    if (!p.finish()) return;
    free_pub_ = pnh.advertise<CloudXYZ>("ground_free_out", 1);
    ground_pub_ = pnh.advertise<CloudXYZ>("ground_out", 1);
    sub_ = pnh.subscribe("cloud_in", 1, &GroundFilterNodelet::callback, this);
  }
  void callback(const boost::shared_ptr<const CloudXYZ>& in) {
    if (in->empty()) {
      NODELET_WARN_THROTTLE(10.0, "empty cloud: nothing to do");
      return;
    }
    auto free = boost::make_shared<CloudXYZ>();
    auto ground = boost::make_shared<CloudXYZ>();
    const GroundPlane g = removeGround(*in, cfg_, free.get(), ground.get());
    if (!g.found)
      NODELET_WARN_THROTTLE(
          10.0, "no near-horizontal ground plane found in %zu points: nothing removed", in->size());
    else
      NODELET_DEBUG("ground plane slope %.1f deg, %zu inliers", g.slopeDeg(), g.inliers);
    free->header = in->header;
    ground->header = in->header;
    ground_pub_.publish(ground);  // first: the matcher pairs the ground with the clusters by stamp
    free_pub_.publish(free);
  }
  GroundRemovalConfig cfg_;
  ros::Subscriber sub_;
  ros::Publisher free_pub_, ground_pub_;
};

// ============================================================== stage 4: clustering
class ClusterNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader p(pnh, getName());
    loadClustering(p, &cfg_);
    p.check(validate(cfg_));
    if (!p.finish()) return;
    pub_ = pnh.advertise<CloudXYZL>("clusters_out", 1);
    viz_pub_ = pnh.advertise<pcl::PointCloud<pcl::PointXYZRGB>>("clusters_viz_out", 1);
    sub_ = pnh.subscribe("cloud_in", 1, &ClusterNodelet::callback, this);
  }
  void callback(const boost::shared_ptr<const CloudXYZ>& in) {
    const auto clusters = euclideanClusters(*in, cfg_);
    auto out = boost::make_shared<CloudXYZL>();
    out->header = in->header;
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int i : clusters[c]) {
        pcl::PointXYZL q;
        q.x = (*in)[i].x;
        q.y = (*in)[i].y;
        q.z = (*in)[i].z;
        q.label = std::uint32_t(c);
        out->push_back(q);
      }
    out->width = std::uint32_t(out->size());
    out->height = 1;
    pub_.publish(out);
    if (viz_pub_.getNumSubscribers()) {
      auto viz = boost::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
      viz->header = in->header;
      for (const auto& q : *out) {
        pcl::PointXYZRGB r;
        r.x = q.x;
        r.y = q.y;
        r.z = q.z;
        const std::uint32_t h = (q.label + 1) * 2654435761u;  // a distinct colour per id
        r.r = std::uint8_t(64 + (h & 0xBF));
        r.g = std::uint8_t(64 + ((h >> 8) & 0xBF));
        r.b = std::uint8_t(64 + ((h >> 16) & 0xBF));
        viz->push_back(r);
      }
      viz->width = std::uint32_t(viz->size());
      viz->height = 1;
      viz_pub_.publish(viz);
    }
  }
  ClusteringConfig cfg_;
  ros::Subscriber sub_;
  ros::Publisher pub_, viz_pub_;
};

// ============================================================== stage 5 + 6: matcher
//
// Threading (README "Threads"): the subscriber callbacks and the state timer run on the manager's
// worker threads and never wait for an evaluation. callback() only stores the newest map's
// clusters (with its ground and recent points) in `pending_` and wakes the evaluation thread; a
// map not yet evaluated when the next one arrives is replaced (counted: maps_skipped). The
// evaluation thread owns the core while it evaluates:
//   - `input_mutex_` (held for microseconds): pending_, ground_, recent_, pending_scan_s_;
//   - `matcher_mutex_` (held for a whole evaluation): matcher_ and everything published from it.
// The scan callback records the newest scan stamp under input_mutex_ only; whoever next holds
// matcher_mutex_ (the evaluation thread, or the state timer) hands it to the core first. The state
// timer only try_locks matcher_mutex_: while an evaluation runs it skips that tick (the evaluation
// publishes the state itself; the next tick repeats the clock check). Lock order: matcher_mutex_
// before input_mutex_, never the other way.
class MatcherNodelet : public nodelet::Nodelet {
 public:
  ~MatcherNodelet() override {
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      stop_ = true;
    }
    input_cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader p(pnh, getName());
    p.get("world_frame", &world_frame_);
    p.get("turbine_frame", &turbine_frame_);
    p.get("state_check_rate_hz", &state_check_rate_hz_);
    p.get("model_pcd", &model_pcd_);
    p.get("time_jump_back_s", &jump_.threshold_s);
    loadMatcher(p, &cfg_);
    loadMatcherTurbine(p, &cfg_);
    p.check(validate(cfg_));
    p.check(!world_frame_.empty() && !turbine_frame_.empty() && world_frame_ != turbine_frame_,
            "world_frame and turbine_frame must be set and differ");
    p.check(state_check_rate_hz_ > 0 && state_check_rate_hz_ <= 200,
            "state_check_rate_hz must be in (0, 200] Hz");
    p.check(jump_.threshold_s > 0, "time_jump_back_s must be > 0 s");
    CloudXYZL::Ptr model;
    if (!model_pcd_.empty()) {
      model.reset(new CloudXYZL);
      if (pcl::io::loadPCDFile(model_pcd_, *model) < 0 || model->empty())
        p.check("model_pcd '" + model_pcd_ + "' could not be read or is empty");
    }
    if (!p.finish()) return;
    const double t0 = threadCpuMs();
    matcher_ = std::make_unique<TurbineMatcher>(cfg_, model);
    NODELET_INFO("model %s: %zu points in %.0f ms CPU",
                 model_pcd_.empty() ? "built from parameters" : model_pcd_.c_str(),
                 matcher_->model()->size(), cpuMs(t0));
    match_pub_ = pnh.advertise<turbine_matching::TurbineMatch>("match_out", 5, true);
    best_pub_ = pnh.advertise<CloudXYZ>("best_cluster_out", 1, true);
    model_pub_ = pnh.advertise<CloudXYZ>("model_out", 1, true);
    diag_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("diagnostics", 1);
    sub_ = pnh.subscribe("clusters_in", 1, &MatcherNodelet::callback, this);
    ground_sub_ = pnh.subscribe("ground_in", 1, &MatcherNodelet::groundCallback, this);
    scans_sub_ = pnh.subscribe("scans_in", 20, &MatcherNodelet::scanCallback, this);
    recent_sub_ = pnh.subscribe("recent_in", 5, &MatcherNodelet::recentCallback, this);
    last_msg_.header.frame_id = world_frame_;
    last_msg_.state_name = toString(MatchState::kSearching);
    last_msg_.status = "no map yet";
    worker_ = std::thread(&MatcherNodelet::evaluationLoop, this);
    // Wall timer, ROS time inside: the scan-gap check must run even when no map arrives.
    state_timer_ = nh.createWallTimer(ros::WallDuration(1.0 / state_check_rate_hz_),
                                      &MatcherNodelet::stateTimer, this);
  }

  void groundCallback(const boost::shared_ptr<const CloudXYZ>& in) {
    std::lock_guard<std::mutex> lock(input_mutex_);
    ground_ = in;
  }

  void recentCallback(const boost::shared_ptr<const CloudXYZ>& in) {
    std::lock_guard<std::mutex> lock(input_mutex_);
    // kept for a few maps: the clusters of a map arrive after ground removal and clustering, when
    // the map builder may already have published the next map's recent points
    recent_.push_back(in);
    while (recent_.size() > 5) recent_.pop_front();
  }

  void scanCallback(const std_msgs::HeaderConstPtr& h) {
    std::lock_guard<std::mutex> lock(input_mutex_);  // never waits for an evaluation
    pending_scan_s_ = std::max(pending_scan_s_, h->stamp.toSec());
  }

  /// Hands the newest scan stamp seen by scanCallback to the core. Caller holds matcher_mutex_.
  void syncScans() {
    double t;
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      t = pending_scan_s_;
    }
    if (t > -1e299) matcher_->noteScan(t);  // the core keeps the newest
  }

  /// One map to evaluate: the clusters and, looked up when it arrived, its ground and recent
  /// points.
  struct PendingMap {
    boost::shared_ptr<const CloudXYZL> clusters;
    boost::shared_ptr<const CloudXYZ> ground, recent;
  };

  /// Subscriber callback: stores the newest map and returns (no evaluation here).
  void callback(const boost::shared_ptr<const CloudXYZL>& in) {
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      PendingMap m;
      m.clusters = in;
      // The ground of the same map (published just before the clusters).
      if (ground_ && ground_->header.stamp == in->header.stamp) m.ground = ground_;
      // The recent points of the same map: rotor and nacelle as they are now.
      for (const auto& r : recent_)
        if (r->header.stamp == in->header.stamp) m.recent = r;
      if (pending_.clusters) ++maps_skipped_;  // not evaluated in time: replaced by this one
      pending_ = std::move(m);
    }
    input_cv_.notify_one();
  }

  void evaluationLoop() {
    for (;;) {
      PendingMap m;
      {
        std::unique_lock<std::mutex> lock(input_mutex_);
        input_cv_.wait(lock, [this] { return stop_ || pending_.clusters; });
        if (stop_) return;
        m = std::move(pending_);
        pending_ = PendingMap();
      }
      std::lock_guard<std::mutex> lock(matcher_mutex_);
      try {
        evaluateMap(m);
      } catch (const std::exception& e) {  // never take the manager down
        NODELET_ERROR_THROTTLE(5.0, "evaluation failed: %s", e.what());
      }
    }
  }

  /// Fills the state fields of `m` from the matcher (and `accepted`, which follows the state).
  void fillState(turbine_matching::TurbineMatch* m) const {
    const MatchState st = matcher_->state();
    m->state = std::uint8_t(st);
    m->state_name = toString(st);
    m->accepted = isAccepted(st);
    m->evidence_stamp = m->accepted ? ros::Time(matcher_->evidenceStamp()) : ros::Time();
    m->evidence_age_s = matcher_->evidenceAge();
  }

  /// The evaluation thread, holding matcher_mutex_.
  void evaluateMap(const PendingMap& pm) {
    const double t0 = threadCpuMs();
    const boost::shared_ptr<const CloudXYZL>& in = pm.clusters;
    ros::Time stamp;
    pcl_conversions::fromPCL(in->header.stamp, stamp);
    syncScans();
    if (jump_.jumpedBack(stamp.toSec())) {  // the map builder reset on a confirmed time jump
      NODELET_WARN("map stamps went back (time jump): match reset, TF %s -> %s withdrawn",
                   world_frame_.c_str(), turbine_frame_.c_str());
      resetMatch();
    }
    CloudXYZ pts;
    pts.reserve(in->size());
    std::vector<std::vector<int>> clusters;
    for (const auto& q : *in) {
      if (q.label >= clusters.size()) clusters.resize(q.label + 1);
      clusters[q.label].push_back(int(pts.size()));
      pts.push_back(pcl::PointXYZ(q.x, q.y, q.z));
    }
    clusters.erase(
        std::remove_if(clusters.begin(), clusters.end(), [](const auto& c) { return c.empty(); }),
        clusters.end());
    const MatchState before = matcher_->state();
    // The ground of the same map fixes the tower-foot height; the recent points of the same map
    // are the rotor and nacelle as they are now (a yawing nacelle).
    if (!pm.recent && cfg_.rotor_from_recent)
      NODELET_WARN_THROTTLE(10.0, "no recent points for the map at %.3f: rotor from the map",
                            stamp.toSec());
    const Evaluation ev =
        matcher_->evaluate(pts, clusters, pm.ground.get(), stamp.toSec(), pm.recent.get());
    ++evaluations_;
    const double ms = cpuMs(t0);
    if (ev.state != before) logTransition(before, ev);
    NODELET_INFO_THROTTLE(5.0, "evaluation %zu: %d clusters, %d candidates, %s: %s (%.0f ms CPU)",
                          evaluations_, ev.clusters_total, ev.candidates_evaluated,
                          toString(ev.state), ev.status.c_str(), ms);

    turbine_matching::TurbineMatch m;
    m.header.stamp = stamp;
    m.header.frame_id = world_frame_;
    const Pose4D& P = ev.accepted ? ev.T_world_turbine : ev.best.T_world_turbine;
    m.pose = tf2::toMsg(P.isometry());
    m.x_m = P.x;
    m.y_m = P.y;
    m.z_m = P.z;
    m.yaw_rad = P.yaw;
    m.score_m2 = ev.have_match ? ev.best.score_m2 : 0.0;
    m.inlier_fraction = ev.best.inlier_fraction;
    m.front_back_margin_m2 = ev.have_match ? ev.best.flipped_score_m2 - ev.best.score_m2 : 0.0;
    m.cluster_size = std::uint32_t(ev.best.cluster_size);
    m.scans_used = in->header.seq;
    m.candidates_evaluated = std::uint32_t(ev.candidates_evaluated);
    m.clusters_total = std::uint32_t(ev.clusters_total);
    m.stable_count = std::uint32_t(ev.stable_count);
    m.status = ev.status;
    fillState(&m);
    last_msg_ = m;
    last_eval_ms_ = ms;
    match_pub_.publish(m);
    // The TF is a fact about the evidence: stamped with the evidence stamp, sent once per stamp
    // (tf2 drops repeated stamps with TF_REPEATED_DATA), never while not accepted.
    if (ev.accepted && ev.new_evidence) sendTf(ev.T_world_turbine, matcher_->evidenceStamp());

    if (ev.have_match && !ev.best.cluster_indices.empty()) {
      auto best = boost::make_shared<CloudXYZ>();
      for (int ci : ev.best.cluster_indices)
        for (int i : clusters[std::size_t(ci)]) best->push_back(pts[i]);
      best->header = in->header;
      best_pub_.publish(best);
      auto model = boost::make_shared<CloudXYZ>();
      const Eigen::Isometry3f T = P.isometry().cast<float>();
      for (const auto& q : *matcher_->model()) {
        const Eigen::Vector3f w = T * Eigen::Vector3f(q.x, q.y, q.z);
        model->push_back(pcl::PointXYZ(w.x(), w.y(), w.z()));
      }
      model->header = in->header;
      model_pub_.publish(model);
    }
    publishDiagnostics();
  }

  void sendTf(const Pose4D& pose, double evidence_s) {
    if (!(evidence_s > last_tf_stamp_)) return;  // each evidence stamp once
    last_tf_stamp_ = evidence_s;
    geometry_msgs::TransformStamped t = tf2::eigenToTransform(pose.isometry());
    t.header.stamp = ros::Time(evidence_s);
    t.header.frame_id = world_frame_;
    t.child_frame_id = turbine_frame_;
    broadcaster_.sendTransform(t);
  }

  void logTransition(MatchState before, const Evaluation& ev) {
    if (ev.state == MatchState::kLost)
      NODELET_WARN("%s -> LOST (%s): TF %s -> %s withdrawn, searching the whole map",
                   toString(before), toString(matcher_->lostReason()), world_frame_.c_str(),
                   turbine_frame_.c_str());
    else if (isAccepted(ev.state) && !isAccepted(before))
      NODELET_INFO(
          "turbine ACCEPTED (%s -> %s) at x=%.2f y=%.2f z=%.2f yaw=%.1f deg, score %.3f "
          "m^2",
          toString(before), toString(ev.state), ev.T_world_turbine.x, ev.T_world_turbine.y,
          ev.T_world_turbine.z, ev.T_world_turbine.yaw * 180 / M_PI, ev.accepted_score_m2);
    else
      NODELET_INFO("%s -> %s: %s", toString(before), toString(ev.state), ev.status.c_str());
  }

  /// Caller holds matcher_mutex_.
  void resetMatch() {
    matcher_->reset();
    last_tf_stamp_ = -1e300;
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      recent_.clear();
      pending_ = PendingMap();  // a map of the old timeline is never evaluated after the reset
      pending_scan_s_ = -1e300;
    }
    last_msg_ = turbine_matching::TurbineMatch();  // nothing of the old map survives
    last_msg_.header.frame_id = world_frame_;
    last_msg_.status = "reset (time jump)";
  }

  void stateTimer(const ros::WallTimerEvent&) {
    // Never wait for an evaluation on a manager thread: it publishes the state itself, and the
    // next tick repeats this check (last_clock_ is only advanced here, under the lock).
    std::unique_lock<std::mutex> lock(matcher_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const ros::Time now = ros::Time::now();
    if (now.isZero()) return;
    bool changed = false;
    if (now.toSec() < last_clock_ - jump_.threshold_s) {  // the clock went back: reset
      NODELET_WARN("ROS time jumped backwards: match reset, TF %s -> %s withdrawn",
                   world_frame_.c_str(), turbine_frame_.c_str());
      resetMatch();
      jump_.last = -1e300;
      changed = true;
    }
    last_clock_ = now.toSec();
    syncScans();
    const MatchState before = matcher_->state();
    if (matcher_->checkClock(now.toSec())) {
      changed = true;
      if (matcher_->state() == MatchState::kLost)
        NODELET_WARN(
            "%s -> LOST: no scan reached the map for %.1f s (> max_scan_gap_s %.1f s): "
            "TF %s -> %s withdrawn",
            toString(before), now.toSec() - matcher_->newestScanStamp(), cfg_.max_scan_gap_s,
            world_frame_.c_str(), turbine_frame_.c_str());
      else
        NODELET_INFO("%s -> %s", toString(before), toString(matcher_->state()));
    }
    if (changed) {  // the state is news: say it now, not at the next evaluation
      turbine_matching::TurbineMatch m = last_msg_;
      m.header.stamp = now;
      fillState(&m);
      if (matcher_->state() == MatchState::kLost)
        m.status = std::string("LOST: ") + toString(matcher_->lostReason());
      last_msg_ = m;
      match_pub_.publish(m);
    }
    if (changed || (now - last_diag_).toSec() >= 1.0 || now < last_diag_) publishDiagnostics();
  }

  void publishDiagnostics() {
    const ros::Time now = ros::Time::now();
    last_diag_ = now;
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = now;
    diagnostic_msgs::DiagnosticStatus s;
    s.name = getName() + ": match";
    s.hardware_id = "turbine_matching";
    const MatchState st = matcher_->state();
    s.level = st == MatchState::kTracking ? diagnostic_msgs::DiagnosticStatus::OK
              : st == MatchState::kLost   ? diagnostic_msgs::DiagnosticStatus::ERROR
                                          : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = std::string(toString(st)) + ": " + last_msg_.status;
    s.values = {kv("state", toString(st)),
                kv("accepted", int(isAccepted(st))),
                kv("evidence_stamp", isAccepted(st) ? matcher_->evidenceStamp() : 0.0),
                kv("evidence_age_s", matcher_->evidenceAge()),
                kv("newest_scan_stamp",
                   matcher_->newestScanStamp() > 0 ? matcher_->newestScanStamp() : 0.0),
                kv("lost_reason", toString(matcher_->lostReason())),
                kv("score_m2", last_msg_.score_m2),
                kv("candidates", last_msg_.candidates_evaluated),
                kv("clusters", last_msg_.clusters_total),
                kv("evaluations", evaluations_),
                kv("maps_skipped", maps_skipped()),
                kv("evaluation_cpu_ms", last_eval_ms_),
                kv("scans_used", last_msg_.scans_used)};
    arr.status.push_back(s);
    diag_pub_.publish(arr);
  }

  std::string world_frame_, turbine_frame_, model_pcd_;
  double state_check_rate_hz_ = 10.0, last_clock_ = -1e300, last_tf_stamp_ = -1e300,
         last_eval_ms_ = 0;
  ros::Time last_diag_;
  MatcherConfig cfg_;
  std::size_t maps_skipped() {
    std::lock_guard<std::mutex> lock(input_mutex_);
    return maps_skipped_;
  }

  // guarded by matcher_mutex_ (the evaluation thread, or the state timer when it gets the lock)
  std::mutex matcher_mutex_;
  std::unique_ptr<TurbineMatcher> matcher_;
  StampJump jump_;
  std::size_t evaluations_ = 0;
  turbine_matching::TurbineMatch last_msg_;
  // guarded by input_mutex_ (subscriber callbacks; held for microseconds)
  std::mutex input_mutex_;
  std::condition_variable input_cv_;
  bool stop_ = false;
  PendingMap pending_;
  std::size_t maps_skipped_ = 0;
  double pending_scan_s_ = -1e300;
  boost::shared_ptr<const CloudXYZ> ground_;
  std::deque<boost::shared_ptr<const CloudXYZ>> recent_;
  std::thread worker_;  // the evaluation thread (last member: joined in the destructor)
  ros::Subscriber sub_, ground_sub_, scans_sub_, recent_sub_;
  ros::Publisher match_pub_, best_pub_, model_pub_, diag_pub_;
  ros::WallTimer state_timer_;
  tf2_ros::TransformBroadcaster broadcaster_;
};

}  // namespace turbine_matching

PLUGINLIB_EXPORT_CLASS(turbine_matching::MapBuilderNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::GroundFilterNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::ClusterNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::MatcherNodelet, nodelet::Nodelet)
