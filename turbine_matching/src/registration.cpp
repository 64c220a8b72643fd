// Scan registration with its stamp checks, the time-jump policy and the evaluation schedule
// (pipeline.h, docs/CONTRACTS.md 8.6): the map builder's job, for the nodelet and the tools.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "turbine_matching/pipeline.h"

namespace turbine_matching {

ConvertOptions RegistrationConfig::convertOptions() const {
  ConvertOptions o;
  parseLidarDriver(lidar_driver, &o.driver);
  o.scan_period_s = scan_duration_s;
  o.time_margin_s = point_time_margin_s;
  return o;
}

std::string validate(const RegistrationConfig& c) {
  std::ostringstream e;
  e << validate(c.filter) << validate(c.map) << validate(c.guard);
  LidarDriver d;
  if (c.world_frame.empty()) e << "world_frame must not be empty; ";
  if (!parseLidarDriver(c.lidar_driver, &d))
    e << "lidar_driver must be auto, velodyne, ouster_example1, ouster_example2, ouster_ros or "
         "livox_ros_driver2 (got '"
      << c.lidar_driver << "'); ";
  if (!(c.scan_duration_s > 0.0 && c.scan_duration_s < 1.0))
    e << "scan_duration_s must be in (0, 1) s (deskew: false switches de-skew off); ";
  if (!(c.point_time_margin_s >= 0.0 && c.point_time_margin_s < 1.0))
    e << "point_time_margin_s must be in [0, 1) s; ";
  if (!(c.evaluation_period_s > 0.0)) e << "evaluation_period_s must be > 0 s; ";
  if (!(c.tf_timeout_s >= 0.0 && c.tf_timeout_s < 5.0)) e << "tf_timeout_s must be in [0, 5) s; ";
  if (!(c.recent_window_s > 0.0 && c.recent_window_s <= 60.0))
    e << "recent_window_s must be in (0, 60] s; ";
  if (!(c.recent_leaf_m > 0.0 && c.recent_leaf_m <= 5.0))
    e << "recent_leaf_m must be in (0, 5] m; ";
  return e.str();
}

std::string validate(const PipelineConfig& c) {
  std::ostringstream e;
  e << validate(c.registration) << validate(c.ground) << validate(c.clustering)
    << validate(c.matcher);
  return e.str();
}

ScanRegistrar::ScanRegistrar(const RegistrationConfig& cfg)
    : cfg_(cfg),
      convert_(cfg.convertOptions()),
      guard_(cfg.guard),
      map_(cfg.map),
      recent_(cfg.recent_window_s, cfg.recent_leaf_m),
      schedule_(cfg.evaluation_period_s) {}

void ScanRegistrar::reset() {
  map_.clear();
  recent_.clear();
  schedule_.reset();
}

ScanResult ScanRegistrar::refuse(ScanResult r, ScanVerdict v, const std::string& detail,
                                 bool counted) {
  if (!counted) guard_.countRefusal(v);
  r.verdict = v;
  r.detail = std::string(toString(v)) + (detail.empty() ? "" : ": " + detail);
  last_refusal_detail_ = r.detail;
  return r;
}

ScanResult ScanRegistrar::prepare(const RawCloud& cloud, double clock_now_s, const TfLookup& lookup,
                                  ScanInput* in) {
  ScanResult r;
  const double stamp = cloud.stamp_s;
  // The clock, then the stamp (a confirmed time jump clears the state first).
  const ScanVerdict v = guard_.check(stamp, clock_now_s, &r.time_jumped);
  if (r.time_jumped) reset();
  if (v != ScanVerdict::kAccept) {
    std::ostringstream d;
    d.precision(3);
    d << std::fixed << "stamp " << stamp << ", clock " << clock_now_s;
    return refuse(r, v, d.str(), true);
  }
  // Full layout validation before anything is read; point times as lidar_driver defines them.
  r.conversion =
      convertCloud(cloud.layout, cloud.data, cloud.data_size, stamp, convert_, &points_, &times_);
  const ConvertResult& conv = r.conversion;
  if (!conv.error.empty()) return refuse(r, ScanVerdict::kBadLayout, conv.error, false);
  if (!conv.profile_note.empty() && profile_notes_.insert(conv.profile_note).second)
    r.new_profile_note = conv.profile_note;
  time_field_ = conv.hasTime() ? conv.time_field + " (" + toString(conv.unit) + ")" : "none";
  time_out_of_scan_ += conv.time_out_of_scan;
  const bool has_time = conv.hasTime() && cfg_.deskew;
  // Any valid point at all (stops at the first one: no extra pass over the scan; the map's
  // insert filters each point again).
  if (std::none_of(points_.begin(), points_.end(), [](const pcl::PointXYZ& q) {
        return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
               !(q.x == 0.f && q.y == 0.f && q.z == 0.f);
      }))
    return refuse(r, ScanVerdict::kNoValidPoints,
                  std::to_string(points_.size()) + " points, none valid", false);
  const std::string& frame = cloud.frame_id;
  const std::string& world = cfg_.world_frame;
  *in = ScanInput();
  std::string error;
  if (!lookup(world, frame, 0.0, false, cfg_.tf_timeout_s, &in->T_world_sensor_start, &error))
    return refuse(r, ScanVerdict::kNoTf, world + " <- " + frame + ": " + error, false);
  // De-skew over the span of this scan's point times (either sign around the stamp).
  in->T_world_sensor_end = in->T_world_sensor_start;
  if (has_time && conv.time_max_s > conv.time_min_s &&
      lookup(world, frame, conv.time_min_s, false, cfg_.tf_timeout_s, &in->T_world_sensor_start,
             &error) &&
      lookup(world, frame, conv.time_max_s, false, cfg_.tf_timeout_s, &in->T_world_sensor_end,
             &error)) {
    in->time_start_s = float(conv.time_min_s);
    in->time_end_s = float(conv.time_max_s);
    r.deskewed = true;
  } else if (has_time) {
    ++scans_not_deskewed_;  // the pose at the stamp for every point
    lookup(world, frame, 0.0, false, 0.0, &in->T_world_sensor_start, &error);
    in->T_world_sensor_end = in->T_world_sensor_start;
  }
  if (!cfg_.body_frame.empty() &&
      !lookup(cfg_.body_frame, frame, 0.0, true, 0.0, &in->T_body_sensor, &error)) {
    r.body_tf_missing = true;
    in->T_body_sensor.setIdentity();
  }
  in->points = &points_;
  in->point_time_s = conv.hasTime() ? &times_ : nullptr;  // NaN (out-of-scan) times dropped
  return r;
}

void ScanRegistrar::commit(const ScanInput& scan, double stamp_s, ScanResult* r, bool into_map) {
  if (into_map) {
    pcl::PointCloud<pcl::PointXYZ> world;
    ScanInput in = scan;
    const bool thinned = recent_.sameCells(map_);  // the map thins the scan while inserting it
    (thinned ? in.first_in_voxel_out : in.world_points_out) = &world;
    r->stats = map_.insertScan(in, cfg_.filter);
    recent_.add(stamp_s, std::move(world), thinned);
  }
  guard_.accepted(stamp_s);
  ++scans_;
  r->evaluation_due = schedule_.take(stamp_s);
}

ScanResult ScanRegistrar::addScan(const RawCloud& cloud, double clock_now_s,
                                  const TfLookup& lookup) {
  ScanInput in;
  ScanResult r = prepare(cloud, clock_now_s, lookup, &in);
  if (r.accepted()) commit(in, cloud.stamp_s, &r);
  return r;
}

ScanResult ScanRegistrar::addConverted(const ScanInput& in, double stamp_s, double clock_now_s) {
  ScanResult r;
  const ScanVerdict v = guard_.check(stamp_s, clock_now_s, &r.time_jumped);
  if (r.time_jumped) reset();
  if (v != ScanVerdict::kAccept) return refuse(r, v, "", true);
  commit(in, stamp_s, &r);
  return r;
}

}  // namespace turbine_matching
