// nav_msgs/Odometry -> the TF world -> base_link the pipeline needs (the autopilot side of most UAV
// stacks publishes an odometry topic, not TF). ROS-free: the shell (nodes/odometry_to_tf.cpp) only
// converts the message. The pose is used as it is; the covariance is ignored (a TF carries none,
// and no stage of the pipeline weighs the odometry).
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace turbine_matching {

struct OdometryTfConfig {
  std::string world_frame;        ///< parent frame of the TF; "" = the message's header.frame_id
  std::string base_frame;         ///< child frame of the TF; "" = the message's child_frame_id
  double time_jump_back_s = 1.0;  ///< an older stamp by more than this is a time jump (bag loop)
};
std::string validate(const OdometryTfConfig& c);

/// One odometry message, as the core sees it.
struct OdometrySample {
  double stamp_s = 0;
  std::string frame_id, child_frame_id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< need not be normalised
};

/// What to broadcast for a sample, or why not.
struct OdometryTf {
  bool publish = false;
  bool time_jumped_back = false;  ///< the sample restarted the stream (published if valid)
  std::string reason;             ///< why not published
  std::string parent, child;
  double stamp_s = 0;  ///< the message's stamp, never "now"
  Eigen::Isometry3d T_parent_child = Eigen::Isometry3d::Identity();
};

/// Turns samples into TFs: rejects (with a reason) zero stamps, non-finite values, a quaternion
/// far from unit length, empty frame names, parent == child, a repeated or older stamp (tf2 would
/// drop it with TF_REPEATED_DATA / TF_OLD_DATA); a stamp older by more than time_jump_back_s is a
/// time jump: the stream restarts from it.
class OdometryToTf {
 public:
  explicit OdometryToTf(const OdometryTfConfig& cfg) : cfg_(cfg) {}
  OdometryTf process(const OdometrySample& s);

 private:
  OdometryTfConfig cfg_;
  double last_stamp_s_ = -1;
};

}  // namespace turbine_matching
