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
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <sstream>

#include "bag_tools.h"
#include "param_loader/strict_cli.h"
#include "turbine_matching/rotor_estimator.h"

using namespace turbine_matching;

namespace {

using tools::poseOf;
using tools::YamlSource;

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
  if (truth_path.empty()) truth_path = tools::truthPathOf(bag_path);

  // ---- configuration (matching.yaml) and truth; the turbine dimensions come from the truth file
  PipelineConfig cfg;
  RotorEstimatorConfig rcfg;
  double publish_period_s = 0.25;
  YAML::Node truth;
  try {
    const YAML::Node root = YAML::LoadFile(config_path);
    tools::PipelineSections sections(root);
    YamlSource ro{root["rotor"], "rotor"};
    ro.ignore({"turbine_frame", "turbine"});  // the rotor's dimensions come from the truth file
    sections.load(&cfg);
    loadRotorEstimator(ro, &rcfg);
    ro.get("publish_period_s", &publish_period_s);
    const std::string errs = sections.errors({&ro}, validate(rcfg));
    if (!errs.empty()) {
      std::cerr << "rotor_bag: bad config " << config_path << ": " << errs << "\n";
      return 2;
    }
    truth = YAML::LoadFile(truth_path);
    tools::dimensionsFromTruth(truth, &cfg.matcher.turbine);
    tools::framesFromTruth(truth, &cfg.registration);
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
  const std::string topic = truth["points_topic"].as<std::string>();

  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "rotor_bag: cannot open " << bag_path << ": " << e.what() << "\n";
    return 1;
  }
  tf2::BufferCore tfb(ros::Duration(1e6));
  tools::loadBagTf(bag, &tfb);

  // The map builder's registration (its de-skewed points are the rotor stage's input) and, with
  // --pose matched, the matcher on its evaluation schedule.
  Pipeline pipeline(cfg);
  DeskewedScan ds;
  pipeline.registrar().setDeskewedOutput(&ds);
  EvaluationSchedule rotor_schedule(publish_period_s);  // the rotor stage's publication period
  RotorEstimator rotor(rcfg, cfg.matcher.turbine);
  if (pose_mode != "matched")
    rotor.setTurbinePose(
        poseOf(truth[pose_mode == "true" ? "turbine_pose_world" : "turbine_pose_world_apparent"])
            .isometry());
  std::vector<double> abs_times;
  double first_accept = -1, first_valid = -1;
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
    const ScanResult r = pipeline.addScan(rawCloudOf(*msg), m.getTime().toSec(),
                                          tools::bagTfLookup(tfb, msg->header.stamp));
    if (!r.accepted()) continue;
    const double stamp = msg->header.stamp.toSec();
    ++scans;
    if (pose_mode == "matched" && r.evaluation_due) {
      PipelineResult pr;
      pipeline.evaluate(stamp, &pr);
      if (pr.evaluation.accepted) {
        if (!accepted) first_accept = stamp;
        accepted = true;
        rotor.setTurbinePose(pr.evaluation.T_world_turbine.isometry());
      }
    }
    if (!accepted) continue;
    abs_times.resize(ds.time_s.size());
    for (std::size_t i = 0; i < ds.time_s.size(); ++i) abs_times[i] = stamp + ds.time_s[i];
    const double c0 = threadCpuMs();
    rotor.addScan(ds.points_world, abs_times);
    add_ms.add(threadCpuMs() - c0);
    peak_rotor_bytes =
        std::max(peak_rotor_bytes,
                 rotor.memoryBytes() + ds.points_world.points.capacity() * sizeof(pcl::PointXYZ) +
                     ds.time_s.capacity() * sizeof(float) + abs_times.capacity() * sizeof(double));
    if (!rotor_schedule.take(stamp)) continue;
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
  if (!json.empty() && !tools::writeJsonReport(out.str(), json)) {
    std::cerr << "rotor_bag: cannot write --json '" << json << "'\n";
    return 2;
  }
  return 0;
}
