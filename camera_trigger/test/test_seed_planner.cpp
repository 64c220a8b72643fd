// Seeded prediction on the host (docs/CONTRACTS.md section 6): known rotor truth -> predicted
// crossings -> board times; the policy's SEED / SEED OFF decisions; the protocol and session parts.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "../../firmware/lib/trigger/config.h"  // the board's period range (one place)
#include "camera_trigger/board_session.h"
#include "camera_trigger/clock_mapping.h"
#include "camera_trigger/line_protocol.h"
#include "camera_trigger/seed_planner.h"

using namespace camera_trigger;

namespace {

constexpr double kDeg = M_PI / 180.0;

SeedPlannerConfig config() {
  SeedPlannerConfig c;
  c.turbine_frame = "turbine";
  c.max_rotor_state_age_s = 1.0;
  c.drop_holdoff_s = 10.0;
  return c;
}

// The simulator's rotor (docs/CONTRACTS.md section 4): blade 0 at blade_angle0_deg clockwise
// from the front's up at t = 0, turning clockwise from the front at rpm. In RotorState terms.
RotorStateSummary truthState(double rpm, double blade_angle0_deg, double stamp_s) {
  RotorStateSummary r;
  r.valid = true;
  r.frame_id = "turbine";
  r.stamp_s = stamp_s;
  r.angular_velocity_rad_s = -rpm * 2 * M_PI / 60.0;
  const double angle_at_stamp = blade_angle0_deg * kDeg + rpm * 2 * M_PI / 60.0 * stamp_s;
  r.blade_azimuth_rad =
      std::fmod(std::fmod(-angle_at_stamp, 2 * M_PI / 3) + 2 * M_PI / 3, 2 * M_PI / 3);
  return r;
}

// Brute force: the first t >= t0 at which some blade (clockwise angle blade_angle0 + 120 k +
// 6 rpm t deg; rpm < 0: counter-clockwise) is at the clock angle aim_clock_deg, stepping 10 us.
double bruteCrossing(double rpm, double blade_angle0_deg, double aim_clock_deg, double t0) {
  const double w = 6.0 * rpm;  // deg/s
  auto off = [&](double t) {
    const double a = std::fmod(blade_angle0_deg + w * t - aim_clock_deg, 120.0);
    return a < 0 ? a + 120.0 : a;  // 0 at a crossing
  };
  double prev = off(t0);
  for (double t = t0 + 1e-5;; t += 1e-5) {
    const double o = off(t);
    if (w > 0 ? o < prev : o > prev) return t;  // wrapped through 0
    prev = o;
  }
}

// A ray from `distance` m in front of the disc, at the clock angle (0 up, 90 = 3 o'clock seen
// from the front = +y) and radius r of the disc, along -axis.
DiscHit aim(const TurbineDimensions& d, double clock_deg, double r, double distance) {
  const Eigen::Vector3d a = rotorAxisTurbine(d);
  const Eigen::Vector3d up = (Eigen::Vector3d::UnitZ() - a.z() * a).normalized();
  const Eigen::Vector3d side = up.cross(a);  // +y
  const Eigen::Vector3d p = hubCentreTurbine(d) + r * (std::cos(clock_deg * kDeg) * up +
                                                       std::sin(clock_deg * kDeg) * side);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(100, 50, 0);
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return intersectDisc(d, T, T * (p + distance * a), T.linear() * -a);
}

}  // namespace

TEST(SeedPlanner, PeriodRangeIsTheFirmwares) {
  const SeedPlannerConfig c;
  EXPECT_DOUBLE_EQ(c.min_period_s, trigger::config::kPeriodMinUs * 1e-6);
  EXPECT_DOUBLE_EQ(c.max_period_s, trigger::config::kPeriodMaxUs * 1e-6);
}

TEST(SeedPlanner, AimAzimuthIsRotorStateConvention) {
  const TurbineDimensions d;
  // 3 o'clock from the front (+y): blade angle +90 deg, RotorState azimuth -90 = 270 deg.
  const DiscHit h = aim(d, 90.0, 20.0, 12.0);
  ASSERT_TRUE(h.hits) << h.reason;
  EXPECT_NEAR(h.radial_m, 20.0, 1e-9);
  EXPECT_NEAR(aimAzimuthRad(h), 270.0 * kDeg, 1e-9);
  EXPECT_NEAR(aimAzimuthRad(aim(d, 0.0, 20.0, 12.0)), 0.0, 1e-9);
  EXPECT_NEAR(aimAzimuthRad(aim(d, 200.0, 15.0, 8.0)), 160.0 * kDeg, 1e-9);
}

TEST(SeedPlanner, KnownRotorTruthGivesTheCrossings) {
  // The firmware sim test's rotor: 15 rpm, blade 0 up at t = 0, aim at 3 o'clock: the first
  // crossing at 1.0 s, then every 4/3 s.
  const TurbineDimensions d;
  const double aim_az = aimAzimuthRad(aim(d, 90.0, 20.0, 12.0));
  SeedPlan p = planSeed(config(), truthState(15.0, 0.0, 0.0), aim_az, 0.0);
  ASSERT_TRUE(p.ok) << p.reason;
  EXPECT_NEAR(p.crossing_s, 1.0, 1e-9);
  EXPECT_NEAR(p.period_s, 4.0 / 3.0, 1e-9);
  // Random rotors (both senses), stamps, aim points and query times against the brute force.
  const unsigned seed = 7;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const double rpm = (U(rng) < 0.5 ? -1 : 1) * (3.0 + 20.0 * U(rng));  // < 0: counter-clockwise
    const double a0 = 360.0 * U(rng), clock = 360.0 * U(rng), stamp = 100.0 + 50.0 * U(rng);
    const double now = stamp + (U(rng) - 0.3) * 1.4;  // the state up to 0.98 s old or ahead
    RotorStateSummary r = truthState(rpm, a0, stamp);
    const SeedPlan q = planSeed(config(), r, aimAzimuthRad(aim(d, clock, 10.0, 10.0)), now);
    if (std::fabs(now - stamp) > 1.0) {
      EXPECT_FALSE(q.ok);
      continue;
    }
    ASSERT_TRUE(q.ok) << q.reason << " seed=" << seed << " i=" << i;
    const double truth = bruteCrossing(rpm, a0, clock, now);
    EXPECT_NEAR(q.crossing_s, truth, 2e-5) << "seed=" << seed << " i=" << i << " rpm " << rpm;
    EXPECT_NEAR(q.period_s, 20.0 / std::fabs(rpm), 1e-9);
    EXPECT_GE(q.crossing_s, now);
    EXPECT_LT(q.crossing_s, now + q.period_s);
  }
}

TEST(SeedPlanner, RefusesWhatTheBoardCannotUse) {
  const double az = 0.3;
  RotorStateSummary r = truthState(15.0, 0.0, 50.0);
  EXPECT_TRUE(planSeed(config(), r, az, 50.5).ok);
  auto reason = [&](RotorStateSummary s, double now) {
    const SeedPlan p = planSeed(config(), s, az, now);
    EXPECT_FALSE(p.ok);
    return p.reason;
  };
  RotorStateSummary inv = r;
  inv.valid = false;
  EXPECT_EQ(reason(inv, 50.5), "rotor state not valid");
  RotorStateSummary fr = r;
  fr.frame_id = "world";
  EXPECT_NE(reason(fr, 50.5).find("frame 'world'"), std::string::npos);
  EXPECT_NE(reason(r, 51.2).find("old"), std::string::npos);  // 1.2 s old
  EXPECT_NE(reason(r, 48.7).find("old"), std::string::npos);  // 1.3 s in the future
  // A stopped rotor (0.1 rpm): 200 s per blade pass, beyond the board's 10 s.
  EXPECT_NE(reason(truthState(0.1, 0.0, 50.0), 50.5).find("period"), std::string::npos);
  EXPECT_NE(reason(truthState(0.0, 0.0, 50.0), 50.5).find("period"), std::string::npos);
  EXPECT_NE(reason(truthState(120.0, 0.0, 50.0), 50.5).find("period"), std::string::npos);
  RotorStateSummary nan = r;
  nan.angular_velocity_rad_s = NAN;
  EXPECT_FALSE(planSeed(config(), nan, az, 50.5).ok);
}

TEST(SeedPolicy, SeedsAtEachRotorStateAndStopsOnceWhenItGoesInvalid) {
  const TurbineDimensions d;
  SeedPolicy pol(config());
  SeedInputs in;
  in.guard_ok = true;
  in.hit = aim(d, 90.0, 20.0, 12.0);
  in.clock_valid = true;
  in.rotor = truthState(15.0, 0.0, 10.0);
  in.now_s = 10.05;
  in.new_rotor_state = true;
  SeedAction a = pol.update(in);
  ASSERT_EQ(a.kind, SeedAction::kSeed) << a.reason;
  EXPECT_TRUE(pol.seeding());
  in.new_rotor_state = false;  // the timer between rotor states: nothing to send
  EXPECT_EQ(pol.update(in).kind, SeedAction::kNone);
  // The rotor state goes invalid: one SEED OFF, then nothing.
  in.rotor->valid = false;
  in.new_rotor_state = true;
  a = pol.update(in);
  EXPECT_EQ(a.kind, SeedAction::kOff);
  EXPECT_EQ(a.reason, "rotor state not valid");
  EXPECT_EQ(pol.update(in).kind, SeedAction::kNone);
  EXPECT_FALSE(pol.seeding());
  // Valid again: seeding resumes; then the states stop arriving: SEED OFF when too old.
  in.rotor = truthState(15.0, 0.0, 11.0);
  in.now_s = 11.01;
  EXPECT_EQ(pol.update(in).kind, SeedAction::kSeed);
  in.new_rotor_state = false;
  in.now_s = 11.9;
  EXPECT_EQ(pol.update(in).kind, SeedAction::kNone);
  in.now_s = 12.1;
  a = pol.update(in);
  EXPECT_EQ(a.kind, SeedAction::kOff);
  EXPECT_NE(a.reason.find("old"), std::string::npos) << a.reason;
}

TEST(SeedPolicy, EveryPreconditionStopsTheSeed) {
  const TurbineDimensions d;
  auto base = [&]() {
    SeedInputs in;
    in.guard_ok = true;
    in.hit = aim(d, 90.0, 20.0, 12.0);
    in.clock_valid = true;
    in.rotor = truthState(15.0, 0.0, 10.0);
    in.now_s = 10.05;
    in.new_rotor_state = true;
    return in;
  };
  std::vector<std::pair<std::string, SeedInputs>> cases;
  SeedInputs g = base();
  g.guard_ok = false;
  g.guard_reason = "no accepted TurbineMatch";
  cases.push_back({"turbine guard", g});
  SeedInputs h = base();
  h.hit = aim(d, 90.0, 40.0, 12.0);  // beyond the tip
  cases.push_back({"off the disc", h});
  SeedInputs n = base();
  n.hit.reset();
  cases.push_back({"no gimbal ray", n});
  SeedInputs c = base();
  c.clock_valid = false;
  cases.push_back({"clock", c});
  SeedInputs e = base();
  e.enabled = false;
  cases.push_back({"disabled", e});
  for (const auto& [what, in] : cases) {
    SeedPolicy pol(config());
    ASSERT_EQ(pol.update(base()).kind, SeedAction::kSeed);
    const SeedAction a = pol.update(in);
    EXPECT_EQ(a.kind, SeedAction::kOff) << what;
    EXPECT_NE(a.reason.find(what), std::string::npos) << a.reason;
    SeedPolicy fresh(config());
    EXPECT_EQ(fresh.update(in).kind, SeedAction::kNone) << what;  // never seeded: no OFF
  }
}

TEST(SeedPolicy, ADropStopsSeedingForTheHoldOff) {
  const TurbineDimensions d;
  SeedPolicy pol(config());
  SeedInputs in;
  in.guard_ok = true;
  in.hit = aim(d, 90.0, 20.0, 12.0);
  in.clock_valid = true;
  in.new_rotor_state = true;
  in.rotor = truthState(15.0, 0.0, 10.0);
  in.now_s = 10.0;
  ASSERT_EQ(pol.update(in).kind, SeedAction::kSeed);
  in.drops = 1;  // the board said SEED dropped
  in.now_s = 10.5;
  in.rotor = truthState(15.0, 0.0, 10.5);
  SeedAction a = pol.update(in);
  EXPECT_EQ(a.kind, SeedAction::kOff);
  EXPECT_NE(a.reason.find("dropped"), std::string::npos);
  for (double t = 11.0; t < 20.4; t += 0.5) {
    in.now_s = t;
    in.rotor = truthState(15.0, 0.0, t);
    EXPECT_EQ(pol.update(in).kind, SeedAction::kNone) << t;
  }
  in.now_s = 20.6;
  in.rotor = truthState(15.0, 0.0, 20.6);
  EXPECT_EQ(pol.update(in).kind, SeedAction::kSeed);  // the hold-off is over
}

TEST(ClockMapping, ToBoardInvertsToHostWithDriftAndWrap) {
  ClockMappingConfig cfg;
  cfg.min_drift_span_s = 1.0;
  ClockMapping m(cfg);
  uint32_t b = 0;
  EXPECT_FALSE(m.toBoard(5.0, &b));
  // A board clock running 300 ppm fast, wrapping during the samples, 1000.0 s host offset.
  const double drift = 300e-6;
  const uint32_t b0 = 0xFFFFFFFFu - 3000000u;
  for (int i = 0; i < 20; ++i) {
    const double host = 1000.0 + i * 0.5;
    const uint32_t board = b0 + static_cast<uint32_t>(std::llround(i * 0.5 * 1e6 * (1 + drift)));
    ASSERT_TRUE(m.addSample(host - 0.001, host + 0.001, board) || i > 0);
  }
  ASSERT_TRUE(m.valid());
  for (double h : {1000.0, 1004.3, 1011.0, 1020.0}) {
    ASSERT_TRUE(m.toBoard(h, &b));
    const uint32_t expect =
        b0 + static_cast<uint32_t>(std::llround((h - 1000.0) * 1e6 * (1 + drift)));
    EXPECT_LE(std::abs(static_cast<int32_t>(b - expect)), 2) << h;
    double back = 0;
    ASSERT_TRUE(m.toHost(b, &back));
    EXPECT_NEAR(back, h, 2e-6);
  }
}

TEST(SeedProtocol, LinesAndStatus) {
  EXPECT_EQ(formatSeed(4294967295u, 1333333), "SEED 4294967295 1333333\n");
  EXPECT_EQ(formatSeedOff(), "SEED OFF\n");
  BoardLine l;
  std::string err;
  ASSERT_TRUE(parseBoardLine("SEED dropped -408000", &l, &err)) << err;
  EXPECT_EQ(l.type, LineType::kSeedDropped);
  EXPECT_EQ(l.seed_offset_us, -408000);
  ASSERT_TRUE(parseBoardLine("SEED dropped 12", &l, &err));
  EXPECT_EQ(l.seed_offset_us, 12);
  for (const char* bad : {"SEED dropped", "SEED dropped x", "SEED lost 5", "SEED dropped 5 6",
                          "SEED dropped 2147483648", "SEED dropped --5"}) {
    EXPECT_FALSE(parseBoardLine(bad, &l, &err)) << bad;
  }
  ASSERT_TRUE(parseBoardLine("STATUS armed=1 win_cm=300-2500 mode=P dropped=0 seed=1", &l, &err));
  EXPECT_TRUE(l.status.seed);
  ASSERT_TRUE(parseBoardLine("STATUS armed=1 win_cm=300-2500", &l, &err));
  EXPECT_FALSE(l.status.seed);  // older firmware
  EXPECT_FALSE(parseBoardLine("STATUS armed=1 win_cm=300-2500 seed=2", &l, &err));
}

TEST(SeedSession, SeedMapsIntoBoardTimeAndSwitchesTheMode) {
  BoardSettings b;
  b.lag_ms = 80;
  BoardSession s(ClockMappingConfig(), b, 115200);
  EXPECT_FALSE(s.sendSeed(10.0, 1.0));  // not connected
  s.onConnected();
  auto out = s.takeOutbox();
  EXPECT_EQ(std::vector<std::string>(out.begin(), out.end()),
            (std::vector<std::string>{"LAG 80\n", "DISARM\n", "STATUS\n"}));
  EXPECT_FALSE(s.sendSeed(10.0, 1.0));  // clock not mapped
  // One PING / PONG: board micros() 5000000 at host 100.0005 (+ the PONG line's asymmetry).
  s.requestPing();
  s.takeOutbox();
  s.onSent("PING\n", 100.0);
  std::vector<ShotRecord> shots;
  const std::string pong = "PONG 5000000\n";
  s.onBytes(pong.data(), pong.size(), 100.001, &shots);
  ASSERT_TRUE(s.snapshot().clock_valid);
  ASSERT_TRUE(s.sendSeed(101.25, 4.0 / 3.0));
  out = s.takeOutbox();
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], "MODE P\n");
  const double asym = (pong.size() - 5) * 10.0 / 115200.0;
  const double mid = 100.0005 - asym / 2;
  const uint32_t t_expect = 5000000u + static_cast<uint32_t>(std::llround((101.25 - mid) * 1e6));
  EXPECT_EQ(out[1], formatSeed(t_expect, 1333333));
  ASSERT_TRUE(s.sendSeed(101.25 + 4.0 / 3.0, 4.0 / 3.0));  // the mode is already P
  EXPECT_EQ(s.takeOutbox().size(), 1u);
  EXPECT_TRUE(s.snapshot().seeding);
  EXPECT_EQ(s.snapshot().seeds_sent, 2u);
  // The board drops it.
  const std::string drop = "SEED dropped -250000\n";
  s.onBytes(drop.data(), drop.size(), 102.0, &shots);
  EXPECT_EQ(s.snapshot().seed_drops, 1u);
  EXPECT_EQ(s.snapshot().last_seed_drop_offset_us, -250000);
  EXPECT_FALSE(s.snapshot().seeding);
  s.stopSeed();
  out = s.takeOutbox();
  EXPECT_EQ(std::vector<std::string>(out.begin(), out.end()),
            (std::vector<std::string>{"SEED OFF\n", "MODE R\n"}));
  // A STATUS still in P: the mode is reconciled.
  const std::string st = "STATUS armed=0 win_cm=300-2500 mode=P seed=0\n";
  s.onBytes(st.data(), st.size(), 102.1, &shots);
  out = s.takeOutbox();
  EXPECT_EQ(std::vector<std::string>(out.begin(), out.end()),
            (std::vector<std::string>{"MODE R\n"}));
}
