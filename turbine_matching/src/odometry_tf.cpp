#include "turbine_matching/odometry_tf.h"

#include <cmath>
#include <sstream>

namespace turbine_matching {

std::string validate(const OdometryTfConfig& c) {
  std::ostringstream e;
  if (!(c.time_jump_back_s > 0))
    e << "time_jump_back_s must be > 0 (got " << c.time_jump_back_s << "); ";
  if (!c.world_frame.empty() && c.world_frame == c.base_frame)
    e << "world_frame and base_frame must differ (both '" << c.world_frame << "'); ";
  return e.str();
}

OdometryTf OdometryToTf::process(const OdometrySample& s) {
  OdometryTf out;
  out.parent = cfg_.world_frame.empty() ? s.frame_id : cfg_.world_frame;
  out.child = cfg_.base_frame.empty() ? s.child_frame_id : cfg_.base_frame;
  out.stamp_s = s.stamp_s;
  if (!(s.stamp_s > 0) || !std::isfinite(s.stamp_s)) {
    out.reason = "zero or invalid stamp";
    return out;
  }
  if (out.parent.empty() || out.child.empty()) {
    out.reason = "empty frame name (header.frame_id / child_frame_id and no override)";
    return out;
  }
  if (out.parent == out.child) {
    out.reason = "parent and child frame are both '" + out.parent + "'";
    return out;
  }
  const Eigen::Vector4d q = s.orientation.coeffs();
  if (!s.position.allFinite() || !q.allFinite()) {
    out.reason = "non-finite pose";
    return out;
  }
  if (std::abs(q.norm() - 1.0) > 0.01) {
    std::ostringstream r;
    r << "quaternion not normalised (|q| = " << q.norm() << ")";
    out.reason = r.str();
    return out;
  }
  if (last_stamp_s_ > 0 && s.stamp_s < last_stamp_s_ - cfg_.time_jump_back_s) {
    out.time_jumped_back = true;  // restart the stream from this sample
  } else if (last_stamp_s_ > 0 && s.stamp_s <= last_stamp_s_) {
    out.reason = s.stamp_s == last_stamp_s_ ? "repeated stamp" : "stamp older than the last one";
    return out;
  }
  last_stamp_s_ = s.stamp_s;
  out.T_parent_child.linear() = s.orientation.normalized().toRotationMatrix();
  out.T_parent_child.translation() = s.position;
  out.publish = true;
  return out;
}

}  // namespace turbine_matching
