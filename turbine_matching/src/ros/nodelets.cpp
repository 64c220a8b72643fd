// The four pipeline stages as nodelets: thin shells over the ROS-free core (message conversion,
// parameters, TF, publishing). All heavy PCL/ROS templates of the package live in this one TU.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nodelet/nodelet.h>
#include <pcl_conversions/pcl_conversions.h>
#include <pcl_ros/point_cloud.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <std_msgs/Header.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <turbine_matching/TurbineMatch.h>

#include <pcl/io/pcd_io.h>
#include <algorithm>
#include <boost/make_shared.hpp>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <deque>
#include <memory>
#include <mutex>
#include <pluginlib/class_list_macros.hpp>
#include <set>
#include <thread>

#include "deskewed_cloud.h"
#include "stage_nodelet.h"
#include "turbine_matching/config_keys.h"
#include "turbine_matching/map_pairing.h"
#include "turbine_matching/pipeline.h"
#include "uninit_cloud.h"

namespace turbine_matching {

using CloudXYZ = pcl::PointCloud<pcl::PointXYZ>;
using CloudXYZL = pcl::PointCloud<pcl::PointXYZL>;

namespace {
/// CPU time of the calling thread [ms] (not wall time: the machine may be loaded).
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
double cpuMs(double t0_ms) {
  return threadCpuMs() - t0_ms;
}

}  // namespace

// ============================================================== stage 1 + 2: map builder
// A shell over the core's ScanRegistrar (pipeline.h): the message, the TF buffer behind its
// lookup callback, the publications and the diagnostics.
class MapBuilderNodelet : public StageNodelet {
 private:
  void loadParameters(ParamLoader& p) override {
    loadRegistration(p, &cfg_);
    p.get("diagnostics_period_s", &diagnostics_period_s_);
    p.check(validate(cfg_));
    p.check(diagnostics_period_s_ > 0.0 && diagnostics_period_s_ <= 60.0,
            "diagnostics_period_s must be in (0, 60] s");
  }
  bool hasDiagnostics() const override { return true; }

  void start() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    registrar_ = std::make_unique<ScanRegistrar>(cfg_);
    registrar_->setDeskewedOutput(&deskewed_);  // for ~deskewed_out (rotor stage)
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh);
    map_pub_ = pnh.advertise<CloudXYZ>("map_out", 1);
    scans_pub_ = pnh.advertise<std_msgs::Header>("scans_out", 10);
    recent_pub_ = pnh.advertise<CloudXYZ>("recent_out", 1);
    deskewed_pub_ = pnh.advertise<sensor_msgs::PointCloud2>("deskewed_out", 2);  // rotor stage
    sub_ = pnh.subscribe("points_in", 2, &MapBuilderNodelet::cloudCallback, this);
    // Wall timer: diagnostics keep coming when every scan is refused or the clock stands still.
    diag_timer_ = nh.createWallTimer(ros::WallDuration(diagnostics_period_s_),
                                     &MapBuilderNodelet::diagTimer, this);
    NODELET_INFO("map builder ready: %s -> %s", sub_.getTopic().c_str(),
                 map_pub_.getTopic().c_str());
  }

  /// The core's TfLookup on the TF buffer, at the message's stamp + offset (ros::Time arithmetic).
  TfLookup lookupAt(const ros::Time& stamp) {
    return [this, stamp](const std::string& target, const std::string& source, double offset_s,
                         bool latest, double timeout_s, Eigen::Isometry3f* T, std::string* error) {
      try {
        const ros::Time t = latest ? ros::Time(0) : stamp + ros::Duration(offset_s);
        const auto tf = tf_buffer_->lookupTransform(target, source, t, ros::Duration(timeout_s));
        *T = tf2::transformToEigen(tf).cast<float>();
        return true;
      } catch (const tf2::TransformException& e) {
        *error = e.what();
        return false;
      }
    };
  }

  void cloudCallback(const boost::shared_ptr<const UninitPointCloud2>& msg) {
    const double t0 = threadCpuMs();
    std::lock_guard<std::mutex> lock(mutex_);
    const ScanResult r = registrar_->addScan(rawCloudOf(*msg), ros::Time::now().toSec(),
                                             lookupAt(msg->header.stamp));
    if (r.time_jumped) {  // the registrar cleared the map and the recent points
      NODELET_WARN("ROS time jumped backwards (bag loop?): clearing the map and the TF buffer");
      tf_buffer_->clear();
    }
    if (!r.new_profile_note.empty())
      NODELET_ERROR("point times on %s: %s", sub_.getTopic().c_str(), r.new_profile_note.c_str());
    if (!r.accepted()) {
      NODELET_WARN_THROTTLE(5.0, "scan on %s refused (%s); %zu refused so far, map kept",
                            sub_.getTopic().c_str(), r.detail.c_str(),
                            registrar_->guard().refused());
      return;
    }
    if (r.body_tf_missing)
      NODELET_WARN_THROTTLE(10.0, "no TF %s <- %s: self filter box applied in the sensor frame",
                            cfg_.body_frame.c_str(), msg->header.frame_id.c_str());
    std_msgs::Header h;  // "a scan with this stamp reached the map"
    h.seq = msg->header.seq;
    h.stamp = msg->header.stamp;
    h.frame_id = msg->header.frame_id;
    scans_pub_.publish(h);
    if (deskewed_pub_.getNumSubscribers() > 0)  // the rotor stage's input: this scan, de-skewed
      deskewed_pub_.publish(deskewedToMsg(deskewed_, msg->header.stamp, cfg_.world_frame));
    const ScanStats& st = r.stats;
    if (st.inserted == 0)
      NODELET_WARN_THROTTLE(
          5.0, "scan with %zu points had no valid return (%zu invalid, %zu out of range)",
          st.input_points, st.invalid_points, st.range_rejected);
    if (st.out_of_map > 0)
      NODELET_WARN_THROTTLE(10.0, "%zu points outside the map's key range dropped", st.out_of_map);
    const double ms = cpuMs(t0);
    ms_sum_ += ms;
    last_ms_ = ms;
    if (r.evaluation_due) publishMap(msg->header.stamp);
  }

  /// The map and the recent points, for stages 3-6 (the evaluation schedule said so).
  void publishMap(const ros::Time& stamp) {
    auto out = boost::make_shared<CloudXYZ>();
    registrar_->map().extract(out.get());
    out->header.frame_id = cfg_.world_frame;
    out->header.stamp = pcl_conversions::toPCL(stamp);
    out->header.seq = std::uint32_t(registrar_->map().scans());  // documented: scans in the map
    // the recent points first: the matcher pairs them with the clusters of this map by stamp
    auto recent = boost::make_shared<CloudXYZ>();
    registrar_->recent().extract(recent.get());
    recent->header = out->header;
    recent_pub_.publish(recent);
    map_pub_.publish(out);
  }

  void diagTimer(const ros::WallTimerEvent&) {
    std::lock_guard<std::mutex> lock(mutex_);
    const ScanRegistrar& reg = *registrar_;
    const ScanGuard& guard = reg.guard();
    diagnostic_msgs::DiagnosticStatus s;
    const std::size_t refused = guard.refused();
    const bool new_refusals = refused > refused_reported_;
    refused_reported_ = refused;
    const bool new_bad_times = reg.timesOutOfScan() > time_out_of_scan_reported_;
    time_out_of_scan_reported_ = reg.timesOutOfScan();
    const auto& notes = reg.profileNotes();
    s.level = new_refusals || new_bad_times || !notes.empty()
                  ? diagnostic_msgs::DiagnosticStatus::WARN
                  : diagnostic_msgs::DiagnosticStatus::OK;
    s.message = new_refusals     ? "scans refused: " + reg.lastRefusal()
                : new_bad_times  ? "point times outside the scan window (dropped, counted)"
                : !notes.empty() ? "point times not as lidar_driver says: " + *notes.begin()
                                 : "mapping";
    s.values = {kv("scans", reg.scans()),
                kv("scans_refused", refused),
                kv("time_jumps", guard.jumps()),
                kv("last_refusal", reg.lastRefusal()),
                kv("newest_scan_stamp", guard.newest() > 0 ? guard.newest() : 0.0),
                kv("voxels", reg.map().size()),
                kv("memory_MiB", double(reg.map().memoryBytes()) / (1 << 20)),
                kv("recent_memory_MiB", double(reg.recent().memoryBytes()) / (1 << 20)),
                kv("last_scan_cpu_ms", last_ms_),
                kv("mean_scan_cpu_ms", reg.scans() ? ms_sum_ / double(reg.scans()) : 0.0),
                kv("lidar_driver", cfg_.lidar_driver),
                kv("point_time_field", reg.pointTimeField()),
                kv("point_times_out_of_scan", reg.timesOutOfScan()),
                kv("scans_not_deskewed", reg.scansNotDeskewed())};
    for (std::size_t i = 1; i < std::size_t(ScanVerdict::kCount); ++i)
      s.values.push_back(
          kv(std::string("refused_") + key(ScanVerdict(i)), guard.count(ScanVerdict(i))));
    publishStatus(s, "map", ros::Time::now());
  }

  RegistrationConfig cfg_;
  double diagnostics_period_s_ = 1;
  std::unique_ptr<ScanRegistrar> registrar_;
  DeskewedScan deskewed_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber sub_;
  ros::Publisher map_pub_, scans_pub_, recent_pub_;
  ros::Publisher deskewed_pub_;  // rotor stage input
  ros::WallTimer diag_timer_;
  std::mutex mutex_;
  std::size_t time_out_of_scan_reported_ = 0, refused_reported_ = 0;
  double ms_sum_ = 0, last_ms_ = 0;
};

// ============================================================== stage 3: ground removal
class GroundFilterNodelet : public StageNodelet {
 private:
  void loadParameters(ParamLoader& p) override {
    loadGround(p, &cfg_);
    p.check(validate(cfg_));
  }
  void start() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    free_pub_ = pnh.advertise<CloudXYZ>("ground_free_out", 1);
    ground_pub_ = pnh.advertise<CloudXYZ>("ground_out", 1);
    sub_ = pnh.subscribe("cloud_in", 1, &GroundFilterNodelet::callback, this);
  }
  void callback(const boost::shared_ptr<const CloudXYZ>& in) {
    if (in->empty()) {
      NODELET_WARN_THROTTLE(10.0, "empty cloud: nothing to do");
      return;
    }
    auto free = boost::make_shared<CloudXYZ>();
    auto ground = boost::make_shared<CloudXYZ>();
    const GroundPlane g = removeGround(*in, cfg_, free.get(), ground.get());
    if (!g.found)
      NODELET_WARN_THROTTLE(
          10.0, "no near-horizontal ground plane found in %zu points: nothing removed", in->size());
    else
      NODELET_DEBUG("ground plane slope %.1f deg, %zu inliers", g.slopeDeg(), g.inliers);
    free->header = in->header;
    ground->header = in->header;
    ground_pub_.publish(ground);  // first: the matcher pairs the ground with the clusters by stamp
    free_pub_.publish(free);
  }
  GroundRemovalConfig cfg_;
  ros::Subscriber sub_;
  ros::Publisher free_pub_, ground_pub_;
};

// ============================================================== stage 4: clustering
class ClusterNodelet : public StageNodelet {
 private:
  void loadParameters(ParamLoader& p) override {
    loadClustering(p, &cfg_);
    p.check(validate(cfg_));
  }
  void start() override {
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pub_ = pnh.advertise<CloudXYZL>("clusters_out", 1);
    viz_pub_ = pnh.advertise<pcl::PointCloud<pcl::PointXYZRGB>>("clusters_viz_out", 1);
    sub_ = pnh.subscribe("cloud_in", 1, &ClusterNodelet::callback, this);
  }
  void callback(const boost::shared_ptr<const CloudXYZ>& in) {
    const auto clusters = euclideanClusters(*in, cfg_);
    auto out = boost::make_shared<CloudXYZL>();
    out->header = in->header;
    for (std::size_t c = 0; c < clusters.size(); ++c)
      for (int i : clusters[c]) {
        pcl::PointXYZL q;
        q.x = (*in)[i].x;
        q.y = (*in)[i].y;
        q.z = (*in)[i].z;
        q.label = std::uint32_t(c);
        out->push_back(q);
      }
    out->width = std::uint32_t(out->size());
    out->height = 1;
    pub_.publish(out);
    if (viz_pub_.getNumSubscribers()) {
      auto viz = boost::make_shared<pcl::PointCloud<pcl::PointXYZRGB>>();
      viz->header = in->header;
      for (const auto& q : *out) {
        pcl::PointXYZRGB r;
        r.x = q.x;
        r.y = q.y;
        r.z = q.z;
        const std::uint32_t h = (q.label + 1) * 2654435761u;  // a distinct colour per id
        r.r = std::uint8_t(64 + (h & 0xBF));
        r.g = std::uint8_t(64 + ((h >> 8) & 0xBF));
        r.b = std::uint8_t(64 + ((h >> 16) & 0xBF));
        viz->push_back(r);
      }
      viz->width = std::uint32_t(viz->size());
      viz->height = 1;
      viz_pub_.publish(viz);
    }
  }
  ClusteringConfig cfg_;
  ros::Subscriber sub_;
  ros::Publisher pub_, viz_pub_;
};

// ============================================================== stage 5 + 6: matcher
//
// Threading (README "Threads"): the subscriber callbacks and the state timer run on the manager's
// worker threads and never wait for an evaluation. callback() only stores the newest map's
// clusters (with its ground and recent points) in `pairing_` and wakes the evaluation thread; a
// map not yet evaluated when the next one arrives is replaced (counted: maps_skipped). The
// evaluation thread owns the core while it evaluates:
//   - `input_mutex_` (held for microseconds): pairing_, pending_scan_s_;
//   - `matcher_mutex_` (held for a whole evaluation): matcher_ and everything published from it.
// The scan callback records the newest scan stamp under input_mutex_ only; whoever next holds
// matcher_mutex_ (the evaluation thread, or the state timer) hands it to the core first. The state
// timer only try_locks matcher_mutex_: while an evaluation runs it skips that tick (the evaluation
// publishes the state itself; the next tick repeats the clock check). Lock order: matcher_mutex_
// before input_mutex_, never the other way.
class MatcherNodelet : public StageNodelet {
 public:
  ~MatcherNodelet() override {
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      stop_ = true;
    }
    input_cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  void loadParameters(ParamLoader& p) override {
    double time_jump_back_s = 0;
    p.get("world_frame", &world_frame_);
    p.get("turbine_frame", &turbine_frame_);
    p.get("state_check_rate_hz", &state_check_rate_hz_);
    p.get("model_pcd", &model_pcd_);
    p.get("time_jump_back_s", &time_jump_back_s);
    loadMatcher(p, &cfg_);
    loadMatcherTurbine(p, &cfg_);
    p.check(validate(cfg_));
    p.check(!world_frame_.empty() && !turbine_frame_.empty() && world_frame_ != turbine_frame_,
            "world_frame and turbine_frame must be set and differ");
    p.check(state_check_rate_hz_ > 0 && state_check_rate_hz_ <= 200,
            "state_check_rate_hz must be in (0, 200] Hz");
    p.check(time_jump_back_s > 0, "time_jump_back_s must be > 0 s");
    clock_jump_ = TimeJump(time_jump_back_s);
    map_jump_ = TimeJump(time_jump_back_s);
    if (!model_pcd_.empty()) {  // read here: an unreadable file is a refusal to start
      model_.reset(new CloudXYZL);
      if (pcl::io::loadPCDFile(model_pcd_, *model_) < 0 || model_->empty())
        p.check("model_pcd '" + model_pcd_ + "' could not be read or is empty");
    }
  }
  bool hasDiagnostics() const override { return true; }

  void start() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const double t0 = threadCpuMs();
    matcher_ = std::make_unique<TurbineMatcher>(cfg_, model_);
    NODELET_INFO("model %s: %zu points in %.0f ms CPU",
                 model_pcd_.empty() ? "built from parameters" : model_pcd_.c_str(),
                 matcher_->model()->size(), cpuMs(t0));
    match_pub_ = pnh.advertise<turbine_matching::TurbineMatch>("match_out", 5, true);
    best_pub_ = pnh.advertise<CloudXYZ>("best_cluster_out", 1, true);
    model_pub_ = pnh.advertise<CloudXYZ>("model_out", 1, true);
    sub_ = pnh.subscribe("clusters_in", 1, &MatcherNodelet::callback, this);
    ground_sub_ = pnh.subscribe("ground_in", 1, &MatcherNodelet::groundCallback, this);
    scans_sub_ = pnh.subscribe("scans_in", 20, &MatcherNodelet::scanCallback, this);
    recent_sub_ = pnh.subscribe("recent_in", 5, &MatcherNodelet::recentCallback, this);
    last_msg_.header.frame_id = world_frame_;
    last_msg_.state_name = toString(MatchState::kSearching);
    last_msg_.status = "no map yet";
    worker_ = std::thread(&MatcherNodelet::evaluationLoop, this);
    // Wall timer, ROS time inside: the scan-gap check must run even when no map arrives.
    state_timer_ = nh.createWallTimer(ros::WallDuration(1.0 / state_check_rate_hz_),
                                      &MatcherNodelet::stateTimer, this);
  }

  void groundCallback(const boost::shared_ptr<const CloudXYZ>& in) {
    std::lock_guard<std::mutex> lock(input_mutex_);
    pairing_.setGround(in);
  }

  void recentCallback(const boost::shared_ptr<const CloudXYZ>& in) {
    std::lock_guard<std::mutex> lock(input_mutex_);
    pairing_.addRecent(in);  // kept for a few maps (map_pairing.h)
  }

  void scanCallback(const std_msgs::HeaderConstPtr& h) {
    std::lock_guard<std::mutex> lock(input_mutex_);  // never waits for an evaluation
    pending_scan_s_ = std::max(pending_scan_s_, h->stamp.toSec());
  }

  /// Hands the newest scan stamp seen by scanCallback to the core. Caller holds matcher_mutex_.
  void syncScans() {
    double t;
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      t = pending_scan_s_;
    }
    if (t > -1e299) matcher_->noteScan(t);  // the core keeps the newest
  }

  /// One map to evaluate: the clusters and, looked up when they arrived, the ground and recent
  /// points of the same map (the core's MapPairing).
  using Pairing = MapPairing<boost::shared_ptr<const CloudXYZL>, boost::shared_ptr<const CloudXYZ>>;
  using PendingMap = Pairing::Map;

  /// Subscriber callback: stores the newest map and returns (no evaluation here).
  void callback(const boost::shared_ptr<const CloudXYZL>& in) {
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      pairing_.addClusters(in);  // a map not yet evaluated is replaced (maps_skipped)
    }
    input_cv_.notify_one();
  }

  void evaluationLoop() {
    for (;;) {
      PendingMap m;
      {
        std::unique_lock<std::mutex> lock(input_mutex_);
        input_cv_.wait(lock, [this] { return stop_ || pairing_.hasPending(); });
        if (stop_) return;
        m = pairing_.take();
      }
      std::lock_guard<std::mutex> lock(matcher_mutex_);
      try {
        evaluateMap(m);
      } catch (const std::exception& e) {  // never take the manager down
        NODELET_ERROR_THROTTLE(5.0, "evaluation failed: %s", e.what());
      }
    }
  }

  /// Fills the state fields of `m` from the matcher (and `accepted`, which follows the state).
  void fillState(turbine_matching::TurbineMatch* m) const {
    const MatchState st = matcher_->state();
    m->state = std::uint8_t(st);
    m->state_name = toString(st);
    m->accepted = isAccepted(st);
    m->evidence_stamp = m->accepted ? ros::Time(matcher_->evidenceStamp()) : ros::Time();
    m->evidence_age_s = matcher_->evidenceAge();
  }

  /// The evaluation thread, holding matcher_mutex_.
  void evaluateMap(const PendingMap& pm) {
    const double t0 = threadCpuMs();
    const boost::shared_ptr<const CloudXYZL>& in = pm.clusters;
    ros::Time stamp;
    pcl_conversions::fromPCL(in->header.stamp, stamp);
    syncScans();
    if (map_jump_.wentBack(stamp.toSec())) {  // the map builder reset on a confirmed time jump
      NODELET_WARN("map stamps went back (time jump): match reset, TF %s -> %s withdrawn",
                   world_frame_.c_str(), turbine_frame_.c_str());
      resetMatch();
    }
    CloudXYZ pts;
    pts.reserve(in->size());
    std::vector<std::vector<int>> clusters;
    for (const auto& q : *in) {
      if (q.label >= clusters.size()) clusters.resize(q.label + 1);
      clusters[q.label].push_back(int(pts.size()));
      pts.push_back(pcl::PointXYZ(q.x, q.y, q.z));
    }
    clusters.erase(
        std::remove_if(clusters.begin(), clusters.end(), [](const auto& c) { return c.empty(); }),
        clusters.end());
    const MatchState before = matcher_->state();
    // The ground of the same map fixes the tower-foot height; the recent points of the same map
    // are the rotor and nacelle as they are now (a yawing nacelle).
    if (!pm.recent && cfg_.rotor_from_recent)
      NODELET_WARN_THROTTLE(10.0, "no recent points for the map at %.3f: rotor from the map",
                            stamp.toSec());
    const Evaluation ev =
        matcher_->evaluate(pts, clusters, pm.ground.get(), stamp.toSec(), pm.recent.get());
    ++evaluations_;
    const double ms = cpuMs(t0);
    if (ev.state != before) logTransition(before, ev);
    NODELET_INFO_THROTTLE(5.0, "evaluation %zu: %d clusters, %d candidates, %s: %s (%.0f ms CPU)",
                          evaluations_, ev.clusters_total, ev.candidates_evaluated,
                          toString(ev.state), ev.status.c_str(), ms);

    turbine_matching::TurbineMatch m;
    m.header.stamp = stamp;
    m.header.frame_id = world_frame_;
    const Pose4D& P = ev.accepted ? ev.T_world_turbine : ev.best.T_world_turbine;
    m.pose = tf2::toMsg(P.isometry());
    m.x_m = P.x;
    m.y_m = P.y;
    m.z_m = P.z;
    m.yaw_rad = P.yaw;
    m.score_m2 = ev.have_match ? ev.best.score_m2 : 0.0;
    m.inlier_fraction = ev.best.inlier_fraction;
    m.front_back_margin_m2 = ev.have_match ? ev.best.flipped_score_m2 - ev.best.score_m2 : 0.0;
    m.cluster_size = std::uint32_t(ev.best.cluster_size);
    m.scans_used = in->header.seq;
    m.candidates_evaluated = std::uint32_t(ev.candidates_evaluated);
    m.clusters_total = std::uint32_t(ev.clusters_total);
    m.stable_count = std::uint32_t(ev.stable_count);
    m.status = ev.status;
    fillState(&m);
    last_msg_ = m;
    last_eval_ms_ = ms;
    match_pub_.publish(m);
    // The TF is a fact about the evidence: stamped with the evidence stamp, sent once per stamp
    // (tf2 drops repeated stamps with TF_REPEATED_DATA), never while not accepted.
    if (ev.accepted && ev.new_evidence) sendTf(ev.T_world_turbine, matcher_->evidenceStamp());

    if (ev.have_match && !ev.best.cluster_indices.empty()) {
      auto best = boost::make_shared<CloudXYZ>();
      for (int ci : ev.best.cluster_indices)
        for (int i : clusters[std::size_t(ci)]) best->push_back(pts[i]);
      best->header = in->header;
      best_pub_.publish(best);
      auto model = boost::make_shared<CloudXYZ>();
      const Eigen::Isometry3f T = P.isometry().cast<float>();
      for (const auto& q : *matcher_->model()) {
        const Eigen::Vector3f w = T * Eigen::Vector3f(q.x, q.y, q.z);
        model->push_back(pcl::PointXYZ(w.x(), w.y(), w.z()));
      }
      model->header = in->header;
      model_pub_.publish(model);
    }
    publishDiagnostics();
  }

  void sendTf(const Pose4D& pose, double evidence_s) {
    if (!(evidence_s > last_tf_stamp_)) return;  // each evidence stamp once
    last_tf_stamp_ = evidence_s;
    geometry_msgs::TransformStamped t = tf2::eigenToTransform(pose.isometry());
    t.header.stamp = ros::Time(evidence_s);
    t.header.frame_id = world_frame_;
    t.child_frame_id = turbine_frame_;
    broadcaster_.sendTransform(t);
  }

  void logTransition(MatchState before, const Evaluation& ev) {
    if (ev.state == MatchState::kLost)
      NODELET_WARN("%s -> LOST (%s): TF %s -> %s withdrawn, searching the whole map",
                   toString(before), toString(matcher_->lostReason()), world_frame_.c_str(),
                   turbine_frame_.c_str());
    else if (isAccepted(ev.state) && !isAccepted(before))
      NODELET_INFO(
          "turbine ACCEPTED (%s -> %s) at x=%.2f y=%.2f z=%.2f yaw=%.1f deg, score %.3f "
          "m^2",
          toString(before), toString(ev.state), ev.T_world_turbine.x, ev.T_world_turbine.y,
          ev.T_world_turbine.z, ev.T_world_turbine.yaw * 180 / M_PI, ev.accepted_score_m2);
    else
      NODELET_INFO("%s -> %s: %s", toString(before), toString(ev.state), ev.status.c_str());
  }

  /// Caller holds matcher_mutex_.
  void resetMatch() {
    matcher_->reset();
    last_tf_stamp_ = -1e300;
    {
      std::lock_guard<std::mutex> lock(input_mutex_);
      pairing_.reset();  // a map of the old timeline is never evaluated after the reset
      pending_scan_s_ = -1e300;
    }
    last_msg_ = turbine_matching::TurbineMatch();  // nothing of the old map survives
    last_msg_.header.frame_id = world_frame_;
    last_msg_.status = "reset (time jump)";
  }

  void stateTimer(const ros::WallTimerEvent&) {
    // Never wait for an evaluation on a manager thread: it publishes the state itself, and the
    // next tick repeats this check (clock_jump_ is only advanced here, under the lock).
    std::unique_lock<std::mutex> lock(matcher_mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    const ros::Time now = ros::Time::now();
    if (now.isZero()) return;
    bool changed = false;
    if (clock_jump_.wentBack(now.toSec())) {  // the clock went back: reset
      NODELET_WARN("ROS time jumped backwards: match reset, TF %s -> %s withdrawn",
                   world_frame_.c_str(), turbine_frame_.c_str());
      resetMatch();
      map_jump_.reset();
      changed = true;
    }
    syncScans();
    const MatchState before = matcher_->state();
    if (matcher_->checkClock(now.toSec())) {
      changed = true;
      if (matcher_->state() == MatchState::kLost)
        NODELET_WARN(
            "%s -> LOST: no scan reached the map for %.1f s (> max_scan_gap_s %.1f s): "
            "TF %s -> %s withdrawn",
            toString(before), now.toSec() - matcher_->newestScanStamp(), cfg_.max_scan_gap_s,
            world_frame_.c_str(), turbine_frame_.c_str());
      else
        NODELET_INFO("%s -> %s", toString(before), toString(matcher_->state()));
    }
    if (changed) {  // the state is news: say it now, not at the next evaluation
      turbine_matching::TurbineMatch m = last_msg_;
      m.header.stamp = now;
      fillState(&m);
      if (matcher_->state() == MatchState::kLost)
        m.status = std::string("LOST: ") + toString(matcher_->lostReason());
      last_msg_ = m;
      match_pub_.publish(m);
    }
    if (changed || (now - last_diag_).toSec() >= 1.0 || now < last_diag_) publishDiagnostics();
  }

  void publishDiagnostics() {
    const ros::Time now = ros::Time::now();
    last_diag_ = now;
    diagnostic_msgs::DiagnosticStatus s;
    const MatchState st = matcher_->state();
    s.level = st == MatchState::kTracking ? diagnostic_msgs::DiagnosticStatus::OK
              : st == MatchState::kLost   ? diagnostic_msgs::DiagnosticStatus::ERROR
                                          : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = std::string(toString(st)) + ": " + last_msg_.status;
    s.values = {kv("state", toString(st)),
                kv("accepted", int(isAccepted(st))),
                kv("evidence_stamp", isAccepted(st) ? matcher_->evidenceStamp() : 0.0),
                kv("evidence_age_s", matcher_->evidenceAge()),
                kv("newest_scan_stamp",
                   matcher_->newestScanStamp() > 0 ? matcher_->newestScanStamp() : 0.0),
                kv("lost_reason", toString(matcher_->lostReason())),
                kv("score_m2", last_msg_.score_m2),
                kv("candidates", last_msg_.candidates_evaluated),
                kv("clusters", last_msg_.clusters_total),
                kv("evaluations", evaluations_),
                kv("maps_skipped", maps_skipped()),
                kv("evaluation_cpu_ms", last_eval_ms_),
                kv("scans_used", last_msg_.scans_used)};
    publishStatus(s, "match", now);
  }

  std::string world_frame_, turbine_frame_, model_pcd_;
  double state_check_rate_hz_ = 10.0, last_tf_stamp_ = -1e300, last_eval_ms_ = 0;
  ros::Time last_diag_;
  MatcherConfig cfg_;
  std::size_t maps_skipped() {
    std::lock_guard<std::mutex> lock(input_mutex_);
    return pairing_.mapsSkipped();
  }

  // guarded by matcher_mutex_ (the evaluation thread, or the state timer when it gets the lock)
  std::mutex matcher_mutex_;
  std::unique_ptr<TurbineMatcher> matcher_;
  TimeJump clock_jump_, map_jump_;  // the ROS clock; the map stamps (the map builder's reset)
  CloudXYZL::Ptr model_;            // model_pcd, or null: built from the parameters
  std::size_t evaluations_ = 0;
  turbine_matching::TurbineMatch last_msg_;
  // guarded by input_mutex_ (subscriber callbacks; held for microseconds)
  std::mutex input_mutex_;
  std::condition_variable input_cv_;
  bool stop_ = false;
  Pairing pairing_;  // the newest map's clusters with its ground and recent points
  double pending_scan_s_ = -1e300;
  std::thread worker_;  // the evaluation thread (last member: joined in the destructor)
  ros::Subscriber sub_, ground_sub_, scans_sub_, recent_sub_;
  ros::Publisher match_pub_, best_pub_, model_pub_;
  ros::WallTimer state_timer_;
  tf2_ros::TransformBroadcaster broadcaster_;
};

}  // namespace turbine_matching

PLUGINLIB_EXPORT_CLASS(turbine_matching::MapBuilderNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::GroundFilterNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::ClusterNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(turbine_matching::MatcherNodelet, nodelet::Nodelet)
