// make_bag: writes a scenario's bag (points, /tf, /tf_static, true pose) and FILE.truth.yaml.
// A thin shell: every number comes from turbine_sim::Simulation; this file only converts to
// messages and writes them with the rosbag C++ API (no roscore needed).
//
//   rosrun turbine_sim make_bag --scenario NAME_OR_YAML --out FILE.bag [--seed N]
//       [--duration-s T] [--compression lz4|bz2|none]
#include <geometry_msgs/PoseStamped.h>
#include <ros/package.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>

#include "turbine_sim/cloud_packing.h"
#include "turbine_sim/simulation.h"

namespace {

using turbine_sim::Scenario;
using turbine_sim::Simulation;

void usage() {
  std::fprintf(stderr,
               "usage: make_bag --scenario NAME_OR_YAML --out FILE.bag [--seed N] "
               "[--duration-s T] [--compression lz4|bz2|none]\n"
               "  writes FILE.bag and FILE.truth.yaml; NAME is a file in turbine_sim/scenarios\n");
}

std::string scenarioDir() {
  const std::string pkg = ros::package::getPath("turbine_sim");
  return pkg.empty() ? std::string(TURBINE_SIM_SOURCE_DIR "/scenarios") : pkg + "/scenarios";
}

/// Eigen pose -> TF message (tf2_eigen), the transform part only.
geometry_msgs::Transform transformMsg(const Eigen::Isometry3d& T) {
  return tf2::eigenToTransform(T).transform;
}

/// Bag times need 16 significant digits; a fixed format also keeps them floats in YAML.
std::string timeStr(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

void emitPose4(YAML::Emitter* e, const char* key, const Eigen::Vector4d& p) {
  *e << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << p[0] << p[1] << p[2]
     << p[3] << YAML::EndSeq;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario_arg, out, compression = "lz4";
  long long seed = -1;
  double max_duration_s = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "make_bag: %s needs a value\n", a.c_str());
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "--scenario") {
        scenario_arg = next();
      } else if (a == "--out") {
        out = next();
      } else if (a == "--seed") {
        seed = std::stoll(next());
      } else if (a == "--duration-s") {
        max_duration_s = std::stod(next());
      } else if (a == "--compression") {
        compression = next();
      } else if (a == "-h" || a == "--help") {
        usage();
        return 0;
      } else {
        std::fprintf(stderr, "make_bag: unknown argument '%s'\n", a.c_str());
        usage();
        return 2;
      }
    } catch (const std::exception&) {
      std::fprintf(stderr, "make_bag: bad value for %s\n", a.c_str());
      return 2;
    }
  }
  if (scenario_arg.empty() || out.empty()) {
    usage();
    return 2;
  }
  if (seed < -1 || (max_duration_s != -1 && !(max_duration_s > 0)) ||
      (compression != "lz4" && compression != "bz2" && compression != "none")) {
    std::fprintf(stderr,
                 "make_bag: --seed must be >= 0, --duration-s > 0, --compression one of "
                 "lz4, bz2, none\n");
    return 2;
  }

  Scenario sc;
  try {
    sc = turbine_sim::loadScenario(scenario_arg, scenarioDir());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_bag: bad scenario: %s\n", e.what());
    return 1;
  }
  if (seed >= 0) sc.seed = static_cast<uint64_t>(seed);
  const Simulation sim(sc);
  const turbine_sim::LidarModel& lidar = sim.lidar();
  const double duration = max_duration_s > 0 ? std::min(max_duration_s, sim.flight().duration())
                                             : sim.flight().duration();
  const size_t n_scans =
      std::min(sim.numScans(), static_cast<size_t>(std::floor(duration / lidar.scan_period_s)));

  rosbag::Bag bag;
  try {
    bag.open(out, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_bag: cannot open '%s': %s\n", out.c_str(), e.what());
    return 1;
  }
  bag.setCompression(compression == "lz4"   ? rosbag::compression::LZ4
                     : compression == "bz2" ? rosbag::compression::BZ2
                                            : rosbag::compression::Uncompressed);
  const double t0 = sc.start_time;
  auto stamp = [t0](double t) { return ros::Time(t0 + t); };

  // /tf_static, latched like a static_transform_publisher's.
  {
    tf2_msgs::TFMessage m;
    geometry_msgs::TransformStamped ts;
    ts.header.stamp = stamp(0);
    ts.header.frame_id = "base_link";
    ts.child_frame_id = lidar.frame_id;
    ts.transform = transformMsg(sim.T_base_sensor());
    m.transforms.push_back(ts);
    auto header = boost::make_shared<ros::M_string>();
    (*header)["callerid"] = "/turbine_sim_make_bag";
    (*header)["latching"] = "1";
    (*header)["type"] = ros::message_traits::datatype(m);
    (*header)["md5sum"] = ros::message_traits::md5sum(m);
    (*header)["message_definition"] = ros::message_traits::definition(m);
    bag.write("/tf_static", stamp(0), m, header);
  }

  const turbine_sim::Odometry& odo = sim.odometry();
  size_t next_tf = 0;
  auto write_tf_until = [&](double t_limit) {
    while (next_tf < odo.numSamples() && odo.sampleTime(next_tf) <= t_limit + 1e-9) {
      const double t = odo.sampleTime(next_tf);
      tf2_msgs::TFMessage m;
      geometry_msgs::TransformStamped ts;
      ts.header.stamp = stamp(t);
      ts.header.frame_id = "world";
      ts.child_frame_id = "base_link";
      ts.transform = transformMsg(sim.T_world_base_odom_sample(next_tf));
      m.transforms.push_back(ts);
      bag.write("/tf", stamp(t), m);
      geometry_msgs::PoseStamped truth;
      truth.header = ts.header;
      const geometry_msgs::Transform tt = transformMsg(sim.T_world_base_true(t));
      truth.pose.position.x = tt.translation.x;
      truth.pose.position.y = tt.translation.y;
      truth.pose.position.z = tt.translation.z;
      truth.pose.orientation = tt.rotation;
      bag.write("/sim/base_link_pose_true", stamp(t), truth);
      ++next_tf;
    }
  };

  turbine_sim::PoseAverager apparent;
  turbine_sim::Scan scan;
  sensor_msgs::PointCloud2 cloud;
  double gen_s = 0;
  size_t total_points = 0;
  for (size_t k = 0; k < n_scans; ++k) {
    // CPU time of this thread (the machine may be shared: wall time would measure the others).
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    sim.scan(k, &scan);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    gen_s += (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
    const double t_arrival = scan.t_start_s + lidar.scan_period_s;
    write_tf_until(t_arrival);
    turbine_sim::packCloud(lidar, scan, &cloud);
    cloud.header.stamp = stamp(scan.t_start_s);
    cloud.header.seq = static_cast<uint32_t>(k);
    bag.write(lidar.topic, stamp(t_arrival), cloud);
    total_points += scan.valid_count;
    if (scan.turbine_hits >= 30) {
      apparent.add(turbine_sim::apparentTurbinePose(sim, scan.t_start_s + lidar.scan_period_s / 2),
                   static_cast<double>(scan.turbine_hits));
    }
  }
  write_tf_until(duration);
  const double end_time = t0 + std::max(duration, n_scans * lidar.scan_period_s);
  bag.close();

  // Truth file beside the bag.
  std::string truth_path = out;
  if (truth_path.size() > 4 && truth_path.compare(truth_path.size() - 4, 4, ".bag") == 0) {
    truth_path.resize(truth_path.size() - 4);
  }
  truth_path += ".truth.yaml";
  const Eigen::Vector4d pose_true = turbine_sim::toPose4(sim.T_world_turbine());
  const Eigen::Vector4d pose_apparent = apparent.empty() ? pose_true : apparent.mean();
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  e << YAML::BeginMap;
  e << YAML::Key << "scenario" << YAML::Value << sc.name;
  e << YAML::Key << "seed" << YAML::Value << sc.seed;
  e << YAML::Key << "sensor" << YAML::Value << lidar.name;
  e << YAML::Key << "points_topic" << YAML::Value << lidar.topic;
  e << YAML::Key << "sensor_frame" << YAML::Value << lidar.frame_id;
  e << YAML::Key << "odom_frame" << YAML::Value << "world";
  e << YAML::Key << "base_frame" << YAML::Value << "base_link";
  e << YAML::Key << "true_pose_topic" << YAML::Value << "/sim/base_link_pose_true";
  e << YAML::Key << "start_time" << YAML::Value << timeStr(t0);
  e << YAML::Key << "end_time" << YAML::Value << timeStr(end_time);
  e << YAML::Key << "climb_end_time" << YAML::Value << timeStr(t0 + sim.flight().climbEnd());
  e << YAML::Key << "num_scans" << YAML::Value << n_scans;
  emitPose4(&e, "turbine_pose_world", pose_true);
  emitPose4(&e, "turbine_pose_world_apparent", pose_apparent);
  e << YAML::Key << "apparent_pose_scans_weight" << YAML::Value << apparent.weight();
  const turbine_sim::TurbineParams& t = sc.turbine;
  e << YAML::Key << "hub_height" << YAML::Value << t.hub_height;
  e << YAML::Key << "rotor_radius" << YAML::Value << t.rotor_radius;
  e << YAML::Key << "rotor_width" << YAML::Value << t.rotor_width;
  e << YAML::Key << "rotor_overhang" << YAML::Value << t.rotor_overhang;
  e << YAML::Key << "rotor_tilt_deg" << YAML::Value << t.rotor_tilt_deg;
  e << YAML::Key << "tower_diameter_foot" << YAML::Value << t.tower_diameter_foot;
  e << YAML::Key << "tower_diameter_top" << YAML::Value << t.tower_diameter_top;
  e << YAML::Key << "nacelle_length" << YAML::Value << t.nacelle_length;
  e << YAML::Key << "nacelle_width" << YAML::Value << t.nacelle_width;
  e << YAML::Key << "nacelle_height" << YAML::Value << t.nacelle_height;
  e << YAML::Key << "hub_diameter" << YAML::Value << t.hub_diameter;
  e << YAML::Key << "blade_chord_root" << YAML::Value << t.blade_chord_root;
  e << YAML::Key << "blade_chord_tip" << YAML::Value << t.blade_chord_tip;
  e << YAML::Key << "blade_pitch_deg" << YAML::Value << t.blade_pitch_deg;
  e << YAML::Key << "rpm" << YAML::Value << t.rpm;
  e << YAML::Key << "blade_angle_at_start_deg" << YAML::Value << t.blade_angle_at_start_deg;
  // The same rotor in turbine_matching/RotorState's convention (about +x of the rotor from the
  // rotor plane's "up", right-hand rule: the simulator's clockwise-from-the-front rpm > 0 is a
  // negative angular velocity), so consumers compare without re-deriving the sign.
  e << YAML::Key << "rotor_direction" << YAML::Value
    << (t.rpm > 0   ? "clockwise_from_front"
        : t.rpm < 0 ? "counter_clockwise_from_front"
                    : "stopped");
  e << YAML::Key << "rotor_angular_velocity_rad_s" << YAML::Value << -t.rpm * 2 * M_PI / 60;
  {
    const double pitch = 2 * M_PI / 3;
    double az = std::fmod(-t.blade_angle_at_start_deg * M_PI / 180, pitch);
    if (az < 0) az += pitch;
    e << YAML::Key << "blade_azimuth_at_start_rad" << YAML::Value << (az >= pitch ? 0.0 : az);
  }
  e << YAML::Key << "range_noise_m" << YAML::Value << sc.lidar.range_noise_m;
  e << YAML::Key << "dropout_prob" << YAML::Value << sc.lidar.dropout_prob;
  emitPose4(&e, "takeoff_pose_world", turbine_sim::toPose4(sim.T_world_base_true(0)));
  const Eigen::Isometry3d& Tbs = sim.T_base_sensor();
  e << YAML::Key << "T_base_sensor_xyz_rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq
    << Tbs.translation().x() << Tbs.translation().y() << Tbs.translation().z() << 0.0
    << sc.lidar.mount_pitch_deg * M_PI / 180.0 << 0.0 << YAML::EndSeq;
  const turbine_sim::OdometryParams& o = sc.odometry;
  e << YAML::Key << "odometry" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "drift" << YAML::Value
    << (o.enabled &&
        (o.position_random_walk_m_per_sqrt_s > 0 || o.vertical_random_walk_m_per_sqrt_s > 0 ||
         o.yaw_random_walk_deg_per_sqrt_s > 0 || o.yaw_bias_deg != 0));
  e << YAML::Key << "enabled" << YAML::Value << o.enabled;
  e << YAML::Key << "rate_hz" << YAML::Value << o.rate_hz;
  e << YAML::Key << "position_random_walk_m_per_sqrt_s" << YAML::Value
    << o.position_random_walk_m_per_sqrt_s;
  e << YAML::Key << "vertical_random_walk_m_per_sqrt_s" << YAML::Value
    << o.vertical_random_walk_m_per_sqrt_s;
  e << YAML::Key << "yaw_random_walk_deg_per_sqrt_s" << YAML::Value
    << o.yaw_random_walk_deg_per_sqrt_s;
  e << YAML::Key << "yaw_bias_deg" << YAML::Value << o.yaw_bias_deg;
  e << YAML::Key << "position_noise_m" << YAML::Value << o.position_noise_m;
  e << YAML::Key << "yaw_noise_deg" << YAML::Value << o.yaw_noise_deg;
  e << YAML::EndMap;
  // Everything that is not the turbine and must never become the TF, in world coordinates.
  e << YAML::Key << "distractors" << YAML::Value << YAML::BeginSeq;
  auto distractor = [&](const char* type, double x, double y, double height) {
    const Eigen::Vector3d w = sim.T_world_turbine() * Eigen::Vector3d(x, y, 0);
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << type << YAML::Key
      << "x" << YAML::Value << w.x() << YAML::Key << "y" << YAML::Value << w.y() << YAML::Key
      << "height" << YAML::Value << height << YAML::EndMap;
  };
  for (const auto& m : sc.clutter.masts)
    distractor(m.type == "pole" ? "pole" : "mast", m.x, m.y, m.height);
  for (const auto& b : sc.clutter.buildings) distractor("building", b.x, b.y, b.height);
  for (const auto& tr : sc.clutter.trees) distractor("tree", tr.x, tr.y, tr.height);
  for (const auto& b : sc.clutter.bushes) distractor("bush", b.x, b.y, b.radius);
  e << YAML::EndSeq;
  e << YAML::EndMap;
  std::ofstream f(truth_path);
  f << "# Ground truth of " << out << " (docs/CONTRACTS.md section 4). Poses: [x, y, z, yaw] in\n"
    << "# m, m, m, rad: the turbine frame in world.\n"
    << e.c_str() << "\n";
  if (!f) {
    std::fprintf(stderr, "make_bag: cannot write '%s'\n", truth_path.c_str());
    return 1;
  }
  f.close();
  std::ifstream sz(out, std::ios::binary | std::ios::ate);
  const double mb = static_cast<double>(sz.tellg()) / 1e6;
  std::printf(
      "make_bag: %s: scenario %s seed %llu, %zu scans (%s), %.1f s, %.1f points/scan, "
      "%.2f ms CPU/scan, %.1f MB (%s)\n",
      out.c_str(), sc.name.c_str(), static_cast<unsigned long long>(sc.seed), n_scans,
      lidar.name.c_str(), end_time - t0,
      n_scans ? static_cast<double>(total_points) / n_scans : 0.0,
      n_scans ? 1e3 * gen_s / n_scans : 0.0, mb, compression.c_str());
  std::printf("make_bag: truth %s\n", truth_path.c_str());
  return 0;
}
