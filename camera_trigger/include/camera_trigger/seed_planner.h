// Seeded prediction for the trigger board (docs/CONTRACTS.md section 6, issue 15): from the
// LiDAR's rotor estimate (turbine_matching/RotorState) and the station's aim point, the next
// instant a blade's centre line crosses the range finder's aim point, for `SEED <t_us>
// <period_us>`. ROS-free; the node maps the host time into board time with the clock mapping.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "camera_trigger/blade_window.h"

namespace camera_trigger {

/// The fields of turbine_matching/RotorState the planner uses (docs: issue 15's contract).
struct RotorStateSummary {
  bool valid = false;
  double stamp_s = 0.0;                 ///< s, the instant the azimuth refers to
  std::string frame_id;                 ///< must be the turbine frame
  double angular_velocity_rad_s = 0.0;  ///< about the rotor's +x, right-hand rule
  double blade_azimuth_rad = 0.0;       ///< [0, 2 pi / 3): blades mod 120 deg about +x from "up"
};

struct SeedPlannerConfig {
  std::string turbine_frame;           ///< RotorState.header.frame_id must be this
  double max_rotor_state_age_s = 0.0;  ///< s, older (or further in the future) is not used
  /// s, the board's accepted blade-pass periods (firmware config.h kPeriodMinUs, kPeriodMaxUs;
  /// test_seed_planner checks they agree)
  double min_period_s = 0.2;
  double max_period_s = 10.0;
  double drop_holdoff_s = 0.0;  ///< s without seeding after the board dropped a seed
};

std::string validate(const SeedPlannerConfig& c);

/// The azimuth of a point of the disc in RotorState's convention (about the rotor's +x from the
/// rotor plane's up, right-hand rule), in [0, 2 pi): the disc hit's blade_angle_rad is positive
/// toward +y, i.e. the opposite sense.
double aimAzimuthRad(const DiscHit& hit);

struct SeedPlan {
  bool ok = false;
  std::string reason;     ///< why not (or what is seeded)
  double crossing_s = 0;  ///< s (host time), the first blade-centre crossing at or after now
  double period_s = 0;    ///< s, blade-pass period (a third of the rotor's)
};

/// The next crossing at or after now_s of any of the three blades at aim_azimuth_rad, from the
/// rotor state extrapolated at its constant angular velocity.
SeedPlan planSeed(const SeedPlannerConfig& config, const RotorStateSummary& rotor,
                  double aim_azimuth_rad, double now_s);

/// What the bridge does with the board's seed, one decision per call.
struct SeedInputs {
  double now_s = 0.0;
  bool enabled = true;    ///< the seed_enabled parameter
  bool guard_ok = false;  ///< the turbine guard passes (the turbine frame is usable)
  std::string guard_reason;
  std::optional<DiscHit> hit;  ///< the gimbal ray against the disc (none: no gimbal pose)
  std::optional<RotorStateSummary> rotor;  ///< the newest rotor state
  bool clock_valid = false;                ///< the board clock is mapped
  uint64_t drops = 0;                      ///< `SEED dropped` lines received so far
  bool new_rotor_state = false;            ///< called for a new RotorState message (send a SEED)
};

struct SeedAction {
  enum Kind { kNone, kSeed, kOff } kind = kNone;
  SeedPlan plan;       ///< for kSeed
  std::string reason;  ///< why not seeding (empty while seeding)
};

class SeedPolicy {
 public:
  explicit SeedPolicy(const SeedPlannerConfig& config) : config_(config) {}
  /// kSeed at each new rotor state that passes every check; kOff once when seeding stops (the
  /// rotor state invalid, old, the guard failing, the ray off the disc, the board dropped it).
  SeedAction update(const SeedInputs& in);
  bool seeding() const { return seeding_; }
  const std::string& reason() const { return reason_; }

 private:
  SeedPlannerConfig config_;
  bool seeding_ = false;
  uint64_t drops_seen_ = 0;
  std::optional<double> dropped_at_s_;
  std::string reason_ = "no rotor state yet";
};

}  // namespace camera_trigger
