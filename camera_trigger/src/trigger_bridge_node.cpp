// trigger_bridge: the serial link to the trigger board (docs/CONTRACTS.md section 6) as a ROS node.
// Thin shell over camera_trigger_core: loads and validates parameters, runs one I/O thread that
// owns the termios port (open, reconnect, read, write), publishes Shot messages stamped through the
// clock mapping, and turns TF (world->base_link, world->turbine) plus the gimbal direction into the
// board's distance window and arming. All board state is reconciled from STATUS replies, so a
// command lost in a reset or an unplug is sent again.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_srvs/Trigger.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "camera_trigger/Shot.h"
#include "camera_trigger/arming_policy.h"
#include "camera_trigger/blade_window.h"
#include "camera_trigger/board_session.h"
#include "camera_trigger/clock_mapping.h"
#include "camera_trigger/seed_planner.h"
#include "camera_trigger/serial_port.h"
#include "camera_trigger/turbine_guard.h"
#include "param_loader/strict_loader.h"
#include "tf2_msgs/TFMessage.h"
#include "turbine_description/load.h"
#include "turbine_matching/RotorState.h"
#include "turbine_matching/TurbineMatch.h"

namespace camera_trigger {
namespace {

const char* kLog = "trigger_bridge";
/// On shutdown: how long to wait for the board's `OK DISARM` before exiting anyway.
constexpr double kShutdownDisarmTimeoutS = 0.5;

/// SIGTERM as SIGINT (roscpp handles only SIGINT): an orderly ROS shutdown, so the board is
/// disarmed before the process exits. ros::requestShutdown() only sets a flag (what roscpp's own
/// SIGINT handler does).
void onSigterm(int) {
  ros::requestShutdown();
}

struct BridgeConfig {  // every value from the parameters (config/trigger_bridge.yaml)
  std::string port;
  int baud = 0;
  double reconnect_period_s = 0.0;
  double ping_period_s = 0.0;
  double status_period_s = 0.0;
  double policy_rate_hz = 0.0;
  std::string world_frame;
  std::string base_frame;
  std::string turbine_frame;
  std::string gimbal_frame;  // empty: base_link + offset + yaw/pitch
  Eigen::Vector3d gimbal_offset_m = Eigen::Vector3d::Zero();
  double gimbal_yaw_rad = 0.0;
  double gimbal_pitch_rad = 0.0;
  std::string camera_frame;
  double window_min_update_m = 0.0;
  TurbineDimensions turbine;
  WindowConfig window;
  ArmingConfig arming;
  ClockMappingConfig clock;
  BoardSettings board;
  TurbineGuardConfig guard;
  bool seed_enabled = true;
  SeedPlannerConfig seed;
};

/// Loads every key through the strict loader (docs/CONTRACTS.md 8.1): defaults live only in
/// config/trigger_bridge.yaml. Returns false (the errors logged, naming each key) on any problem.
bool loadConfig(const ros::NodeHandle& pnh, BridgeConfig* c) {
  using param_loader::Range;
  auto p = param_loader::StrictLoader::fromNodeHandle(pnh, kLog);
  p.get("port", &c->port, false);
  p.get("baud", &c->baud);
  p.get("reconnect_period_s", &c->reconnect_period_s, Range::above(0.0));
  // At most half the firmware's host-silence timeout (config.h kHostTimeoutMs, 3 s): a slower
  // ping would let an armed board disarm itself while this bridge is alive.
  p.get("ping_period_s", &c->ping_period_s, Range::leftOpen(0.0, 1.5));
  p.get("status_period_s", &c->status_period_s, Range::above(0.0));
  p.get("policy_rate_hz", &c->policy_rate_hz, Range::leftOpen(0.0, 200.0));
  p.get("world_frame", &c->world_frame, false);
  p.get("base_frame", &c->base_frame, false);
  p.get("turbine_frame", &c->turbine_frame, false);
  p.get("gimbal_frame", &c->gimbal_frame);
  p.get("camera_frame", &c->camera_frame, false);
  std::vector<double> offset{0.0, 0.0, 0.0};
  if (p.get("gimbal_offset_m", &offset, 3))
    c->gimbal_offset_m = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  p.get("gimbal_yaw_rad", &c->gimbal_yaw_rad);
  p.get("gimbal_pitch_rad", &c->gimbal_pitch_rad);
  p.get("window/min_update_m", &c->window_min_update_m, Range::atLeast(0.0));
  p.get("max_turbine_age_s", &c->guard.max_turbine_age_s, Range::above(0.0));
  p.get("turbine_publisher", &c->guard.turbine_publisher, false);

  // every dimension under turbine/ (the launch file loads a turbine_description turbine file)
  turbine_description::loadDimensions(p, "turbine/", &c->turbine);

  WindowConfig& w = c->window;
  p.get("window/margin_m", &w.margin_m);
  p.get("window/sensor_min_m", &w.sensor_min_m);
  p.get("window/sensor_max_m", &w.sensor_max_m);
  p.get("window/min_incidence_cos", &w.min_incidence_cos);

  ArmingConfig& a = c->arming;
  p.get("arming/arm_speed_mps", &a.arm_speed_mps);
  p.get("arming/disarm_speed_mps", &a.disarm_speed_mps);
  p.get("arming/dwell_s", &a.dwell_s);
  p.get("arming/miss_dwell_s", &a.miss_dwell_s);
  p.get("arming/speed_window_s", &a.speed_window_s);
  p.get("arming/pose_timeout_s", &a.pose_timeout_s);

  ClockMappingConfig& k = c->clock;
  p.get("clock/window_s", &k.window_s);
  p.get("clock/segments", &k.segments);
  p.get("clock/min_drift_span_s", &k.min_drift_span_s);
  p.get("clock/max_drift_ppm", &k.max_drift_ppm);
  p.get("clock/max_residual_s", &k.max_residual_s);
  p.get("clock/reset_after_outliers", &k.reset_after_outliers);
  p.get("clock/max_round_trip_s", &k.max_round_trip_s);

  BoardSettings& b = c->board;
  p.get("board/n_frames", &b.n_frames);
  p.get("board/m_frames", &b.m_frames);
  p.get("board/hold_ms", &b.hold_ms);
  p.get("board/pulse_ms", &b.pulse_ms);
  p.get("board/mode", &b.mode);
  p.get("shutter_lag_ms", &b.lag_ms, Range::closed(0, 2000));  // firmware kLagMaxMs
  p.get("seed/enabled", &c->seed_enabled);
  p.get("seed/max_rotor_state_age_s", &c->seed.max_rotor_state_age_s, Range::above(0.0));
  p.get("seed/drop_holdoff_s", &c->seed.drop_holdoff_s, Range::atLeast(0.0));
  c->seed.turbine_frame = c->turbine_frame;

  p.check(SerialPort::supportedBaud(c->baud), "baud " + std::to_string(c->baud) + " unsupported");
  p.check(c->gimbal_offset_m.allFinite() && std::isfinite(c->gimbal_yaw_rad) &&
              std::isfinite(c->gimbal_pitch_rad),
          "gimbal_offset_m, gimbal_yaw_rad and gimbal_pitch_rad must be finite");
  for (const std::string& err :
       {validate(c->turbine), validate(c->window), validate(c->arming), validate(c->clock),
        validate(c->board), validate(c->guard), validate(c->seed)}) {
    p.check(err);
  }
  return p.finish();
}

}  // namespace

class TriggerBridge {
 public:
  TriggerBridge(ros::NodeHandle nh, ros::NodeHandle pnh, const BridgeConfig& config)
      : nh_(nh),
        pnh_(pnh),
        config_(config),
        session_(config.clock, config.board, config.baud,
                 [this](LogLevel l, const std::string& k, const std::string& t) { log(l, k, t); }),
        policy_(config.arming),
        guard_(config.guard),
        seed_policy_(config.seed),
        tf_listener_(tf_buffer_),
        gimbal_pitch_rad_(config.gimbal_pitch_rad) {
    shots_pub_ = pnh_.advertise<Shot>("shots_out", 50);
    diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5);
    pitch_sub_ = pnh_.subscribe("gimbal_pitch_in", 5, &TriggerBridge::onPitch, this);
    match_sub_ = pnh_.subscribe("match_in", 5, &TriggerBridge::onMatch, this);
    rotor_sub_ = pnh_.subscribe("rotor_state_in", 5, &TriggerBridge::onRotorState, this);
    // The raw /tf and /tf_static with their publishers: world -> turbine is taken only from
    // turbine_publisher (a second publisher is refused and blocks arming).
    // (Member callbacks taking a MessageEvent: a lambda would be wrapped as a ConstPtr callback
    // and lose the connection header, i.e. the publisher's name.)
    tf_sub_ = nh_.subscribe("/tf", 100, &TriggerBridge::onTfDynamic, this);
    tf_static_sub_ = nh_.subscribe("/tf_static", 100, &TriggerBridge::onTfStatic, this);
    arm_srv_ = pnh_.advertiseService("arm", &TriggerBridge::onArm, this);
    disarm_srv_ = pnh_.advertiseService("disarm", &TriggerBridge::onDisarm, this);
    auto_srv_ = pnh_.advertiseService("auto", &TriggerBridge::onAuto, this);
    policy_timer_ = nh_.createTimer(ros::Duration(1.0 / config_.policy_rate_hz),
                                    &TriggerBridge::onPolicyTimer, this);
    ping_timer_ = nh_.createTimer(ros::Duration(config_.ping_period_s),
                                  [this](const ros::TimerEvent&) { session_.requestPing(); });
    status_timer_ = nh_.createTimer(ros::Duration(config_.status_period_s),
                                    [this](const ros::TimerEvent&) { session_.requestStatus(); });
    diag_timer_ = nh_.createTimer(ros::Duration(1.0), &TriggerBridge::onDiagnostics, this);
    io_thread_ = std::thread(&TriggerBridge::ioLoop, this);
  }

  ~TriggerBridge() { stop(); }

  /// Orderly exit (after ros::spin() returned: no timer can re-arm): sends DISARM to a connected
  /// board and waits up to kShutdownDisarmTimeoutS for its `OK DISARM`, then ends the I/O thread.
  /// A board left armed would fire shots nobody stamps or tags (docs/fault_matrix.md, bridge
  /// restart). A crash cannot do this: the firmware's host-silence watchdog covers it.
  void stop() {
    if (!io_thread_.joinable()) return;
    stopping_ = true;  // the I/O thread no longer reconnects
    if (session_.snapshot().connected) {
      const ros::WallTime t0 = ros::WallTime::now();
      const uint64_t before = session_.disarmForShutdown();
      bool confirmed = false;
      while ((ros::WallTime::now() - t0).toSec() < kShutdownDisarmTimeoutS) {
        const SessionSnapshot s = session_.snapshot();
        if (s.disarms_confirmed > before) {
          confirmed = true;
          break;
        }
        if (!s.connected) break;
        ros::WallDuration(0.005).sleep();
      }
      const double dt = (ros::WallTime::now() - t0).toSec();
      if (confirmed) {
        shutdownLog("shutting down: trigger board disarmed (OK DISARM after %.3f s)", dt);
      } else {
        shutdownLog(
            "shutting down: NO 'OK DISARM' from the trigger board within %.3f s: it may "
            "stay armed until its host-silence watchdog disarms it",
            dt);
      }
    } else {
      shutdownLog("shutting down: no trigger board connected, nothing to disarm");
    }
    running_ = false;
    io_thread_.join();
  }

 private:
  /// After ros::shutdown() rosconsole prints nothing any more: these go to stderr directly.
  __attribute__((format(printf, 1, 2))) static void shutdownLog(const char* fmt, ...) {
    std::va_list args;
    va_start(args, fmt);
    std::fprintf(stderr, "[trigger_bridge] ");
    std::vfprintf(stderr, fmt, args);
    std::fprintf(stderr, "\n");
    va_end(args);
  }

  /// Core messages to rosconsole, throttled per kind (5 s) except the rare ones.
  void log(LogLevel level, const std::string& key, const std::string& text) {
    if (level == LogLevel::kDebug) {
      ROS_DEBUG_NAMED(kLog, "%s", text.c_str());
      return;
    }
    if (level == LogLevel::kWarn) {
      std::lock_guard<std::mutex> lock(log_mutex_);
      const ros::WallTime now = ros::WallTime::now();
      auto it = last_log_.find(key);
      if (it != last_log_.end() && (now - it->second).toSec() < 5.0) return;
      last_log_[key] = now;
      ROS_WARN_NAMED(kLog, "%s", text.c_str());
      return;
    }
    ROS_INFO_NAMED(kLog, "%s", text.c_str());
  }

  // ---------------------------------------------------------------- I/O thread (owns port_)
  void ioLoop() {
    ros::WallTime next_open(0.0);
    char buf[512];
    std::vector<ShotRecord> shots;
    // Not ros::ok(): after a shutdown request this thread still carries stop()'s DISARM.
    while (running_) {
      std::string err;
      if (!port_.isOpen()) {
        if (stopping_) break;
        if (ros::WallTime::now() < next_open) {
          ros::WallDuration(0.02).sleep();
          continue;
        }
        if (!port_.open(config_.port, config_.baud, &err)) {
          ROS_WARN_THROTTLE_NAMED(10.0, kLog,
                                  "trigger board not reachable (%s); retrying every %.1f s",
                                  err.c_str(), config_.reconnect_period_s);
          next_open = ros::WallTime::now() + ros::WallDuration(config_.reconnect_period_s);
          continue;
        }
        ROS_INFO_NAMED(kLog, "trigger board port %s open at %d baud", config_.port.c_str(),
                       config_.baud);
        session_.onConnected();
      }
      bool ok = true;
      for (const std::string& cmd : session_.takeOutbox()) {
        const double t_send = ros::Time::now().toSec();
        if (!port_.writeAll(cmd, 200, &err)) {
          ok = false;
          break;
        }
        session_.onSent(cmd, t_send);
        ROS_DEBUG_NAMED(kLog, "-> %s", cmd.substr(0, cmd.size() - 1).c_str());
      }
      if (ok) {
        const long n = port_.readSome(buf, sizeof(buf), 10, &err);
        const double t_recv = ros::Time::now().toSec();
        if (n < 0) {
          ok = false;
        } else if (n > 0) {
          shots.clear();
          session_.onBytes(buf, static_cast<std::size_t>(n), t_recv, &shots);
          for (const ShotRecord& r : shots) publishShot(r);
        }
      }
      if (!ok) {
        port_.close();
        session_.onDisconnected();
        next_open = ros::WallTime::now() + ros::WallDuration(config_.reconnect_period_s);
        ROS_WARN_NAMED(kLog, "trigger board on %s lost (%s); reconnecting every %.1f s",
                       config_.port.c_str(), err.c_str(), config_.reconnect_period_s);
      }
    }
    port_.close();
  }

  void publishShot(const ShotRecord& r) {
    Shot shot;
    shot.header.stamp.fromSec(r.stamp_s);
    shot.header.frame_id = config_.camera_frame;
    shot.seq = r.seq;
    shot.board_time_us = r.board_time_us;
    shot.boot_count = r.boot_count;
    shot.distance_m = static_cast<float>(r.dist_cm) * 0.01f;
    shot.mode = std::string(1, r.mode);
    shot.stamp_uncertainty_s = static_cast<float>(r.uncertainty_s);
    shots_pub_.publish(shot);
    ROS_DEBUG_NAMED(kLog, "shot %u/%u at %.6f (%.2f m, %c)", r.boot_count, r.seq, r.stamp_s,
                    shot.distance_m, r.mode);
  }

  // ---------------------------------------------------------------- ROS callbacks (main thread)
  void onPitch(const std_msgs::Float64::ConstPtr& msg) {
    if (!std::isfinite(msg->data) || std::fabs(msg->data) > M_PI) {
      ROS_WARN_THROTTLE_NAMED(5.0, kLog, "ignoring gimbal pitch %f rad", msg->data);
      return;
    }
    gimbal_pitch_rad_ = msg->data;
  }

  void onMatch(const turbine_matching::TurbineMatch::ConstPtr& msg) {
    MatchSummary m;
    m.accepted = msg->accepted;
    m.state = msg->state;
    m.state_name = msg->state_name;
    m.evidence_stamp_s = msg->evidence_stamp.toSec();
    m.status = msg->status;
    std::lock_guard<std::mutex> lock(guard_mutex_);
    guard_.onMatch(m);
  }

  void onRotorState(const turbine_matching::RotorState::ConstPtr& msg) {
    RotorStateSummary r;
    r.valid = msg->valid;
    r.stamp_s = msg->header.stamp.toSec();
    r.frame_id = msg->header.frame_id;
    r.angular_velocity_rad_s = msg->angular_velocity_rad_s;
    r.blade_azimuth_rad = msg->blade_azimuth_rad;
    rotor_ = r;
    const double now = ros::Time::now().toSec();
    GuardDecision guard;
    {
      std::lock_guard<std::mutex> lock(guard_mutex_);
      guard = guard_.evaluate(now);
    }
    std::optional<DiscHit> hit;
    Eigen::Vector3d origin, dir;
    std::string why;
    if (guard.ok && gimbalRay(&origin, &dir, &why)) {
      hit = intersectDisc(config_.turbine, guard.T_world_turbine, origin, dir);
    }
    seedStep(now, guard, hit, true);
  }

  /// The seeded prediction: SEED at each rotor state that passes, SEED OFF when it stops.
  void seedStep(double now, const GuardDecision& guard, const std::optional<DiscHit>& hit,
                bool new_rotor_state) {
    const SessionSnapshot snap = session_.snapshot();
    SeedInputs in;
    in.now_s = now;
    in.enabled = config_.seed_enabled;
    in.guard_ok = guard.ok;
    in.guard_reason = guard.reason;
    in.hit = hit;
    in.rotor = rotor_;
    in.clock_valid = snap.connected && snap.clock_valid;
    in.drops = snap.seed_drops;
    in.new_rotor_state = new_rotor_state;
    const bool was = seed_policy_.seeding();
    const SeedAction a = seed_policy_.update(in);
    if (a.kind == SeedAction::kSeed) {
      if (!session_.sendSeed(a.plan.crossing_s, a.plan.period_s)) return;
      if (!was) {
        ROS_INFO_NAMED(kLog, "SEED: predictive shots from the rotor state (%s, lag %d ms)",
                       a.plan.reason.c_str(), config_.board.lag_ms);
      }
      ROS_DEBUG_NAMED(kLog, "seed: crossing at %.6f, period %.6f s", a.plan.crossing_s,
                      a.plan.period_s);
    } else if (a.kind == SeedAction::kOff) {
      session_.stopSeed();
      ROS_WARN_NAMED(kLog, "SEED OFF: back to the board's own mode: %s", a.reason.c_str());
    }
    // A seed the session lost (board reset, reconnect) while the policy still seeds: the next
    // rotor state sends it again (sendSeed needs the new clock mapping first).
  }

  void onTfDynamic(const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, false); }
  void onTfStatic(const ros::MessageEvent<tf2_msgs::TFMessage const>& e) { onTf(e, true); }
  void onTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event, bool is_static) {
    const double now = ros::Time::now().toSec();
    for (const geometry_msgs::TransformStamped& t : event.getMessage()->transforms) {
      if (t.child_frame_id != config_.turbine_frame) continue;
      const std::string& who = event.getPublisherName();
      if (t.header.frame_id != config_.world_frame) {
        ROS_WARN_THROTTLE_NAMED(10.0, kLog, "ignoring %s -> %s from %s (expected parent %s)",
                                t.header.frame_id.c_str(), t.child_frame_id.c_str(), who.c_str(),
                                config_.world_frame.c_str());
        continue;
      }
      TransformVerdict v;
      {
        std::lock_guard<std::mutex> lock(guard_mutex_);
        v = guard_.onTransform(who, t.header.stamp.toSec(), tf2::transformToEigen(t), is_static,
                               now);
      }
      if (v == TransformVerdict::kRefusedNewPublisher) {
        ROS_ERROR_NAMED(kLog,
                        "REFUSED %s -> %s from a second publisher %s on %s (only %s is trusted): "
                        "disarmed while it publishes",
                        config_.world_frame.c_str(), config_.turbine_frame.c_str(), who.c_str(),
                        is_static ? "/tf_static" : "/tf", config_.guard.turbine_publisher.c_str());
      }
    }
  }

  bool setOverride(ArmingOverride o, const std::string& what, std_srvs::Trigger::Response& res) {
    policy_.setOverride(o);
    ROS_INFO_NAMED(kLog, "arming override: %s", what.c_str());
    res.success = true;
    res.message = what;
    return true;
  }
  bool onArm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return setOverride(ArmingOverride::kForceArmed, "forced armed (call ~auto to return)", res);
  }
  bool onDisarm(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return setOverride(ArmingOverride::kForceDisarmed, "forced disarmed (call ~auto to return)",
                       res);
  }
  bool onAuto(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    return setOverride(ArmingOverride::kAuto, "automatic arming policy", res);
  }

  /// The gimbal ray in world: from TF world->gimbal_frame (+x), or base_link + offset + yaw/pitch.
  bool gimbalRay(Eigen::Vector3d* origin, Eigen::Vector3d* dir, std::string* why) {
    try {
      if (!config_.gimbal_frame.empty()) {
        const Eigen::Isometry3d T_world_gimbal = tf2::transformToEigen(
            tf_buffer_.lookupTransform(config_.world_frame, config_.gimbal_frame, ros::Time(0)));
        *origin = T_world_gimbal.translation();
        *dir = T_world_gimbal.linear() * Eigen::Vector3d::UnitX();
        return true;
      }
      const Eigen::Isometry3d T_world_base = tf2::transformToEigen(
          tf_buffer_.lookupTransform(config_.world_frame, config_.base_frame, ros::Time(0)));
      // Pitch as trajectory_gen's `gimbal_pitch`: positive up, negative down (an elevation angle;
      // the rotation about +y is its negative).
      const Eigen::Matrix3d R_base_gimbal =
          (Eigen::AngleAxisd(config_.gimbal_yaw_rad, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(-gimbal_pitch_rad_, Eigen::Vector3d::UnitY()))
              .toRotationMatrix();
      *origin = T_world_base * config_.gimbal_offset_m;
      *dir = T_world_base.linear() * R_base_gimbal * Eigen::Vector3d::UnitX();
      return true;
    } catch (const tf2::TransformException& ex) {
      *why = std::string("no gimbal pose: ") + ex.what();
      return false;
    }
  }

  void onPolicyTimer(const ros::TimerEvent&) {
    const ros::Time now = ros::Time::now();
    // Odometry for the speed estimate.
    try {
      const geometry_msgs::TransformStamped T =
          tf_buffer_.lookupTransform(config_.world_frame, config_.base_frame, ros::Time(0));
      // A static (stamp 0) transform is valid at any time.
      const ros::Time stamp = T.header.stamp.isZero() ? now : T.header.stamp;
      if (stamp != last_pose_stamp_) {
        last_pose_stamp_ = stamp;
        policy_.addPose(stamp.toSec(),
                        Eigen::Vector3d(T.transform.translation.x, T.transform.translation.y,
                                        T.transform.translation.z));
      }
    } catch (const tf2::TransformException& ex) {
      ROS_WARN_THROTTLE_NAMED(10.0, kLog, "no odometry %s -> %s: %s", config_.world_frame.c_str(),
                              config_.base_frame.c_str(), ex.what());
    }

    DistanceWindow window;
    DiscHit hit;
    std::optional<DiscHit> ray_hit;  // set when the gimbal ray is known (the seed's aim point)
    std::string why;
    Eigen::Vector3d origin, dir;
    GuardDecision guard;
    {
      std::lock_guard<std::mutex> lock(guard_mutex_);
      guard = guard_.evaluate(now.toSec());
      refused_tf_ = guard_.refusedCount();
    }
    // Log each change of the guard's verdict (its reason up to the first number), not every tick.
    auto kind = [](const std::string& r) { return r.substr(0, r.find_first_of("0123456789")); };
    if (guard.ok != guard_ok_ || kind(guard.reason) != kind(guard_reason_)) {
      if (guard.ok) {
        ROS_INFO_NAMED(kLog, "turbine guard: %s", guard.reason.c_str());
      } else {
        ROS_WARN_NAMED(kLog, "turbine guard: NOT using the turbine TF: %s", guard.reason.c_str());
      }
    }
    guard_ok_ = guard.ok;
    guard_reason_ = guard.reason;
    if (!guard.ok) {
      why = guard.reason;
    } else if (gimbalRay(&origin, &dir, &why)) {
      hit = intersectDisc(config_.turbine, guard.T_world_turbine, origin, dir);
      ray_hit = hit;
      window = computeWindow(hit, config_.window);
      why = window.valid ? "" : (hit.hits ? "window outside the sensor range" : hit.reason);
    }
    seedStep(now.toSec(), guard, ray_hit, false);
    const ArmingDecision decision =
        policy_.update(now.toSec(), window.valid, guard.ok ? "" : "turbine guard: " + guard.reason);
    policy_reason_ = decision.reason + (why.empty() ? "" : " (" + why + ")");
    speed_mps_ = decision.speed_mps;
    window_ = window;
    if (window.valid) {
      // Outward to whole cm (the tolerance keeps 23.000000001 m at 2300 cm).
      const uint32_t min_cm = static_cast<uint32_t>(std::floor(window.min_m * 100.0 + 1e-6));
      const uint32_t max_cm = static_cast<uint32_t>(std::ceil(window.max_m * 100.0 - 1e-6));
      const double step_cm = config_.window_min_update_m * 100.0;
      if (!sent_window_ || std::fabs(static_cast<double>(min_cm) - sent_window_->first) > step_cm ||
          std::fabs(static_cast<double>(max_cm) - sent_window_->second) > step_cm) {
        sent_window_ = std::make_pair(min_cm, max_cm);
        session_.setDesiredWindow(min_cm, max_cm);
        ROS_INFO_THROTTLE_NAMED(2.0, kLog,
                                "window %.2f-%.2f m (blade expected at %.2f m, r=%.1f m)",
                                window.min_m, window.max_m, window.expected_m, hit.radial_m);
      }
    }
    if (decision.changed || decision.armed != armed_) {
      armed_ = decision.armed;
      session_.setDesiredArmed(armed_);
      ROS_INFO_NAMED(kLog, "%s: %s", armed_ ? "ARM" : "DISARM", policy_reason_.c_str());
    }
  }

  void onDiagnostics(const ros::TimerEvent&) {
    const SessionSnapshot s = session_.snapshot();
    diagnostic_msgs::DiagnosticArray arr;
    arr.header.stamp = ros::Time::now();
    diagnostic_msgs::DiagnosticStatus st;
    st.name = ros::this_node::getName() + ": trigger board";
    st.hardware_id = config_.port;
    auto kv = [&st](const std::string& k, const std::string& v) {
      diagnostic_msgs::KeyValue p;
      p.key = k;
      p.value = v;
      st.values.push_back(p);
    };
    auto num = [](double v, int prec) {
      char b[64];
      std::snprintf(b, sizeof(b), "%.*f", prec, v);
      return std::string(b);
    };
    auto win = [](uint32_t a, uint32_t b) { return std::to_string(a) + "-" + std::to_string(b); };
    if (!s.connected) {
      st.level = diagnostic_msgs::DiagnosticStatus::ERROR;
      st.message = "board not connected";
    } else if (!s.have_status) {
      st.level = diagnostic_msgs::DiagnosticStatus::WARN;
      st.message = "connected, no STATUS yet";
    } else if (!s.clock_valid) {
      st.level = diagnostic_msgs::DiagnosticStatus::WARN;
      st.message = "connected, board clock not mapped yet";
    } else if (s.status.armed != s.desired_armed) {
      st.level = diagnostic_msgs::DiagnosticStatus::WARN;
      st.message = "board arming differs from the policy (resending)";
    } else {
      st.level = diagnostic_msgs::DiagnosticStatus::OK;
      st.message = s.desired_armed ? "armed" : "disarmed";
    }
    kv("connected", s.connected ? "1" : "0");
    kv("connections", std::to_string(s.connections));
    kv("firmware", s.firmware);
    kv("hellos", std::to_string(s.hellos));
    kv("boot_count", std::to_string(s.boot_count));
    kv("policy_armed", s.desired_armed ? "1" : "0");
    kv("policy_reason", policy_reason_);
    kv("turbine_guard_ok", guard_ok_ ? "1" : "0");
    kv("turbine_guard_reason", guard_reason_);
    kv("turbine_tf_refused", std::to_string(refused_tf_));
    kv("speed_mps", num(speed_mps_, 3));
    kv("expected_distance_m", window_.valid ? num(window_.expected_m, 3) : "");
    kv("window_cm",
       s.desired_window_cm ? win(s.desired_window_cm->first, s.desired_window_cm->second) : "");
    kv("board_status", s.have_status ? "1" : "0");
    kv("board_armed", s.have_status ? (s.status.armed ? "1" : "0") : "");
    kv("board_win_cm", s.have_status ? win(s.status.win_min_cm, s.status.win_max_cm) : "");
    kv("board_mode", s.have_status ? std::string(1, s.status.mode) : "");
    kv("board_period_us", s.have_status ? std::to_string(s.status.period_us) : "");
    kv("board_shots", s.have_status ? std::to_string(s.status.shots) : "");
    kv("board_frames", s.have_status ? std::to_string(s.status.frames) : "");
    kv("board_bad_frames", s.have_status ? std::to_string(s.status.bad) : "");
    kv("shots_published", std::to_string(s.shots));
    kv("shots_lost", std::to_string(s.shots_lost));
    kv("stamps_clamped", std::to_string(s.stamps_clamped));
    kv("clock_valid", s.clock_valid ? "1" : "0");
    kv("clock_drift_ppm", num(s.clock_drift_ppm, 1));
    kv("clock_uncertainty_ms", num(s.clock_uncertainty_s * 1e3, 3));
    kv("clock_resets", std::to_string(s.clock_resets));
    kv("clock_rejected_samples", std::to_string(s.clock_rejected));
    kv("last_round_trip_ms", num(s.last_round_trip_s * 1e3, 3));
    kv("parse_errors", std::to_string(s.parse_errors));
    kv("board_errors", std::to_string(s.board_errors));
    kv("last_board_error", s.last_board_error);
    kv("board_watchdog_disarms", std::to_string(s.watchdog_disarms));
    kv("seeding", s.seeding ? "1" : "0");
    kv("seed_reason", seed_policy_.reason());
    kv("seeds_sent", std::to_string(s.seeds_sent));
    kv("seed_drops", std::to_string(s.seed_drops));
    kv("last_seed_drop_offset_ms", num(s.last_seed_drop_offset_us * 1e-3, 1));
    kv("board_seed", s.have_status ? (s.status.seed ? "1" : "0") : "");
    kv("shutter_lag_ms", std::to_string(config_.board.lag_ms));
    arr.status.push_back(st);
    diag_pub_.publish(arr);
  }

  ros::NodeHandle nh_, pnh_;
  BridgeConfig config_;
  BoardSession session_;  // thread-safe; shared by the I/O thread and the timers
  ros::Publisher shots_pub_, diag_pub_;
  ros::Subscriber pitch_sub_, match_sub_, rotor_sub_, tf_sub_, tf_static_sub_;
  ros::ServiceServer arm_srv_, disarm_srv_, auto_srv_;
  ros::Timer policy_timer_, ping_timer_, status_timer_, diag_timer_;

  SerialPort port_;  // I/O thread only

  // Main thread (timers, services) only.
  ArmingPolicy policy_;
  std::mutex guard_mutex_;  // the subscribers may run on other spinner threads one day
  TurbineGuard guard_;
  SeedPolicy seed_policy_;
  std::optional<RotorStateSummary> rotor_;
  bool guard_ok_ = false;
  std::string guard_reason_ = "starting";
  std::size_t refused_tf_ = 0;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  double gimbal_pitch_rad_;
  ros::Time last_pose_stamp_;
  bool armed_ = false;
  std::optional<std::pair<uint32_t, uint32_t>> sent_window_;
  DistanceWindow window_;
  std::string policy_reason_ = "starting";
  double speed_mps_ = -1.0;

  std::mutex log_mutex_;
  std::map<std::string, ros::WallTime> last_log_;

  std::atomic<bool> running_{true};
  std::atomic<bool> stopping_{false};
  std::thread io_thread_;
};

}  // namespace camera_trigger

int main(int argc, char** argv) {
  ros::init(argc, argv, "trigger_bridge");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  camera_trigger::BridgeConfig config;
  if (!camera_trigger::loadConfig(pnh, &config)) return 2;
  ROS_INFO_NAMED(
      camera_trigger::kLog,
      "port %s @ %d baud; frames %s/%s/%s gimbal %s; window margin %.2f m in "
      "[%.2f, %.2f] m; arm below %.2f m/s for %.1f s, disarm above %.2f m/s; turbine "
      "hub %.1f m, radius %.1f m, tilt %.1f deg; turbine TF only from %s, evidence younger than "
      "%.2f s",
      config.port.c_str(), config.baud, config.world_frame.c_str(), config.base_frame.c_str(),
      config.turbine_frame.c_str(),
      config.gimbal_frame.empty() ? "(base_link + offset + pitch)" : config.gimbal_frame.c_str(),
      config.window.margin_m, config.window.sensor_min_m, config.window.sensor_max_m,
      config.arming.arm_speed_mps, config.arming.dwell_s, config.arming.disarm_speed_mps,
      config.turbine.hub_height, config.turbine.rotor_radius, config.turbine.rotor_tilt_deg,
      config.guard.turbine_publisher.c_str(), config.guard.max_turbine_age_s);
  const camera_trigger::BoardSettings& b = config.board;
  ROS_INFO_NAMED(camera_trigger::kLog,
                 "clock fit: window %.0f s, %zu segments, drift after %.0f s, clamp %.0f ppm; "
                 "board settings (-1 = firmware default): N %d, M %d, HOLD %d ms, PULSE %d ms, "
                 "shutter lag (LAG) %d ms, MODE '%s'; ping %.2f s, status %.2f s, reconnect "
                 "%.2f s; seeding %s (rotor state younger than %.2f s, %.1f s pause after a drop)",
                 config.clock.window_s, config.clock.segments, config.clock.min_drift_span_s,
                 config.clock.max_drift_ppm, b.n_frames, b.m_frames, b.hold_ms, b.pulse_ms,
                 b.lag_ms, b.mode.c_str(), config.ping_period_s, config.status_period_s,
                 config.reconnect_period_s, config.seed_enabled ? "on" : "off",
                 config.seed.max_rotor_state_age_s, config.seed.drop_holdoff_s);
  std::signal(SIGTERM, &camera_trigger::onSigterm);
  camera_trigger::TriggerBridge bridge(nh, pnh, config);
  ros::spin();
  bridge.stop();
  return 0;
}
