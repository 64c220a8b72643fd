#include <gtest/gtest.h>

#include <random>

#include "config.h"
#include "fake_board.h"
#include "period_estimator.h"

using trigger::PeriodConfig;
using trigger::PeriodEstimator;
using trigger_test::FakeBoard;

namespace {

PeriodConfig defaults() {
  PeriodConfig c;
  c.history = trigger::config::kPeriodHistory;
  c.tol_pct = trigger::config::kPeriodTolPct;
  c.min_us = trigger::config::kPeriodMinUs;
  c.max_us = trigger::config::kPeriodMaxUs;
  return c;
}

// One blade passage of `dwell` frames every `period_frames` frames (250 Hz).
void passage(FakeBoard* b, int period_frames, int dwell = 10, uint16_t dist = 1200) {
  b->frames(dwell, dist);
  b->clear(period_frames - dwell);
}

}  // namespace

TEST(PeriodEstimator, NeedsKConsistentPeriods) {
  PeriodEstimator e(defaults());
  uint32_t t = 1000;
  for (int i = 0; i < 4; ++i) {
    e.addPassage(t);
    EXPECT_FALSE(e.stable()) << i;
    t += 1000000;
  }
  e.addPassage(t);
  EXPECT_TRUE(e.stable());
  EXPECT_EQ(e.periodUs(), 1000000u);
}

TEST(PeriodEstimator, UnstableWhenSpreadExceedsTolerance) {
  PeriodEstimator e(defaults());
  uint32_t t = 0;
  const uint32_t periods[] = {1000000, 1040000, 960000, 1000000, 1120000};
  e.addPassage(t);
  for (uint32_t p : periods) e.addPassage(t += p);
  // last four: 1.04, 0.96, 1.00, 1.12 s: spread 160 ms > 10 % of 1.03 s
  EXPECT_FALSE(e.stable());
  EXPECT_EQ(e.periodUs(), 0u);
  for (int i = 0; i < 4; ++i) e.addPassage(t += 1050000);
  EXPECT_TRUE(e.stable());
  EXPECT_EQ(e.periodUs(), 1050000u);
}

TEST(PeriodEstimator, SpreadAtTheToleranceIsStable) {
  PeriodEstimator e(defaults());
  uint32_t t = 0;
  e.addPassage(t);
  for (uint32_t p : {950000u, 1050000u, 1000000u, 1000000u}) e.addPassage(t += p);
  EXPECT_TRUE(e.stable());  // spread 100 ms = 10 % of the 1.0 s mean
}

TEST(PeriodEstimator, OutOfRangePeriodEmptiesTheHistory) {
  PeriodEstimator e(defaults());
  uint32_t t = 0;
  for (int i = 0; i < 6; ++i) e.addPassage(t += 1000000);
  ASSERT_TRUE(e.stable());
  e.addPassage(t += 100000);  // 0.1 s: below kPeriodMinUs (spurious passage)
  EXPECT_FALSE(e.stable());
  EXPECT_EQ(e.count(), 0u);
  e.addPassage(t += 20000000);  // 20 s: above kPeriodMaxUs (rotor stopped)
  EXPECT_EQ(e.count(), 0u);
}

TEST(PeriodEstimator, WrapOfMicros) {
  PeriodEstimator e(defaults());
  uint32_t t = 0xFFFFFFFFu - 2500000u;
  for (int i = 0; i < 5; ++i) e.addPassage(t += 1000000);
  EXPECT_TRUE(e.stable());
  EXPECT_EQ(e.periodUs(), 1000000u);
}

TEST(Predictive, FiresAtPredictedEntryMinusLag) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  b.command("LAG 60");
  const int period_frames = 250;  // 1.0 s blade-pass period (20 rpm, three blades)
  std::vector<uint32_t> entries;
  for (int i = 0; i < 8; ++i) {
    entries.push_back(b.now_us);
    passage(&b, period_frames);
  }
  b.drain();
  const auto rising = b.rising();
  const auto evts = b.events();
  // 8 passages: 5 reactive, 3 predicted, and the shot predicted for the 9th (entry at now_us)
  // has already fired.
  ASSERT_EQ(rising.size(), 9u);
  ASSERT_EQ(evts.size(), 9u);
  entries.push_back(b.now_us);
  int predicted = 0;
  for (size_t i = 0; i < rising.size(); ++i) {
    const bool p_line = evts[i].back() == 'P';
    if (i < 5) {
      // Passages 0..4: the period is not known yet (4 periods needed): reactive, at the
      // confirming frame (entry + 4 ms).
      EXPECT_FALSE(p_line) << i;
      EXPECT_EQ(rising[i].t_us, entries[i] + 4000u) << i;
    } else {
      EXPECT_TRUE(p_line) << i << " " << evts[i];
      EXPECT_EQ(rising[i].t_us, entries[i] - 60000u) << i;
      ++predicted;
    }
  }
  EXPECT_EQ(predicted, 4);
}

TEST(Predictive, FallsBackToReactiveWhenThePeriodIsUnstable) {
  const unsigned seed = 42;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> jitter(-40, 40);  // +-160 ms on 1.0 s: spread > 10 %
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  for (int i = 0; i < 12; ++i) passage(&b, 250 + jitter(rng));
  b.drain();
  ASSERT_EQ(b.rising().size(), 12u) << "seed=" << seed;
  int reactive = 0;
  for (const std::string& e : b.events()) reactive += e.back() == 'R' ? 1 : 0;
  // Unstable most of the time: reactive shots dominate (a lucky run of four may predict).
  EXPECT_GE(reactive, 8) << "seed=" << seed;
}

TEST(Predictive, EarlyBladeCancelsThePredictionAndFiresReactively) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  b.command("LAG 40");
  for (int i = 0; i < 4; ++i) passage(&b, 250);
  b.frames(10, 1200);  // passage 4: the period is stable now, a shot is scheduled
  ASSERT_TRUE(b.ctl.predictionPending());
  EXPECT_EQ(b.ctl.pendingFireUs(), b.now_us - 40000u + 1000000u - 40000u);
  b.clear(190);  // the rotor speeds up: the next blade comes 200 ms early
  const size_t before = b.rising().size();
  b.frames(10, 1200);
  EXPECT_FALSE(b.ctl.predictionPending());
  EXPECT_EQ(b.rising().size(), before + 1);
  b.drain();
  EXPECT_EQ(b.events().back().back(), 'R');
  b.clear(300);  // 1.0, 1.0, 1.0, 0.8 s: unstable, nothing is predicted
  EXPECT_EQ(b.rising().size(), before + 1);
}

TEST(Predictive, MissingBladeMeansNoChainedPredictionAndReactiveNext) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  for (int i = 0; i < 6; ++i) passage(&b, 250);
  const size_t before = b.rising().size();  // includes the shot predicted for passage 6
  b.clear(500);  // passages 6 and 7 missing (beam off the blade): no more predicted shots
  EXPECT_EQ(b.rising().size(), before);
  passage(&b, 250);  // far outside the cover window: fired reactively
  b.drain();
  EXPECT_EQ(b.rising().size(), before + 1);
  EXPECT_EQ(b.events().back().back(), 'R');
}

TEST(Predictive, LagLongerThanPeriodStaysReactive) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  b.command("LAG 1500");
  for (int i = 0; i < 8; ++i) passage(&b, 250);
  b.drain();
  for (const std::string& e : b.events()) EXPECT_EQ(e.back(), 'R') << e;
  EXPECT_EQ(b.rising().size(), 8u);
}

TEST(Predictive, ReactiveModeNeverPredicts) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  for (int i = 0; i < 8; ++i) passage(&b, 250);
  EXPECT_FALSE(b.ctl.predictionPending());
  b.drain();
  ASSERT_EQ(b.events().size(), 8u);
  for (const std::string& e : b.events()) EXPECT_EQ(e.back(), 'R') << e;
}

TEST(Predictive, DisarmCancelsThePendingShot) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  for (int i = 0; i < 4; ++i) passage(&b, 250);
  b.frames(10, 1200);
  ASSERT_TRUE(b.ctl.predictionPending());
  const size_t before = b.rising().size();
  b.command("DISARM");
  b.clear(240);
  passage(&b, 250);
  EXPECT_EQ(b.rising().size(), before);
  EXPECT_FALSE(b.ctl.predictionPending());
}

TEST(Predictive, PredictedShotBlockedByALongPulseDoesNotCoverThePassage) {
  FakeBoard b;
  b.keepalive_us = 1000000;  // an attached host (the bridge) pings every second
  b.command("MODE P");
  b.command("PULSE 990");  // reactive pulses last until 6 ms before the next blade
  for (int i = 0; i < 5; ++i) passage(&b, 250);
  // The shot predicted for passage 5 (50 ms before it) found the shutter still busy: not fired,
  // so passage 5 itself fires reactively.
  b.frames(10, 1200);
  b.drain();
  const auto evts = b.events();
  ASSERT_EQ(evts.size(), 6u);
  EXPECT_EQ(evts.back().back(), 'R') << evts.back();
}
