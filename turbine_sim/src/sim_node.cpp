// sim_node: publishes a scenario's world live (points, /tf odometry, /tf_static, optional /clock)
// for the demo and RVIZ. A thin shell over turbine_sim::Simulation: it only loads parameters,
// converts to messages and publishes. The UAV follows the scenario's flight, or the pose on
// ~uav_pose_in (geometry_msgs/PoseStamped in world) when ~use_pose_topic is true.
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <param_loader/strict_loader.h>
#include <ros/callback_queue.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Time.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include "turbine_sim/cloud_packing.h"
#include "turbine_sim/simulation.h"

namespace {

constexpr char kLog[] = "turbine_sim";

/// Eigen pose -> TF message (tf2_eigen), the transform part only.
geometry_msgs::Transform transformMsg(const Eigen::Isometry3d& T) {
  return tf2::eigenToTransform(T).transform;
}

struct NodeConfig {
  std::string scenario = "paper_os1_64";  ///< name in turbine_sim/scenarios or a YAML path
  int seed = -1;                          ///< -1: the scenario's seed
  bool publish_clock = false;   ///< publish /clock (stamps then start at the scenario start_time)
  bool use_pose_topic = false;  ///< the UAV pose comes from ~uav_pose_in instead of the flight
  bool nacelle_yaw_on_request = false;  ///< the scenario's nacelle yaw starts at ~start_nacelle_yaw
  std::string world_frame = "world", base_frame = "base_link";
};

class SimNode {
 public:
  SimNode(ros::NodeHandle& nh, ros::NodeHandle& pnh, const NodeConfig& cfg,
          const turbine_sim::Scenario& sc)
      : cfg_(cfg), sim_(sc, 24 * 3600.0) {
    points_pub_ = pnh.advertise<sensor_msgs::PointCloud2>("points_out", 2);
    true_pose_pub_ = pnh.advertise<geometry_msgs::PoseStamped>("true_pose_out", 10);
    // The true turbine frame in world (it turns when the scenario yaws the nacelle).
    turbine_pose_pub_ = pnh.advertise<geometry_msgs::PoseStamped>("true_turbine_pose_out", 10);
    if (cfg_.publish_clock) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    if (cfg_.use_pose_topic) {
      pose_sub_ = pnh.subscribe("uav_pose_in", 10, &SimNode::onPose, this);
    }
    // ~start_nacelle_yaw (std_srvs/Trigger): the scenario's nacelle yaw motion (rate, total)
    // starts now; ~set_lidar_enabled (std_srvs/SetBool): false = the LiDAR is cut (no cloud is
    // published; /tf odometry, the true poses and the scan clock go on), true = back.
    if (cfg_.nacelle_yaw_on_request) {
      sim_.startNacelleYawAt(std::numeric_limits<double>::infinity());  // not before the request
    }
    yaw_srv_ = pnh.advertiseService("start_nacelle_yaw", &SimNode::onStartYaw, this);
    lidar_srv_ = pnh.advertiseService("set_lidar_enabled", &SimNode::onSetLidar, this);
    wall_start_ = ros::WallTime::now();
    base_time_ = cfg_.publish_clock ? sc.start_time : wall_start_.toSec();
    // The stamp of simulation time 0 (the instant of the scenario's blade_angle_at_start_deg and
    // of the flight's start), latched: a consumer that simulates more of the same world (the
    // demo's gimbal camera and range finder) puts the rotor where this node's LiDAR sees it.
    start_time_pub_ = pnh.advertise<std_msgs::Time>("start_time_out", 1, /*latch=*/true);
    std_msgs::Time start;
    start.data = stamp(0);
    start_time_pub_.publish(start);
    driver_ = turbine_sim::lidarDriver(sc.lidar);
    std::vector<geometry_msgs::TransformStamped> frames;
    for (const auto& f :
         turbine_sim::sensorFrames(driver_, cfg_.base_frame, sim_.T_base_sensor())) {
      geometry_msgs::TransformStamped st;
      st.header.stamp = stamp(0);
      st.header.frame_id = f.parent;
      st.child_frame_id = f.child;
      st.transform = transformMsg(f.T_parent_child);
      frames.push_back(st);
    }
    static_tf_.sendTransform(frames);
    const double period = 1.0 / sc.odometry.rate_hz;
    timer_ = nh.createWallTimer(ros::WallDuration(period), &SimNode::onTick, this);
    // Scans are generated on their own thread and queue so that /tf keeps its 50 Hz.
    ros::NodeHandle scan_nh(nh);
    scan_nh.setCallbackQueue(&scan_queue_);
    scan_timer_ = scan_nh.createWallTimer(ros::WallDuration(0.01), &SimNode::onScanTick, this);
    scan_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &scan_queue_);
    scan_spinner_->start();
  }
  ~SimNode() {
    scan_timer_.stop();
    if (scan_spinner_) scan_spinner_->stop();
  }

 private:
  ros::Time stamp(double t) const { return ros::Time(base_time_ + t); }

  bool onStartYaw(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    const auto& t = sim_.scenario().turbine;
    const double now = (ros::WallTime::now() - wall_start_).toSec();
    char buf[256];
    if (t.nacelle_yaw_total_deg == 0) {
      res.success = false;
      res.message = "scenario " + sim_.scenario().name + " has turbine.nacelle_yaw_total_deg 0";
    } else if (sim_.world().nacelleYawStart() <= now) {
      res.success = false;
      std::snprintf(buf, sizeof(buf), "the nacelle yaw started already at %.2f s",
                    sim_.world().nacelleYawStart());
      res.message = buf;
    } else {
      sim_.startNacelleYawAt(now);
      res.success = true;
      std::snprintf(buf, sizeof(buf),
                    "nacelle yaw started at %.2f s (stamp %.3f): %.1f deg at %.2f deg/s", now,
                    stamp(now).toSec(), t.nacelle_yaw_total_deg, t.nacelle_yaw_rate_deg_s);
      res.message = buf;
    }
    ROS_INFO_NAMED(kLog, "~start_nacelle_yaw: %s", res.message.c_str());
    return true;
  }

  bool onSetLidar(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    const bool was = lidar_enabled_.exchange(req.data);
    res.success = true;
    res.message = std::string("LiDAR ") + (req.data ? "on" : "CUT (no cloud published)") +
                  (was == req.data ? " (unchanged)" : "");
    ROS_WARN_NAMED(kLog, "~set_lidar_enabled: %s at %.2f s", res.message.c_str(),
                   (ros::WallTime::now() - wall_start_).toSec());
    return true;
  }

  void onPose(const geometry_msgs::PoseStamped::ConstPtr& msg) {
    if (msg->header.frame_id != cfg_.world_frame) {
      ROS_WARN_THROTTLE_NAMED(5, kLog, "uav_pose_in in frame '%s', expected '%s': ignored",
                              msg->header.frame_id.c_str(), cfg_.world_frame.c_str());
      return;
    }
    const auto& p = msg->pose.position;
    const auto& o = msg->pose.orientation;
    Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
    if (!std::isfinite(p.x + p.y + p.z + q.w() + q.x() + q.y() + q.z()) || q.norm() < 1e-6) {
      ROS_WARN_THROTTLE_NAMED(5, kLog, "uav_pose_in: non-finite or zero quaternion pose ignored");
      return;
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(p.x, p.y, p.z);
    std::lock_guard<std::mutex> lock(pose_mutex_);
    external_pose_ = T;
    have_external_pose_ = true;
  }

  Eigen::Isometry3d trueBase(double t) {
    if (!cfg_.use_pose_topic) return sim_.T_world_base_true(t);
    std::lock_guard<std::mutex> lock(pose_mutex_);
    return have_external_pose_ ? external_pose_ : sim_.T_world_base_true(0);
  }

  void onTick(const ros::WallTimerEvent&) {
    const double t = (ros::WallTime::now() - wall_start_).toSec();
    if (cfg_.publish_clock) {
      rosgraph_msgs::Clock c;
      c.clock = stamp(t);
      clock_pub_.publish(c);
    }
    const Eigen::Isometry3d T_true = trueBase(t);
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = stamp(t);
    tf.header.frame_id = cfg_.world_frame;
    tf.child_frame_id = cfg_.base_frame;
    tf.transform = transformMsg(sim_.odometry().errorAt(t).apply(T_true));
    tf_.sendTransform(tf);
    geometry_msgs::PoseStamped ps;
    ps.header = tf.header;
    const geometry_msgs::Transform tt = transformMsg(T_true);
    ps.pose.position.x = tt.translation.x;
    ps.pose.position.y = tt.translation.y;
    ps.pose.position.z = tt.translation.z;
    ps.pose.orientation = tt.rotation;
    true_pose_pub_.publish(ps);
    geometry_msgs::PoseStamped tp;
    tp.header = tf.header;
    tp.pose = tf2::toMsg(sim_.T_world_turbine_at(t));
    turbine_pose_pub_.publish(tp);
  }

  /// Publishes every scan that has completed since the last call (scan thread).
  void onScanTick(const ros::WallTimerEvent&) {
    const double t = (ros::WallTime::now() - wall_start_).toSec();
    const double period = sim_.lidar().scan_period_s;
    while ((next_scan_ + 1) * period <= t) {
      const double t0 = next_scan_ * period;
      sim_.scanWithPose(
          t0, [this](double tc) { return trueBase(tc); }, next_scan_, &scan_);
      turbine_sim::packCloud(sim_.lidar(), driver_, scan_, base_time_, &cloud_);  // driver's stamp
      cloud_.header.seq = static_cast<uint32_t>(next_scan_);
      if (lidar_enabled_.load()) points_pub_.publish(cloud_);
      ++next_scan_;
      if ((next_scan_ + 1) * period <= t - 1.0) {
        ROS_WARN_THROTTLE_NAMED(5, kLog,
                                "scan generation more than 1 s behind real time: "
                                "skipping ahead");
        next_scan_ = static_cast<uint64_t>(t / period) - 1;
      }
    }
  }

  NodeConfig cfg_;
  turbine_sim::Simulation sim_;
  std::string driver_;  // the driver profile the clouds follow (lidar.driver)
  ros::Publisher points_pub_, true_pose_pub_, turbine_pose_pub_, clock_pub_, start_time_pub_;
  ros::Subscriber pose_sub_;
  ros::ServiceServer yaw_srv_, lidar_srv_;
  std::atomic<bool> lidar_enabled_{true};
  ros::WallTimer timer_, scan_timer_;
  ros::CallbackQueue scan_queue_;
  std::unique_ptr<ros::AsyncSpinner> scan_spinner_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  ros::WallTime wall_start_;
  double base_time_ = 0;
  uint64_t next_scan_ = 0;
  turbine_sim::Scan scan_;
  sensor_msgs::PointCloud2 cloud_;
  std::mutex pose_mutex_;
  Eigen::Isometry3d external_pose_ = Eigen::Isometry3d::Identity();
  bool have_external_pose_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "turbine_sim");
  ros::NodeHandle nh, pnh("~");
  NodeConfig cfg;
  {
    // Every key required, typed, no unknown key (param_loader, docs/CONTRACTS.md 8.1): the
    // defaults live only in config/sim_node.yaml.
    auto p = param_loader::StrictLoader::fromNodeHandle(pnh, "turbine_sim");
    p.get("scenario", &cfg.scenario, /*allow_empty=*/false);
    p.get("seed", &cfg.seed, param_loader::Range::atLeast(-1));
    p.get("publish_clock", &cfg.publish_clock);
    p.get("use_pose_topic", &cfg.use_pose_topic);
    p.get("nacelle_yaw_on_request", &cfg.nacelle_yaw_on_request);
    p.get("world_frame", &cfg.world_frame, /*allow_empty=*/false);
    p.get("base_frame", &cfg.base_frame, /*allow_empty=*/false);
    p.check(cfg.world_frame != cfg.base_frame ? "" : "world_frame and base_frame must differ");
    if (!p.finish()) return 2;
  }
  if (cfg.publish_clock) {
    bool sim_time = false;
    if (nh.getParam("/use_sim_time", sim_time) && sim_time) {
      ROS_FATAL_NAMED(kLog,
                      "~publish_clock with /use_sim_time true: this node runs on wall time "
                      "and is the clock source; set use_sim_time only for the others");
      return 1;
    }
  }
  turbine_sim::Scenario sc;
  try {
    std::string dir = ros::package::getPath("turbine_sim");
    dir = dir.empty() ? std::string(TURBINE_SIM_SOURCE_DIR "/scenarios") : dir + "/scenarios";
    sc = turbine_sim::loadScenario(cfg.scenario, dir);
    if (cfg.seed >= 0) sc.seed = static_cast<uint64_t>(cfg.seed);
  } catch (const std::exception& e) {
    ROS_FATAL_NAMED(kLog, "cannot load scenario '%s': %s", cfg.scenario.c_str(), e.what());
    return 1;
  }
  ROS_INFO_NAMED(kLog,
                 "scenario %s (seed %llu): sensor %s, hub %.1f m, rotor %.1f m, %.1f rpm; "
                 "publish_clock %d, use_pose_topic %d, nacelle yaw %s, frames %s -> %s",
                 sc.name.c_str(), static_cast<unsigned long long>(sc.seed), sc.lidar.model.c_str(),
                 sc.turbine.hub_height, sc.turbine.rotor_radius, sc.turbine.rpm, cfg.publish_clock,
                 cfg.use_pose_topic,
                 sc.turbine.nacelle_yaw_total_deg == 0 ? "none"
                 : cfg.nacelle_yaw_on_request          ? "on ~start_nacelle_yaw"
                                                       : "at the scenario's start_s",
                 cfg.world_frame.c_str(), cfg.base_frame.c_str());
  ROS_DEBUG_NAMED(kLog, "scenario parameters:\n%s", turbine_sim::scenarioToYaml(sc).c_str());
  SimNode node(nh, pnh, cfg, sc);
  ros::spin();
  return 0;
}
