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

struct Args {
  std::string bag, truth, config, pose = "matched", json;
  bool verbose = false;
};

/// The command line (param_loader/strict_cli.h; --json checked writable before any work); false
/// with *status set: exit with it.
bool parseArgs(int argc, char** argv, Args* a, int* status) {
  namespace cli = param_loader::cli;
  try {
    cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("--bag"))
        a->bag = args.text();
      else if (args.is("--truth"))
        a->truth = args.text();
      else if (args.is("--config"))
        a->config = args.text();
      else if (args.is("--pose"))
        a->pose = args.choice({"matched", "apparent", "true"});
      else if (args.is("--json"))
        a->json = args.output();
      else if (args.is("--verbose"))
        a->verbose = true;
      else
        args.unknown();
    }
    if (a->bag.empty() || a->config.empty())
      throw cli::UsageError("--bag and --config are required");
  } catch (const cli::UsageError& e) {
    *status = cli::usageError("rotor_bag", e);
    usage();
    return false;
  }
  if (a->truth.empty()) a->truth = tools::truthPathOf(a->bag);
  return true;
}

/// matching.yaml's pipeline and rotor sections, and the truth file (its turbine and frames over
/// the config's). False with *status set: exit with it.
struct Config {
  PipelineConfig pipeline;
  RotorEstimatorConfig rotor;
  double publish_period_s = 0.25;
  YAML::Node truth;
};
bool loadConfig(const Args& a, Config* c, int* status) {
  try {
    const YAML::Node root = YAML::LoadFile(a.config);
    tools::PipelineSections sections(root);
    YamlSource ro{root["rotor"], "rotor"};
    ro.ignore({"turbine_frame", "turbine"});  // the rotor's dimensions come from the truth file
    sections.load(&c->pipeline);
    loadRotorEstimator(ro, &c->rotor);
    ro.get("publish_period_s", &c->publish_period_s);
    const std::string errs = sections.errors({&ro}, validate(c->rotor));
    if (!errs.empty()) {
      std::cerr << "rotor_bag: bad config " << a.config << ": " << errs << "\n";
      *status = 2;
      return false;
    }
    c->truth = YAML::LoadFile(a.truth);
    tools::dimensionsFromTruth(c->truth, &c->pipeline.matcher.turbine);
    tools::framesFromTruth(c->truth, &c->pipeline.registration);
  } catch (const YAML::Exception& e) {
    std::cerr << "rotor_bag: cannot read YAML: " << e.what() << "\n";
    *status = 1;
    return false;
  }
  const std::string bad = validate(c->pipeline);
  if (!bad.empty()) {
    std::cerr << "rotor_bag: invalid configuration: " << bad << "\n";
    *status = 1;
    return false;
  }
  return true;
}

/// The truth file's rotor in RotorState's convention (older truth files: from the simulator's).
struct TruthRotor {
  explicit TruthRotor(const YAML::Node& t)
      : start(t["start_time"].as<double>()),
        w(t["rotor_angular_velocity_rad_s"] ? t["rotor_angular_velocity_rad_s"].as<double>()
                                            : -t["rpm"].as<double>() * 2 * M_PI / 60),
        az0(t["blade_azimuth_at_start_rad"]
                ? t["blade_azimuth_at_start_rad"].as<double>()
                : -t["blade_angle_at_start_deg"].as<double>() * M_PI / 180) {}
  double azimuthAt(double t) const { return wrapBladeAzimuth(az0 + w * (t - start)); }
  double start, w, az0;
};

/// The rotor stage as it runs: the map builder's registration (its de-skewed points are the
/// stage's input) and, with --pose matched, the matcher on its evaluation schedule; every estimate
/// scored against the truth.
class RotorRun {
 public:
  RotorRun(const Args& a, const Config& c)
      : a_(a),
        c_(c),
        truth_(c.truth),
        pipeline_(c.pipeline),
        schedule_(c.publish_period_s),
        rotor_(c.rotor, c.pipeline.matcher.turbine) {
    pipeline_.registrar().setDeskewedOutput(&ds_);
    accepted_ = a.pose != "matched";
    if (accepted_) {
      first_accept_ = truth_.start;
      const char* key = a.pose == "true" ? "turbine_pose_world" : "turbine_pose_world_apparent";
      rotor_.setTurbinePose(poseOf(c.truth[key]).isometry());
    }
  }

  /// One cloud of the bag (`clock_s`: its record time, what rosbag play puts on /clock).
  void scan(const sensor_msgs::PointCloud2& msg, double clock_s, const tf2::BufferCore& tfb) {
    const ScanResult r =
        pipeline_.addScan(rawCloudOf(msg), clock_s, tools::bagTfLookup(tfb, msg.header.stamp));
    if (!r.accepted()) return;
    const double stamp = msg.header.stamp.toSec();
    ++scans_;
    if (a_.pose == "matched" && r.evaluation_due) match(stamp);
    if (!accepted_) return;
    abs_times_.resize(ds_.time_s.size());
    for (std::size_t i = 0; i < ds_.time_s.size(); ++i) abs_times_[i] = stamp + ds_.time_s[i];
    const double c0 = threadCpuMs();
    rotor_.addScan(ds_.points_world, abs_times_);
    add_ms_.add(threadCpuMs() - c0);
    peak_rotor_bytes_ = std::max(
        peak_rotor_bytes_,
        rotor_.memoryBytes() + ds_.points_world.points.capacity() * sizeof(pcl::PointXYZ) +
            ds_.time_s.capacity() * sizeof(float) + abs_times_.capacity() * sizeof(double));
    if (schedule_.take(stamp)) estimate(stamp);
  }

  std::string report() const;

 private:
  void match(double stamp) {
    PipelineResult pr;
    pipeline_.evaluate(stamp, &pr);
    if (!pr.evaluation.accepted) return;
    if (!accepted_) first_accept_ = stamp;
    accepted_ = true;
    rotor_.setTurbinePose(pr.evaluation.T_world_turbine.isometry());
  }

  void estimate(double stamp) {
    const double c1 = threadCpuMs();
    const RotorEstimate e = rotor_.estimate();
    est_ms_.add(threadCpuMs() - c1);
    ++estimates_;
    last_ = e;
    const double az_true = truth_.azimuthAt(e.stamp_s);
    last_true_az_ = az_true;
    if (a_.verbose)
      std::fprintf(stderr,
                   "t=%6.2f %s omega %+.4f (true %+.4f) az %6.2f (true %6.2f) deg std %.4f/%.3f "
                   "obs %u/%u inl %.2f peak %.2f rms %.3f m %s\n",
                   e.stamp_s - truth_.start, e.valid ? "VALID  " : "invalid",
                   e.angular_velocity_rad_s, truth_.w, e.blade_azimuth_rad * 180 / M_PI,
                   az_true * 180 / M_PI, e.angular_velocity_std_rad_s,
                   e.blade_azimuth_std_rad * 180 / M_PI, e.blade_observations, e.sightings,
                   e.inlier_fraction, e.peak_ratio, e.residual_rms_m, e.why.c_str());
    if (e.valid) {
      if (first_valid_ < 0) first_valid_ = stamp;
      ++valid_estimates_;
      rpm_err_.add(std::fabs(e.angular_velocity_rad_s - truth_.w) * 60 / (2 * M_PI));
      az_err_.add(bladeAzimuthDiff(e.blade_azimuth_rad, az_true) * 180 / M_PI);
    } else if (first_valid_ >= 0) {
      ++invalid_after_valid_;
    }
  }

  /// The bars of the rotor requirement (issue 15): valid within this long after acceptance, the
  /// azimuth within this much.
  static constexpr double kValidWithinS = 10.0, kMaxAzimuthErrorDeg = 5.0;

  const Args& a_;
  const Config& c_;
  const TruthRotor truth_;
  Pipeline pipeline_;
  DeskewedScan ds_;
  EvaluationSchedule schedule_;  // the rotor stage's publication period
  RotorEstimator rotor_;
  std::vector<double> abs_times_;
  double first_accept_ = -1, first_valid_ = -1;
  bool accepted_ = false;
  Stats rpm_err_, az_err_, add_ms_, est_ms_;  // errors; CPU ms of addScan / estimate
  long estimates_ = 0, valid_estimates_ = 0, invalid_after_valid_ = 0, scans_ = 0;
  // the rotor stage's buffers: its window, the de-skewed scan it is fed and its absolute times
  std::size_t peak_rotor_bytes_ = 0;
  RotorEstimate last_;
  double last_true_az_ = 0;
};

std::string RotorRun::report() const {
  const double start = truth_.start;
  const double true_rpm = std::fabs(truth_.w) * 60 / (2 * M_PI);
  const double rpm_bar = std::max(0.01 * true_rpm, 0.1);
  const bool meets = first_valid_ >= 0 && first_valid_ - first_accept_ <= kValidWithinS &&
                     rpm_err_.max <= rpm_bar && az_err_.max <= kMaxAzimuthErrorDeg &&
                     (true_rpm > 0 || rpm_err_.max < 0.2);
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "scenario: " << c_.truth["scenario"].as<std::string>()
      << "\nsensor: " << c_.truth["sensor"].as<std::string>() << "\npose: " << a_.pose
      << "\nscans: " << scans_ << "\ntrue_rpm: " << true_rpm
      << "\ntrue_angular_velocity_rad_s: " << truth_.w
      << "\nfirst_accept_s: " << (first_accept_ >= 0 ? first_accept_ - start : -1.0)
      << "\nfirst_valid_s: " << (first_valid_ >= 0 ? first_valid_ - start : -1.0)
      << "\nvalid_after_accept_s: "
      << (first_valid_ >= 0 && first_accept_ >= 0 ? first_valid_ - first_accept_ : -1.0)
      << "\nestimates: " << estimates_ << "\nvalid_estimates: " << valid_estimates_
      << "\ninvalid_after_valid: " << invalid_after_valid_ << "\nmax_rpm_error: " << rpm_err_.max
      << "\nrms_rpm_error: " << rpm_err_.rms() << "\nrpm_error_bar: " << rpm_bar
      << "\nmax_azimuth_error_deg: " << az_err_.max << "\nrms_azimuth_error_deg: " << az_err_.rms()
      << "\nfinal_valid: " << (last_.valid ? "true" : "false") << "\nfinal_rpm: " << last_.rpm
      << "\nfinal_angular_velocity_rad_s: " << last_.angular_velocity_rad_s
      << "\nfinal_azimuth_deg: " << last_.blade_azimuth_rad * 180 / M_PI
      << "\nfinal_true_azimuth_deg: " << last_true_az_ * 180 / M_PI
      << "\nfinal_blade_observations: " << last_.blade_observations
      << "\ncpu_ms_add_scan_mean: " << (add_ms_.n ? add_ms_.sum / double(add_ms_.n) : 0.0)
      << "\ncpu_ms_estimate_mean: " << (est_ms_.n ? est_ms_.sum / double(est_ms_.n) : 0.0)
      << "\ncpu_ms_estimate_max: " << est_ms_.max
      << "\npeak_rotor_buffers_MiB: " << double(peak_rotor_bytes_) / (1 << 20)
      << "\nfinal_why: " << (last_.why.empty() ? "-" : last_.why)
      << "\nmeets_bars: " << (meets ? "true" : "false") << "\n";
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  Config c;
  int status = 0;
  if (!parseArgs(argc, argv, &a, &status) || !loadConfig(a, &c, &status)) return status;
  rosbag::Bag bag;
  try {
    bag.open(a.bag, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "rotor_bag: cannot open " << a.bag << ": " << e.what() << "\n";
    return 1;
  }
  tf2::BufferCore tfb(ros::Duration(1e6));
  tools::loadBagTf(bag, &tfb);
  RotorRun run(a, c);
  for (const auto& m :
       rosbag::View(bag, rosbag::TopicQuery(c.truth["points_topic"].as<std::string>()))) {
    auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (msg) run.scan(*msg, m.getTime().toSec(), tfb);
  }
  const std::string report = run.report();
  std::cout << report;
  if (!a.json.empty() && !tools::writeJsonReport(report, a.json)) {
    std::cerr << "rotor_bag: cannot write --json '" << a.json << "'\n";
    return 2;
  }
  return 0;
}
