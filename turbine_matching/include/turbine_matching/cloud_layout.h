// A LiDAR cloud's byte layout (a ROS-free description of sensor_msgs/PointCloud2), its full
// validation, and the conversion to the core's scan input: x, y, z and each point's time relative
// to the header stamp, as the drivers define it (docs/CONTRACTS.md 8.3). ROS-free: PCL point types.
//
// Driver profiles (field, type and meaning of the point time):
//   velodyne           `time` float32, s relative to the stamp; the default driver stamps the last
//                      packet, so the times are about [-period, +1.3 ms]
//   ouster_example1    `t` float32 (ouster_example 2018: fraction of the scan in [0, 1); Jan 2019:
//                      ns from the stamp, as a float); the unit follows from the values
//   ouster_example2    `t` uint32, ns from the stamp (ouster_example 2019-2020)
//   ouster_ros         `t` uint32, ns from the stamp (ouster-ros)
//   livox_ros_driver2  `timestamp` float64, absolute ns (the stamp is the first point's time)
//   auto               decided per cloud from the name, the type and the values
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace turbine_matching {

/// sensor_msgs/PointField datatype codes.
enum FieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};
/// Size in bytes of a datatype code, 0 for an unknown code.
std::size_t fieldTypeSize(std::uint8_t datatype);

struct CloudField {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

/// Everything of a PointCloud2 but the header and the data bytes.
struct CloudLayout {
  std::uint32_t width = 0, height = 0;
  std::uint32_t point_step = 0, row_step = 0;
  bool is_bigendian = false;
  std::vector<CloudField> fields;
};

/// Empty when the layout is readable with `data_size` bytes of data, otherwise the reason: an
/// unknown datatype or zero count, a field whose offset + size * count exceeds point_step, a
/// row_step shorter than width * point_step, width * height * point_step overflowing or more
/// than the data, big-endian data, x/y/z missing, duplicated or not float32 with count 1.
std::string validateLayout(const CloudLayout& layout, std::size_t data_size);

enum class LidarDriver { kAuto, kVelodyne, kOusterExample1, kOusterExample2, kOusterRos, kLivox2 };
/// "auto", "velodyne", "ouster_example1", "ouster_example2", "ouster_ros", "livox_ros_driver2".
bool parseLidarDriver(const std::string& name, LidarDriver* out);
std::string toString(LidarDriver d);

/// How the time field's values are turned into seconds relative to the stamp.
enum class TimeUnit {
  kNone,                 ///< no usable time field
  kRelativeSeconds,      ///< value [s] from the stamp
  kRelativeNanoseconds,  ///< value [ns] from the stamp
  kScanFraction,         ///< value * scan_period_s from the stamp
  kAbsoluteNanoseconds,  ///< value [ns] since the epoch
  kAbsoluteSeconds       ///< value [s] since the epoch
};
std::string toString(TimeUnit u);

struct ConvertOptions {
  LidarDriver driver = LidarDriver::kAuto;
  double scan_period_s = 0.1;   ///< one revolution / one frame
  double time_margin_s = 0.02;  ///< tolerance of the scan window below
};

/// The conversion of one cloud. A point time outside the scan window [-period - margin,
/// period + margin] (relative to the stamp) is never clamped: its time is set to NaN (the map
/// drops and counts such points) and it is counted here.
struct ConvertResult {
  std::string error;  ///< non-empty: the cloud was rejected (nothing was read)
  TimeUnit unit = TimeUnit::kNone;
  std::string time_field;  ///< name of the field the times came from, empty without one
  /// Non-empty when the profile does not fit the cloud (wrong field or type, or values that
  /// contradict it): the reason, for one log line. The cloud is still used (without times when no
  /// usable time field was found).
  std::string profile_note;
  std::size_t points = 0;
  std::size_t time_out_of_scan = 0;       ///< times outside the scan window (set to NaN)
  double time_min_s = 0, time_max_s = 0;  ///< range of the in-window times (relative to the stamp)
  bool hasTime() const { return unit != TimeUnit::kNone; }
};

/// Validates the layout (validateLayout) and only then copies x, y, z into `points` and the
/// per-point time relative to `stamp_s` [s] into `times_s` (same size as points, or empty without
/// a usable time field). Organized clouds keep their order (row by row, using row_step).
ConvertResult convertCloud(const CloudLayout& layout, const std::uint8_t* data,
                           std::size_t data_size, double stamp_s, const ConvertOptions& options,
                           pcl::PointCloud<pcl::PointXYZ>* points, std::vector<float>* times_s);

/// One cloud as the core's scan registration reads it (ScanRegistrar::addScan): the layout, the
/// bytes (not owned), the stamp and the frame of the message.
struct RawCloud {
  CloudLayout layout;
  const std::uint8_t* data = nullptr;
  std::size_t data_size = 0;
  double stamp_s = 0;
  std::string frame_id;
};

/// A RawCloud viewing `msg`: any type with sensor_msgs/PointCloud2's fields (a template: no ROS
/// include here). The bytes stay the message's.
template <typename Msg>
RawCloud rawCloudOf(const Msg& msg) {
  RawCloud c;
  c.layout.width = msg.width;
  c.layout.height = msg.height;
  c.layout.point_step = msg.point_step;
  c.layout.row_step = msg.row_step;
  c.layout.is_bigendian = msg.is_bigendian;
  c.layout.fields.reserve(msg.fields.size());
  for (const auto& f : msg.fields)
    c.layout.fields.push_back(CloudField{f.name, f.offset, f.datatype, f.count});
  c.data = msg.data.data();
  c.data_size = msg.data.size();
  c.stamp_s = msg.header.stamp.toSec();
  c.frame_id = msg.header.frame_id;
  return c;
}

}  // namespace turbine_matching
