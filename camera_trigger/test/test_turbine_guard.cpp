// The trigger bridge's turbine-TF guard (docs/CONTRACTS.md 8.2) and the arming veto it drives.
#include <gtest/gtest.h>

#include "camera_trigger/arming_policy.h"
#include "camera_trigger/turbine_guard.h"

using namespace camera_trigger;

namespace {
const char* kPub = "/turbine_matching/turbine_matching_manager";

TurbineGuardConfig config() {
  TurbineGuardConfig c;
  c.max_turbine_age_s = 1.5;
  c.turbine_publisher = kPub;
  return c;
}
MatchSummary accepted(double stamp, std::uint8_t state = 2) {
  MatchSummary m;
  m.accepted = true;
  m.state = state;
  m.state_name = state == 2 ? "TRACKING" : "STALE";
  m.evidence_stamp_s = stamp;
  return m;
}
Eigen::Isometry3d at(double x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().x() = x;
  return T;
}
}  // namespace

TEST(TurbineGuard, Validate) {
  EXPECT_EQ(validate(config()), "");
  TurbineGuardConfig c = config();
  c.max_turbine_age_s = 0.0;
  EXPECT_NE(validate(c).find("max_turbine_age_s"), std::string::npos);
  c = config();
  c.turbine_publisher = "";
  EXPECT_NE(validate(c).find("turbine_publisher"), std::string::npos);
}

TEST(TurbineGuard, AcceptsFreshAcceptedFromThePublisher) {
  TurbineGuard g(config());
  EXPECT_FALSE(g.evaluate(100.0).ok);
  EXPECT_NE(g.evaluate(100.0).reason.find("no TurbineMatch"), std::string::npos);
  g.onMatch(accepted(99.5));
  EXPECT_NE(g.evaluate(100.0).reason.find("no world -> turbine"), std::string::npos);
  EXPECT_EQ(g.onTransform(kPub, 99.5, at(3.0), false, 100.0), TransformVerdict::kTaken);
  GuardDecision d = g.evaluate(100.0);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_DOUBLE_EQ(d.T_world_turbine.translation().x(), 3.0);
  EXPECT_NEAR(d.evidence_age_s, 0.5, 1e-9);
  g.onMatch(accepted(99.5, 3));  // STALE is still accepted
  EXPECT_TRUE(g.evaluate(100.9).ok);
  // an older transform does not replace a newer one
  g.onTransform(kPub, 99.0, at(7.0), false, 100.9);
  EXPECT_DOUBLE_EQ(g.evaluate(100.9).T_world_turbine.translation().x(), 3.0);
}

TEST(TurbineGuard, RefusesNotAccepted) {
  for (std::uint8_t s : {0, 1, 4}) {
    TurbineGuard g(config());
    g.onTransform(kPub, 99.9, at(0), false, 100.0);
    MatchSummary m;
    m.state = s;
    m.state_name = s == 0 ? "SEARCHING" : s == 1 ? "CANDIDATE" : "LOST";
    m.evidence_stamp_s = 99.9;
    m.status = "no scan";
    g.onMatch(m);
    const GuardDecision d = g.evaluate(100.0);
    EXPECT_FALSE(d.ok);
    EXPECT_NE(d.reason.find("not accepted (state " + m.state_name), std::string::npos) << d.reason;
  }
}

TEST(TurbineGuard, RefusesOldEvidenceAndOldTf) {
  TurbineGuard g(config());
  g.onMatch(accepted(100.0));
  g.onTransform(kPub, 100.0, at(0), false, 100.0);
  EXPECT_TRUE(g.evaluate(101.5).ok);
  GuardDecision d = g.evaluate(101.51);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("old > max_turbine_age_s"), std::string::npos) << d.reason;
  g.onMatch(accepted(101.4));  // fresh evidence, TF not renewed
  d = g.evaluate(101.6);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("turbine TF"), std::string::npos) << d.reason;
  EXPECT_FALSE(g.evaluate(96.0).ok);  // stamps far in the future: clock mismatch
  TurbineGuard g2(config());
  g2.onMatch(accepted(0.0));
  g2.onTransform(kPub, 100.0, at(0), false, 100.0);
  EXPECT_NE(g2.evaluate(100.0).reason.find("no evidence_stamp"), std::string::npos);
}

TEST(TurbineGuard, RefusesASecondPublisher) {
  TurbineGuard g(config());
  g.onMatch(accepted(100.0));
  g.onTransform(kPub, 100.0, at(1.0), false, 100.0);
  EXPECT_EQ(g.onTransform("/rogue", 100.05, at(50.0), false, 100.05),
            TransformVerdict::kRefusedNewPublisher);
  EXPECT_EQ(g.onTransform("/rogue", 100.1, at(50.0), false, 100.1), TransformVerdict::kRefused);
  GuardDecision d = g.evaluate(100.2);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("/rogue"), std::string::npos);
  EXPECT_NE(d.reason.find(kPub), std::string::npos);
  EXPECT_EQ(g.refusedCount(), 2u);
  // the rogue silent for max_turbine_age_s, fresh evidence: usable again, its pose never taken
  g.onMatch(accepted(101.7));
  g.onTransform(kPub, 101.7, at(1.0), false, 101.7);
  d = g.evaluate(101.7);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_DOUBLE_EQ(d.T_world_turbine.translation().x(), 1.0);
  // a static one blocks for good
  g.onTransform("/static_rogue", 0.0, at(50.0), true, 101.8);
  g.onMatch(accepted(200.0));
  g.onTransform(kPub, 200.0, at(1.0), false, 200.0);
  d = g.evaluate(200.0);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("/static_rogue"), std::string::npos);
}

TEST(ArmingPolicy, VetoDisarmsAtOnceAndRestartsTheDwell) {
  ArmingConfig c;
  ArmingPolicy p(c);
  double t = 0.0;
  ArmingDecision d;
  for (; t < 3.0; t += 0.02) {
    p.addPose(t, Eigen::Vector3d::Zero());
    d = p.update(t, true);
  }
  ASSERT_TRUE(d.armed);
  p.addPose(t, Eigen::Vector3d::Zero());
  d = p.update(t, true, "turbine evidence 2.00 s old");
  EXPECT_FALSE(d.armed);
  EXPECT_TRUE(d.changed);
  EXPECT_EQ(d.reason, "turbine evidence 2.00 s old");
  // veto lifted: the full hover dwell again before arming
  const double t_lift = t + 0.02;
  double t_armed = -1.0;
  for (t = t_lift; t < t_lift + 3.0; t += 0.02) {
    p.addPose(t, Eigen::Vector3d::Zero());
    d = p.update(t, true);
    if (d.armed && t_armed < 0) t_armed = t;
  }
  EXPECT_GE(t_armed - t_lift, c.dwell_s - 1e-9);
  // the manual override still wins over a veto
  p.setOverride(ArmingOverride::kForceArmed);
  EXPECT_TRUE(p.update(t, true, "vetoed").armed);
}

TEST(TurbineGuard, BackwardTimeJump) {
  TurbineGuard g(config());
  g.onMatch(accepted(1000.0));
  g.onTransform(kPub, 1000.0, at(1.0), false, 1000.0);
  g.onTransform("/rogue", 1000.0, at(50.0), false, 1000.0);
  EXPECT_EQ(g.activeForeign(1000.5).size(), 1u);
  // time went back to 100 s (bag loop): the rogue's receipt time lies "in the future"
  EXPECT_TRUE(g.activeForeign(100.0).empty());
  // the evidence of the old timeline is refused until new evidence arrives
  EXPECT_FALSE(g.evaluate(100.0).ok);
  g.onMatch(accepted(100.0));
  EXPECT_EQ(g.onTransform(kPub, 100.0, at(2.0), false, 100.0), TransformVerdict::kTaken);
  const GuardDecision d = g.evaluate(100.1);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_DOUBLE_EQ(d.T_world_turbine.translation().x(), 2.0);
}
