// sensor_msgs/PointCloud2 -> the core's CloudLayout and convertCloud (turbine_matching/
// cloud_layout.h: full layout validation, then x, y, z and the point times as the drivers define
// them). Only the message is touched here. Shared by the map-builder nodelet and the offline tools.
#pragma once

#include <sensor_msgs/PointCloud2.h>

#include "turbine_matching/cloud_layout.h"

namespace turbine_matching {

inline CloudLayout layoutOf(const sensor_msgs::PointCloud2& msg) {
  CloudLayout l;
  l.width = msg.width;
  l.height = msg.height;
  l.point_step = msg.point_step;
  l.row_step = msg.row_step;
  l.is_bigendian = msg.is_bigendian;
  l.fields.reserve(msg.fields.size());
  for (const auto& f : msg.fields)
    l.fields.push_back(CloudField{f.name, f.offset, f.datatype, f.count});
  return l;
}

/// convertCloud on a message: times relative to msg.header.stamp.
inline ConvertResult convertMsg(const sensor_msgs::PointCloud2& msg, const ConvertOptions& opt,
                                pcl::PointCloud<pcl::PointXYZ>* points,
                                std::vector<float>* times_s) {
  return convertCloud(layoutOf(msg), msg.data.data(), msg.data.size(), msg.header.stamp.toSec(),
                      opt, points, times_s);
}

}  // namespace turbine_matching
