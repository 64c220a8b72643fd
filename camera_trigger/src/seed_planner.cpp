#include "camera_trigger/seed_planner.h"

#include <cmath>
#include <cstdio>

namespace camera_trigger {
namespace {

constexpr double kThird = 2.0 * M_PI / 3.0;  // blade spacing, rad

double positiveMod(double x, double m) {
  const double r = std::fmod(x, m);
  return r < 0.0 ? r + m : r;
}

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), f, a, b);
  return buf;
}

}  // namespace

std::string validate(const SeedPlannerConfig& c) {
  if (c.turbine_frame.empty()) return "turbine_frame must not be empty";
  if (!(c.max_rotor_state_age_s > 0.0) || !std::isfinite(c.max_rotor_state_age_s)) {
    return "seed/max_rotor_state_age_s must be finite and > 0";
  }
  if (!(c.min_period_s > 0.0 && c.max_period_s > c.min_period_s)) {
    return "the seed period range must satisfy 0 < min < max";
  }
  if (!(c.drop_holdoff_s >= 0.0) || !std::isfinite(c.drop_holdoff_s)) {
    return "seed/drop_holdoff_s must be finite and >= 0";
  }
  return "";
}

double aimAzimuthRad(const DiscHit& hit) {
  return positiveMod(-hit.blade_angle_rad, 2.0 * M_PI);
}

SeedPlan planSeed(const SeedPlannerConfig& config, const RotorStateSummary& rotor,
                  double aim_azimuth_rad, double now_s) {
  SeedPlan plan;
  if (!rotor.valid) {
    plan.reason = "rotor state not valid";
    return plan;
  }
  if (rotor.frame_id != config.turbine_frame) {
    plan.reason =
        "rotor state in frame '" + rotor.frame_id + "', expected '" + config.turbine_frame + "'";
    return plan;
  }
  const double age = now_s - rotor.stamp_s;
  if (!(std::fabs(age) <= config.max_rotor_state_age_s)) {
    plan.reason = fmt("rotor state %.2f s old (limit %.2f s)", age, config.max_rotor_state_age_s);
    return plan;
  }
  const double w = rotor.angular_velocity_rad_s;
  if (!std::isfinite(w) || !std::isfinite(rotor.blade_azimuth_rad) ||
      !std::isfinite(aim_azimuth_rad)) {
    plan.reason = "rotor state not finite";
    return plan;
  }
  const double period = w == 0.0 ? INFINITY : kThird / std::fabs(w);
  if (!(period >= config.min_period_s && period <= config.max_period_s)) {
    plan.reason =
        fmt("blade-pass period %.2f s outside the board's [%.2f, ", period, config.min_period_s) +
        fmt("%.2f] s", config.max_period_s);
    return plan;
  }
  // Blade azimuths at t: psi + w (t - stamp) + k * 120 deg. A crossing at the aim point:
  // w (t - stamp) = aim - psi (mod 120 deg).
  const double phase = aim_azimuth_rad - rotor.blade_azimuth_rad;
  const double dt0 =
      (w > 0.0 ? positiveMod(phase, kThird) : positiveMod(-phase, kThird)) / std::fabs(w);
  // The first crossing at or after the stamp, moved to the first at or after now (the state may
  // be a little old, or a little ahead of this host's clock).
  const double t = now_s + positiveMod(rotor.stamp_s + dt0 - now_s, period);
  plan.ok = true;
  plan.crossing_s = t;
  plan.period_s = period;
  plan.reason =
      fmt("seeding: blade-pass period %.3f s, next crossing in %.3f s", period, t - now_s);
  return plan;
}

SeedAction SeedPolicy::update(const SeedInputs& in) {
  SeedAction a;
  std::string why;
  if (in.drops > drops_seen_) {
    drops_seen_ = in.drops;
    dropped_at_s_ = in.now_s;  // (seeding_ stays: SEED OFF follows, in case a re-send crossed)
  }
  SeedPlan plan;
  if (!in.enabled) {
    why = "seeding disabled (seed/enabled false)";
  } else if (dropped_at_s_ && in.now_s - *dropped_at_s_ < config_.drop_holdoff_s) {
    why =
        fmt("the board dropped the seed (it disagreed with the range finder) %.1f s ago: "
            "not seeding for %.1f s",
            in.now_s - *dropped_at_s_, config_.drop_holdoff_s);
  } else if (!in.rotor) {
    why = "no rotor state yet";
  } else if (!in.guard_ok) {
    why = "turbine guard: " + in.guard_reason;
  } else if (!in.hit) {
    why = "no gimbal ray";
  } else if (!in.hit->hits) {
    why = "aim point off the disc: " + in.hit->reason;
  } else if (!in.clock_valid) {
    why = "board clock not mapped yet";
  } else {
    plan = planSeed(config_, *in.rotor, aimAzimuthRad(*in.hit), in.now_s);
    if (!plan.ok) why = plan.reason;
  }
  if (why.empty()) {
    reason_.clear();
    if (in.new_rotor_state) {
      a.kind = SeedAction::kSeed;
      a.plan = plan;
      seeding_ = true;
    }
    return a;
  }
  a.reason = why;
  reason_ = why;
  if (seeding_) {
    a.kind = SeedAction::kOff;
    seeding_ = false;
  }
  return a;
}

}  // namespace camera_trigger
