// odometry_to_tf: nav_msgs/Odometry (e.g. mavros/local_position/odom, <ns>/odometry) -> TF
// world_frame -> base_frame, stamped with the message's stamp (never now()). A thin shell over
// turbine_matching::OdometryToTf; parameters (config/odometry_to_tf.yaml) through param_loader.
// The covariance is ignored: a TF carries none and the pipeline does not weigh the odometry.
#include <nav_msgs/Odometry.h>
#include <param_loader/strict_loader.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_broadcaster.h>

#include <set>

#include "turbine_matching/odometry_tf.h"

namespace {
constexpr const char* kLog = "odometry_to_tf";

class OdometryToTfNode {
 public:
  OdometryToTfNode(ros::NodeHandle& pnh, const turbine_matching::OdometryTfConfig& cfg)
      : core_(cfg) {
    sub_ = pnh.subscribe("odom_in", 50, &OdometryToTfNode::callback, this);
    ROS_INFO_NAMED(kLog, "odometry_to_tf: %s -> TF %s -> %s", sub_.getTopic().c_str(),
                   cfg.world_frame.empty() ? "(message frame_id)" : cfg.world_frame.c_str(),
                   cfg.base_frame.empty() ? "(message child_frame_id)" : cfg.base_frame.c_str());
  }

 private:
  void callback(const nav_msgs::OdometryConstPtr& m) {
    turbine_matching::OdometrySample s;
    s.stamp_s = m->header.stamp.toSec();
    s.frame_id = m->header.frame_id;
    s.child_frame_id = m->child_frame_id;
    const auto& p = m->pose.pose.position;
    const auto& q = m->pose.pose.orientation;
    s.position = Eigen::Vector3d(p.x, p.y, p.z);
    s.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
    const turbine_matching::OdometryTf out = core_.process(s);
    if (out.time_jumped_back)
      ROS_WARN_NAMED(kLog, "odometry stamp jumped back to %.3f (bag loop?): stream restarted",
                     s.stamp_s);
    if (!out.publish) {
      ++rejected_;
      ROS_WARN_THROTTLE_NAMED(5.0, kLog, "odometry on %s at %.3f not used (%zu so far): %s",
                              sub_.getTopic().c_str(), s.stamp_s, rejected_, out.reason.c_str());
      return;
    }
    geometry_msgs::TransformStamped t = tf2::eigenToTransform(out.T_parent_child);
    t.header.stamp = m->header.stamp;
    t.header.frame_id = out.parent;
    t.child_frame_id = out.child;
    broadcaster_.sendTransform(t);
  }

  turbine_matching::OdometryToTf core_;
  ros::Subscriber sub_;
  tf2_ros::TransformBroadcaster broadcaster_;
  std::size_t rejected_ = 0;
};
}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "odometry_to_tf");
  ros::NodeHandle pnh("~");
  turbine_matching::OdometryTfConfig cfg;
  auto p = param_loader::StrictLoader::fromNodeHandle(pnh, ros::this_node::getName());
  p.get("world_frame", &cfg.world_frame);
  p.get("base_frame", &cfg.base_frame);
  p.get("time_jump_back_s", &cfg.time_jump_back_s, param_loader::Range::above(0.0));
  p.check(turbine_matching::validate(cfg));
  if (!p.finish()) return 2;
  OdometryToTfNode node(pnh, cfg);
  ros::spin();
  return 0;
}
