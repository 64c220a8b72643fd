#include "turbine_matching/rotor_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <map>
#include <sstream>

namespace turbine_matching {
namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kBladePitch = kTwoPi / 3.0;
// Enlargement of the stored slab so that a pose refinement can re-derive the sightings.
constexpr double kStoreMarginM = 1.0;

double wrapPi(double a) {  // (-pi, pi]
  a = std::fmod(a + M_PI, kTwoPi);
  if (a <= 0) a += kTwoPi;
  return a - M_PI;
}
double wrap2Pi(double a) {  // [0, 2 pi)
  a = std::fmod(a, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a >= kTwoPi ? 0.0 : a;
}

struct RotorAxes {
  Eigen::Vector3d hub, axis, up, left;  ///< in the turbine frame
};
RotorAxes axesOf(const TurbineDimensions& d) {
  const double tilt = d.rotor_tilt_deg * M_PI / 180.0;
  RotorAxes a;
  a.hub = Eigen::Vector3d(d.rotor_overhang, 0, d.hub_height);
  a.axis = Eigen::Vector3d(std::cos(tilt), 0, std::sin(tilt));
  a.up = Eigen::Vector3d(-std::sin(tilt), 0, std::cos(tilt));  // turbine +z projected on the disc
  a.left = a.axis.cross(a.up);  // = -y: +90 deg about +x from "up" (right-hand rule)
  return a;
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(m), v.end());
  return v[m];
}
}  // namespace

double wrapBladeAzimuth(double a) {
  a = std::fmod(a, kBladePitch);
  if (a < 0) a += kBladePitch;
  return a >= kBladePitch ? 0.0 : a;
}

double bladeAzimuthDiff(double a, double b) {
  const double d = wrapBladeAzimuth(a - b);
  return std::min(d, kBladePitch - d);
}

double RotorEstimate::azimuthAt(double t_s) const {
  return wrapBladeAzimuth(blade_azimuth_rad + angular_velocity_rad_s * (t_s - stamp_s));
}

BladePass nextBladePass(double stamp_s, double az, double w, double az_std, double w_std,
                        double aim, double t_s, double min_rpm) {
  BladePass b;
  const double aw = std::fabs(w);
  if (!(aw * 60.0 / kTwoPi >= min_rpm) || !std::isfinite(aw)) return b;
  const double now = wrapBladeAzimuth(az + w * (t_s - stamp_s));
  // angle still to turn (in the direction of rotation) until a blade reaches the aim azimuth
  const double to_go = w > 0 ? wrapBladeAzimuth(aim - now) : wrapBladeAzimuth(now - aim);
  b.ok = true;
  b.time_s = t_s + to_go / aw;
  b.period_s = kBladePitch / aw;
  const double dt = b.time_s - stamp_s;
  b.std_s = std::hypot(az_std, w_std * dt) / aw;
  return b;
}

RotorCoordinates rotorCoordinates(const TurbineDimensions& dims, const Eigen::Vector3d& p) {
  const RotorAxes ax = axesOf(dims);
  const Eigen::Vector3d q = p - ax.hub;
  RotorCoordinates c;
  c.axial_m = q.dot(ax.axis);
  const double u = q.dot(ax.up), l = q.dot(ax.left);
  c.radius_m = std::hypot(u, l);
  c.azimuth_rad = std::atan2(l, u);
  return c;
}

std::string validate(const RotorEstimatorConfig& c) {
  std::ostringstream e;
  auto positive = [&](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) e << name << " must be > 0 (got " << v << "); ";
  };
  auto nonneg = [&](const char* name, double v) {
    if (!(v >= 0) || !std::isfinite(v)) e << name << " must be >= 0 (got " << v << "); ";
  };
  nonneg("axial_margin_m", c.axial_margin_m);
  nonneg("min_radius_m", c.min_radius_m);
  nonneg("radial_margin_m", c.radial_margin_m);
  positive("group_time_s", c.group_time_s);
  positive("group_radial_m", c.group_radial_m);
  positive("window_s", c.window_s);
  positive("gate_m", c.gate_m);
  positive("gate_sigmas", c.gate_sigmas);
  positive("pose_rebuild_m", c.pose_rebuild_m);
  positive("pose_rebuild_deg", c.pose_rebuild_deg);
  positive("max_angular_velocity_std_rad_s", c.max_angular_velocity_std_rad_s);
  positive("max_azimuth_std_rad", c.max_azimuth_std_rad);
  if (!(c.max_rpm > 0 && c.max_rpm <= 100))
    e << "max_rpm must be in (0, 100] (got " << c.max_rpm << "); ";
  if (!(c.periodogram_oversampling >= 2 && c.periodogram_oversampling <= 50))
    e << "periodogram_oversampling must be in [2, 50] (got " << c.periodogram_oversampling << "); ";
  if (c.group_time_s > 0.05) e << "group_time_s must be <= 0.05 s (got " << c.group_time_s << "); ";
  if (c.min_group_points < 1)
    e << "min_group_points must be >= 1 (got " << c.min_group_points << "); ";
  if (!(c.min_span_s > 0 && c.min_span_s < c.window_s))
    e << "min_span_s must be in (0, window_s) (got " << c.min_span_s << "); ";
  if (!(c.accel_min_span_s > 0))
    e << "accel_min_span_s must be > 0 (got " << c.accel_min_span_s << "); ";
  if (c.min_observations < 3)
    e << "min_observations must be >= 3 (got " << c.min_observations << "); ";
  if (!(c.min_inlier_fraction >= 0 && c.min_inlier_fraction <= 1))
    e << "min_inlier_fraction must be in [0, 1] (got " << c.min_inlier_fraction << "); ";
  if (!(c.max_peak_ratio > 0 && c.max_peak_ratio <= 1))
    e << "max_peak_ratio must be in (0, 1] (got " << c.max_peak_ratio << "); ";
  if (c.max_window_points < 1000)
    e << "max_window_points must be >= 1000 (got " << c.max_window_points << "); ";
  return e.str();
}

RotorEstimator::RotorEstimator(const RotorEstimatorConfig& cfg, const TurbineDimensions& dims)
    : cfg_(cfg), dims_(dims) {}

void RotorEstimator::reset() {
  scans_.clear();
  sightings_.clear();
  newest_t_ = -1e300;
}

std::size_t RotorEstimator::storedPoints() const {
  std::size_t n = 0;
  for (const auto& s : scans_) n += s.points.size();
  return n;
}

std::size_t RotorEstimator::memoryBytes() const {
  std::size_t b = 0;
  for (const auto& s : scans_) b += sizeof(Scan) + s.points.capacity() * sizeof(Point);
  for (const auto& s : sightings_) b += sizeof(s) + s.capacity() * sizeof(Sighting);
  return b;
}

void RotorEstimator::setTurbinePose(const Eigen::Isometry3d& T) {
  if (have_pose_) {
    const double dt = (T.translation() - T_world_turbine_.translation()).norm();
    const double dr = Eigen::AngleAxisd(T.linear() * T_world_turbine_.linear().transpose()).angle();
    if (dt <= cfg_.pose_rebuild_m && dr <= cfg_.pose_rebuild_deg * M_PI / 180) return;
  }
  const bool had = have_pose_;
  have_pose_ = true;
  T_world_turbine_ = T;
  T_rotor_world_ = T.inverse();  // world -> turbine; the rotor axes are applied per point
  if (had) rebuild();
}

void RotorEstimator::rebuild() {
  sightings_.clear();
  for (std::size_t i = 0; i < scans_.size(); ++i) {
    sightings_.emplace_back();
    sightingsOf(scans_[i], int(i), &sightings_.back());
  }
}

void RotorEstimator::sightingsOf(const Scan& s, int scan_index, std::vector<Sighting>* out) const {
  const RotorAxes ax = axesOf(dims_);
  const double half_w = dims_.rotor_width / 2 + cfg_.axial_margin_m;
  const double r_max = dims_.rotor_radius + cfg_.radial_margin_m;
  struct Acc {
    std::complex<double> z{0, 0};
    double t = 0, r = 0;
    int n = 0;
  };
  std::map<std::pair<long, long>, Acc> groups;
  for (const Point& p : s.points) {
    const Eigen::Vector3d q = T_rotor_world_ * p.p_world.cast<double>() - ax.hub;
    const double axial = q.dot(ax.axis);
    if (std::fabs(axial) > half_w) continue;
    const double u = q.dot(ax.up), l = q.dot(ax.left);
    const double r = std::hypot(u, l);
    if (r < cfg_.min_radius_m || r > r_max) continue;
    const double phi = std::atan2(l, u);
    const long kt = long(std::floor((p.t - s.t_min) / cfg_.group_time_s));
    const long kr = long(std::floor((r - cfg_.min_radius_m) / cfg_.group_radial_m));
    Acc& a = groups[{kt, kr}];
    a.z += std::polar(1.0, 3.0 * phi);
    a.t += p.t;
    a.r += r;
    ++a.n;
  }
  for (const auto& kv : groups) {
    const Acc& a = kv.second;
    if (a.n < cfg_.min_group_points) continue;
    Sighting g;
    g.t = a.t / a.n;
    g.r = a.r / a.n;
    g.weight = std::abs(a.z);
    if (!(g.weight > 1e-9)) continue;
    g.psi = std::arg(a.z);
    g.scan = scan_index;
    out->push_back(g);
  }
}

std::size_t RotorEstimator::addScan(const pcl::PointCloud<pcl::PointXYZ>& pts,
                                    const std::vector<double>& times) {
  if (!have_pose_ || pts.size() != times.size() || pts.empty()) return 0;
  const RotorAxes ax = axesOf(dims_);
  const double half_w = dims_.rotor_width / 2 + cfg_.axial_margin_m + kStoreMarginM;
  const double r_min = std::max(0.0, cfg_.min_radius_m - kStoreMarginM);
  const double r_max = dims_.rotor_radius + cfg_.radial_margin_m + kStoreMarginM;
  Scan s;
  s.t_min = 1e300;
  s.t_max = -1e300;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const pcl::PointXYZ& p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        !std::isfinite(times[i]))
      continue;
    const Eigen::Vector3d q = T_rotor_world_ * Eigen::Vector3d(p.x, p.y, p.z) - ax.hub;
    if (std::fabs(q.dot(ax.axis)) > half_w) continue;
    const double r = std::hypot(q.dot(ax.up), q.dot(ax.left));
    if (r < r_min || r > r_max) continue;
    s.points.push_back({Eigen::Vector3f(p.x, p.y, p.z), times[i]});
    s.t_min = std::min(s.t_min, times[i]);
    s.t_max = std::max(s.t_max, times[i]);
  }
  if (s.points.empty()) return 0;
  if (s.t_max < newest_t_ - cfg_.window_s) reset();  // time jumped back (bag loop)
  newest_t_ = std::max(newest_t_, s.t_max);
  sightings_.emplace_back();
  sightingsOf(s, 0, &sightings_.back());
  scans_.push_back(std::move(s));
  trim();
  return scans_.back().points.size();
}

void RotorEstimator::trim() {
  std::size_t total = storedPoints();
  while (!scans_.empty() &&
         (scans_.front().t_max < newest_t_ - cfg_.window_s || total > cfg_.max_window_points)) {
    total -= scans_.front().points.size();
    scans_.pop_front();
    sightings_.pop_front();
  }
}

RotorEstimate RotorEstimator::estimate() {
  RotorEstimate est;
  double t_first = 0, t_ref = 0;
  const std::vector<Sighting> g = windowSightings(&t_first, &t_ref);
  est.sightings = std::uint32_t(g.size());
  est.scans = std::uint32_t(scans_.size());
  if (g.size() < 3) {
    est.why = "too few blade sightings (" + std::to_string(g.size()) + ")";
    return est;
  }
  const double span = t_ref - t_first;
  est.span_s = span;
  est.stamp_s = t_ref;
  if (span < 0.3) {
    est.why = "window spans only " + std::to_string(span) + " s";
    return est;
  }
  Eigen::Vector3d x = periodogramStart(g, t_ref, span, &est.peak_ratio);
  const bool fit_accel = span >= cfg_.accel_min_span_s;
  double gate_m = cfg_.gate_m;
  if (!refineFit(g, t_ref, fit_accel, &x, &gate_m)) {
    est.why = "singular fit";
    return est;
  }
  fillEstimate(g, t_ref, fit_accel, x, gate_m, &est);
  est.why = invalidBecause(est);
  est.valid = est.why.empty();
  return est;
}

std::vector<RotorEstimator::Sighting> RotorEstimator::windowSightings(double* t_first,
                                                                      double* t_newest) const {
  std::vector<Sighting> g;
  double t_ref = -1e300, t_min = 1e300;
  for (std::size_t i = 0; i < sightings_.size(); ++i)
    for (Sighting s : sightings_[i]) {
      s.scan = int(i);
      g.push_back(s);
      t_ref = std::max(t_ref, s.t);
      t_min = std::min(t_min, s.t);
    }
  *t_first = t_min;
  *t_newest = t_ref;
  return g;
}

namespace {
/// Best other local maximum of the periodogram magnitudes `mag` (farther than `excl` bins from
/// the main peak `kb`) over the main peak; 1 when the main peak is zero.
double secondPeakRatio(const std::vector<double>& mag, int kb, int excl) {
  const int K = int(mag.size());
  double second = 0;
  for (int k = 0; k < K; ++k) {
    if (std::abs(k - kb) <= excl) continue;
    const double l = k > 0 ? mag[std::size_t(k - 1)] : 0,
                 r = k + 1 < K ? mag[std::size_t(k + 1)] : 0;
    if (mag[std::size_t(k)] >= l && mag[std::size_t(k)] >= r)
      second = std::max(second, mag[std::size_t(k)]);
  }
  return mag[std::size_t(kb)] > 0 ? second / mag[std::size_t(kb)] : 1.0;
}

/// Sub-bin offset of the peak `kb` in [-0.5, 0.5] by parabolic interpolation (0 at the edges).
double parabolicPeakOffset(const std::vector<double>& mag, int kb) {
  const int K = int(mag.size());
  double off = 0;
  if (kb > 0 && kb + 1 < K) {
    const double a = mag[std::size_t(kb - 1)], b = mag[std::size_t(kb)],
                 c = mag[std::size_t(kb + 1)];
    const double den = a - 2 * b + c;
    if (den < 0) off = std::clamp(0.5 * (a - c) / den, -0.5, 0.5);
  }
  return off;
}
}  // namespace

Eigen::Vector3d RotorEstimator::periodogramStart(const std::vector<Sighting>& g, double t_ref,
                                                 double span, double* peak_ratio) const {
  const double R = dims_.rotor_radius;
  // The phase periodogram over Omega = 3 omega in [-Omega_max, Omega_max].
  const double omega_max = 3.0 * cfg_.max_rpm * kTwoPi / 60.0;
  const double step = kTwoPi / (span * cfg_.periodogram_oversampling);
  const int half = int(std::ceil(omega_max / step));
  const int K = 2 * half + 1;
  std::vector<std::complex<double>> P(std::size_t(K), {0, 0});
  for (const Sighting& s : g) {
    const double tau = s.t - t_ref;
    std::complex<double> e = std::polar(s.weight * s.r / R, s.psi + half * step * tau);
    const std::complex<double> m = std::polar(1.0, -step * tau);
    for (int k = 0; k < K; ++k) {
      P[std::size_t(k)] += e;
      e *= m;
    }
  }
  std::vector<double> mag(static_cast<std::size_t>(K));
  for (int k = 0; k < K; ++k) mag[std::size_t(k)] = std::abs(P[std::size_t(k)]);
  const int kb = int(std::max_element(mag.begin(), mag.end()) - mag.begin());
  *peak_ratio = secondPeakRatio(mag, kb, int(std::ceil(cfg_.periodogram_oversampling)));
  Eigen::Vector3d x(0, (kb - half + parabolicPeakOffset(mag, kb)) * step, 0);
  std::complex<double> z{0, 0};
  for (const Sighting& s : g) z += std::polar(s.weight * s.r / R, s.psi - x[1] * (s.t - t_ref));
  x[0] = std::arg(z);  // phase of psi at t_ref
  return x;
}

namespace {
/// psi - model(tau), wrapped into (-pi, pi].
double wrappedResidual(double psi, double tau, const Eigen::Vector3d& x) {
  return wrapPi(psi - (x[0] + x[1] * tau + 0.5 * x[2] * tau * tau));
}
}  // namespace

bool RotorEstimator::refineFit(const std::vector<Sighting>& g, double t_ref, bool fit_accel,
                               Eigen::Vector3d* x, double* gate_m) const {
  std::vector<double> e(g.size()), d(g.size());
  std::vector<char> in(g.size(), 0);
  double gate = cfg_.gate_m;
  const int kIterations = 10;
  for (int it = 0; it < kIterations; ++it) {
    for (std::size_t i = 0; i < g.size(); ++i) {
      e[i] = wrappedResidual(g[i].psi, g[i].t - t_ref, *x);
      d[i] = g[i].r * e[i] / 3.0;  // tangential distance [m]
    }
    if (it < 2) {
      for (std::size_t i = 0; i < g.size(); ++i) in[i] = std::fabs(e[i]) <= M_PI / 2;
    } else {
      std::vector<double> ad;
      for (std::size_t i = 0; i < g.size(); ++i)
        if (in[i]) ad.push_back(std::fabs(d[i]));
      const double sigma = 1.4826 * medianOf(ad);
      gate = std::min(cfg_.gate_m, std::max(cfg_.gate_sigmas * sigma, 0.05));
      for (std::size_t i = 0; i < g.size(); ++i) in[i] = std::fabs(d[i]) <= gate;
    }
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (!in[i]) continue;
      const double tau = g[i].t - t_ref;
      const double w = g[i].weight * g[i].r * g[i].r;
      const Eigen::Vector3d J(1.0, tau, 0.5 * tau * tau);
      A += w * J * J.transpose();
      b += w * e[i] * J;
    }
    Eigen::Vector3d dx = Eigen::Vector3d::Zero();
    if (fit_accel) {
      dx = A.ldlt().solve(b);
    } else {
      const Eigen::Vector2d d2 = A.topLeftCorner<2, 2>().ldlt().solve(b.head<2>());
      dx.head<2>() = d2;
    }
    if (!dx.allFinite()) return false;
    (*x)[0] += dx[0];
    (*x)[1] += dx[1];
    (*x)[2] += dx[2];
  }
  *gate_m = gate;
  return true;
}

namespace {
/// The sandwich covariance A^-1 meat A^-1 with the small-sample factor clusters / (clusters - np)
/// from the per-scan scores `u` (sightings of one scan share its errors); 1e6 everywhere when
/// there are no more scans than parameters. Without the acceleration its row and column are cut.
Eigen::Matrix3d clusteredCovariance(Eigen::Matrix3d A, const std::vector<Eigen::Vector3d>& u,
                                    bool fit_accel) {
  const int np = fit_accel ? 3 : 2;
  Eigen::Matrix3d meat = Eigen::Matrix3d::Zero();
  int clusters = 0;
  for (const auto& v : u)
    if (!v.isZero()) {
      meat += v * v.transpose();
      ++clusters;
    }
  if (!fit_accel) {
    A(2, 2) = 1;
    A(0, 2) = A(2, 0) = A(1, 2) = A(2, 1) = 0;
    meat.row(2).setZero();
    meat.col(2).setZero();
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Constant(1e6);
  if (clusters > np) {
    const Eigen::Matrix3d Ai = A.inverse();
    cov = Ai * meat * Ai * (double(clusters) / double(clusters - np));
  }
  return cov;
}
}  // namespace

void RotorEstimator::fillEstimate(const std::vector<Sighting>& g, double t_ref, bool fit_accel,
                                  const Eigen::Vector3d& x, double gate_m,
                                  RotorEstimate* est) const {
  double w_all = 0, w_in = 0, ss = 0;
  std::uint32_t n_in = 0;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  std::vector<Eigen::Vector3d> u(scans_.size(), Eigen::Vector3d::Zero());
  for (const Sighting& s : g) {
    const double tau = s.t - t_ref;
    const double e = wrappedResidual(s.psi, tau, x);
    const double d = s.r * e / 3.0;
    w_all += s.weight;
    if (std::fabs(d) > gate_m) continue;
    const double w = s.weight * s.r * s.r;
    const Eigen::Vector3d J(1.0, tau, 0.5 * tau * tau);
    A += w * J * J.transpose();
    u[std::size_t(s.scan)] += w * e * J;
    w_in += s.weight;
    ss += s.weight * d * d;
    ++n_in;
  }
  const Eigen::Matrix3d cov = clusteredCovariance(A, u, fit_accel);
  est->have = true;
  est->angular_velocity_rad_s = x[1] / 3.0;
  est->angular_acceleration_rad_s2 = x[2] / 3.0;
  est->rpm = std::fabs(est->angular_velocity_rad_s) * 60.0 / kTwoPi;
  est->blade_azimuth_rad = wrapBladeAzimuth(wrap2Pi(x[0]) / 3.0);
  est->angular_velocity_std_rad_s = std::sqrt(std::max(0.0, cov(1, 1))) / 3.0;
  est->blade_azimuth_std_rad = std::sqrt(std::max(0.0, cov(0, 0))) / 3.0;
  est->blade_observations = n_in;
  est->inlier_fraction = w_all > 0 ? w_in / w_all : 0;
  est->residual_rms_m = w_in > 0 ? std::sqrt(ss / w_in) : 0;
}

std::string RotorEstimator::invalidBecause(const RotorEstimate& est) const {
  std::ostringstream why;
  if (est.span_s < cfg_.min_span_s)
    why << "window spans " << est.span_s << " s < min_span_s " << cfg_.min_span_s << "; ";
  if (int(est.blade_observations) < cfg_.min_observations)
    why << est.blade_observations << " inlier sightings < min_observations "
        << cfg_.min_observations << "; ";
  if (est.inlier_fraction < cfg_.min_inlier_fraction)
    why << "inlier fraction " << est.inlier_fraction << " < " << cfg_.min_inlier_fraction << "; ";
  if (!(est.angular_velocity_std_rad_s <= cfg_.max_angular_velocity_std_rad_s))
    why << "angular velocity std " << est.angular_velocity_std_rad_s << " rad/s > "
        << cfg_.max_angular_velocity_std_rad_s << "; ";
  if (!(est.blade_azimuth_std_rad <= cfg_.max_azimuth_std_rad))
    why << "azimuth std " << est.blade_azimuth_std_rad << " rad > " << cfg_.max_azimuth_std_rad
        << "; ";
  if (est.peak_ratio > cfg_.max_peak_ratio)
    why << "ambiguous speed: second periodogram peak " << est.peak_ratio << " of the main > "
        << cfg_.max_peak_ratio << "; ";
  return why.str();
}

}  // namespace turbine_matching
