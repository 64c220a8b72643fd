// The rotor estimator on synthetic blades: a small spinning-LiDAR ray caster (columns fired at
// their own times, beams at fixed elevations) against three flat blades turning in the tilted
// rotor plane, with range noise, outliers and the tower hiding the lower disc. Known rpm,
// direction and phase; fixed seeds (printed on failure).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "turbine_matching/rotor_estimator.h"
#include "turbine_matching/voxel_map.h"

using namespace turbine_matching;

namespace {
constexpr double kDeg = M_PI / 180.0;

struct Lidar {
  int columns = 1024;
  std::vector<double> elevations_rad;
  double period_s = 0.1;
  static Lidar os1_64() {
    Lidar l;
    for (int b = 0; b < 64; ++b) l.elevations_rad.push_back((-16.6 + 33.2 * b / 63.0) * kDeg);
    return l;
  }
  static Lidar vlp16() {
    Lidar l;
    l.columns = 1800;
    for (int b = 0; b < 16; ++b) l.elevations_rad.push_back((-15.0 + 2.0 * b) * kDeg);
    return l;
  }
};

/// The truth: blade azimuth (message convention) of blade 0 at time t.
struct Rotor {
  double azimuth0_rad = 0;
  std::function<double(double)> omega = [](double) { return 0.0; };  ///< rad/s at t
  std::function<double(double)> angle;  ///< integral of omega from 0, set by the scenario
  double azimuth(double t) const { return azimuth0_rad + angle(t); }
};

struct Scene {
  TurbineDimensions dims;
  Eigen::Isometry3d T_world_turbine = Eigen::Isometry3d::Identity();
  Eigen::Vector3d sensor_turbine{60, 0, 45};  ///< sensor position in the turbine frame
  Lidar lidar = Lidar::os1_64();
  Rotor rotor;
  double range_noise_m = 0.03;
  double outlier_fraction = 0.0;  ///< of the blade points, uniform in the disc
  bool tower_occludes = true;     ///< a sector of the lower disc hidden by the tower
  double chord_root_m = 3.0, chord_tip_m = 1.0;
};

/// One scan starting at t0: world points and absolute times.
void scan(const Scene& sc, double t0, std::mt19937* rng, pcl::PointCloud<pcl::PointXYZ>* pts,
          std::vector<double>* times) {
  pts->clear();
  times->clear();
  const double tilt = sc.dims.rotor_tilt_deg * kDeg;
  const Eigen::Vector3d hub(sc.dims.rotor_overhang, 0, sc.dims.hub_height);
  const Eigen::Vector3d axis(std::cos(tilt), 0, std::sin(tilt));
  const Eigen::Vector3d up(-std::sin(tilt), 0, std::cos(tilt));
  const Eigen::Vector3d left = axis.cross(up);
  const Eigen::Vector3d s = sc.sensor_turbine;
  std::normal_distribution<double> noise(0.0, sc.range_noise_m);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double R = sc.dims.rotor_radius, r_root = 1.5;
  // Only the columns that can see the disc are cast (the others cannot hit it).
  const Eigen::Vector3d to_hub = hub - s;
  const double az_hub = std::atan2(to_hub.y(), to_hub.x());
  const double half_view = std::atan2(R + 2, std::hypot(to_hub.x(), to_hub.y()) - R) + 0.05;
  const int C = sc.lidar.columns;
  for (int c = 0; c < C; ++c) {
    const double az = -M_PI + 2 * M_PI * c / C;
    if (std::fabs(std::remainder(az - az_hub, 2 * M_PI)) > half_view) continue;
    const double t = t0 + sc.lidar.period_s * c / C;
    const double blade0 = sc.rotor.azimuth(t);
    for (double el : sc.lidar.elevations_rad) {
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      const double den = d.dot(axis);
      if (std::fabs(den) < 1e-6) continue;
      const double lambda = -(s - hub).dot(axis) / den;
      if (lambda <= 0) continue;
      const Eigen::Vector3d q = s + lambda * d - hub;
      const double u = q.dot(up), l = q.dot(left);
      const double r = std::hypot(u, l), phi = std::atan2(l, u);
      if (r < r_root || r > R) continue;
      bool on_blade = false;
      for (int k = 0; k < 3 && !on_blade; ++k) {
        const double dphi = std::remainder(phi - blade0 - k * 2 * M_PI / 3, 2 * M_PI);
        if (std::cos(dphi) <= 0) continue;
        const double chord =
            sc.chord_root_m + (sc.chord_tip_m - sc.chord_root_m) * (r - r_root) / (R - r_root);
        on_blade = std::fabs(r * std::sin(dphi)) <= chord / 2;
      }
      if (!on_blade) continue;
      // The tower hides a sector of the lower disc (as seen from behind, or its shadow in the
      // returns): no blade points within +-25 deg of straight down.
      if (sc.tower_occludes && std::fabs(std::remainder(phi - M_PI, 2 * M_PI)) < 25 * kDeg)
        continue;
      const Eigen::Vector3d p = s + (lambda + noise(*rng)) * d;
      const Eigen::Vector3d w = sc.T_world_turbine * p;
      pts->push_back(pcl::PointXYZ(float(w.x()), float(w.y()), float(w.z())));
      times->push_back(t);
      if (sc.outlier_fraction > 0 && uni(*rng) < sc.outlier_fraction) {
        const double rr = 3 + (R - 3) * uni(*rng), pp = 2 * M_PI * uni(*rng);
        const Eigen::Vector3d o =
            hub + rr * (std::cos(pp) * up + std::sin(pp) * left) + (uni(*rng) - 0.5) * 2.0 * axis;
        const Eigen::Vector3d ow = sc.T_world_turbine * o;
        pts->push_back(pcl::PointXYZ(float(ow.x()), float(ow.y()), float(ow.z())));
        times->push_back(t);
      }
    }
  }
}

/// Rotor turning at constant rpm (signed: right-hand rule about +x; negative = clockwise from the
/// front).
Rotor constantRotor(double rpm_signed, double azimuth0_deg) {
  Rotor r;
  const double w = rpm_signed * 2 * M_PI / 60;
  r.azimuth0_rad = azimuth0_deg * kDeg;
  r.omega = [w](double) { return w; };
  r.angle = [w](double t) { return w * t; };
  return r;
}

struct RunResult {
  double first_valid_s = -1;  ///< scan time of the first valid estimate
  double max_rpm_err_after_valid = 0, max_az_err_deg_after_valid = 0;
  int invalid_after_valid = 0;
  RotorEstimate last;
  double last_true_omega = 0, last_true_az = 0;
};

/// Runs `duration_s` of scans, estimating every `estimate_every` scans.
RunResult run(const Scene& sc, const RotorEstimatorConfig& cfg, double duration_s,
              std::uint32_t seed, int estimate_every = 5) {
  std::mt19937 rng(seed);
  RotorEstimator est(cfg, sc.dims);
  est.setTurbinePose(sc.T_world_turbine);
  RunResult res;
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<double> times;
  const int n = int(std::round(duration_s / sc.lidar.period_s));
  for (int i = 0; i < n; ++i) {
    const double t0 = i * sc.lidar.period_s;
    scan(sc, t0, &rng, &pts, &times);
    est.addScan(pts, times);
    if ((i + 1) % estimate_every) continue;
    const RotorEstimate e = est.estimate();
    res.last = e;
    if (!e.have) continue;
    const double w_true = sc.rotor.omega(e.stamp_s);
    const double az_true = wrapBladeAzimuth(sc.rotor.azimuth(e.stamp_s));
    res.last_true_omega = w_true;
    res.last_true_az = az_true;
    if (e.valid && res.first_valid_s < 0) res.first_valid_s = t0 + sc.lidar.period_s;
    if (res.first_valid_s >= 0) {
      if (!e.valid) ++res.invalid_after_valid;
      const double rpm_err = std::fabs(e.angular_velocity_rad_s - w_true) * 60 / (2 * M_PI);
      res.max_rpm_err_after_valid = std::max(res.max_rpm_err_after_valid, rpm_err);
      res.max_az_err_deg_after_valid = std::max(
          res.max_az_err_deg_after_valid, bladeAzimuthDiff(e.blade_azimuth_rad, az_true) / kDeg);
    }
  }
  return res;
}

std::string describe(const RunResult& r, std::uint32_t seed) {
  std::ostringstream s;
  s << "seed=" << seed << " first_valid_s=" << r.first_valid_s
    << " max_rpm_err=" << r.max_rpm_err_after_valid
    << " max_az_err_deg=" << r.max_az_err_deg_after_valid
    << " invalid_after_valid=" << r.invalid_after_valid << " | last: have=" << r.last.have
    << " valid=" << r.last.valid << " omega=" << r.last.angular_velocity_rad_s << " (true "
    << r.last_true_omega << ") az_deg=" << r.last.blade_azimuth_rad / kDeg << " (true "
    << r.last_true_az / kDeg << ") std_w=" << r.last.angular_velocity_std_rad_s
    << " std_az_deg=" << r.last.blade_azimuth_std_rad / kDeg << " obs=" << r.last.blade_observations
    << "/" << r.last.sightings << " inl=" << r.last.inlier_fraction
    << " peak_ratio=" << r.last.peak_ratio << " rms_m=" << r.last.residual_rms_m
    << " why=" << r.last.why;
  return s.str();
}

Eigen::Isometry3d pose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

/// The acceptance bars of issue 15 (tighter on synthetic data where noted).
void expectAccurate(const RunResult& r, double true_rpm, std::uint32_t seed,
                    double max_first_valid_s = 10.0, double max_az_deg = 3.0) {
  SCOPED_TRACE(describe(r, seed));
  std::cout << "  " << ::testing::UnitTest::GetInstance()->current_test_info()->name() << ": "
            << describe(r, seed) << "\n";
  ASSERT_GE(r.first_valid_s, 0.0) << "never valid";
  EXPECT_LE(r.first_valid_s, max_first_valid_s);
  EXPECT_LE(r.max_rpm_err_after_valid, std::max(0.01 * std::fabs(true_rpm), 0.1));
  EXPECT_LE(r.max_az_err_deg_after_valid, max_az_deg);
  EXPECT_EQ(r.invalid_after_valid, 0);
  EXPECT_TRUE(r.last.valid);
}
}  // namespace

TEST(RotorCoordinates, ConventionUpLeftAndTilt) {
  TurbineDimensions d;  // tilt 5 deg, overhang 4, hub 45
  const double tilt = d.rotor_tilt_deg * kDeg;
  const Eigen::Vector3d hub(d.rotor_overhang, 0, d.hub_height);
  const Eigen::Vector3d up(-std::sin(tilt), 0, std::cos(tilt));
  auto c = rotorCoordinates(d, hub + 10 * up);
  EXPECT_NEAR(c.azimuth_rad, 0.0, 1e-12);
  EXPECT_NEAR(c.radius_m, 10.0, 1e-12);
  EXPECT_NEAR(c.axial_m, 0.0, 1e-12);
  // +90 deg about +x (right-hand rule) from up is -y: seen from the front (+x looking toward -x)
  // -y is on the left, so a counter-clockwise (from the front) turn is positive.
  c = rotorCoordinates(d, hub + Eigen::Vector3d(0, -10, 0));
  EXPECT_NEAR(c.azimuth_rad, M_PI / 2, 1e-12);
  c = rotorCoordinates(d, hub + Eigen::Vector3d(0, 10, 0));
  EXPECT_NEAR(c.azimuth_rad, -M_PI / 2, 1e-12);
  // a point on the tilted axis in front of the hub
  c = rotorCoordinates(d, hub + 3 * Eigen::Vector3d(std::cos(tilt), 0, std::sin(tilt)));
  EXPECT_NEAR(c.axial_m, 3.0, 1e-12);
  EXPECT_NEAR(c.radius_m, 0.0, 1e-12);
}

TEST(RotorCoordinates, BladeAzimuthWrap) {
  EXPECT_NEAR(wrapBladeAzimuth(2 * M_PI / 3 + 0.1), 0.1, 1e-12);
  EXPECT_NEAR(wrapBladeAzimuth(-0.1), 2 * M_PI / 3 - 0.1, 1e-12);
  EXPECT_NEAR(bladeAzimuthDiff(0.05, 2 * M_PI / 3 - 0.05), 0.1, 1e-12);
  EXPECT_NEAR(bladeAzimuthDiff(1.0, 1.0 + 4 * M_PI / 3), 0.0, 1e-9);
}

TEST(BladePassPrediction, NextPassBothDirectionsAndStopped) {
  const double w = 12.0 * 2 * M_PI / 60;  // 12 rpm: a blade every 1.6667 s
  // counter-clockwise (w > 0), blades at 10 deg at t = 100 s, aim at 40 deg: 30 deg to go
  BladePass b = nextBladePass(100.0, 10 * kDeg, w, 0.0, 0.0, 40 * kDeg, 100.0);
  ASSERT_TRUE(b.ok);
  EXPECT_NEAR(b.time_s, 100.0 + (30 * kDeg) / w, 1e-9);
  EXPECT_NEAR(b.period_s, 5.0 / 3.0, 1e-9);
  // the predicted instant really puts a blade at the aim
  RotorEstimate e;
  e.stamp_s = 100.0;
  e.blade_azimuth_rad = 10 * kDeg;
  e.angular_velocity_rad_s = w;
  EXPECT_LT(bladeAzimuthDiff(e.azimuthAt(b.time_s), 40 * kDeg), 1e-9);
  // clockwise (w < 0): from 10 deg down to 40 deg - 120 = -80 deg: 90 deg to go
  b = nextBladePass(100.0, 10 * kDeg, -w, 0.0, 0.0, 40 * kDeg, 100.0);
  ASSERT_TRUE(b.ok);
  EXPECT_NEAR(b.time_s, 100.0 + (90 * kDeg) / w, 1e-9);
  e.angular_velocity_rad_s = -w;
  EXPECT_LT(bladeAzimuthDiff(e.azimuthAt(b.time_s), 40 * kDeg), 1e-9);
  // queried later than the state: propagated, and never in the past
  b = nextBladePass(100.0, 10 * kDeg, w, 0.0, 0.0, 40 * kDeg, 103.0);
  EXPECT_GE(b.time_s, 103.0);
  EXPECT_LT(b.time_s, 103.0 + 5.0 / 3.0);
  // the std grows with the prediction horizon (angular-velocity std x time)
  const BladePass near = nextBladePass(100.0, 0.0, w, 0.01, 0.001, 0.5, 100.0);
  const BladePass far = nextBladePass(100.0, 0.0, w, 0.01, 0.001, 0.5, 130.0);
  EXPECT_GT(far.std_s, near.std_s);
  // a stopped rotor has no pass
  EXPECT_FALSE(nextBladePass(100.0, 0.3, 0.001, 0.0, 0.0, 0.5, 100.0).ok);
}

TEST(DeskewedOutput, TheMapBuildersPointsInWorldWithTheirTimes) {
  // The rotor stage's input: exactly the points the map received, de-skewed, with their times.
  VoxelMap map;
  DeskewedScan out;
  map.setDeskewedOutput(&out);
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<float> t;
  pts.push_back(pcl::PointXYZ(10, 0, 0));  // kept, at the start of the scan
  t.push_back(0.0f);
  pts.push_back(pcl::PointXYZ(0.2f, 0, 0));  // too close: dropped
  t.push_back(0.05f);
  pts.push_back(pcl::PointXYZ(0, 20, 0));  // kept, at the end of the scan
  t.push_back(0.099f);
  ScanInput in;
  in.points = &pts;
  in.point_time_s = &t;
  in.T_world_sensor_start = Eigen::Isometry3f(Eigen::Translation3f(100, 0, 0));
  in.T_world_sensor_end = Eigen::Isometry3f(Eigen::Translation3f(101, 0, 0));  // 10 m/s
  in.T_body_sensor.setIdentity();
  in.time_start_s = 0.0f;  // the point times span [0, 0.1] s from the stamp
  in.time_end_s = 0.1f;
  map.insertScan(in, ScanFilterConfig());
  ASSERT_EQ(out.points_world.size(), 2u);
  ASSERT_EQ(out.time_s.size(), 2u);
  EXPECT_NEAR(out.points_world[0].x, 110.0, 0.05);
  EXPECT_NEAR(out.points_world[1].x, 101.0, 0.05);  // de-skewed: the end pose
  EXPECT_NEAR(out.points_world[1].y, 20.0, 1e-4);
  EXPECT_FLOAT_EQ(out.time_s[1], 0.099f);
  map.insertScan(in, ScanFilterConfig());  // replaced, not appended
  EXPECT_EQ(out.points_world.size(), 2u);
  map.setDeskewedOutput(nullptr);
  map.insertScan(in, ScanFilterConfig());
  EXPECT_EQ(out.points_world.size(), 2u);
}

TEST(RotorEstimatorConfig, ValidateNamesTheParameter) {
  RotorEstimatorConfig c;
  EXPECT_EQ(validate(c), "");
  c.window_s = -1;
  EXPECT_NE(validate(c).find("window_s"), std::string::npos);
  c = RotorEstimatorConfig();
  c.max_peak_ratio = 2;
  EXPECT_NE(validate(c).find("max_peak_ratio"), std::string::npos);
  c = RotorEstimatorConfig();
  c.min_span_s = 30;
  EXPECT_NE(validate(c).find("min_span_s"), std::string::npos);
}

TEST(RotorEstimator, Os1FrontClockwise12Rpm) {
  const std::uint32_t seed = 1;
  Scene sc;
  sc.T_world_turbine = pose(120, -40, 2, 0.7);
  sc.rotor = constantRotor(-12.0, 30.0);  // clockwise from the front: negative
  sc.outlier_fraction = 0.05;
  const RunResult r = run(sc, RotorEstimatorConfig(), 25.0, seed);
  expectAccurate(r, 12.0, seed, 5.0);
  EXPECT_LT(r.last.angular_velocity_rad_s, 0.0);
}

TEST(RotorEstimator, Vlp16SparseCounterClockwise15RpmOffAxis45) {
  const std::uint32_t seed = 2;
  Scene sc;
  sc.lidar = Lidar::vlp16();
  sc.sensor_turbine = Eigen::Vector3d(40 * std::cos(45 * kDeg), 40 * std::sin(45 * kDeg), 45);
  sc.rotor = constantRotor(15.0, 100.0);
  const RunResult r = run(sc, RotorEstimatorConfig(), 30.0, seed);
  expectAccurate(r, 15.0, seed);
  EXPECT_GT(r.last.angular_velocity_rad_s, 0.0);
}

TEST(RotorEstimator, Vlp16FarOnlyTheBandAroundTheHub) {
  // From 70 m the VLP-16's 30 deg fan covers +-19 m around the hub: the blades are seen in the
  // horizontal band only, the tips of the upper and lower blades rarely.
  const std::uint32_t seed = 3;
  Scene sc;
  sc.lidar = Lidar::vlp16();
  sc.sensor_turbine = Eigen::Vector3d(70, 10, 45);
  sc.rotor = constantRotor(-14.0, 5.0);
  const RunResult r = run(sc, RotorEstimatorConfig(), 40.0, seed);
  expectAccurate(r, 14.0, seed);
}

TEST(RotorEstimator, StoppedRotorIsAnEstimate) {
  const std::uint32_t seed = 4;
  Scene sc;
  sc.rotor = constantRotor(0.0, 47.0);
  sc.outlier_fraction = 0.05;
  const RunResult r = run(sc, RotorEstimatorConfig(), 15.0, seed);
  expectAccurate(r, 0.0, seed, 5.0);
  EXPECT_LT(r.last.rpm, 0.05) << describe(r, seed);
}

TEST(RotorEstimator, Fast20Rpm) {
  const std::uint32_t seed = 5;
  Scene sc;
  sc.rotor = constantRotor(-20.0, 0.0);
  const RunResult r = run(sc, RotorEstimatorConfig(), 25.0, seed);
  expectAccurate(r, 20.0, seed, 5.0);
}

TEST(RotorEstimator, SpeedRampFourRpmPerMinute) {
  // 10 rpm -> 14 rpm over 60 s, clockwise: the acceleration term follows it.
  const std::uint32_t seed = 6;
  Scene sc;
  const double w0 = -10.0 * 2 * M_PI / 60, a = -(4.0 / 60.0) * 2 * M_PI / 60;  // rad/s, rad/s^2
  sc.rotor.azimuth0_rad = 0.3;
  sc.rotor.omega = [=](double t) { return w0 + a * t; };
  sc.rotor.angle = [=](double t) { return w0 * t + 0.5 * a * t * t; };
  const RunResult r = run(sc, RotorEstimatorConfig(), 60.0, seed, 10);
  expectAccurate(r, 10.0, seed, 5.0);
}

TEST(RotorEstimator, PoseRefinementRebuildsTheSightings) {
  // The same data, but the pose given first is 0.8 m off (then corrected): the estimate after the
  // correction is as good as with the right pose from the start.
  const std::uint32_t seed = 7;
  Scene sc;
  sc.rotor = constantRotor(-12.0, 60.0);
  std::mt19937 rng(seed);
  RotorEstimator est(RotorEstimatorConfig(), sc.dims);
  est.setTurbinePose(sc.T_world_turbine * pose(0.8, 0.3, 0.0, 0.01));
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<double> times;
  for (int i = 0; i < 100; ++i) {
    scan(sc, i * 0.1, &rng, &pts, &times);
    est.addScan(pts, times);
  }
  est.setTurbinePose(sc.T_world_turbine);
  const RotorEstimate e = est.estimate();
  SCOPED_TRACE("seed=7 " + e.why);
  ASSERT_TRUE(e.valid);
  EXPECT_NEAR(e.angular_velocity_rad_s, -12.0 * 2 * M_PI / 60, 0.002);
  EXPECT_LT(bladeAzimuthDiff(e.blade_azimuth_rad, sc.rotor.azimuth(e.stamp_s)), 1.0 * kDeg);
}

TEST(RotorEstimator, NotValidOnTooLittleDataAndWithoutPose) {
  Scene sc;
  sc.rotor = constantRotor(-12.0, 0.0);
  std::mt19937 rng(8);
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<double> times;
  scan(sc, 0.0, &rng, &pts, &times);
  RotorEstimator est(RotorEstimatorConfig(), sc.dims);
  EXPECT_EQ(est.addScan(pts, times), 0u);  // no pose yet: nothing kept
  est.setTurbinePose(sc.T_world_turbine);
  EXPECT_GT(est.addScan(pts, times), 100u);
  const RotorEstimate e = est.estimate();
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(e.why.empty());
  // nothing in the slab (wrong pose, 50 m away): no estimate, a reason
  RotorEstimator far(RotorEstimatorConfig(), sc.dims);
  far.setTurbinePose(pose(50, 0, 0, 0));
  far.addScan(pts, times);
  EXPECT_FALSE(far.estimate().have);
}

TEST(RotorEstimator, TimeJumpBackResets) {
  Scene sc;
  sc.rotor = constantRotor(-12.0, 0.0);
  std::mt19937 rng(9);
  RotorEstimator est(RotorEstimatorConfig(), sc.dims);
  est.setTurbinePose(sc.T_world_turbine);
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<double> times;
  for (int i = 0; i < 50; ++i) {
    scan(sc, 100 + i * 0.1, &rng, &pts, &times);
    est.addScan(pts, times);
  }
  const std::size_t before = est.storedPoints();
  scan(sc, 0.0, &rng, &pts, &times);  // 100 s back in time: a new run (bag loop)
  est.addScan(pts, times);
  EXPECT_LT(est.storedPoints(), before / 10);
  EXPECT_FALSE(est.estimate().valid);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
