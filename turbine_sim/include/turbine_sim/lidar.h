// Spinning LiDAR models (Ouster OS1-64 / OS1-32, Velodyne VLP-16) with per-column firing times,
// and the scan generator. ROS-free.
//
// Ouster (os_sensor frame): column c is fired at t = c * period / columns, all beams of a column
// at once, azimuth pi - 2 pi c / columns (column 0 looks backwards along -x, the head turns
// clockwise seen from above, as the Ouster SDK's XYZ table has it); ring 0 is the top beam
// (+22.5 deg), beams spread uniformly over 45 deg. Velodyne VLP-16 (velodyne frame): 16 lasers at
// -15..+15 deg every 2 deg, fired one after the other 2.304 us apart in the sensor's interleaved
// order inside each column, turning clockwise seen from above starting backwards; ring 0 is the
// lowest beam. Beam-origin offsets of the real heads (about 1.5 cm) and intensity calibration are
// not modelled.
//
// Livox Mid-360 (`mid360`, livox_frame): no spinning columns but a non-repetitive pattern over
// 360 x [-7, 52] deg: 4 lines (`line` 0..3) fire together every 20 us (200 000 points/s, 20 000 per
// 0.1 s frame); the head turns at 10 rev/s and each line's elevation sweeps its band with a
// frequency incommensurate with the turn, so successive frames fill the gaps (Livox does not
// publish the exact pattern: this reproduces its point rate, field of view and time structure,
// not its exact rosette). A frame is stored as 4 rows x 5000 columns (row = line).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "turbine_sim/world.h"

namespace turbine_sim {

struct LidarModel {
  std::string name;       ///< os1-64 | os1-32 | vlp16
  std::string frame_id;   ///< os_sensor | velodyne
  std::string topic;      ///< /os_cloud_node/points | /velodyne_points
  bool organized = true;  ///< Ouster: organized with zero points; Velodyne: returns only
  int beams = 0, columns = 0;
  double scan_period_s = 0.1;
  double min_range_m = 0.8, max_range_m = 120.0;
  std::vector<double> elevation_rad;  ///< per ring
  std::vector<double> ring_dt_s;      ///< firing offset of each ring inside its column
  double azimuth_start_rad = M_PI;
  double azimuth_sign = -1.0;   ///< -1: clockwise seen from above (both heads)
  bool non_repetitive = false;  ///< Livox: direction from the absolute firing time (livoxDirection)

  double columnTime(int c) const { return c * scan_period_s / columns; }
  double azimuth(int c) const { return azimuth_start_rad + azimuth_sign * 2 * M_PI * c / columns; }
};

/// Livox Mid-360 beam direction (sensor frame, unit) of line `line` fired at `t_abs_s` (s since the
/// scenario start): the pattern never repeats, so it depends on the absolute time.
Eigen::Vector3d livoxDirection(int line, double t_abs_s);

/// Throws ScenarioError for an unknown model name.
LidarModel makeLidarModel(const std::string& name);

struct ScanPoint {
  float x = 0, y = 0, z = 0;  ///< m, sensor frame; all zero without a return
  float intensity = 0;
  uint32_t t_ns = 0;  ///< firing time since the scan start
  uint16_t ring = 0;
  Surface surface = Surface::kNone;
  bool valid = false;
};

struct Scan {
  double t_start_s = 0;  ///< scan start (s since the scenario start)
  int width = 0, height = 0;
  std::vector<ScanPoint> points;  ///< row-major: index = ring * width + column
  size_t valid_count = 0, turbine_hits = 0;
};

struct ScanNoise {
  double range_noise_m = 0.03;
  double dropout_prob = 0.02;
};

/// How firing times are used. kPerColumn is the simulator; kFrozen (one pose and one blade angle
/// for the whole scan, at its start) exists only as the naive baseline of bench_scan.
enum class ScanTiming { kPerColumn, kFrozen };

/// Pose of the sensor in the turbine frame as a function of time (s since the scenario start).
using SensorPoseFn = std::function<Eigen::Isometry3d(double)>;

/// Generates one scan starting at `t_start_s`: every column is cast from the sensor pose at its
/// own firing time and against the blades at that time. Noise draws come from `noise_seed` only,
/// so a scan is reproducible on its own.
void generateScan(const World& world, const LidarModel& lidar, const ScanNoise& noise,
                  const SensorPoseFn& T_turbine_sensor, double t_start_s, uint64_t noise_seed,
                  Scan* scan, ScanTiming timing = ScanTiming::kPerColumn);

}  // namespace turbine_sim
