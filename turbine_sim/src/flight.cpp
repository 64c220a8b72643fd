#include "turbine_sim/flight.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace turbine_sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}
}  // namespace

uint64_t mixSeed(uint64_t seed, uint64_t stream) {
  uint64_t z =
      seed * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

Eigen::Vector4d toPose4(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d x = T.linear().col(0);
  return Eigen::Vector4d(T.translation().x(), T.translation().y(), T.translation().z(),
                         std::atan2(x.y(), x.x()));
}

Eigen::Isometry3d fromPose4(const Eigen::Vector4d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(p[3], Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p.head<3>();
  return T;
}

Flight::Flight(const Scenario& s, const World& world) : f_(s.flight) {
  const double b = f_.bearing_deg * kDeg;
  takeoff_xy_ = Eigen::Vector2d(f_.distance_m * std::cos(b), f_.distance_m * std::sin(b));
  const double zg = world.groundHeight(takeoff_xy_.x(), takeoff_xy_.y());
  z0_ = zg + f_.start_height_agl_m;
  z1_ = s.turbine.hub_height + f_.final_height_above_hub_m;
  climb_start_ = f_.hold_s;
  accel_ = f_.climb_accel_mps2;
  const double dh = z1_ - z0_;
  v_peak_ = f_.climb_rate_mps;
  t_acc_ = v_peak_ / accel_;
  double t_climb;
  if (dh < v_peak_ * t_acc_) {  // triangular profile: never reaches the climb rate
    v_peak_ = std::sqrt(dh * accel_);
    t_acc_ = v_peak_ / accel_;
    t_climb = 2 * t_acc_;
  } else {
    t_climb = dh / v_peak_ + t_acc_;
  }
  climb_end_ = climb_start_ + t_climb;
  hover_s_ = f_.hover_s;
  std::mt19937_64 rng(mixSeed(s.seed, 0xF11687));
  std::uniform_real_distribution<double> uni(0, 2 * M_PI);
  for (double& p : phase_) p = uni(rng);

  // world origin = ground point below base_link at take-off; world is the turbine frame turned by
  // yaw_world_deg about z.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(s.turbine.yaw_world_deg * kDeg, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  T_world_turbine_ = Eigen::Isometry3d::Identity();
  T_world_turbine_.linear() = R;
  T_world_turbine_.translation() = -R * Eigen::Vector3d(takeoff_xy_.x(), takeoff_xy_.y(), zg);
}

double Flight::nominalHeight(double t) const {
  if (t <= climb_start_) return z0_;
  if (t >= climb_end_) return z1_;
  const double tau = t - climb_start_, total = climb_end_ - climb_start_;
  if (tau < t_acc_) return z0_ + 0.5 * accel_ * tau * tau;
  const double rem = total - tau;
  if (rem < t_acc_) return z1_ - 0.5 * accel_ * rem * rem;
  return z0_ + 0.5 * accel_ * t_acc_ * t_acc_ + v_peak_ * (tau - t_acc_);  // cruise
}

double Flight::swayGain(double t) const {
  return smoothstep((t - climb_start_) / 3.0);
}

Eigen::Isometry3d Flight::T_turbine_base(double t) const {
  const double g = swayGain(t);
  const double w = 2 * M_PI;
  const double sx = f_.sway_m * (0.6 * std::sin(w * 0.071 * t + phase_[0]) +
                                 0.4 * std::sin(w * 0.193 * t + phase_[1]));
  const double sy = f_.sway_m * (0.6 * std::sin(w * 0.083 * t + phase_[2]) +
                                 0.4 * std::sin(w * 0.217 * t + phase_[3]));
  const double sz = f_.vertical_sway_m * std::sin(w * 0.109 * t + phase_[4]);
  const Eigen::Vector3d p(takeoff_xy_.x() + g * sx, takeoff_xy_.y() + g * sy,
                          nominalHeight(t) + g * sz);
  const double yaw_face = std::atan2(-p.y(), -p.x());
  const double wob =
      f_.yaw_wobble_deg * kDeg *
      (0.7 * std::sin(w * 0.131 * t + phase_[5]) + 0.3 * std::sin(w * 0.311 * t + phase_[6]));
  const double roll = g * f_.tilt_wobble_deg * kDeg * std::sin(w * 0.27 * t + phase_[7]);
  const double pitch = g * f_.tilt_wobble_deg * kDeg * std::sin(w * 0.23 * t + phase_[8]);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Turning during the climb (scenario option), then holding the heading reached.
  const double turn = f_.climb_yaw_rate_deg_s * kDeg *
                      std::min(std::max(t - climb_start_, 0.0), climb_end_ - climb_start_);
  T.linear() = (Eigen::AngleAxisd(yaw_face + g * wob + turn, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = p;
  return T;
}

Eigen::Isometry3d OdometryError::apply(const Eigen::Isometry3d& T) const {
  Eigen::Isometry3d out = T;
  out.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * T.linear();
  out.translation() = T.translation() + dp;
  return out;
}

Odometry::Odometry(const OdometryParams& p, uint64_t seed, double duration_s)
    : rate_hz_(p.rate_hz) {
  const size_t n = static_cast<size_t>(std::ceil(std::max(0.0, duration_s) * rate_hz_)) + 1;
  samples_.resize(n);
  drift_.assign(n, Eigen::Vector4d::Zero());
  if (!p.enabled) return;
  std::mt19937_64 rng(mixSeed(seed, 0x0D0));
  std::normal_distribution<double> N(0.0, 1.0);
  const double dt = 1.0 / rate_hz_;
  const double sq = std::sqrt(dt);
  Eigen::Vector4d d = Eigen::Vector4d::Zero();
  for (size_t k = 0; k < n; ++k) {
    if (k > 0) {
      d[0] += p.position_random_walk_m_per_sqrt_s * sq * N(rng);
      d[1] += p.position_random_walk_m_per_sqrt_s * sq * N(rng);
      d[2] += p.vertical_random_walk_m_per_sqrt_s * sq * N(rng);
      d[3] += p.yaw_random_walk_deg_per_sqrt_s * kDeg * sq * N(rng);
    }
    drift_[k] = d;
    OdometryError& e = samples_[k];
    e.dp = d.head<3>() + p.position_noise_m * Eigen::Vector3d(N(rng), N(rng), N(rng));
    e.dyaw = d[3] + p.yaw_bias_deg * kDeg + p.yaw_noise_deg * kDeg * N(rng);
  }
}

OdometryError Odometry::errorAt(double t) const {
  const double x = std::clamp(t * rate_hz_, 0.0, static_cast<double>(samples_.size() - 1));
  const size_t k = static_cast<size_t>(std::floor(x));
  if (k + 1 >= samples_.size()) return samples_.back();
  const double a = x - k;
  OdometryError e;
  e.dp = (1 - a) * samples_[k].dp + a * samples_[k + 1].dp;
  e.dyaw = (1 - a) * samples_[k].dyaw + a * samples_[k + 1].dyaw;
  return e;
}

}  // namespace turbine_sim
