// The map builder's de-skewed scan on the wire (map_builder/deskewed_out -> rotor/points_in):
// sensor_msgs/PointCloud2 in the world frame, header.stamp = the scan stamp, unorganized, fields
// x, y, z (float32, m) and time (float32, s relative to header.stamp, either sign: the point's own
// time, docs/CONTRACTS.md 8.3). Written and read here only.
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include <boost/make_shared.hpp>
#include <cstring>
#include <string>
#include <vector>

#include "turbine_matching/voxel_map.h"

namespace turbine_matching {

inline sensor_msgs::PointCloud2::Ptr deskewedToMsg(const DeskewedScan& d, const ros::Time& stamp,
                                                   const std::string& frame) {
  auto m = boost::make_shared<sensor_msgs::PointCloud2>();
  m->header.stamp = stamp;
  m->header.frame_id = frame;
  m->height = 1;
  m->width = std::uint32_t(d.points_world.size());
  const char* names[4] = {"x", "y", "z", "time"};
  for (std::uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = 4 * i;
    f.datatype = sensor_msgs::PointField::FLOAT32;
    f.count = 1;
    m->fields.push_back(f);
  }
  m->point_step = 16;
  m->row_step = m->point_step * m->width;
  m->is_dense = true;
  m->data.resize(std::size_t(m->row_step));
  for (std::size_t i = 0; i < d.points_world.size(); ++i) {
    std::uint8_t* p = m->data.data() + 16 * i;
    std::memcpy(p, &d.points_world[i].x, 4);
    std::memcpy(p + 4, &d.points_world[i].y, 4);
    std::memcpy(p + 8, &d.points_world[i].z, 4);
    std::memcpy(p + 12, &d.time_s[i], 4);
  }
  return m;
}

/// Reads what deskewedToMsg wrote: world points and absolute times [s]. False (with the reason)
/// for any other layout.
inline bool deskewedFromMsg(const sensor_msgs::PointCloud2& m, pcl::PointCloud<pcl::PointXYZ>* pts,
                            std::vector<double>* times, std::string* why) {
  const char* names[4] = {"x", "y", "z", "time"};
  if (m.fields.size() != 4 || m.point_step != 16 ||
      m.data.size() < std::size_t(m.width) * m.height * 16) {
    *why = "not a de-skewed scan (x, y, z, time float32, point_step 16)";
    return false;
  }
  for (std::uint32_t i = 0; i < 4; ++i)
    if (m.fields[i].name != names[i] || m.fields[i].offset != 4 * i ||
        m.fields[i].datatype != sensor_msgs::PointField::FLOAT32) {
      *why = "unexpected field " + m.fields[i].name;
      return false;
    }
  const std::size_t n = std::size_t(m.width) * m.height;
  pts->resize(n);
  times->resize(n);
  const double stamp = m.header.stamp.toSec();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = m.data.data() + 16 * i;
    float t;
    std::memcpy(&(*pts)[i].x, p, 4);
    std::memcpy(&(*pts)[i].y, p + 4, 4);
    std::memcpy(&(*pts)[i].z, p + 8, 4);
    std::memcpy(&t, p + 12, 4);
    (*times)[i] = stamp + double(t);
  }
  return true;
}

}  // namespace turbine_matching
