// Offline run of the pipeline on a bag (no roscore): the same core as the nodelets, TF from the
// bag's /tf and /tf_static, scored against the simulator's truth file. Also runs the benchmark's
// PCL baselines (tools/baselines.h: "fair" and "naive"). Prints one `key: value` summary (and
// optionally JSON).
//
//   rosrun turbine_matching match_bag --bag FILE.bag [--truth FILE.truth.yaml] [--config
//   matching.yaml]
//       [--pipeline ours|fair|naive] [--json OUT.json] [--verbose] [--max-scans N]
//       [--lidar-driver D] [--no-deskew] [--map-only]
// --map-only registers the scans without matching (fast; for the tower fit of the map).
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sys/resource.h>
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
#include <limits>
#include <set>
#include <sstream>

#include "../src/ros/cloud_conversion.h"
#include "baselines.h"
#include "param_loader/strict_cli.h"
#include "turbine_matching/config_keys.h"
#include "turbine_matching/tower_fit.h"
#include "yaml_source.h"

using namespace turbine_matching;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

using bench::threadCpuMs;

using tools::YamlSource;

struct Truth {
  bool have = false;
  Pose4D pose, apparent;
  /// turbine_pose_series (stamp, pose) of the truth file: the pose at every scan stamp (the
  /// nacelle may yaw); empty in old truth files (then the constant poses above).
  std::vector<std::pair<double, Pose4D>> series_true, series_apparent;
  static Pose4D at(const std::vector<std::pair<double, Pose4D>>& s, const Pose4D& fallback,
                   double t) {
    if (s.empty()) return fallback;
    if (t <= s.front().first) return s.front().second;
    if (t >= s.back().first) return s.back().second;
    const auto hi = std::lower_bound(s.begin(), s.end(), t,
                                     [](const auto& e, double v) { return e.first < v; });
    const auto lo = hi - 1;
    const double a = (t - lo->first) / (hi->first - lo->first);
    const Pose4D &p = lo->second, &q = hi->second;
    return Pose4D{p.x + a * (q.x - p.x), p.y + a * (q.y - p.y), p.z + a * (q.z - p.z),
                  p.yaw + a * std::remainder(q.yaw - p.yaw, 2 * M_PI)};
  }
  Pose4D apparentAt(double t) const { return at(series_apparent, apparent, t); }
  Pose4D trueAt(double t) const { return at(series_true, pose, t); }
  double climb_end = 0, start = 0;
  std::string points_topic, sensor_frame, base_frame = "base_link", odom_frame = "world", scenario,
                                          sensor;
  int distractors = 0;
};

struct Args {
  std::string bag, truth, config, pipeline = "ours", json;
  bool verbose = false, no_deskew = false, map_only = false;
  std::string lidar_driver;  // empty: the config's map_builder/lidar_driver
  long max_scans = -1;
};

void usage() {
  std::cerr
      << "usage: match_bag --bag FILE.bag [--truth FILE.truth.yaml] [--config matching.yaml]\n"
         "                 [--pipeline ours|fair|naive] [--json OUT.json] [--verbose] [--max-scans "
         "N]\n"
         "                 [--lidar-driver D] [--no-deskew] [--map-only]\n";
}

/// Errors of an estimate against the truth: horizontal, vertical [m], yaw [deg] (full circle).
struct Errors {
  double horizontal = 0, vertical = 0, yaw_deg = 0, yaw_mod180_deg = 0;
};
Errors errorsOf(const Pose4D& e, const Pose4D& t) {
  Errors r;
  r.horizontal = std::hypot(e.x - t.x, e.y - t.y);
  r.vertical = std::abs(e.z - t.z);
  r.yaw_deg = angleDiff(e.yaw, t.yaw) * 180 / M_PI;
  r.yaw_mod180_deg = std::min(r.yaw_deg, 180 - r.yaw_deg);
  return r;
}

/// p50 / p95 / max of a sample (nearest rank), 0 for an empty one.
struct Dist {
  double p50 = 0, p95 = 0, max = 0;
};
Dist distOf(std::vector<double> v) {
  Dist d;
  if (v.empty()) return d;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    return v[std::min(v.size() - 1, std::size_t(std::ceil(q * v.size())) - 1)];
  };
  d.p50 = rank(0.5);
  d.p95 = rank(0.95);
  d.max = v.back();
  return d;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  try {
    namespace cli = param_loader::cli;
    cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("-h") || args.is("--help")) {
        usage();
        return 0;
      } else if (args.is("--bag")) {
        a.bag = args.text();
      } else if (args.is("--truth")) {
        a.truth = args.text();
      } else if (args.is("--config")) {
        a.config = args.text();
      } else if (args.is("--pipeline")) {
        a.pipeline = args.text();  // checked below
      } else if (args.is("--json")) {
        a.json = args.output();
      } else if (args.is("--max-scans")) {
        a.max_scans = static_cast<long>(args.integer(1, std::numeric_limits<long>::max()));
      } else if (args.is("--verbose")) {
        a.verbose = true;
      } else if (args.is("--lidar-driver")) {
        a.lidar_driver = args.choice({"auto", "velodyne", "ouster_example1", "ouster_example2",
                                      "ouster_ros", "livox_ros_driver2"});
      } else if (args.is("--no-deskew")) {
        a.no_deskew = true;
      } else if (args.is("--map-only")) {
        a.map_only = true;
      } else {
        args.unknown();
      }
    }
    if (a.bag.empty()) throw cli::UsageError("--bag is required");
  } catch (const param_loader::cli::UsageError& e) {
    const int status = param_loader::cli::usageError("match_bag", e);
    usage();
    return status;
  }
  if (a.bag.empty() || (a.pipeline != "ours" && a.pipeline != "fair" && a.pipeline != "naive")) {
    usage();
    return 2;
  }
  if (a.truth.empty()) {
    const std::string stem = a.bag.size() > 4 && a.bag.substr(a.bag.size() - 4) == ".bag"
                                 ? a.bag.substr(0, a.bag.size() - 4)
                                 : a.bag;
    a.truth = stem + ".truth.yaml";
  }
  // ---- configuration: config file sections, the turbine dimensions from the truth file
  PipelineConfig cfg;
  Truth truth;
  ConvertOptions convert;
  std::string driver_name = "auto";
  bool deskew = true;
  try {
    if (!a.config.empty()) {
      const YAML::Node root = YAML::LoadFile(a.config);
      YamlSource mb{root["map_builder"], "map_builder"}, gf{root["ground_filter"], "ground_filter"},
          cl{root["clusterer"], "clusterer"}, ma{root["matcher"], "matcher"};
      tools::ignoreNodeletOnlyKeys(&mb, &ma);
      loadFilter(mb, &cfg.filter);
      loadMap(mb, &cfg.map);
      loadGround(gf, &cfg.ground);
      loadClustering(cl, &cfg.clustering);
      loadMatcher(ma, &cfg.matcher);
      mb.get("publish_period_s", &cfg.evaluation_period_s);
      mb.get("scan_duration_s", &convert.scan_period_s);
      mb.get("point_time_margin_s", &convert.time_margin_s);
      mb.get("lidar_driver", &driver_name);
      mb.get("deskew", &deskew);
      mb.get("recent_window_s", &cfg.recent_window_s);
      mb.get("recent_leaf_m", &cfg.recent_leaf_m);
      const std::string errs = tools::allErrors({&mb, &gf, &cl, &ma});
      if (!errs.empty()) {
        std::cerr << "match_bag: bad config " << a.config << ": " << errs << "\n";
        return 2;
      }
    }
    std::ifstream tf(a.truth);
    if (tf.good()) {
      const YAML::Node t = YAML::LoadFile(a.truth);
      auto pose = [](const YAML::Node& n) {
        return Pose4D{n[0].as<double>(), n[1].as<double>(), n[2].as<double>(), n[3].as<double>()};
      };
      truth.have = true;
      truth.pose = pose(t["turbine_pose_world"]);
      truth.apparent =
          t["turbine_pose_world_apparent"] ? pose(t["turbine_pose_world_apparent"]) : truth.pose;
      truth.climb_end = t["climb_end_time"].as<double>();
      if (const YAML::Node ser = t["turbine_pose_series"]) {
        for (const char* which : {"true", "apparent"})
          for (const auto& row : ser[which])
            (which[0] == 't' ? truth.series_true : truth.series_apparent)
                .emplace_back(row[0].as<double>(),
                              Pose4D{row[1].as<double>(), row[2].as<double>(), row[3].as<double>(),
                                     row[4].as<double>()});
      }
      truth.start = t["start_time"].as<double>();
      truth.points_topic = t["points_topic"].as<std::string>();
      truth.sensor_frame = t["sensor_frame"].as<std::string>();
      if (t["base_frame"]) truth.base_frame = t["base_frame"].as<std::string>();
      if (t["odom_frame"]) truth.odom_frame = t["odom_frame"].as<std::string>();
      truth.scenario = t["scenario"].as<std::string>();
      truth.sensor = t["sensor"].as<std::string>();
      truth.distractors = t["distractors"] ? int(t["distractors"].size()) : 0;
      TurbineDimensions& d = cfg.matcher.turbine;
      for (const char* k : {"hub_height", "rotor_radius", "rotor_width", "rotor_overhang",
                            "rotor_tilt_deg", "tower_diameter_foot", "tower_diameter_top",
                            "nacelle_length", "nacelle_width", "nacelle_height"}) {
        if (!t[k]) continue;
        const double v = t[k].as<double>();
        const std::string s = k;
        if (s == "hub_height") d.hub_height = v;
        if (s == "rotor_radius") d.rotor_radius = v;
        if (s == "rotor_width") d.rotor_width = v;
        if (s == "rotor_overhang") d.rotor_overhang = v;
        if (s == "rotor_tilt_deg") d.rotor_tilt_deg = v;
        if (s == "tower_diameter_foot") d.tower_diameter_foot = v;
        if (s == "tower_diameter_top") d.tower_diameter_top = v;
        if (s == "nacelle_length") d.nacelle_length = v;
        if (s == "nacelle_width") d.nacelle_width = v;
        if (s == "nacelle_height") d.nacelle_height = v;
      }
    }
  } catch (const YAML::Exception& e) {
    std::cerr << "match_bag: cannot read YAML: " << e.what() << "\n";
    return 1;
  }
  if (!a.lidar_driver.empty()) driver_name = a.lidar_driver;
  if (a.no_deskew) deskew = false;
  if (!parseLidarDriver(driver_name, &convert.driver)) {
    std::cerr << "match_bag: unknown lidar driver '" << driver_name << "'\n";
    return 2;
  }
  const std::string bad = validate(cfg);
  if (!bad.empty()) {
    std::cerr << "match_bag: invalid configuration: " << bad << "\n";
    return 1;
  }
  // ---- the bag: TF first (whole bag), then the scans in order
  rosbag::Bag bag;
  try {
    bag.open(a.bag, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "match_bag: cannot open " << a.bag << ": " << e.what() << "\n";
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
  std::string topic = truth.points_topic;
  if (topic.empty()) {
    rosbag::View all(bag);
    for (const auto* c : all.getConnections())
      if (c->datatype == "sensor_msgs/PointCloud2") topic = c->topic;
  }
  const std::string world = truth.odom_frame;
  Pipeline ours(cfg);
  std::unique_ptr<bench::BenchPipeline> baseline;
  if (a.pipeline == "fair") baseline = bench::makeFairBaseline(cfg);
  if (a.pipeline == "naive") baseline = bench::makeNaiveBaseline(cfg);
  const bool use_baseline = baseline != nullptr;
  // Thread CPU per scan (registration), per evaluation and per stage of the evaluations [ms].
  std::vector<double> reg_ms, eval_ms, map_ms, ground_ms, cluster_ms, match_ms, amort_ms;
  Cloud pts;
  std::vector<float> times;
  std::set<std::string> notes;
  std::size_t time_out_of_scan = 0;
  long rejected = 0, not_deskewed = 0;
  std::string time_field = "none";
  double cpu_ms = 0, cpu_max_scan = 0, cpu_eval_max = 0;
  long scans = 0, evaluations = 0, skipped_tf = 0, wrong_tf = 0;
  double final_stamp = 0;
  double first_accept = -1, last_eval_t = -1e300, max_err_h = 0, max_err_yaw = 0;
  bool accepted = false;
  Pose4D final_pose;
  double final_score = 0;
  std::size_t peak_map_bytes = 0, map_bytes_at_60s = 0, map_bytes_end = 0, peak_buffers_bytes = 0;
  long scans_total = 0;
  {
    rosbag::View count(bag, rosbag::TopicQuery(topic));
    scans_total = long(count.size());
  }
  const long half_scan = (a.max_scans >= 0 ? std::min(a.max_scans, scans_total) : scans_total) / 2;
  std::size_t map_bytes_at_half = 0;
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const auto& m : view) {
    auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) continue;
    if (a.max_scans >= 0 && scans >= a.max_scans) break;
    const double t0 = threadCpuMs();
    const ConvertResult conv = convertMsg(*msg, convert, &pts, &times);
    if (!conv.error.empty()) {
      ++rejected;
      continue;
    }
    if (!conv.profile_note.empty() && notes.insert(conv.profile_note).second)
      std::cerr << "match_bag: point times: " << conv.profile_note << "\n";
    time_out_of_scan += conv.time_out_of_scan;
    time_field = conv.hasTime() ? conv.time_field + " (" + toString(conv.unit) + ")" : "none";
    const bool has_time = conv.hasTime() && deskew && conv.time_max_s > conv.time_min_s;
    ScanInput in;
    try {
      in.T_world_sensor_start =
          tf2::transformToEigen(tfb.lookupTransform(world, msg->header.frame_id, msg->header.stamp))
              .cast<float>();
    } catch (const tf2::TransformException&) {
      ++skipped_tf;
      continue;
    }
    in.T_world_sensor_end = in.T_world_sensor_start;
    if (has_time) try {
        // as the map builder: the poses at the first and the last point time (either sign)
        const auto at = [&](double dt) {
          return tf2::transformToEigen(tfb.lookupTransform(world, msg->header.frame_id,
                                                           msg->header.stamp + ros::Duration(dt)))
              .cast<float>();
        };
        const Eigen::Isometry3f T0 = at(conv.time_min_s), T1 = at(conv.time_max_s);
        in.T_world_sensor_start = T0;
        in.T_world_sensor_end = T1;
        in.time_start_s = float(conv.time_min_s);
        in.time_end_s = float(conv.time_max_s);
      } catch (const tf2::TransformException&) {
        ++not_deskewed;
      }
    try {
      in.T_body_sensor =
          tf2::transformToEigen(
              tfb.lookupTransform(truth.base_frame, msg->header.frame_id, ros::Time(0)))
              .cast<float>();
    } catch (const tf2::TransformException&) {
    }
    in.points = &pts;
    in.point_time_s = conv.hasTime() ? &times : nullptr;
    const double stamp = msg->header.stamp.toSec();
    ++scans;
    bool eval_now = !a.map_only && stamp - last_eval_t >= cfg.evaluation_period_s;
    Pose4D pose;
    double score = 0;
    bool acc = false;
    double t_eval0 = 0, evidence = stamp;
    if (use_baseline) {
      baseline->addScan(in, stamp);
      t_eval0 = threadCpuMs();
      if (eval_now) {
        bench::EvalOut eo;
        bench::StageMs sm;
        baseline->evaluate(stamp, &eo, &sm);
        acc = eo.accepted;
        pose = eo.pose;
        score = eo.score_m2;
        map_ms.push_back(sm.map);
        ground_ms.push_back(sm.ground);
        cluster_ms.push_back(sm.cluster);
        match_ms.push_back(sm.match);
        if (a.verbose)
          std::fprintf(stderr,
                       "t=%6.1f map %6zu free %6zu clusters %3zu | %s | ms %.0f/%.0f/%.0f/%.0f\n",
                       stamp - truth.start, eo.map_points, eo.free_points, eo.clusters,
                       eo.status.c_str(), sm.map, sm.ground, sm.cluster, sm.match);
      }
      peak_map_bytes = std::max(peak_map_bytes, baseline->memoryBytes());
    } else {
      ours.addScan(in, stamp);
      t_eval0 = threadCpuMs();
      if (eval_now) {
        PipelineResult r;
        ours.evaluate(stamp, &r);
        acc = r.evaluation.accepted;
        pose = r.evaluation.T_world_turbine;
        evidence = r.evaluation.evidence_stamp_s;
        score = r.evaluation.have_match ? r.evaluation.best.score_m2 : 0;
        if (a.verbose)
          std::fprintf(stderr,
                       "t=%6.1f map %6zu free %6zu clusters %3zu | %s | best %.2f %.2f %.2f yaw "
                       "%.1f score %.3f | ms %.0f/%.0f/%.0f/%.0f\n",
                       stamp - truth.start, r.map.size(), r.ground_free.size(), r.clusters.size(),
                       r.evaluation.status.c_str(), r.evaluation.best.T_world_turbine.x,
                       r.evaluation.best.T_world_turbine.y, r.evaluation.best.T_world_turbine.z,
                       r.evaluation.best.T_world_turbine.yaw * 180 / M_PI,
                       r.evaluation.best.score_m2, r.ms_extract, r.ms_ground, r.ms_cluster,
                       r.ms_match);
        map_ms.push_back(r.ms_extract);
        ground_ms.push_back(r.ms_ground);
        cluster_ms.push_back(r.ms_cluster);
        match_ms.push_back(r.ms_match);
        peak_buffers_bytes = std::max(peak_buffers_bytes, bench::oursMemoryBytes(ours, r));
      }
      peak_map_bytes = std::max(peak_map_bytes, ours.map().memoryBytes());
    }
    const double t1 = threadCpuMs();
    map_bytes_end = use_baseline ? baseline->memoryBytes() : ours.map().memoryBytes();
    if (use_baseline) peak_buffers_bytes = std::max(peak_buffers_bytes, map_bytes_end);
    if (scans == half_scan) map_bytes_at_half = map_bytes_end;
    if (truth.have && map_bytes_at_60s == 0 && stamp - truth.start >= 60.0)
      map_bytes_at_60s = map_bytes_end;
    cpu_ms += t1 - t0;
    cpu_max_scan = std::max(cpu_max_scan, t_eval0 - t0);
    reg_ms.push_back(t_eval0 - t0);
    amort_ms.push_back(t1 - t0);
    if (eval_now) eval_ms.push_back(t1 - t_eval0);
    if (eval_now) {
      last_eval_t = stamp;
      ++evaluations;
      cpu_eval_max = std::max(cpu_eval_max, t1 - t_eval0);
      if (acc) {
        if (!accepted) first_accept = stamp;
        accepted = true;
        final_pose = pose;
        final_score = score;
        final_stamp = evidence;
        if (truth.have) {  // against the pose at the TF's own (evidence) stamp
          const Errors e = errorsOf(pose, truth.apparentAt(evidence));
          max_err_h = std::max(max_err_h, e.horizontal);
          max_err_yaw = std::max(max_err_yaw, e.yaw_deg);
          if (e.horizontal > 2.0 || e.yaw_deg > 10.0) ++wrong_tf;
        }
      }
    }
  }
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  TowerFit tower;
  if (truth.have && !use_baseline) {
    Cloud map_now;
    ours.map().extract(&map_now);
    tower = fitTowerCircles(map_now, truth.apparentAt(final_stamp), cfg.matcher.turbine);
  }
  const Errors e =
      accepted && truth.have ? errorsOf(final_pose, truth.apparentAt(final_stamp)) : Errors();
  const Errors et =
      accepted && truth.have ? errorsOf(final_pose, truth.trueAt(final_stamp)) : Errors();
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "pipeline: " << a.pipeline << "\nscenario: " << truth.scenario
      << "\nsensor: " << truth.sensor << "\nscans: " << scans
      << "\nscans_skipped_no_tf: " << skipped_tf << "\nevaluations: " << evaluations
      << "\ncpu_ms_per_scan: " << (scans ? cpu_ms / double(scans) : 0)
      << "\ncpu_ms_max_scan_registration: " << cpu_max_scan
      << "\ncpu_ms_max_evaluation: " << cpu_eval_max
      << "\npeak_map_MiB: " << double(peak_map_bytes) / (1 << 20)
      << "\npeak_buffers_MiB: " << double(peak_buffers_bytes) / (1 << 20)
      << "\nmap_MiB_at_60s: " << double(map_bytes_at_60s) / (1 << 20)
      << "\nmap_MiB_at_half: " << double(map_bytes_at_half) / (1 << 20)
      << "\nmap_MiB_at_end: " << double(map_bytes_end) / (1 << 20)
      << "\npeak_rss_MiB: " << double(ru.ru_maxrss) / 1024.0
      << "\naccepted: " << (accepted ? "true" : "false")
      << "\nfirst_accept_s: " << (accepted ? first_accept - truth.start : -1.0)
      << "\nclimb_end_s: " << (truth.have ? truth.climb_end - truth.start : -1.0)
      << "\naccepted_before_climb_end: "
      << (accepted && first_accept <= truth.climb_end ? "true" : "false")
      << "\nscore_m2: " << final_score << "\nx: " << final_pose.x << "\ny: " << final_pose.y
      << "\nz: " << final_pose.z << "\nyaw_deg: " << final_pose.yaw * 180 / M_PI
      << "\nhorizontal_error_m: " << e.horizontal << "\nvertical_error_m: " << e.vertical
      << "\nyaw_error_deg: " << e.yaw_deg << "\nhorizontal_error_vs_true_pose_m: " << et.horizontal
      << "\nyaw_error_vs_true_pose_deg: " << et.yaw_deg
      << "\nmax_horizontal_error_while_accepted_m: " << max_err_h
      << "\nmax_yaw_error_while_accepted_deg: " << max_err_yaw
      << "\nwrong_tf_evaluations: " << wrong_tf << "\nlidar_driver: " << driver_name
      << "\ndeskew: " << (deskew ? "true" : "false") << "\npoint_time_field: " << time_field
      << "\npoint_times_out_of_scan: " << time_out_of_scan << "\nclouds_rejected: " << rejected
      << "\nscans_not_deskewed: " << not_deskewed << "\ntower_fit_points: " << tower.points
      << "\ntower_fit_slices: " << tower.slices << "\ntower_fit_rms_m: " << tower.rms_m << "\n";
  // Distributions of thread CPU [ms]: registration per scan, each evaluation and its stages, and
  // the whole work of each scan (registration + the evaluation it triggered).
  const std::pair<const char*, const std::vector<double>*> dists[] = {
      {"registration", &reg_ms},    {"evaluation", &eval_ms},       {"stage_map", &map_ms},
      {"stage_ground", &ground_ms}, {"stage_cluster", &cluster_ms}, {"stage_match", &match_ms},
      {"scan_total", &amort_ms}};
  for (const auto& [name, v] : dists) {
    const Dist d = distOf(*v);
    double sum = 0;
    for (double x : *v) sum += x;
    out << "cpu_ms_" << name << "_p50: " << d.p50 << "\ncpu_ms_" << name << "_p95: " << d.p95
        << "\ncpu_ms_" << name << "_max: " << d.max << "\ncpu_ms_" << name
        << "_per_scan: " << (scans ? sum / double(scans) : 0) << "\n";
  }
  std::cout << out.str();
  if (!a.json.empty()) {
    std::ofstream j(a.json);
    j << "{";
    std::istringstream lines(out.str());
    std::string line;
    bool first = true;
    while (std::getline(lines, line)) {
      const auto c = line.find(": ");
      const std::string k = line.substr(0, c), v = line.substr(c + 2);
      const bool num =
          !v.empty() && (std::isdigit(static_cast<unsigned char>(v[0])) || v[0] == '-');
      const bool boolean = v == "true" || v == "false";
      j << (first ? "" : ", ") << "\"" << k << "\": " << (num || boolean ? v : "\"" + v + "\"");
      first = false;
    }
    j << "}\n";
    j.close();
    if (!j) {
      std::cerr << "match_bag: cannot write --json '" << a.json << "'\n";
      return 2;
    }
  }
  return 0;
}
