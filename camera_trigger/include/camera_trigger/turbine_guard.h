// When may the trigger bridge act on the turbine TF (docs/CONTRACTS.md 8.2, issue 12.2). ROS-free.
// The same rules as trajectory_gen's Python TurbineGuard:
//  - the newest TurbineMatch must say `accepted` (states TRACKING or STALE);
//  - its evidence_stamp and the stamp of the newest transform from the expected publisher must
//    both be younger than max_turbine_age_s (a stamp more than that in the future is refused too);
//  - only transforms published by `turbine_publisher` (the matcher's node name on the master; for
//    a nodelet, its manager) are used. A world -> turbine transform from anyone else is refused and
//    blocks everything while it is fresh: for max_turbine_age_s after the last one on /tf, for
//    good after one on /tf_static (a static transform never expires in a TF buffer).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace camera_trigger {

struct TurbineGuardConfig {
  double max_turbine_age_s = 0.0;  ///< s, older evidence or TF is not used
  std::string turbine_publisher;   ///< callerid of the only trusted world -> turbine publisher
};

std::string validate(const TurbineGuardConfig& c);

/// The fields of turbine_matching/TurbineMatch the guard uses.
struct MatchSummary {
  bool accepted = false;
  std::uint8_t state = 0;
  std::string state_name;
  double evidence_stamp_s = 0.0;  ///< s, ROS time of the newest supporting scan
  std::string status;
};

enum class TransformVerdict { kTaken, kRefused, kRefusedNewPublisher };

struct GuardDecision {
  bool ok = false;
  std::string reason;  ///< why not, or what was accepted
  Eigen::Isometry3d T_world_turbine = Eigen::Isometry3d::Identity();
  double stamp_s = 0.0;
  double evidence_age_s = 0.0;
};

class TurbineGuard {
 public:
  explicit TurbineGuard(const TurbineGuardConfig& config) : config_(config) {}

  void onMatch(const MatchSummary& m) { match_ = m; }
  /// A world -> turbine transform seen on /tf (is_static false) or /tf_static, with its publisher.
  TransformVerdict onTransform(const std::string& callerid, double stamp_s,
                               const Eigen::Isometry3d& T_world_turbine, bool is_static,
                               double now_s);
  GuardDecision evaluate(double now_s) const;

  /// Publishers refused so far whose block is still active at now_s.
  std::vector<std::string> activeForeign(double now_s) const;
  std::size_t refusedCount() const { return refused_; }

 private:
  struct Foreign {
    double last_s = 0.0;
    bool is_static = false;
  };
  TurbineGuardConfig config_;
  std::optional<MatchSummary> match_;
  std::optional<Eigen::Isometry3d> T_;
  double T_stamp_s_ = 0.0;
  std::map<std::string, Foreign> foreign_;
  std::size_t refused_ = 0;
};

}  // namespace camera_trigger
