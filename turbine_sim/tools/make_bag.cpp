// make_bag: writes a scenario's bag (points, /tf, /tf_static, true pose) and FILE.truth.yaml.
// A thin shell: every number comes from turbine_sim::Simulation; this file only converts to
// messages and writes them with the rosbag C++ API (no roscore needed).
//
//   rosrun turbine_sim make_bag --scenario NAME_OR_YAML --out FILE.bag [--seed N]
//       [--duration-s T] [--compression lz4|bz2|none] [--frame-prefix P] [--odometry-topic T]
//   --frame-prefix red/: frames red/map (instead of world), red/base_link, red/<sensor frame>,
//     topics /red/<points topic> (a namespaced UAV); --odometry-topic T: the odometry as
//     nav_msgs/Odometry on T instead of TF world -> base_link on /tf.
#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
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
#include <limits>
#include <string>

#include "param_loader/strict_cli.h"
#include "turbine_sim/cloud_packing.h"
#include "turbine_sim/simulation.h"

namespace {

using turbine_sim::Scenario;
using turbine_sim::Simulation;

constexpr const char* kUsage =
    "usage: make_bag --scenario NAME_OR_YAML --out FILE.bag [--seed N] [--duration-s T] "
    "[--compression lz4|bz2|none]\n"
    "                [--frame-prefix P] [--odometry-topic T]\n"
    "  writes FILE.bag and FILE.truth.yaml; NAME is a file in turbine_sim/scenarios;\n"
    "  --seed >= 0 overrides the scenario's seed; --duration-s > 0 cuts the flight (s);\n"
    "  --frame-prefix red/ names the frames red/map, red/base_link, red/<sensor> and the points\n"
    "  topic /red/<topic>; --odometry-topic T writes nav_msgs/Odometry on T instead of /tf\n";

/// FILE.bag -> FILE.truth.yaml (docs/CONTRACTS.md section 4).
std::string truthPath(std::string out) {
  if (out.size() > 4 && out.compare(out.size() - 4, 4, ".bag") == 0) out.resize(out.size() - 4);
  return out + ".truth.yaml";
}

struct Options {
  std::string scenario, out, compression = "lz4";
  std::string frame_prefix;    ///< "red/": a namespaced UAV's frames and points topic
  std::string odometry_topic;  ///< non-empty: nav_msgs/Odometry there instead of /tf
  long long seed = -1;         ///< -1: the scenario's own seed
  double max_duration_s = -1;  ///< -1: the whole flight
  bool help = false;
};

/// Strict: every value whole and finite, in range; the outputs writable. Throws UsageError.
Options parseArgs(int argc, char** argv) {
  namespace cli = param_loader::cli;
  Options o;
  cli::Args args(argc, argv);
  while (args.next()) {
    if (args.is("-h") || args.is("--help")) {
      o.help = true;
      return o;
    } else if (args.is("--frame-prefix")) {
      o.frame_prefix = args.text();
    } else if (args.is("--odometry-topic")) {
      o.odometry_topic = args.text();
    } else if (args.is("--scenario")) {
      o.scenario = args.text();
    } else if (args.is("--out")) {
      o.out = args.output();
    } else if (args.is("--seed")) {
      o.seed = args.integer(0, std::numeric_limits<int64_t>::max());
    } else if (args.is("--duration-s")) {
      o.max_duration_s = args.number(param_loader::Range::above(0.0));
    } else if (args.is("--compression")) {
      o.compression = args.choice({"lz4", "bz2", "none"});
    } else {
      args.unknown();
    }
  }
  if (o.scenario.empty() || o.out.empty())
    throw cli::UsageError("--scenario and --out are required");
  cli::requireWritable("the truth file", truthPath(o.out));
  return o;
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

/// Everything one bag is made of: the scenario, its simulation, the names (--frame-prefix,
/// --odometry-topic) and the flight's extent (--duration-s).
struct BagPlan {
  const Scenario& sc;
  const Simulation& sim;
  std::string driver;                   ///< the scenario LiDAR's driver profile
  turbine_sim::DriverOutput out_topic;  ///< points topic and sensor frame (with the prefix)
  std::string prefix;                   ///< --frame-prefix
  std::string world_frame, base_frame;
  std::string odom_topic;  ///< empty: TF world -> base_link on /tf
  double t0;               ///< bag time of the scenario's t = 0
  double duration;         ///< s of flight written
  size_t n_scans;

  ros::Time stamp(double t) const { return ros::Time(t0 + t); }
};

BagPlan makePlan(const Scenario& sc, const Simulation& sim, const Options& opt) {
  const turbine_sim::LidarModel& lidar = sim.lidar();
  const double duration = opt.max_duration_s > 0
                              ? std::min(opt.max_duration_s, sim.flight().duration())
                              : sim.flight().duration();
  const size_t n_scans =
      std::min(sim.numScans(), static_cast<size_t>(std::floor(duration / lidar.scan_period_s)));
  const std::string driver = turbine_sim::lidarDriver(sc.lidar);
  const std::string& prefix = opt.frame_prefix;
  turbine_sim::DriverOutput out_topic = turbine_sim::driverOutput(driver);
  if (!prefix.empty()) {
    out_topic.frame_id = prefix + out_topic.frame_id;
    out_topic.topic = "/" + prefix + out_topic.topic.substr(1);
  }
  return BagPlan{sc,
                 sim,
                 driver,
                 out_topic,
                 prefix,
                 prefix.empty() ? "world" : prefix + "map",
                 prefix + "base_link",
                 opt.odometry_topic,
                 sc.start_time,
                 duration,
                 n_scans};
}

/// /tf_static, latched like a static_transform_publisher's.
void writeTfStatic(const BagPlan& p, rosbag::Bag* bag) {
  tf2_msgs::TFMessage m;
  for (const auto& f : turbine_sim::sensorFrames(p.driver, p.base_frame, p.sim.T_base_sensor())) {
    geometry_msgs::TransformStamped ts;
    ts.header.stamp = p.stamp(0);
    ts.header.frame_id = f.parent == p.base_frame ? f.parent : p.prefix + f.parent;
    ts.child_frame_id = p.prefix + f.child;
    ts.transform = transformMsg(f.T_parent_child);
    m.transforms.push_back(ts);
  }
  auto header = boost::make_shared<ros::M_string>();
  (*header)["callerid"] = "/turbine_sim_make_bag";
  (*header)["latching"] = "1";
  (*header)["type"] = ros::message_traits::datatype(m);
  (*header)["md5sum"] = ros::message_traits::md5sum(m);
  (*header)["message_definition"] = ros::message_traits::definition(m);
  bag->write("/tf_static", p.stamp(0), m, header);
}

/// The odometry samples in time order, each as /tf (or nav_msgs/Odometry) plus the true pose.
class OdometryWriter {
 public:
  OdometryWriter(const BagPlan& p, rosbag::Bag* bag) : p_(p), odo_(p.sim.odometry()), bag_(bag) {}

  /// Writes every sample up to t_limit (s of the scenario) not written yet.
  void writeUntil(double t_limit) {
    while (next_ < odo_.numSamples() && odo_.sampleTime(next_) <= t_limit + 1e-9) {
      writeSample(next_);
      ++next_;
    }
  }

 private:
  void writeSample(size_t i) {
    const double t = odo_.sampleTime(i);
    geometry_msgs::TransformStamped ts;
    ts.header.stamp = p_.stamp(t);
    ts.header.frame_id = p_.world_frame;
    ts.child_frame_id = p_.base_frame;
    ts.transform = transformMsg(p_.sim.T_world_base_odom_sample(i));
    if (p_.odom_topic.empty()) {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(ts);
      bag_->write("/tf", p_.stamp(t), m);
    } else {
      nav_msgs::Odometry od;
      od.header = ts.header;
      od.child_frame_id = p_.base_frame;
      od.pose.pose.position.x = ts.transform.translation.x;
      od.pose.pose.position.y = ts.transform.translation.y;
      od.pose.pose.position.z = ts.transform.translation.z;
      od.pose.pose.orientation = ts.transform.rotation;
      bag_->write(p_.odom_topic, p_.stamp(t), od);
    }
    geometry_msgs::PoseStamped truth;
    truth.header = ts.header;
    const geometry_msgs::Transform tt = transformMsg(p_.sim.T_world_base_true(t));
    truth.pose.position.x = tt.translation.x;
    truth.pose.position.y = tt.translation.y;
    truth.pose.position.z = tt.translation.z;
    truth.pose.orientation = tt.rotation;
    bag_->write("/sim/base_link_pose_true", p_.stamp(t), truth);
  }

  const BagPlan& p_;
  const turbine_sim::Odometry& odo_;
  rosbag::Bag* bag_;
  size_t next_ = 0;
};

/// What the flight loop measured, for the truth file and the report.
struct FlightStats {
  turbine_sim::PoseAverager apparent;  ///< the turbine's apparent pose, weighted by its hits
  double gen_s = 0;                    ///< CPU s spent simulating scans
  size_t total_points = 0;
  double end_time = 0;  ///< bag time of the last message
};

/// The flight: every scan at its arrival time with the odometry up to it, then the rest of the
/// odometry up to the end of the flight.
FlightStats writeFlight(const BagPlan& p, rosbag::Bag* bag) {
  const turbine_sim::LidarModel& lidar = p.sim.lidar();
  OdometryWriter odometry(p, bag);
  FlightStats stats;
  turbine_sim::Scan scan;
  sensor_msgs::PointCloud2 cloud;
  for (size_t k = 0; k < p.n_scans; ++k) {
    // CPU time of this thread (the machine may be shared: wall time would measure the others).
    timespec c0{}, c1{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c0);
    p.sim.scan(k, &scan);
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &c1);
    stats.gen_s += (c1.tv_sec - c0.tv_sec) + 1e-9 * (c1.tv_nsec - c0.tv_nsec);
    const double t_arrival = scan.t_start_s + lidar.scan_period_s;
    odometry.writeUntil(t_arrival);
    turbine_sim::packCloud(lidar, p.driver, scan, p.t0, &cloud);  // the driver's stamp convention
    cloud.header.frame_id = p.out_topic.frame_id;                 // with --frame-prefix
    cloud.header.seq = static_cast<uint32_t>(k);
    bag->write(p.out_topic.topic, p.stamp(t_arrival), cloud);
    stats.total_points += scan.valid_count;
    if (scan.turbine_hits >= 30) {
      stats.apparent.add(
          turbine_sim::apparentTurbinePose(p.sim, scan.t_start_s + lidar.scan_period_s / 2),
          static_cast<double>(scan.turbine_hits));
    }
  }
  odometry.writeUntil(p.duration);
  stats.end_time = p.t0 + std::max(p.duration, p.n_scans * lidar.scan_period_s);
  return stats;
}

// ---- the truth file (docs/CONTRACTS.md section 4), in the order of its keys ----

/// What was simulated and where it is in the bag.
void emitBagFacts(const BagPlan& p, const FlightStats& stats, YAML::Emitter* e) {
  *e << YAML::Key << "scenario" << YAML::Value << p.sc.name;
  *e << YAML::Key << "seed" << YAML::Value << p.sc.seed;
  *e << YAML::Key << "sensor" << YAML::Value << p.sim.lidar().name;
  *e << YAML::Key << "lidar_driver" << YAML::Value << p.driver;
  *e << YAML::Key << "points_topic" << YAML::Value << p.out_topic.topic;
  *e << YAML::Key << "sensor_frame" << YAML::Value << p.out_topic.frame_id;
  *e << YAML::Key << "odom_frame" << YAML::Value << p.world_frame;
  *e << YAML::Key << "base_frame" << YAML::Value << p.base_frame;
  *e << YAML::Key << "odometry_topic" << YAML::Value
     << (p.odom_topic.empty() ? "/tf" : p.odom_topic);
  *e << YAML::Key << "true_pose_topic" << YAML::Value << "/sim/base_link_pose_true";
  *e << YAML::Key << "start_time" << YAML::Value << timeStr(p.t0);
  *e << YAML::Key << "end_time" << YAML::Value << timeStr(stats.end_time);
  *e << YAML::Key << "climb_end_time" << YAML::Value << timeStr(p.t0 + p.sim.flight().climbEnd());
  *e << YAML::Key << "num_scans" << YAML::Value << p.n_scans;
}

/// The turbine's pose: true, apparent (through the odometry) and as a time series (issue 12: the
/// nacelle may yaw during the flight), one row per scan at its stamp: every published TF is
/// scored against the pose at its own stamp.
void emitTurbinePoses(const BagPlan& p, const FlightStats& stats, YAML::Emitter* e) {
  const Eigen::Vector4d pose_true = turbine_sim::toPose4(p.sim.T_world_turbine());
  const Eigen::Vector4d pose_apparent = stats.apparent.empty() ? pose_true : stats.apparent.mean();
  emitPose4(e, "turbine_pose_world", pose_true);
  emitPose4(e, "turbine_pose_world_apparent", pose_apparent);
  *e << YAML::Key << "apparent_pose_scans_weight" << YAML::Value << stats.apparent.weight();
  const turbine_sim::TurbineParams& tp = p.sc.turbine;
  *e << YAML::Key << "nacelle_yaw" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
     << "start_s" << YAML::Value << tp.nacelle_yaw_start_s << YAML::Key << "rate_deg_s"
     << YAML::Value << tp.nacelle_yaw_rate_deg_s << YAML::Key << "total_deg" << YAML::Value
     << tp.nacelle_yaw_total_deg << YAML::EndMap;
  *e << YAML::Key << "turbine_pose_series" << YAML::Value << YAML::BeginMap;
  *e << YAML::Key << "doc" << YAML::Value
     << "rows [stamp s, x, y, z, yaw]: true = the turbine frame in world (yawed nacelle), "
        "apparent = where it appears through the odometry at that stamp";
  const double period = p.sim.lidar().scan_period_s;
  for (const char* which : {"true", "apparent"}) {
    *e << YAML::Key << which << YAML::Value << YAML::BeginSeq;
    for (size_t k = 0; k <= p.n_scans; ++k) {
      const double ts = k * period;
      const Eigen::Vector4d q = which[0] == 't' ? turbine_sim::toPose4(p.sim.T_world_turbine_at(ts))
                                                : turbine_sim::apparentTurbinePose(p.sim, ts);
      *e << YAML::Flow << YAML::BeginSeq << timeStr(p.t0 + ts) << q[0] << q[1] << q[2] << q[3]
         << YAML::EndSeq;
    }
    *e << YAML::EndSeq;
  }
  *e << YAML::EndMap;
}

/// The turbine's dimensions and its rotor, also in turbine_matching/RotorState's convention.
void emitTurbine(const turbine_sim::TurbineParams& t, YAML::Emitter* e) {
  *e << YAML::Key << "hub_height" << YAML::Value << t.hub_height;
  *e << YAML::Key << "rotor_radius" << YAML::Value << t.rotor_radius;
  *e << YAML::Key << "rotor_width" << YAML::Value << t.rotor_width;
  *e << YAML::Key << "rotor_overhang" << YAML::Value << t.rotor_overhang;
  *e << YAML::Key << "rotor_tilt_deg" << YAML::Value << t.rotor_tilt_deg;
  *e << YAML::Key << "tower_diameter_foot" << YAML::Value << t.tower_diameter_foot;
  *e << YAML::Key << "tower_diameter_top" << YAML::Value << t.tower_diameter_top;
  *e << YAML::Key << "nacelle_length" << YAML::Value << t.nacelle_length;
  *e << YAML::Key << "nacelle_width" << YAML::Value << t.nacelle_width;
  *e << YAML::Key << "nacelle_height" << YAML::Value << t.nacelle_height;
  *e << YAML::Key << "hub_diameter" << YAML::Value << t.hub_diameter;
  *e << YAML::Key << "blade_chord_root" << YAML::Value << t.blade_chord_root;
  *e << YAML::Key << "blade_chord_tip" << YAML::Value << t.blade_chord_tip;
  *e << YAML::Key << "blade_pitch_deg" << YAML::Value << t.blade_pitch_deg;
  *e << YAML::Key << "rpm" << YAML::Value << t.rpm;
  *e << YAML::Key << "blade_angle_at_start_deg" << YAML::Value << t.blade_angle_at_start_deg;
  // The same rotor in turbine_matching/RotorState's convention (about +x of the rotor from the
  // rotor plane's "up", right-hand rule: the simulator's clockwise-from-the-front rpm > 0 is a
  // negative angular velocity), so consumers compare without re-deriving the sign.
  *e << YAML::Key << "rotor_direction" << YAML::Value
     << (t.rpm > 0   ? "clockwise_from_front"
         : t.rpm < 0 ? "counter_clockwise_from_front"
                     : "stopped");
  *e << YAML::Key << "rotor_angular_velocity_rad_s" << YAML::Value << -t.rpm * 2 * M_PI / 60;
  const double pitch = 2 * M_PI / 3;
  double az = std::fmod(-t.blade_angle_at_start_deg * M_PI / 180, pitch);
  if (az < 0) az += pitch;
  *e << YAML::Key << "blade_azimuth_at_start_rad" << YAML::Value << (az >= pitch ? 0.0 : az);
}

/// The sensor's noise and mounting, the take-off pose and the odometry's error model.
void emitSensorsAndOdometry(const BagPlan& p, YAML::Emitter* e) {
  const Scenario& sc = p.sc;
  *e << YAML::Key << "range_noise_m" << YAML::Value << sc.lidar.range_noise_m;
  *e << YAML::Key << "dropout_prob" << YAML::Value << sc.lidar.dropout_prob;
  emitPose4(e, "takeoff_pose_world", turbine_sim::toPose4(p.sim.T_world_base_true(0)));
  const Eigen::Isometry3d& Tbs = p.sim.T_base_sensor();
  *e << YAML::Key << "T_base_sensor_xyz_rpy" << YAML::Value << YAML::Flow << YAML::BeginSeq
     << Tbs.translation().x() << Tbs.translation().y() << Tbs.translation().z() << 0.0
     << sc.lidar.mount_pitch_deg * M_PI / 180.0 << 0.0 << YAML::EndSeq;
  const turbine_sim::OdometryParams& o = sc.odometry;
  *e << YAML::Key << "odometry" << YAML::Value << YAML::BeginMap;
  *e << YAML::Key << "drift" << YAML::Value
     << (o.enabled &&
         (o.position_random_walk_m_per_sqrt_s > 0 || o.vertical_random_walk_m_per_sqrt_s > 0 ||
          o.yaw_random_walk_deg_per_sqrt_s > 0 || o.yaw_bias_deg != 0));
  *e << YAML::Key << "enabled" << YAML::Value << o.enabled;
  *e << YAML::Key << "rate_hz" << YAML::Value << o.rate_hz;
  *e << YAML::Key << "position_random_walk_m_per_sqrt_s" << YAML::Value
     << o.position_random_walk_m_per_sqrt_s;
  *e << YAML::Key << "vertical_random_walk_m_per_sqrt_s" << YAML::Value
     << o.vertical_random_walk_m_per_sqrt_s;
  *e << YAML::Key << "yaw_random_walk_deg_per_sqrt_s" << YAML::Value
     << o.yaw_random_walk_deg_per_sqrt_s;
  *e << YAML::Key << "yaw_bias_deg" << YAML::Value << o.yaw_bias_deg;
  *e << YAML::Key << "position_noise_m" << YAML::Value << o.position_noise_m;
  *e << YAML::Key << "yaw_noise_deg" << YAML::Value << o.yaw_noise_deg;
  *e << YAML::EndMap;
}

/// Everything that is not the turbine and must never become the TF, in world coordinates.
void emitDistractors(const BagPlan& p, YAML::Emitter* e) {
  *e << YAML::Key << "distractors" << YAML::Value << YAML::BeginSeq;
  auto distractor = [&](const char* type, double x, double y, double height) {
    const Eigen::Vector3d w = p.sim.T_world_turbine() * Eigen::Vector3d(x, y, 0);
    *e << YAML::Flow << YAML::BeginMap << YAML::Key << "type" << YAML::Value << type << YAML::Key
       << "x" << YAML::Value << w.x() << YAML::Key << "y" << YAML::Value << w.y() << YAML::Key
       << "height" << YAML::Value << height << YAML::EndMap;
  };
  const turbine_sim::ClutterParams& c = p.sc.clutter;
  for (const auto& m : c.masts) distractor(m.type == "pole" ? "pole" : "mast", m.x, m.y, m.height);
  for (const auto& b : c.buildings) distractor("building", b.x, b.y, b.height);
  for (const auto& tr : c.trees) distractor("tree", tr.x, tr.y, tr.height);
  for (const auto& b : c.bushes) distractor("bush", b.x, b.y, b.radius);
  *e << YAML::EndSeq;
}

/// FILE.truth.yaml beside the bag. False (said on stderr) when it cannot be written.
bool writeTruth(const BagPlan& p, const FlightStats& stats, const std::string& bag_path,
                const std::string& truth_path) {
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  e << YAML::BeginMap;
  emitBagFacts(p, stats, &e);
  emitTurbinePoses(p, stats, &e);
  emitTurbine(p.sc.turbine, &e);
  emitSensorsAndOdometry(p, &e);
  emitDistractors(p, &e);
  e << YAML::EndMap;
  std::ofstream f(truth_path);
  f << "# Ground truth of " << bag_path
    << " (docs/CONTRACTS.md section 4). Poses: [x, y, z, yaw] in\n"
    << "# m, m, m, rad: the turbine frame in world.\n"
    << e.c_str() << "\n";
  if (!f) {
    std::fprintf(stderr, "make_bag: cannot write the truth file '%s'\n", truth_path.c_str());
    return false;
  }
  return true;
}

/// One line about the bag (scans, points, CPU, size) and one naming the truth file.
void printReport(const BagPlan& p, const FlightStats& stats, const Options& opt,
                 const std::string& truth_path) {
  std::ifstream sz(opt.out, std::ios::binary | std::ios::ate);
  const double mb = static_cast<double>(sz.tellg()) / 1e6;
  const size_t n = p.n_scans;
  std::printf(
      "make_bag: %s: scenario %s seed %llu, %zu scans (%s), %.1f s, %.1f points/scan, "
      "%.2f ms CPU/scan, %.1f MB (%s)\n",
      opt.out.c_str(), p.sc.name.c_str(), static_cast<unsigned long long>(p.sc.seed), n,
      p.sim.lidar().name.c_str(), stats.end_time - p.t0,
      n ? static_cast<double>(stats.total_points) / n : 0.0, n ? 1e3 * stats.gen_s / n : 0.0, mb,
      opt.compression.c_str());
  std::printf("make_bag: truth %s\n", truth_path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  try {
    opt = parseArgs(argc, argv);
  } catch (const param_loader::cli::UsageError& e) {
    return param_loader::cli::usageError("make_bag", e, kUsage);
  }
  if (opt.help) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  Scenario sc;
  try {
    sc = turbine_sim::loadScenario(opt.scenario, scenarioDir());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_bag: bad scenario: %s\n", e.what());
    return 1;
  }
  if (opt.seed >= 0) sc.seed = static_cast<uint64_t>(opt.seed);
  const Simulation sim(sc);
  const BagPlan plan = makePlan(sc, sim, opt);

  rosbag::Bag bag;
  try {
    bag.open(opt.out, rosbag::bagmode::Write);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_bag: cannot write --out '%s': %s\n", opt.out.c_str(), e.what());
    return 2;
  }
  bag.setCompression(opt.compression == "lz4"   ? rosbag::compression::LZ4
                     : opt.compression == "bz2" ? rosbag::compression::BZ2
                                                : rosbag::compression::Uncompressed);
  writeTfStatic(plan, &bag);
  const FlightStats stats = writeFlight(plan, &bag);
  bag.close();

  const std::string truth_path = truthPath(opt.out);
  if (!writeTruth(plan, stats, opt.out, truth_path)) return 2;
  printReport(plan, stats, opt, truth_path);
  return 0;
}
