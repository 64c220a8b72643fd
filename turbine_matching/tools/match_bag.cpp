// Offline run of the pipeline on a bag (no roscore): the same core glue as the nodelets (Pipeline,
// ScanRegistrar: the stamp checks, conversion, TF, time-jump policy and evaluation schedule of the
// map builder; docs/CONTRACTS.md 8.6), TF from the bag's /tf and /tf_static, the clock the bag's
// record time, scored against the simulator's truth file. Also runs the benchmark's PCL baselines
// (tools/baselines.h: "fair" and "naive") on the same registration. Prints one `key: value`
// summary (and optionally JSON).
//
//   rosrun turbine_matching match_bag --bag FILE.bag --config matching.yaml
//       [--truth FILE.truth.yaml] [--pipeline ours|fair|naive] [--json OUT.json] [--verbose]
//       [--max-scans N] [--lidar-driver D] [--no-deskew] [--map-only]
// --map-only registers the scans without matching (fast; for the tower fit of the map).
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>

#include "bag_tools.h"
#include "baselines.h"
#include "param_loader/strict_cli.h"
#include "turbine_matching/tower_fit.h"

using namespace turbine_matching;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

using bench::threadCpuMs;
using tools::Dist;
using tools::distOf;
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
  std::string points_topic, scenario, sensor;
  int distractors = 0;
};

/// Reads a truth file (absent: truth.have stays false); its turbine and frames go into `cfg`.
Truth readTruth(const std::string& path, PipelineConfig* cfg) {
  Truth truth;
  std::ifstream probe(path);
  if (!probe.good()) return truth;
  const YAML::Node t = YAML::LoadFile(path);
  truth.have = true;
  truth.pose = tools::poseOf(t["turbine_pose_world"]);
  truth.apparent = t["turbine_pose_world_apparent"]
                       ? tools::poseOf(t["turbine_pose_world_apparent"])
                       : truth.pose;
  truth.climb_end = t["climb_end_time"].as<double>();
  if (const YAML::Node ser = t["turbine_pose_series"]) {
    for (const char* which : {"true", "apparent"})
      for (const auto& row : ser[which])
        (which[0] == 't' ? truth.series_true : truth.series_apparent)
            .emplace_back(row[0].as<double>(), Pose4D{row[1].as<double>(), row[2].as<double>(),
                                                      row[3].as<double>(), row[4].as<double>()});
  }
  truth.start = t["start_time"].as<double>();
  truth.points_topic = t["points_topic"].as<std::string>();
  truth.scenario = t["scenario"].as<std::string>();
  truth.sensor = t["sensor"].as<std::string>();
  truth.distractors = t["distractors"] ? int(t["distractors"].size()) : 0;
  tools::dimensionsFromTruth(t, &cfg->matcher.turbine);
  tools::framesFromTruth(t, &cfg->registration);
  return truth;
}

struct Args {
  std::string bag, truth, config, pipeline = "ours", json;
  bool verbose = false, no_deskew = false, map_only = false;
  std::string lidar_driver;  // empty: the config's map_builder/lidar_driver
  long max_scans = -1;
};

void usage() {
  std::cerr << "usage: match_bag --bag FILE.bag --config matching.yaml [--truth FILE.truth.yaml]\n"
               "                 [--pipeline ours|fair|naive] [--json OUT.json] [--verbose]\n"
               "                 [--max-scans N] [--lidar-driver D] [--no-deskew] [--map-only]\n";
}

/// The command line (param_loader/strict_cli.h); false with *status set: exit with it.
bool parseArgs(int argc, char** argv, Args* a, int* status) {
  namespace cli = param_loader::cli;
  try {
    cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("-h") || args.is("--help")) {
        usage();
        *status = 0;
        return false;
      } else if (args.is("--bag")) {
        a->bag = args.text();
      } else if (args.is("--truth")) {
        a->truth = args.text();
      } else if (args.is("--config")) {
        a->config = args.text();
      } else if (args.is("--pipeline")) {
        a->pipeline = args.choice({"ours", "fair", "naive"});
      } else if (args.is("--json")) {
        a->json = args.output();
      } else if (args.is("--max-scans")) {
        a->max_scans = static_cast<long>(args.integer(1, std::numeric_limits<long>::max()));
      } else if (args.is("--verbose")) {
        a->verbose = true;
      } else if (args.is("--lidar-driver")) {
        a->lidar_driver = args.choice({"auto", "velodyne", "ouster_example1", "ouster_example2",
                                       "ouster_ros", "livox_ros_driver2"});
      } else if (args.is("--no-deskew")) {
        a->no_deskew = true;
      } else if (args.is("--map-only")) {
        a->map_only = true;
      } else {
        args.unknown();
      }
    }
    if (a->bag.empty()) throw cli::UsageError("--bag is required");
    if (a->config.empty())
      throw cli::UsageError("--config is required (the defaults live in config/matching.yaml)");
  } catch (const cli::UsageError& e) {
    *status = cli::usageError("match_bag", e);
    usage();
    return false;
  }
  if (a->truth.empty()) a->truth = tools::truthPathOf(a->bag);
  return true;
}

/// The configuration: the config file's sections (strict), the truth file's turbine and frames,
/// the command line's overrides. False with *status set: exit with it.
bool loadConfig(const Args& a, PipelineConfig* cfg, Truth* truth, int* status) {
  try {
    const YAML::Node root = YAML::LoadFile(a.config);
    tools::PipelineSections sections(root);
    sections.load(cfg);
    const std::string errs = sections.errors();
    if (!errs.empty()) {
      std::cerr << "match_bag: bad config " << a.config << ": " << errs << "\n";
      *status = 2;
      return false;
    }
    *truth = readTruth(a.truth, cfg);
  } catch (const YAML::Exception& e) {
    std::cerr << "match_bag: cannot read YAML: " << e.what() << "\n";
    *status = 1;
    return false;
  }
  if (!a.lidar_driver.empty()) cfg->registration.lidar_driver = a.lidar_driver;
  if (a.no_deskew) cfg->registration.deskew = false;
  const std::string bad = validate(*cfg);
  if (!bad.empty()) {
    std::cerr << "match_bag: invalid configuration: " << bad << "\n";
    *status = 1;
    return false;
  }
  return true;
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

/// One evaluation as the report sees it.
struct EvalSample {
  bool accepted = false;
  Pose4D pose;
  double score_m2 = 0, evidence_s = 0;
};

/// The run over the bag's scans: ours or a baseline on the same registration, and every figure
/// of the report.
class Run {
 public:
  Run(const Args& a, const PipelineConfig& cfg, const Truth& truth, long scans_total)
      : a_(a), cfg_(cfg), truth_(truth), ours_(cfg) {
    if (a.pipeline == "fair") baseline_ = bench::makeFairBaseline(cfg);
    if (a.pipeline == "naive") baseline_ = bench::makeNaiveBaseline(cfg);
    half_scan_ = (a.max_scans >= 0 ? std::min(a.max_scans, scans_total) : scans_total) / 2;
  }

  /// False once --max-scans scans are in.
  bool wantsMore() const { return a_.max_scans < 0 || scans_ < a_.max_scans; }

  /// One cloud of the bag (`clock_s`: its record time, what rosbag play puts on /clock).
  void scan(const sensor_msgs::PointCloud2& msg, double clock_s, const tf2::BufferCore& tfb) {
    const double t0 = threadCpuMs();
    ScanRegistrar& reg = ours_.registrar();
    const TfLookup lookup = tools::bagTfLookup(tfb, msg.header.stamp);
    const RawCloud raw = rawCloudOf(msg);
    ScanResult r;
    if (baseline_) {  // the same registration; the baseline's own map takes the scan
      ScanInput in;
      r = reg.prepare(raw, clock_s, lookup, &in);
      if (r.accepted()) {
        baseline_->addScan(in, raw.stamp_s);
        reg.commit(in, raw.stamp_s, &r, false);
      }
    } else {
      r = ours_.addScan(raw, clock_s, lookup);
    }
    if (!r.new_profile_note.empty())
      std::cerr << "match_bag: point times: " << r.new_profile_note << "\n";
    time_jumps_ += r.time_jumped;
    if (!r.accepted()) {
      countRefusal(r.verdict);
      return;
    }
    const double stamp = raw.stamp_s;
    ++scans_;
    const bool eval_now = !a_.map_only && r.evaluation_due;
    const double t_eval0 = threadCpuMs();
    if (eval_now) record(stamp, baseline_ ? evaluateBaseline(stamp) : evaluateOurs(stamp));
    peak_map_bytes_ =
        std::max(peak_map_bytes_, baseline_ ? baseline_->memoryBytes() : ours_.map().memoryBytes());
    const double t1 = threadCpuMs();
    noteMemory(stamp);
    cpu_ms_ += t1 - t0;
    cpu_max_scan_ = std::max(cpu_max_scan_, t_eval0 - t0);
    reg_ms_.push_back(t_eval0 - t0);
    amort_ms_.push_back(t1 - t0);
    if (eval_now) {
      eval_ms_.push_back(t1 - t_eval0);
      cpu_eval_max_ = std::max(cpu_eval_max_, t1 - t_eval0);
    }
  }

  /// The `key: value` report.
  std::string report() const;

 private:
  void countRefusal(ScanVerdict v) {
    if (v == ScanVerdict::kBadLayout)
      ++rejected_;
    else if (v == ScanVerdict::kNoTf)
      ++skipped_tf_;
    else
      ++refused_other_;
  }

  EvalSample evaluateOurs(double stamp) {
    PipelineResult r;
    ours_.evaluate(stamp, &r);
    EvalSample e;
    e.accepted = r.evaluation.accepted;
    e.pose = r.evaluation.T_world_turbine;
    e.evidence_s = r.evaluation.evidence_stamp_s;
    e.score_m2 = r.evaluation.have_match ? r.evaluation.best.score_m2 : 0;
    if (a_.verbose) printOurs(stamp, r, e);
    map_ms_.push_back(r.ms_extract);
    ground_ms_.push_back(r.ms_ground);
    cluster_ms_.push_back(r.ms_cluster);
    match_ms_.push_back(r.ms_match);
    peak_buffers_bytes_ = std::max(peak_buffers_bytes_, bench::oursMemoryBytes(ours_, r));
    return e;
  }

  EvalSample evaluateBaseline(double stamp) {
    bench::EvalOut eo;
    bench::StageMs sm;
    baseline_->evaluate(stamp, &eo, &sm);
    EvalSample e;
    e.accepted = eo.accepted;
    e.pose = eo.pose;
    e.score_m2 = eo.score_m2;
    e.evidence_s = stamp;
    map_ms_.push_back(sm.map);
    ground_ms_.push_back(sm.ground);
    cluster_ms_.push_back(sm.cluster);
    match_ms_.push_back(sm.match);
    if (a_.verbose)
      std::fprintf(stderr,
                   "t=%6.1f map %6zu free %6zu clusters %3zu | %s | ms %.0f/%.0f/%.0f/%.0f\n",
                   stamp - truth_.start, eo.map_points, eo.free_points, eo.clusters,
                   eo.status.c_str(), sm.map, sm.ground, sm.cluster, sm.match);
    return e;
  }

  void printOurs(double stamp, const PipelineResult& r, const EvalSample& e) const {
    char err[96] = "";
    if (e.accepted && truth_.have) {  // the accepted pose against the truth at its evidence stamp
      const Errors x = errorsOf(e.pose, truth_.apparentAt(e.evidence_s));
      std::snprintf(err, sizeof err, " | err %.3f m %.3f m %.2f deg", x.horizontal, x.vertical,
                    x.yaw_deg);
    }
    const Pose4D& b = r.evaluation.best.T_world_turbine;
    std::fprintf(stderr,
                 "t=%6.1f map %6zu free %6zu clusters %3zu | %s | best %.2f %.2f %.2f yaw "
                 "%.1f score %.3f%s | ms %.0f/%.0f/%.0f/%.0f\n",
                 stamp - truth_.start, r.map.size(), r.ground_free.size(), r.clusters.size(),
                 r.evaluation.status.c_str(), b.x, b.y, b.z, b.yaw * 180 / M_PI,
                 r.evaluation.best.score_m2, err, r.ms_extract, r.ms_ground, r.ms_cluster,
                 r.ms_match);
  }

  /// One evaluation's outcome: acceptance, the final pose and its errors against the truth.
  void record(double stamp, const EvalSample& e) {
    ++evaluations_;
    if (!e.accepted) return;
    if (!accepted_) first_accept_ = stamp;
    accepted_ = true;
    final_pose_ = e.pose;
    final_score_ = e.score_m2;
    final_stamp_ = e.evidence_s;
    if (truth_.have) {  // against the pose at the TF's own (evidence) stamp
      const Errors x = errorsOf(e.pose, truth_.apparentAt(e.evidence_s));
      max_err_h_ = std::max(max_err_h_, x.horizontal);
      max_err_yaw_ = std::max(max_err_yaw_, x.yaw_deg);
      if (x.horizontal > kWrongTfHorizontalM || x.yaw_deg > kWrongTfYawDeg) ++wrong_tf_;
    }
  }

  void noteMemory(double stamp) {
    map_bytes_end_ = baseline_ ? baseline_->memoryBytes() : ours_.map().memoryBytes();
    if (baseline_) peak_buffers_bytes_ = std::max(peak_buffers_bytes_, map_bytes_end_);
    if (scans_ == half_scan_) map_bytes_at_half_ = map_bytes_end_;
    if (truth_.have && map_bytes_at_60s_ == 0 && stamp - truth_.start >= 60.0)
      map_bytes_at_60s_ = map_bytes_end_;
  }

  /// An accepted pose farther than this from the truth counts as a wrong TF.
  static constexpr double kWrongTfHorizontalM = 2.0, kWrongTfYawDeg = 10.0;

  const Args& a_;
  const PipelineConfig& cfg_;
  const Truth& truth_;
  Pipeline ours_;  // also the registration of a baseline run
  std::unique_ptr<bench::BenchPipeline> baseline_;
  // Thread CPU per scan (registration), per evaluation and per stage of the evaluations [ms].
  std::vector<double> reg_ms_, eval_ms_, map_ms_, ground_ms_, cluster_ms_, match_ms_, amort_ms_;
  long rejected_ = 0, skipped_tf_ = 0, refused_other_ = 0, time_jumps_ = 0;
  long scans_ = 0, evaluations_ = 0, wrong_tf_ = 0, half_scan_ = 0;
  double cpu_ms_ = 0, cpu_max_scan_ = 0, cpu_eval_max_ = 0;
  double final_stamp_ = 0, first_accept_ = -1, max_err_h_ = 0, max_err_yaw_ = 0;
  bool accepted_ = false;
  Pose4D final_pose_;
  double final_score_ = 0;
  std::size_t peak_map_bytes_ = 0, map_bytes_at_60s_ = 0, map_bytes_end_ = 0,
              peak_buffers_bytes_ = 0, map_bytes_at_half_ = 0;
};

std::string Run::report() const {
  rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  TowerFit tower;
  if (truth_.have && !baseline_) {
    Cloud map_now;
    ours_.map().extract(&map_now);
    tower = fitTowerCircles(map_now, truth_.apparentAt(final_stamp_), cfg_.matcher.turbine);
  }
  const bool scored = accepted_ && truth_.have;
  const Errors e = scored ? errorsOf(final_pose_, truth_.apparentAt(final_stamp_)) : Errors();
  const Errors et = scored ? errorsOf(final_pose_, truth_.trueAt(final_stamp_)) : Errors();
  const ScanRegistrar& reg = ours_.registrar();
  const double MiB = 1 << 20;
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(3);
  out << "pipeline: " << a_.pipeline << "\nscenario: " << truth_.scenario
      << "\nsensor: " << truth_.sensor << "\nscans: " << scans_
      << "\nscans_skipped_no_tf: " << skipped_tf_ << "\nscans_refused: " << refused_other_
      << "\ntime_jumps: " << time_jumps_ << "\nevaluations: " << evaluations_
      << "\ncpu_ms_per_scan: " << (scans_ ? cpu_ms_ / double(scans_) : 0)
      << "\ncpu_ms_max_scan_registration: " << cpu_max_scan_
      << "\ncpu_ms_max_evaluation: " << cpu_eval_max_
      << "\npeak_map_MiB: " << double(peak_map_bytes_) / MiB
      << "\npeak_buffers_MiB: " << double(peak_buffers_bytes_) / MiB
      << "\nmap_MiB_at_60s: " << double(map_bytes_at_60s_) / MiB
      << "\nmap_MiB_at_half: " << double(map_bytes_at_half_) / MiB
      << "\nmap_MiB_at_end: " << double(map_bytes_end_) / MiB
      << "\npeak_rss_MiB: " << double(ru.ru_maxrss) / 1024.0
      << "\naccepted: " << (accepted_ ? "true" : "false")
      << "\nfirst_accept_s: " << (accepted_ ? first_accept_ - truth_.start : -1.0)
      << "\nclimb_end_s: " << (truth_.have ? truth_.climb_end - truth_.start : -1.0)
      << "\naccepted_before_climb_end: "
      << (accepted_ && first_accept_ <= truth_.climb_end ? "true" : "false")
      << "\nscore_m2: " << final_score_ << "\nx: " << final_pose_.x << "\ny: " << final_pose_.y
      << "\nz: " << final_pose_.z << "\nyaw_deg: " << final_pose_.yaw * 180 / M_PI
      << "\nhorizontal_error_m: " << e.horizontal << "\nvertical_error_m: " << e.vertical
      << "\nyaw_error_deg: " << e.yaw_deg << "\nhorizontal_error_vs_true_pose_m: " << et.horizontal
      << "\nyaw_error_vs_true_pose_deg: " << et.yaw_deg
      << "\nmax_horizontal_error_while_accepted_m: " << max_err_h_
      << "\nmax_yaw_error_while_accepted_deg: " << max_err_yaw_
      << "\nwrong_tf_evaluations: " << wrong_tf_
      << "\nlidar_driver: " << cfg_.registration.lidar_driver
      << "\ndeskew: " << (cfg_.registration.deskew ? "true" : "false")
      << "\npoint_time_field: " << reg.pointTimeField()
      << "\npoint_times_out_of_scan: " << reg.timesOutOfScan() << "\nclouds_rejected: " << rejected_
      << "\nscans_not_deskewed: " << reg.scansNotDeskewed()
      << "\ntower_fit_points: " << tower.points << "\ntower_fit_slices: " << tower.slices
      << "\ntower_fit_rms_m: " << tower.rms_m << "\n";
  // Distributions of thread CPU [ms]: registration per scan, each evaluation and its stages, and
  // the whole work of each scan (registration + the evaluation it triggered).
  const std::pair<const char*, const std::vector<double>*> dists[] = {
      {"registration", &reg_ms_},    {"evaluation", &eval_ms_},       {"stage_map", &map_ms_},
      {"stage_ground", &ground_ms_}, {"stage_cluster", &cluster_ms_}, {"stage_match", &match_ms_},
      {"scan_total", &amort_ms_}};
  for (const auto& [name, v] : dists) {
    const Dist d = distOf(*v);
    double sum = 0;
    for (double x : *v) sum += x;
    out << "cpu_ms_" << name << "_p50: " << d.p50 << "\ncpu_ms_" << name << "_p95: " << d.p95
        << "\ncpu_ms_" << name << "_max: " << d.max << "\ncpu_ms_" << name
        << "_per_scan: " << (scans_ ? sum / double(scans_) : 0) << "\n";
  }
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  int status = 0;
  if (!parseArgs(argc, argv, &a, &status)) return status;
  PipelineConfig cfg;
  Truth truth;
  if (!loadConfig(a, &cfg, &truth, &status)) return status;
  // ---- the bag: TF first (whole bag), then the scans in order
  rosbag::Bag bag;
  try {
    bag.open(a.bag, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "match_bag: cannot open " << a.bag << ": " << e.what() << "\n";
    return 1;
  }
  tf2::BufferCore tfb(ros::Duration(1e6));
  tools::loadBagTf(bag, &tfb);
  const std::string topic = tools::pointsTopic(bag, truth.points_topic);
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  Run run(a, cfg, truth, long(view.size()));
  for (const auto& m : view) {
    auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) continue;
    if (!run.wantsMore()) break;
    run.scan(*msg, m.getTime().toSec(), tfb);
  }
  const std::string report = run.report();
  std::cout << report;
  if (!a.json.empty() && !tools::writeJsonReport(report, a.json)) {
    std::cerr << "match_bag: cannot write --json '" << a.json << "'\n";
    return 2;
  }
  return 0;
}
