#include "turbine_sim/lidar.h"

#include <cmath>
#include <random>

namespace turbine_sim {
namespace {
constexpr double kDeg = M_PI / 180.0;
}

LidarModel makeLidarModel(const std::string& name) {
  LidarModel m;
  m.name = name;
  if (name == "os1-64" || name == "os1-32") {
    m.frame_id = "os_sensor";
    m.topic = "/os_cloud_node/points";
    m.organized = true;
    m.beams = name == "os1-64" ? 64 : 32;
    m.columns = name == "os1-64" ? 1024 : 512;
    m.scan_period_s = 0.1;
    m.min_range_m = 0.8;
    m.max_range_m = 120.0;
    for (int i = 0; i < m.beams; ++i) {
      m.elevation_rad.push_back((22.5 - 45.0 * i / (m.beams - 1)) * kDeg);
      m.ring_dt_s.push_back(0.0);  // all beams of a column fire together
    }
    // As the Ouster SDK's XYZ table: encoder angle 2 pi - c * 2 pi / W in os_lidar, which is
    // os_sensor turned by 180 deg about z: column 0 looks along -x, then clockwise from above.
    m.azimuth_start_rad = M_PI;
    m.azimuth_sign = -1.0;
  } else if (name == "vlp16") {
    m.frame_id = "velodyne";
    m.topic = "/velodyne_points";
    m.organized = false;
    m.beams = 16;
    m.columns = 1800;
    m.scan_period_s = 0.1;
    m.min_range_m = 0.4;
    m.max_range_m = 100.0;
    for (int ring = 0; ring < 16; ++ring) {
      m.elevation_rad.push_back((-15.0 + 2.0 * ring) * kDeg);
      // Laser ids fire in order 0..15 with elevations -15, 1, -13, 3, ...: id of a ring.
      const int laser_id = ring < 8 ? 2 * ring : 2 * (ring - 8) + 1;
      m.ring_dt_s.push_back(laser_id * 2.304e-6);
    }
    m.azimuth_start_rad = M_PI;
    m.azimuth_sign = -1.0;
  } else if (name == "mid360") {
    m.frame_id = "livox_frame";
    m.topic = "/livox/lidar";
    m.organized = false;
    m.beams = 4;
    m.columns = 5000;  // 4 x 5000 = 20 000 points per 0.1 s frame = 200 000 points/s
    m.scan_period_s = 0.1;
    m.min_range_m = 0.1;
    m.max_range_m = 70.0;  // Mid-360: 70 m at 80 % reflectivity
    for (int l = 0; l < 4; ++l) {
      m.elevation_rad.push_back(0.0);  // unused: livoxDirection
      m.ring_dt_s.push_back(0.0);      // the 4 lines fire together
    }
    m.non_repetitive = true;
  } else {
    throw ScenarioError("unknown LiDAR model '" + name + "' (os1-64, os1-32, vlp16, mid360)");
  }
  return m;
}

Eigen::Vector3d livoxDirection(int line, double t) {
  // 10 rev/s; the 4 lines 90 deg apart in azimuth; elevation sweeps [-7, 52] deg at ~1.37 kHz
  // (not a multiple of the turn rate: the pattern drifts from frame to frame).
  const double az = 2 * M_PI * (10.0 * t + 0.25 * line);
  const double f_el = 1370.0 * (1.0 + 0.0137 * line) + 3.1415926;  // Hz
  const double lo = -7.0 * kDeg, hi = 52.0 * kDeg;
  const double el = 0.5 * (lo + hi) + 0.5 * (hi - lo) * std::sin(2 * M_PI * f_el * t + 1.3 * line);
  return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

void generateScan(const World& world, const LidarModel& lidar, const ScanNoise& noise,
                  const SensorPoseFn& T_turbine_sensor, double t_start_s, uint64_t noise_seed,
                  Scan* scan, ScanTiming timing) {
  const bool frozen = timing == ScanTiming::kFrozen;
  const Eigen::Isometry3d T_start = T_turbine_sensor(t_start_s);
  scan->t_start_s = t_start_s;
  scan->width = lidar.columns;
  scan->height = lidar.beams;
  scan->points.assign(static_cast<size_t>(lidar.columns) * lidar.beams, ScanPoint());
  scan->valid_count = 0;
  scan->turbine_hits = 0;
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<double> cos_el(lidar.beams), sin_el(lidar.beams);
  for (int r = 0; r < lidar.beams; ++r) {
    cos_el[r] = std::cos(lidar.elevation_rad[r]);
    sin_el[r] = std::sin(lidar.elevation_rad[r]);
  }
  for (int c = 0; c < lidar.columns; ++c) {
    const double t_col = lidar.columnTime(c);
    // The true sensor pose at this column's firing time.
    const Eigen::Isometry3d T = frozen ? T_start : T_turbine_sensor(t_start_s + t_col);
    const Eigen::Vector3d origin = T.translation();
    const double az = lidar.azimuth(c);
    const double ca = std::cos(az), sa = std::sin(az);
    for (int r = 0; r < lidar.beams; ++r) {
      const double t_point = t_col + lidar.ring_dt_s[r];
      const Eigen::Vector3d dir_s =
          lidar.non_repetitive ? livoxDirection(r, t_start_s + t_point)
                               : Eigen::Vector3d(cos_el[r] * ca, cos_el[r] * sa, sin_el[r]);
      const Eigen::Vector3d dir = T.linear() * dir_s;
      const Hit hit = world.cast(origin, dir, frozen ? t_start_s : t_start_s + t_point,
                                 lidar.min_range_m, lidar.max_range_m);
      // Draw both numbers for every beam so the noise stream does not depend on the geometry.
      const double n = gauss(rng);
      const double u = uni(rng);
      ScanPoint& p = scan->points[static_cast<size_t>(r) * lidar.columns + c];
      p.ring = static_cast<uint16_t>(r);
      p.t_ns = static_cast<uint32_t>(std::llround(t_point * 1e9));
      if (hit.surface == Surface::kNone || u < noise.dropout_prob) continue;
      const double range = hit.range_m + noise.range_noise_m * n;
      if (range < lidar.min_range_m || range > lidar.max_range_m) continue;
      const Eigen::Vector3d q = range * dir_s;
      p.x = static_cast<float>(q.x());
      p.y = static_cast<float>(q.y());
      p.z = static_cast<float>(q.z());
      // Lambertian return, weaker with range (uncalibrated, for display and filters only).
      const double fall = std::max(1.0, (range / 20.0) * (range / 20.0));
      p.intensity = static_cast<float>(1000.0 * hit.reflectivity * hit.cos_incidence / fall);
      p.surface = hit.surface;
      p.valid = true;
      ++scan->valid_count;
      if (isTurbine(hit.surface)) ++scan->turbine_hits;
    }
  }
}

}  // namespace turbine_sim
