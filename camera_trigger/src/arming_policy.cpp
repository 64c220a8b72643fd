#include "camera_trigger/arming_policy.h"

#include <cmath>

namespace camera_trigger {

std::string validate(const ArmingConfig& c) {
  if (!(c.arm_speed_mps > 0.0)) return "arming.arm_speed_mps must be > 0";
  if (!(c.disarm_speed_mps >= c.arm_speed_mps)) {
    return "arming.disarm_speed_mps must be >= arm_speed_mps";
  }
  if (!(c.dwell_s >= 0.0) || !std::isfinite(c.dwell_s)) return "arming.dwell_s must be >= 0";
  if (!(c.miss_dwell_s >= 0.0)) return "arming.miss_dwell_s must be >= 0";
  if (!(c.speed_window_s > 0.0)) return "arming.speed_window_s must be > 0";
  if (!(c.pose_timeout_s > 0.0)) return "arming.pose_timeout_s must be > 0";
  return "";
}

void ArmingPolicy::addPose(double t_s, const Eigen::Vector3d& position_world) {
  if (!std::isfinite(t_s) || !position_world.allFinite()) return;
  if (!poses_.empty() && t_s <= poses_.back().t_s) {
    if (t_s < poses_.back().t_s - 1.0)
      poses_.clear();  // time jumped back (bag loop): restart
    else
      return;
  }
  poses_.push_back({t_s, position_world});
  // Keep one pose older than the window so the speed spans the full window.
  while (poses_.size() > 2 && poses_.back().t_s - poses_[1].t_s >= config_.speed_window_s) {
    poses_.pop_front();
  }
}

double ArmingPolicy::speedMps() const {
  if (poses_.size() < 2) return -1.0;
  const double dt = poses_.back().t_s - poses_.front().t_s;
  if (dt < 0.5 * config_.speed_window_s) return -1.0;
  return (poses_.back().p - poses_.front().p).norm() / dt;
}

ArmingDecision ArmingPolicy::update(double t_s, bool ray_hits_disc, const std::string& veto) {
  ArmingDecision d;
  d.speed_mps = speedMps();
  const bool stale = poses_.empty() || t_s - poses_.back().t_s > config_.pose_timeout_s;

  if (!veto.empty()) {
    armed_ = false;
    have_hover_start_ = false;
    have_miss_start_ = false;
    d.reason = veto;
  } else if (stale || d.speed_mps < 0.0) {
    armed_ = false;
    have_hover_start_ = false;
    d.reason = stale ? "no recent pose" : "speed unknown yet";
  } else if (d.speed_mps > config_.disarm_speed_mps ||
             (!armed_ && d.speed_mps >= config_.arm_speed_mps)) {
    armed_ = false;
    have_hover_start_ = false;
    d.reason = "in transit";
  } else if (!ray_hits_disc) {
    have_hover_start_ = false;
    if (armed_) {
      if (!have_miss_start_) {
        have_miss_start_ = true;
        miss_start_s_ = t_s;
      }
      if (t_s - miss_start_s_ >= config_.miss_dwell_s) armed_ = false;
    }
    d.reason = "gimbal ray misses the disc";
  } else {
    have_miss_start_ = false;
    if (!have_hover_start_) {
      have_hover_start_ = true;
      hover_start_s_ = t_s;
    }
    if (t_s - hover_start_s_ >= config_.dwell_s) {
      armed_ = true;
      d.reason = "hovering at the disc";
    } else {
      d.reason = armed_ ? "hovering at the disc" : "hover dwell";
    }
  }
  if (ray_hits_disc) have_miss_start_ = false;

  d.armed = armed_;
  if (override_ == ArmingOverride::kForceArmed) {
    d.armed = true;
    d.reason = "manual override: armed";
  } else if (override_ == ArmingOverride::kForceDisarmed) {
    d.armed = false;
    d.reason = "manual override: disarmed";
  }
  d.changed = d.armed != last_output_;
  last_output_ = d.armed;
  return d;
}

}  // namespace camera_trigger
