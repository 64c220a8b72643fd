// When the trigger board should be armed: the UAV hovers (speed below a threshold for a dwell time)
// at a place where the gimbal ray hits the disc; disarmed in transit. ROS-free.
#pragma once

#include <Eigen/Core>
#include <deque>
#include <string>

namespace camera_trigger {

struct ArmingConfig {
  double arm_speed_mps = 0.3;     ///< hover: speed below this, m/s
  double disarm_speed_mps = 0.8;  ///< transit: speed above this disarms at once, m/s (hysteresis)
  double dwell_s = 2.0;           ///< hover this long (and hit the disc) before arming, s
  double miss_dwell_s = 0.5;      ///< ray off the disc this long disarms, s
  double speed_window_s = 0.5;    ///< speed = displacement over this window of poses, s
  double pose_timeout_s = 0.5;    ///< no pose for this long disarms (stale odometry), s
};

std::string validate(const ArmingConfig& c);

enum class ArmingOverride { kAuto, kForceArmed, kForceDisarmed };

struct ArmingDecision {
  bool armed = false;
  bool changed = false;    ///< armed differs from the previous decision
  double speed_mps = 0.0;  ///< negative until enough poses were seen
  std::string reason;      ///< human-readable cause of the current state
};

class ArmingPolicy {
 public:
  explicit ArmingPolicy(const ArmingConfig& config = ArmingConfig()) : config_(config) {}

  /// One pose of base_link in world at time t_s (s, monotonic).
  void addPose(double t_s, const Eigen::Vector3d& position_world);
  /// Evaluate at time t_s; `ray_hits_disc`: the distance window is valid now. A non-empty
  /// `veto` (e.g. the turbine TF guard's reason) disarms at once and restarts the hover dwell;
  /// only a manual override (kForceArmed) still arms then.
  ArmingDecision update(double t_s, bool ray_hits_disc, const std::string& veto = "");

  void setOverride(ArmingOverride o) { override_ = o; }
  ArmingOverride override() const { return override_; }
  /// Speed over the window ending at the newest pose, m/s; negative if unknown.
  double speedMps() const;

 private:
  struct Pose {
    double t_s;
    Eigen::Vector3d p;
  };
  ArmingConfig config_;
  std::deque<Pose> poses_;
  ArmingOverride override_ = ArmingOverride::kAuto;
  bool armed_ = false;
  bool last_output_ = false;
  bool have_hover_start_ = false;
  double hover_start_s_ = 0.0;
  bool have_miss_start_ = false;
  double miss_start_s_ = 0.0;
};

}  // namespace camera_trigger
