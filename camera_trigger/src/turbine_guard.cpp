#include "camera_trigger/turbine_guard.h"

#include <cmath>
#include <cstdio>

namespace camera_trigger {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.2f", v);
  return b;
}

const char* stateName(std::uint8_t s) {
  static const char* names[] = {"SEARCHING", "CANDIDATE", "TRACKING", "STALE", "LOST"};
  return s < 5 ? names[s] : "UNKNOWN";
}

}  // namespace

std::string validate(const TurbineGuardConfig& c) {
  if (!(c.max_turbine_age_s > 0.0) || !std::isfinite(c.max_turbine_age_s)) {
    return "max_turbine_age_s must be > 0";
  }
  if (c.turbine_publisher.empty()) return "turbine_publisher must not be empty";
  return "";
}

TransformVerdict TurbineGuard::onTransform(const std::string& callerid, double stamp_s,
                                           const Eigen::Isometry3d& T_world_turbine, bool is_static,
                                           double now_s) {
  if (callerid != config_.turbine_publisher) {
    ++refused_;
    auto it = foreign_.find(callerid);
    const bool is_new = it == foreign_.end();
    Foreign& f = foreign_[callerid];
    f.last_s = now_s;
    f.is_static = f.is_static || is_static;
    return is_new ? TransformVerdict::kRefusedNewPublisher : TransformVerdict::kRefused;
  }
  if (is_static) stamp_s = now_s;  // a static transform is valid at any time
  // Newest wins; a jump back by more than 1 s is a time jump (bag loop): restart from it.
  if (!T_ || stamp_s >= T_stamp_s_ || stamp_s < T_stamp_s_ - 1.0) {
    T_ = T_world_turbine;
    T_stamp_s_ = stamp_s;
  }
  return TransformVerdict::kTaken;
}

std::vector<std::string> TurbineGuard::activeForeign(double now_s) const {
  std::vector<std::string> out;
  for (const auto& [name, f] : foreign_) {
    // (a receipt time more than 1 s in the future is from before a backward time jump)
    const double since = now_s - f.last_s;
    if (f.is_static || (since >= -1.0 && since < config_.max_turbine_age_s)) out.push_back(name);
  }
  return out;
}

GuardDecision TurbineGuard::evaluate(double now_s) const {
  GuardDecision d;
  const double max_age = config_.max_turbine_age_s;
  const std::vector<std::string> foreign = activeForeign(now_s);
  if (!foreign.empty()) {
    std::string list;
    for (const std::string& f : foreign) list += (list.empty() ? "" : ", ") + f;
    d.reason = "refusing world -> turbine: a second publisher " + list + " (only " +
               config_.turbine_publisher + " is trusted)";
    return d;
  }
  if (!match_) {
    d.reason = "no TurbineMatch received yet";
    return d;
  }
  const std::string name =
      match_->state_name.empty() ? stateName(match_->state) : match_->state_name;
  if (!match_->accepted) {
    d.reason = "turbine match not accepted (state " + name +
               (match_->status.empty() ? "" : ": " + match_->status) + ")";
    return d;
  }
  if (!(match_->evidence_stamp_s > 0.0)) {
    d.reason = "TurbineMatch (state " + name + ") carries no evidence_stamp";
    return d;
  }
  const double age = now_s - match_->evidence_stamp_s;
  d.evidence_age_s = age;
  if (age > max_age) {
    d.reason = "turbine evidence " + fmt(age) + " s old > max_turbine_age_s " + fmt(max_age) +
               " s (state " + name + ")";
    return d;
  }
  if (age < -max_age) {
    d.reason = "turbine evidence stamp " + fmt(-age) + " s in the future (clock mismatch?)";
    return d;
  }
  if (!T_) {
    d.reason = "no world -> turbine transform from " + config_.turbine_publisher + " yet";
    return d;
  }
  const double tf_age = now_s - T_stamp_s_;
  if (tf_age > max_age || tf_age < -max_age) {
    d.reason = "turbine TF " + fmt(tf_age) + " s old (max_turbine_age_s " + fmt(max_age) + " s)";
    return d;
  }
  d.ok = true;
  d.reason = "turbine TF accepted (state " + name + ", evidence " + fmt(age) + " s old)";
  d.T_world_turbine = *T_;
  d.stamp_s = T_stamp_s_;
  return d;
}

}  // namespace camera_trigger
