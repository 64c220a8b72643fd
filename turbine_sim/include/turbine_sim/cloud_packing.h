// Scan -> sensor_msgs/PointCloud2 exactly as one driver publishes it (docs/CONTRACTS.md section 3:
// field names, offsets, types, point_step, is_dense, organization, frame, topic and the stamp
// convention). Header-only, shared by make_bag and sim_node (the only ROS-typed part besides the
// shells). Sources of every layout: turbine_sim/README.md "Driver profiles".
#pragma once

#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "turbine_sim/lidar.h"

namespace turbine_sim {

/// Where a driver publishes and in which frame.
struct DriverOutput {
  std::string topic, frame_id;
  /// ouster_ros publishes in os_lidar: the static TF os_sensor -> os_lidar is needed too.
  bool lidar_frame = false;
};

inline DriverOutput driverOutput(const std::string& driver) {
  if (driver == "ouster_example1") return {"/os1_node/points", "os1", false};
  if (driver == "ouster_example2") return {"/os_cloud_node/points", "os_sensor", false};
  if (driver == "ouster_ros") return {"/ouster/points", "os_lidar", true};
  if (driver == "velodyne") return {"/velodyne_points", "velodyne", false};
  return {"/livox/lidar", "livox_frame", false};  // livox_ros_driver2
}

/// OS1's lidar_to_sensor_transform: os_lidar is os_sensor turned by 180 deg about z, 36.18 mm up.
inline Eigen::Isometry3d T_os_sensor_os_lidar() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0, 0, 0.03618);
  return T;
}

/// The static frames from the UAV body to the cloud's frame: base -> sensor frame (the mount),
/// and for ouster_ros base -> os_sensor -> os_lidar.
struct StaticFrame {
  std::string parent, child;
  Eigen::Isometry3d T_parent_child;
};
inline std::vector<StaticFrame> sensorFrames(const std::string& driver, const std::string& base,
                                             const Eigen::Isometry3d& T_base_sensor) {
  const DriverOutput out = driverOutput(driver);
  if (out.lidar_frame)
    return {{base, "os_sensor", T_base_sensor},
            {"os_sensor", out.frame_id, T_os_sensor_os_lidar()}};
  return {{base, out.frame_id, T_base_sensor}};
}

inline void addField(sensor_msgs::PointCloud2* c, const char* name, uint32_t offset, uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  c->fields.push_back(f);
}

template <typename T>
inline void putAt(uint8_t* d, const T& v) {
  std::memcpy(d, &v, sizeof(T));
}

/// The header stamp a driver gives this scan [s since the scenario start]: the scan start for the
/// Ouster drivers (first column) and Livox (first point), the last packet for velodyne_pointcloud
/// with its default timestamp_first_packet: false (packets of 24 columns: 12 blocks x 2 firings).
inline double driverStamp(const std::string& driver, const LidarModel& lidar, const Scan& scan) {
  if (driver == "velodyne")
    return scan.t_start_s + lidar.columnTime(std::max(0, lidar.columns - 24));
  return scan.t_start_s;
}

namespace detail {

inline const ScanPoint& pointAt(const Scan& scan, int row, int col) {
  return scan.points[static_cast<size_t>(row) * scan.width + col];
}

/// ouster_example1 (2018): unorganized (height 1), all W x H points column by column, zero points
/// included, point_step 32: x y z (0,4,8) t float32 16 = fraction of the scan, reflectivity
/// uint16 20, intensity uint16 22, ring uint8 24.
inline void packOusterExample1(const LidarModel& lidar, const Scan& scan,
                               sensor_msgs::PointCloud2* c) {
  using sensor_msgs::PointField;
  const int W = scan.width, H = scan.height;
  addField(c, "x", 0, PointField::FLOAT32);
  addField(c, "y", 4, PointField::FLOAT32);
  addField(c, "z", 8, PointField::FLOAT32);
  addField(c, "t", 16, PointField::FLOAT32);
  addField(c, "reflectivity", 20, PointField::UINT16);
  addField(c, "intensity", 22, PointField::UINT16);
  addField(c, "ring", 24, PointField::UINT8);
  c->point_step = 32;
  c->height = 1;
  c->width = static_cast<uint32_t>(W * H);
  c->row_step = c->point_step * c->width;
  c->is_dense = true;  // PCL's default for a push_back cloud (the zero points are not NaN)
  c->data.assign(c->row_step, 0);
  size_t i = 0;
  for (int col = 0; col < W; ++col)
    for (int row = 0; row < H; ++row, ++i) {
      const ScanPoint& p = pointAt(scan, row, col);
      uint8_t* d = c->data.data() + i * 32;
      putAt(d + 0, p.x);
      putAt(d + 4, p.y);
      putAt(d + 8, p.z);
      putAt(d + 16, static_cast<float>(p.t_ns * 1e-9 / lidar.scan_period_s));
      putAt(d + 20, static_cast<uint16_t>(std::min(65535.f, p.intensity * 0.5f)));
      putAt(d + 22, static_cast<uint16_t>(std::min(65535.f, p.intensity)));
      putAt(d + 24, static_cast<uint8_t>(row));
    }
}

/// ouster_example2 (2020): organized H x W row-major, zero points, point_step 48: x y z,
/// intensity float32 16, t uint32 20 (ns), reflectivity uint16 24, ring uint8 26 (ouster_ros:
/// uint16), ambient uint16 28, range uint32 32 (mm); in os_lidar when `lidar_frame`.
inline void packOusterExample2(const Scan& scan, bool ring16, bool lidar_frame,
                               sensor_msgs::PointCloud2* c) {
  using sensor_msgs::PointField;
  const int W = scan.width, H = scan.height;
  addField(c, "x", 0, PointField::FLOAT32);
  addField(c, "y", 4, PointField::FLOAT32);
  addField(c, "z", 8, PointField::FLOAT32);
  addField(c, "intensity", 16, PointField::FLOAT32);
  addField(c, "t", 20, PointField::UINT32);
  addField(c, "reflectivity", 24, PointField::UINT16);
  addField(c, "ring", 26, ring16 ? PointField::UINT16 : PointField::UINT8);
  addField(c, "ambient", 28, PointField::UINT16);
  addField(c, "range", 32, PointField::UINT32);
  c->point_step = 48;
  c->height = static_cast<uint32_t>(H);
  c->width = static_cast<uint32_t>(W);
  c->row_step = c->point_step * c->width;
  c->is_dense = true;  // pcl::PointCloud(W, H)'s default, as the drivers leave it
  c->data.assign(static_cast<size_t>(c->row_step) * c->height, 0);
  const Eigen::Isometry3f T_lidar_sensor = T_os_sensor_os_lidar().inverse().cast<float>();
  for (int row = 0; row < H; ++row)
    for (int col = 0; col < W; ++col) {
      const ScanPoint& p = pointAt(scan, row, col);
      uint8_t* d = c->data.data() + (static_cast<size_t>(row) * W + col) * 48;
      Eigen::Vector3f q(p.x, p.y, p.z);
      if (p.valid && lidar_frame) q = T_lidar_sensor * q;
      putAt(d + 0, q.x());
      putAt(d + 4, q.y());
      putAt(d + 8, q.z());
      putAt(d + 16, p.intensity);
      putAt(d + 20, p.t_ns);
      putAt(d + 24, static_cast<uint16_t>(std::min(65535.f, p.intensity * 0.5f)));
      if (ring16)
        putAt(d + 26, static_cast<uint16_t>(row));
      else
        putAt(d + 26, static_cast<uint8_t>(row));
      putAt(d + 28, static_cast<uint16_t>(50));
      putAt(d + 32, static_cast<uint32_t>(p.valid ? std::lround(q.norm() * 1000.0) : 0));
    }
}

/// The head shared by the unorganized drivers' clouds (velodyne, livox): returns only, one row,
/// `point_step` bytes packed, starting with x y z intensity (float32 0,4,8,12); the caller adds
/// its other fields and appends the points.
inline void beginPackedReturns(const Scan& scan, uint32_t point_step, sensor_msgs::PointCloud2* c) {
  using sensor_msgs::PointField;
  addField(c, "x", 0, PointField::FLOAT32);
  addField(c, "y", 4, PointField::FLOAT32);
  addField(c, "z", 8, PointField::FLOAT32);
  addField(c, "intensity", 12, PointField::FLOAT32);
  c->point_step = point_step;
  c->height = 1;
  c->is_dense = true;
  c->data.clear();
  c->data.reserve(scan.valid_count * point_step);
}
/// width and row_step of such a cloud once its points are appended.
inline void endPackedReturns(sensor_msgs::PointCloud2* c) {
  c->width = static_cast<uint32_t>(c->data.size() / c->point_step);
  c->row_step = static_cast<uint32_t>(c->data.size());
}

/// velodyne: unorganized, returns only, firing order, point_step 22 packed: x y z intensity
/// (float32 0,4,8,12), ring uint16 16, time float32 18 (s from the stamp: negative).
inline void packVelodyne(const LidarModel& lidar, const Scan& scan, double stamp_s,
                         sensor_msgs::PointCloud2* c) {
  using sensor_msgs::PointField;
  const int W = scan.width, H = scan.height;
  beginPackedReturns(scan, 22, c);
  addField(c, "ring", 16, PointField::UINT16);
  addField(c, "time", 18, PointField::FLOAT32);
  const double stamp_rel = stamp_s - scan.t_start_s;
  // Firing order: column by column, lasers in the sensor's firing (time) order.
  std::vector<int> ring_order(static_cast<size_t>(H));
  for (int r = 0; r < H; ++r) ring_order[r] = r;
  std::sort(ring_order.begin(), ring_order.end(),
            [&](int a, int b) { return lidar.ring_dt_s[a] < lidar.ring_dt_s[b]; });
  uint8_t buf[22];
  for (int col = 0; col < W; ++col) {
    for (const int r : ring_order) {
      const ScanPoint& p = pointAt(scan, r, col);
      if (!p.valid) continue;
      putAt(buf + 0, p.x);
      putAt(buf + 4, p.y);
      putAt(buf + 8, p.z);
      putAt(buf + 12, p.intensity);
      putAt(buf + 16, p.ring);
      putAt(buf + 18, static_cast<float>(p.t_ns * 1e-9 - stamp_rel));
      c->data.insert(c->data.end(), buf, buf + 22);
    }
  }
  endPackedReturns(c);
}

/// livox_ros_driver2 (xfer_format 0): unorganized, returns only, point_step 26 packed: x y z
/// intensity (float32), tag uint8 16, line uint8 17, timestamp float64 18 (absolute ns).
inline void packLivox(const Scan& scan, double t0_s, sensor_msgs::PointCloud2* c) {
  using sensor_msgs::PointField;
  const int W = scan.width, H = scan.height;
  beginPackedReturns(scan, 26, c);
  addField(c, "tag", 16, PointField::UINT8);
  addField(c, "line", 17, PointField::UINT8);
  addField(c, "timestamp", 18, PointField::FLOAT64);
  uint8_t buf[26];
  for (int col = 0; col < W; ++col)
    for (int line = 0; line < H; ++line) {
      const ScanPoint& p = pointAt(scan, line, col);
      if (!p.valid) continue;
      putAt(buf + 0, p.x);
      putAt(buf + 4, p.y);
      putAt(buf + 8, p.z);
      putAt(buf + 12, std::min(255.f, p.intensity * 0.25f));  // reflectivity 0..255
      putAt(buf + 16, static_cast<uint8_t>(0));               // tag: normal return
      putAt(buf + 17, static_cast<uint8_t>(line));
      putAt(buf + 18, (t0_s + scan.t_start_s) * 1e9 + static_cast<double>(p.t_ns));
      c->data.insert(c->data.end(), buf, buf + 26);
    }
  endPackedReturns(c);
}

}  // namespace detail

/// Packs `scan` as `driver` publishes it (layouts: the detail::pack* functions above); sets
/// header.stamp (bag clock: t0_s + driverStamp) and frame_id.
inline void packCloud(const LidarModel& lidar, const std::string& driver, const Scan& scan,
                      double t0_s, sensor_msgs::PointCloud2* c) {
  const DriverOutput out = driverOutput(driver);
  const double stamp_s = driverStamp(driver, lidar, scan);
  c->fields.clear();
  c->header.frame_id = out.frame_id;
  c->header.stamp = ros::Time(t0_s + stamp_s);
  c->is_bigendian = false;
  if (driver == "ouster_example1") {
    detail::packOusterExample1(lidar, scan, c);
  } else if (driver == "ouster_example2" || driver == "ouster_ros") {
    detail::packOusterExample2(scan, driver == "ouster_ros", out.lidar_frame, c);
  } else if (driver == "velodyne") {
    detail::packVelodyne(lidar, scan, stamp_s, c);
  } else {  // livox_ros_driver2
    detail::packLivox(scan, t0_s, c);
  }
}

}  // namespace turbine_sim
