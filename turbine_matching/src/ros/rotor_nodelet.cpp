// The rotor stage (issue 15): a thin shell over RotorEstimator (rotor_estimator.h). Subscribes to
// the map builder's de-skewed scans (~points_in) and the matcher's TurbineMatch (~match_in); while
// the match is accepted, publishes turbine_matching/RotorState on ~rotor_state_out at most every
// publish_period_s of scan time (valid = false until the estimate meets the validity rule). A
// match that is no longer accepted resets the estimator.
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <turbine_matching/RotorState.h>
#include <turbine_matching/TurbineMatch.h>
#include <visualization_msgs/Marker.h>

#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>

#include "deskewed_cloud.h"
#include "params.h"
#include "turbine_matching/rotor_estimator.h"

namespace turbine_matching {

class RotorNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    ParamLoader p(pnh, getName());
    p.get("turbine_frame", &turbine_frame_);
    p.get("publish_period_s", &publish_period_s_);
    turbine_description::loadDimensions(p, "turbine/", &dims_);  // every dimension, as the matcher
    loadRotorEstimator(p, &cfg_);
    p.check(validate(cfg_));
    if (turbine_frame_.empty()) p.check("turbine_frame must not be empty; ");
    if (!(publish_period_s_ > 0.0 && publish_period_s_ <= 0.5))
      p.check("publish_period_s must be in (0, 0.5] s (RotorState at >= 2 Hz); ");
    p.check(turbine_description::validate(dims_));
    if (!p.finish()) return;
    estimator_ = std::make_unique<RotorEstimator>(cfg_, dims_);
    pub_ = pnh.advertise<turbine_matching::RotorState>("rotor_state_out", 10);
    blades_pub_ = pnh.advertise<visualization_msgs::Marker>("blades_out", 2);
    match_sub_ = pnh.subscribe("match_in", 5, &RotorNodelet::matchCallback, this);
    points_sub_ = pnh.subscribe("points_in", 5, &RotorNodelet::pointsCallback, this);
    NODELET_INFO("rotor stage ready: %s + %s -> %s", points_sub_.getTopic().c_str(),
                 match_sub_.getTopic().c_str(), pub_.getTopic().c_str());
  }

  void matchCallback(const turbine_matching::TurbineMatch::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (m->accepted) {
      if (!accepted_) NODELET_INFO("turbine match accepted: rotor estimation starts");
      accepted_ = true;
      Eigen::Isometry3d T;
      tf2::fromMsg(m->pose, T);
      estimator_->setTurbinePose(T);
    } else if (accepted_) {
      NODELET_WARN("turbine match no longer accepted (%s): rotor state reset, not published",
                   m->state_name.c_str());
      accepted_ = false;
      was_valid_ = false;
      estimator_ = std::make_unique<RotorEstimator>(cfg_, dims_);
    }
  }

  void pointsCallback(const sensor_msgs::PointCloud2::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!accepted_) return;
    std::string why;
    if (!deskewedFromMsg(*msg, &points_, &times_, &why)) {
      NODELET_ERROR_THROTTLE(5.0, "%s: %s", points_sub_.getTopic().c_str(), why.c_str());
      return;
    }
    estimator_->addScan(points_, times_);
    const double stamp = msg->header.stamp.toSec();
    if (stamp < last_publish_) last_publish_ = -1e300;  // time went back (bag loop)
    if (stamp - last_publish_ < publish_period_s_) return;
    last_publish_ = stamp;
    const RotorEstimate e = estimator_->estimate();
    turbine_matching::RotorState s;
    s.header.stamp = e.have ? ros::Time(e.stamp_s) : msg->header.stamp;
    s.header.frame_id = turbine_frame_;
    s.valid = e.valid;
    if (e.have) {
      s.angular_velocity_rad_s = e.angular_velocity_rad_s;
      s.rpm = e.rpm;
      s.blade_azimuth_rad = e.blade_azimuth_rad;
      s.angular_velocity_std_rad_s = e.angular_velocity_std_rad_s;
      s.blade_azimuth_std_rad = e.blade_azimuth_std_rad;
      s.blade_observations = e.blade_observations;
    }
    pub_.publish(s);
    if (blades_pub_.getNumSubscribers() > 0) publishBlades(s);
    if (e.valid && !was_valid_)
      NODELET_INFO("rotor state VALID: %.2f rpm (%s), blade azimuth %.1f deg, %u sightings", e.rpm,
                   e.angular_velocity_rad_s < 0 ? "clockwise from the front" : "counter-clockwise",
                   e.blade_azimuth_rad * 180 / M_PI, e.blade_observations);
    if (!e.valid) NODELET_INFO_THROTTLE(5.0, "rotor state not valid yet: %s", e.why.c_str());
    was_valid_ = e.valid;
  }

  /// The three estimated blades as lines in the disc (turbine frame), green when valid.
  void publishBlades(const turbine_matching::RotorState& s) {
    visualization_msgs::Marker m;
    m.header = s.header;
    m.ns = "rotor_blades";
    m.type = visualization_msgs::Marker::LINE_LIST;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1;
    m.scale.x = 0.4;
    m.color.a = 1;
    m.color.r = s.valid ? 0.1f : 0.9f;
    m.color.g = s.valid ? 0.9f : 0.5f;
    m.color.b = 0.1f;
    m.lifetime = ros::Duration(1.0);
    const double tilt = dims_.rotor_tilt_deg * M_PI / 180;
    const Eigen::Vector3d hub(dims_.rotor_overhang, 0, dims_.hub_height);
    const Eigen::Vector3d up(-std::sin(tilt), 0, std::cos(tilt)), left(0, -1, 0);
    for (int k = 0; k < 3; ++k) {
      const double a = s.blade_azimuth_rad + k * 2 * M_PI / 3;
      const Eigen::Vector3d dir = std::cos(a) * up + std::sin(a) * left;
      for (double r : {cfg_.min_radius_m, dims_.rotor_radius}) {
        geometry_msgs::Point p;
        p.x = hub.x() + r * dir.x();
        p.y = hub.y() + r * dir.y();
        p.z = hub.z() + r * dir.z();
        m.points.push_back(p);
      }
    }
    blades_pub_.publish(m);
  }

  std::string turbine_frame_ = "turbine";
  double publish_period_s_ = 0.25, last_publish_ = -1e300;
  TurbineDimensions dims_;
  RotorEstimatorConfig cfg_;
  std::unique_ptr<RotorEstimator> estimator_;
  bool accepted_ = false, was_valid_ = false;
  std::mutex mutex_;
  pcl::PointCloud<pcl::PointXYZ> points_;
  std::vector<double> times_;
  ros::Subscriber match_sub_, points_sub_;
  ros::Publisher pub_, blades_pub_;
};

}  // namespace turbine_matching

PLUGINLIB_EXPORT_CLASS(turbine_matching::RotorNodelet, nodelet::Nodelet)
