// Offline evaluation of the rotor estimator on a simulator bag (no roscore): the scans registered
// and de-skewed as the map builder does, the turbine pose from the matching pipeline (default; as
// the running stage gets it: only once accepted) or from the truth file, the estimator run at the
// stage's publication period, every estimate scored against the truth file's rotor.
//
//   rosrun turbine_matching rotor_bag --bag FILE.bag --config config/matching.yaml
//       [--truth FILE.truth.yaml] [--pose matched|apparent|true] [--json OUT.json] [--verbose]
//
// Prints `key: value` lines: first_accept_s, first_valid_s, valid_after_accept_s, the max and rms
// |rpm error| and azimuth error over the valid estimates, the final estimate.
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>

#include "../src/ros/cloud_conversion.h"
#include "param_loader/strict_cli.h"
#include "turbine_matching/config_keys.h"
#include "turbine_matching/rotor_estimator.h"
#include "yaml_source.h"

using namespace turbine_matching;

namespace {

/// One section of config/matching.yaml; `strict`: a missing key is an error (the rotor section has
/// no defaults in code), otherwise the struct's value stays.
using tools::YamlSource;

Pose4D poseOf(const YAML::Node& n) {
  return Pose4D{n[0].as<double>(), n[1].as<double>(), n[2].as<double>(), n[3].as<double>()};
}

void usage() {
  std::cerr << "usage: rotor_bag --bag FILE.bag --config matching.yaml [--truth FILE.truth.yaml]\n"
               "                 [--pose matched|apparent|true] [--json OUT.json] [--verbose]\n";
}

double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

struct Stats {
  double max = 0, sum = 0, sum2 = 0;
  long n = 0;
  void add(double v) {
    max = std::max(max, v);
    sum += v;
    sum2 += v * v;
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum2 / double(n)) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  std::string bag_path, truth_path, config_path, pose_mode = "matched", json;
  bool verbose = false;
  try {  // strict flags (param_loader/strict_cli.h); --json checked writable before any work
    namespace cli = param_loader::cli;
    cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("--bag"))
        bag_path = args.text();
      else if (args.is("--truth"))
        truth_path = args.text();
      else if (args.is("--config"))
        config_path = args.text();
      else if (args.is("--pose"))
        pose_mode = args.choice({"matched", "apparent", "true"});
      else if (args.is("--json"))
        json = args.output();
      else if (args.is("--verbose"))
        verbose = true;
      else
        args.unknown();
    }
    if (bag_path.empty() || config_path.empty())
      throw cli::UsageError("--bag and --config are required");
  } catch (const param_loader::cli::UsageError& e) {
    const int status = param_loader::cli::usageError("rotor_bag", e);
    usage();
    return status;
  }
  if (truth_path.empty())
    truth_path =
        bag_path.substr(0, bag_path.size() - (bag_path.size() > 4 ? 4 : 0)) + ".truth.yaml";

  // ---- configuration (matching.yaml) and truth; the turbine dimensions come from the truth file
  PipelineConfig cfg;
  RotorEstimatorConfig rcfg;
  double publish_period_s = 0.25;
  YAML::Node truth;
  try {
    const YAML::Node root = YAML::LoadFile(config_path);
    YamlSource mb{root["map_builder"], "map_builder"}, gf{root["ground_filter"], "ground_filter"},
        cl{root["clusterer"], "clusterer"}, ma{root["matcher"], "matcher"},
        ro{root["rotor"], "rotor"};
    tools::ignoreNodeletOnlyKeys(&mb, &ma);
    // the match_bag keys of the map builder this tool does not use (it reads no conversion
    // options: the points are converted with the defaults of the bag's driver profile)
    mb.ignore({"scan_duration_s", "lidar_driver", "point_time_margin_s", "deskew",
               "recent_window_s", "recent_leaf_m"});
    ro.ignore({"turbine_frame", "turbine"});  // the rotor's dimensions come from the truth file
    loadFilter(mb, &cfg.filter);
    loadMap(mb, &cfg.map);
    loadGround(gf, &cfg.ground);
    loadClustering(cl, &cfg.clustering);
    loadMatcher(ma, &cfg.matcher);
    mb.get("publish_period_s", &cfg.evaluation_period_s);
    loadRotorEstimator(ro, &rcfg);
    ro.get("publish_period_s", &publish_period_s);
    const std::string errs = tools::allErrors({&mb, &gf, &cl, &ma, &ro}, validate(rcfg));
    if (!errs.empty()) {
      std::cerr << "rotor_bag: bad config " << config_path << ": " << errs << "\n";
      return 2;
    }
    truth = YAML::LoadFile(truth_path);
    TurbineDimensions& d = cfg.matcher.turbine;
    d.hub_height = truth["hub_height"].as<double>();
    d.rotor_radius = truth["rotor_radius"].as<double>();
    d.rotor_width = truth["rotor_width"].as<double>();
    d.rotor_overhang = truth["rotor_overhang"].as<double>();
    d.rotor_tilt_deg = truth["rotor_tilt_deg"].as<double>();
    d.tower_diameter_foot = truth["tower_diameter_foot"].as<double>();
    d.tower_diameter_top = truth["tower_diameter_top"].as<double>();
    if (truth["nacelle_length"]) d.nacelle_length = truth["nacelle_length"].as<double>();
    if (truth["nacelle_width"]) d.nacelle_width = truth["nacelle_width"].as<double>();
    if (truth["nacelle_height"]) d.nacelle_height = truth["nacelle_height"].as<double>();
  } catch (const YAML::Exception& e) {
    std::cerr << "rotor_bag: cannot read YAML: " << e.what() << "\n";
    return 1;
  }
  const std::string bad = validate(cfg);
  if (!bad.empty()) {
    std::cerr << "rotor_bag: invalid configuration: " << bad << "\n";
    return 1;
  }
  const double start = truth["start_time"].as<double>();
  // The truth rotor in RotorState's convention (older truth files: from the simulator's).
  const double w_true = truth["rotor_angular_velocity_rad_s"]
                            ? truth["rotor_angular_velocity_rad_s"].as<double>()
                            : -truth["rpm"].as<double>() * 2 * M_PI / 60;
  const double az0_true = truth["blade_azimuth_at_start_rad"]
                              ? truth["blade_azimuth_at_start_rad"].as<double>()
                              : -truth["blade_angle_at_start_deg"].as<double>() * M_PI / 180;
  const std::string world = truth["odom_frame"] ? truth["odom_frame"].as<std::string>() : "world";
  const std::string base =
      truth["base_frame"] ? truth["base_frame"].as<std::string>() : "base_link";
  const std::string topic = truth["points_topic"].as<std::string>();

  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "rotor_bag: cannot open " << bag_path << ": " << e.what() << "\n";
    return 1;
  }
  tf2::BufferCore tfb(ros::Duration(1e6));
  {
    rosbag::View v(bag, rosbag::TopicQuery(std::vector<std::string>{"/tf", "/tf_static"}));
    for (const auto& m : v) {
      auto tfm = m.instantiate<tf2_msgs::TFMessage>();
      if (!tfm) continue;
      for (const auto& t : tfm->transforms)
        tfb.setTransform(t, "bag", m.getTopic() == "/tf_static");
    }
  }

  Pipeline pipeline(cfg);
  DeskewedScan ds;
  VoxelMap deskewer(cfg.map);  // the map builder's registration, for its de-skewed points
  deskewer.setDeskewedOutput(&ds);
  RotorEstimator rotor(rcfg, cfg.matcher.turbine);
  if (pose_mode != "matched")
    rotor.setTurbinePose(
        poseOf(truth[pose_mode == "true" ? "turbine_pose_world" : "turbine_pose_world_apparent"])
            .isometry());
  pcl::PointCloud<pcl::PointXYZ> pts;
  std::vector<float> times;
  std::vector<double> abs_times;
  double first_accept = -1, first_valid = -1, last_pub = -1e300, last_eval = -1e300;
  bool accepted = pose_mode != "matched";
  if (accepted) first_accept = start;
  Stats rpm_err, az_err, add_ms, est_ms;  // errors; CPU ms of addScan / estimate
  long estimates = 0, valid_estimates = 0, invalid_after_valid = 0, scans = 0;
  // the rotor stage's buffers: its window, the de-skewed scan it is fed and its absolute times
  std::size_t peak_rotor_bytes = 0;
  RotorEstimate last;
  double last_true_az = 0;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const auto& m : view) {
    auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) continue;
    // the map builder's conversion (cloud_layout.h: point times as the driver defines them)
    const ConvertResult conv = convertMsg(*msg, ConvertOptions(), &pts, &times);
    if (!conv.error.empty()) continue;
    const bool has_time = conv.hasTime();
    ScanInput in;
    try {
      const auto at = [&](double dt) {
        return tf2::transformToEigen(tfb.lookupTransform(world, msg->header.frame_id,
                                                         msg->header.stamp + ros::Duration(dt)))
            .cast<float>();
      };
      in.T_world_sensor_start = at(has_time ? conv.time_min_s : 0.0);
      in.T_world_sensor_end = has_time ? at(conv.time_max_s) : in.T_world_sensor_start;
      if (has_time) {
        in.time_start_s = float(conv.time_min_s);
        in.time_end_s = float(conv.time_max_s);
      }
      in.T_body_sensor =
          tf2::transformToEigen(tfb.lookupTransform(base, msg->header.frame_id, ros::Time(0)))
              .cast<float>();
    } catch (const tf2::TransformException&) {
      continue;
    }
    in.points = &pts;
    in.point_time_s = has_time ? &times : nullptr;
    const double stamp = msg->header.stamp.toSec();
    ++scans;
    if (pose_mode == "matched") {
      pipeline.addScan(in, stamp);
      if (stamp - last_eval >= cfg.evaluation_period_s) {
        last_eval = stamp;
        PipelineResult r;
        pipeline.evaluate(stamp, &r);
        if (r.evaluation.accepted) {
          if (!accepted) first_accept = stamp;
          accepted = true;
          rotor.setTurbinePose(r.evaluation.T_world_turbine.isometry());
        }
      }
    }
    if (!accepted) continue;
    deskewer.insertScan(in, cfg.filter);
    if (deskewer.size() > 200000) deskewer.clear();  // only its de-skewed output is used
    abs_times.resize(ds.time_s.size());
    for (std::size_t i = 0; i < ds.time_s.size(); ++i) abs_times[i] = stamp + ds.time_s[i];
    const double c0 = threadCpuMs();
    rotor.addScan(ds.points_world, abs_times);
    add_ms.add(threadCpuMs() - c0);
    peak_rotor_bytes =
        std::max(peak_rotor_bytes,
                 rotor.memoryBytes() + ds.points_world.points.capacity() * sizeof(pcl::PointXYZ) +
                     ds.time_s.capacity() * sizeof(float) + abs_times.capacity() * sizeof(double));
    if (stamp - last_pub < publish_period_s) continue;
    last_pub = stamp;
    const double c1 = threadCpuMs();
    const RotorEstimate e = rotor.estimate();
    est_ms.add(threadCpuMs() - c1);
    ++estimates;
    last = e;
    const double az_true = wrapBladeAzimuth(az0_true + w_true * (e.stamp_s - start));
    last_true_az = az_true;
    if (verbose)
      std::fprintf(stderr,
                   "t=%6.2f %s omega %+.4f (true %+.4f) az %6.2f (true %6.2f) deg std %.4f/%.3f "
                   "obs %u/%u inl %.2f peak %.2f rms %.3f m %s\n",
                   e.stamp_s - start, e.valid ? "VALID  " : "invalid", e.angular_velocity_rad_s,
                   w_true, e.blade_azimuth_rad * 180 / M_PI, az_true * 180 / M_PI,
                   e.angular_velocity_std_rad_s, e.blade_azimuth_std_rad * 180 / M_PI,
                   e.blade_observations, e.sightings, e.inlier_fraction, e.peak_ratio,
                   e.residual_rms_m, e.why.c_str());
    if (e.valid) {
      if (first_valid < 0) first_valid = stamp;
      ++valid_estimates;
      rpm_err.add(std::fabs(e.angular_velocity_rad_s - w_true) * 60 / (2 * M_PI));
      az_err.add(bladeAzimuthDiff(e.blade_azimuth_rad, az_true) * 180 / M_PI);
    } else if (first_valid >= 0) {
      ++invalid_after_valid;
    }
  }
  const double true_rpm = std::fabs(w_true) * 60 / (2 * M_PI);
  const double rpm_bar = std::max(0.01 * true_rpm, 0.1);
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "scenario: " << truth["scenario"].as<std::string>()
      << "\nsensor: " << truth["sensor"].as<std::string>() << "\npose: " << pose_mode
      << "\nscans: " << scans << "\ntrue_rpm: " << true_rpm
      << "\ntrue_angular_velocity_rad_s: " << w_true
      << "\nfirst_accept_s: " << (first_accept >= 0 ? first_accept - start : -1.0)
      << "\nfirst_valid_s: " << (first_valid >= 0 ? first_valid - start : -1.0)
      << "\nvalid_after_accept_s: "
      << (first_valid >= 0 && first_accept >= 0 ? first_valid - first_accept : -1.0)
      << "\nestimates: " << estimates << "\nvalid_estimates: " << valid_estimates
      << "\ninvalid_after_valid: " << invalid_after_valid << "\nmax_rpm_error: " << rpm_err.max
      << "\nrms_rpm_error: " << rpm_err.rms() << "\nrpm_error_bar: " << rpm_bar
      << "\nmax_azimuth_error_deg: " << az_err.max << "\nrms_azimuth_error_deg: " << az_err.rms()
      << "\nfinal_valid: " << (last.valid ? "true" : "false") << "\nfinal_rpm: " << last.rpm
      << "\nfinal_angular_velocity_rad_s: " << last.angular_velocity_rad_s
      << "\nfinal_azimuth_deg: " << last.blade_azimuth_rad * 180 / M_PI
      << "\nfinal_true_azimuth_deg: " << last_true_az * 180 / M_PI
      << "\nfinal_blade_observations: " << last.blade_observations
      << "\ncpu_ms_add_scan_mean: " << (add_ms.n ? add_ms.sum / double(add_ms.n) : 0.0)
      << "\ncpu_ms_estimate_mean: " << (est_ms.n ? est_ms.sum / double(est_ms.n) : 0.0)
      << "\ncpu_ms_estimate_max: " << est_ms.max
      << "\npeak_rotor_buffers_MiB: " << double(peak_rotor_bytes) / (1 << 20)
      << "\nfinal_why: " << (last.why.empty() ? "-" : last.why) << "\nmeets_bars: "
      << (first_valid >= 0 && first_valid - first_accept <= 10.0 && rpm_err.max <= rpm_bar &&
                  az_err.max <= 5.0 && (true_rpm > 0 || rpm_err.max < 0.2)
              ? "true"
              : "false")
      << "\n";
  std::cout << out.str();
  if (!json.empty()) {
    std::ofstream j(json);
    j << "{";
    std::istringstream lines(out.str());
    std::string line;
    bool first = true;
    while (std::getline(lines, line)) {
      const auto c = line.find(": ");
      const std::string k = line.substr(0, c), v = line.substr(c + 2);
      const bool num = !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) ||
                                      (v[0] == '-' && v.size() > 1));
      const bool boolean = v == "true" || v == "false";
      j << (first ? "" : ", ") << "\"" << k << "\": " << (num || boolean ? v : "\"" + v + "\"");
      first = false;
    }
    j << "}\n";
  }
  return 0;
}
