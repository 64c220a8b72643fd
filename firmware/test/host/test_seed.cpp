// Seeded prediction (SEED <t_us> <period_us>, docs/CONTRACTS.md section 6): a host that knows the
// rotor's phase seeds the blade-centre crossings; the board fires at each crossing minus the lag
// from the first pass on, checks the seed against the range finder and drops it when they
// disagree, and forgets it kSeedTtlMs after it arrived.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "config.h"
#include "fake_board.h"

using trigger_test::FakeBoard;

namespace {

constexpr uint32_t kFrameUs = FakeBoard::kFramePeriodUs;

// A rotor in front of the range finder and a host (the bridge) that seeds it. Times are int64
// "run" microseconds from the start of the run; the board's micros() is start_now + run (mod 2^32).
struct SeedRun {
  // truth
  int64_t first_centre_us = 300000;  // a blade's centre line crosses the beam here ...
  int64_t period_us = 1000000;       // ... and every period after it (20 rpm)
  int64_t dwell_us = 40000;          // the blade is in the beam for this long around the crossing
  bool blades = true;                // false: the beam misses the blades (nothing to check)
  // host
  int64_t seed_error_us = 0;   // the host's seeded crossings are truth + this
  int64_t seed_jitter_us = 0;  // ... +- this, alternating from one re-send to the next
  int64_t seed_period_us = 0;  // 0: the true period
  int64_t reseed_us = 500000;  // re-sends the seed this often (0: once, at the start)
  bool seeding = true;
  // results
  std::vector<int64_t> rises;  // run time of each rising edge
  std::vector<std::string> evts;
  std::vector<std::string> replies;  // SEED replies and SEED dropped lines
  bool dropped = false;

  int64_t centre(int64_t k) const { return first_centre_us + k * period_us; }
  bool bladeAt(int64_t t) const {
    if (!blades || t < first_centre_us - period_us / 2) return false;
    const int64_t k = (t - first_centre_us + period_us / 2) / period_us;
    const int64_t d = t - centre(k);
    return d >= -dwell_us / 2 && d < dwell_us / 2;
  }
  uint32_t seedFor(int64_t run_now, uint32_t start_now, int n) const {
    const int64_t p = seed_period_us ? seed_period_us : period_us;
    const int64_t c0 = first_centre_us + seed_error_us + (n % 2 ? seed_jitter_us : -seed_jitter_us);
    int64_t k = (run_now - c0 + p - 1) / p;  // first seeded crossing at or after now
    if (run_now - c0 + p - 1 < 0) k = 0;
    return static_cast<uint32_t>(start_now + static_cast<uint32_t>(c0 + k * p));
  }

  void run(FakeBoard* b, int64_t duration_us) {
    const uint32_t start_now = b->now_us;
    int64_t last_seed = -1;
    int sends = 0;
    b->keepalive_us = 1000000;
    const int64_t p = seed_period_us ? seed_period_us : period_us;
    for (int64_t t = 0; t < duration_us; t += kFrameUs) {
      if (seeding && !dropped && (last_seed < 0 || (reseed_us > 0 && t - last_seed >= reseed_us))) {
        last_seed = t;
        const std::string line =
            "SEED " + std::to_string(seedFor(t, start_now, sends++)) + " " + std::to_string(p);
        replies.push_back(b->command(line));
      }
      b->frame(bladeAt(t) ? 1200 : 0, bladeAt(t) ? 1000 : 0);
      b->advance(kFrameUs);
      b->drain();
      for (const std::string& l : b->lines) {
        if (l.rfind("SEED dropped ", 0) == 0 && !dropped) {
          dropped = true;  // the host stops seeding (the bridge: SEED OFF and reactive)
          replies.push_back(l);
        }
      }
    }
    for (const auto& e : b->rising()) rises.push_back(static_cast<uint32_t>(e.t_us - start_now));
    evts = b->events();
  }
};

FakeBoard seededBoard(uint32_t start_us = 1000000, const char* lag = "LAG 80") {
  FakeBoard b;
  b.now_us = start_us;
  b.last_keepalive_us = start_us;
  b.command("MODE P");
  b.command(lag);
  b.lines.clear();
  return b;
}

std::string modes(const std::vector<std::string>& evts) {
  std::string m;
  for (const std::string& e : evts) m.push_back(e.back());
  return m;
}

}  // namespace

TEST(SeedCommand, AcceptedRejectedAndShownInStatus) {
  FakeBoard b;
  b.now_us = 5000000;
  EXPECT_EQ(b.command("SEED 5300000 1000000"), "OK SEED\n");
  EXPECT_TRUE(b.ctl.seeded());
  EXPECT_NE(b.command("STATUS").find(" dropped=0 seed=1\n"), std::string::npos);
  EXPECT_EQ(b.command("seed off"), "OK SEED\n");
  EXPECT_FALSE(b.ctl.seeded());
  EXPECT_NE(b.command("STATUS").find(" dropped=0 seed=0\n"), std::string::npos);
  const std::pair<const char*, const char*> cases[] = {
      {"SEED", "ERR wrong number of arguments\n"},
      {"SEED 5300000", "ERR wrong number of arguments\n"},
      {"SEED OFF 1", "ERR bad number\n"},
      {"SEED 5300000 1000000 1", "ERR wrong number of arguments\n"},
      {"SEED 5300000 199999", "ERR out of range\n"},    // below kPeriodMinUs
      {"SEED 5300000 10000001", "ERR out of range\n"},  // above kPeriodMaxUs
      {"SEED -5300000 1000000", "ERR bad number\n"},
      {"SEED 4294967296 1000000", "ERR bad number\n"},      // above uint32
      {"SEED 53000000000 1000000", "ERR bad number\n"},     // 11 digits
      {"SEED 3999999 1000000", "ERR seed out of range\n"},  // more than a period in the past
      {"SEED 7000001 1000000", "ERR seed out of range\n"},  // more than 2 periods ahead
  };
  for (const auto& c : cases) EXPECT_EQ(b.command(c.first), c.second) << c.first;
  EXPECT_FALSE(b.ctl.seeded());
  // The edges of the accepted range, and the largest board time.
  EXPECT_EQ(b.command("SEED 4000000 1000000"), "OK SEED\n");
  EXPECT_EQ(b.command("SEED 7000000 1000000"), "OK SEED\n");
  b.now_us = 4294000000u;
  EXPECT_EQ(b.command("SEED 4294967295 1000000"), "OK SEED\n");
}

TEST(Seed, CorrectSeedFiresAtTheFirstPassLeadingTheCentreByTheLag) {
  FakeBoard b = seededBoard();
  SeedRun r;
  r.run(&b, 6000000);  // 6 crossings (0.3 ... 5.3 s)
  EXPECT_FALSE(r.dropped);
  ASSERT_EQ(r.rises.size(), 6u) << modes(r.evts);
  EXPECT_EQ(modes(r.evts), "PPPPPP");  // no warm-up passes, no reactive shot
  for (size_t k = 0; k < r.rises.size(); ++k) {
    const int64_t lead = r.centre(static_cast<int64_t>(k)) - r.rises[k];
    EXPECT_GE(lead, 80000) << k;  // the pulse leads the centre by the lag (100 us polls)
    EXPECT_LE(lead, 80000 + 100) << k;
  }
  EXPECT_NE(b.command("STATUS").find(" mode=P lag_ms=80 "), std::string::npos);
}

TEST(Seed, CorrectSeedAcrossTheMicrosWrap) {
  FakeBoard b = seededBoard(0xFFFFFFFFu - 2500000u);
  SeedRun r;
  r.run(&b, 6000000);
  EXPECT_FALSE(r.dropped);
  ASSERT_EQ(r.rises.size(), 6u) << modes(r.evts);
  EXPECT_EQ(modes(r.evts), "PPPPPP");
  for (size_t k = 0; k < r.rises.size(); ++k) {
    const int64_t lead = r.centre(static_cast<int64_t>(k)) - r.rises[k];
    EXPECT_TRUE(lead >= 80000 && lead <= 80100) << k << " lead " << lead;
  }
}

TEST(Seed, ShortLagFiresInsideTheDwellWithoutAReactiveDouble) {
  // LAG 0 with a 40 ms dwell: the blade enters (and is confirmed) before the seeded shot; the
  // seeded shot stands for the passage, no reactive shot is added.
  FakeBoard b = seededBoard(1000000, "LAG 0");
  SeedRun r;
  r.run(&b, 4000000);
  EXPECT_FALSE(r.dropped);
  ASSERT_EQ(r.rises.size(), 4u) << modes(r.evts);
  EXPECT_EQ(modes(r.evts), "PPPP");
  for (size_t k = 0; k < r.rises.size(); ++k) {
    const int64_t late = r.rises[k] - r.centre(static_cast<int64_t>(k));
    EXPECT_TRUE(late >= 0 && late <= 100) << k << " late " << late;
  }
}

TEST(Seed, SeedWithinTheToleranceIsKept) {
  FakeBoard b = seededBoard();
  SeedRun r;
  // 6 % of the period late (kSeedTolerancePct 10): kept, every shot 80 ms before the seeded
  // crossing (the seed is what the board has: the error is the host's).
  ASSERT_GE(trigger::config::kSeedTolerancePct, 8);
  r.seed_error_us = 60000;
  r.run(&b, 5000000);
  EXPECT_FALSE(r.dropped);
  EXPECT_EQ(modes(r.evts), "PPPPP");
  for (size_t k = 0; k < r.rises.size(); ++k) {
    EXPECT_NEAR(static_cast<double>(r.rises[k]), r.centre(static_cast<int64_t>(k)) + 60000 - 80000,
                100.0)
        << k;
  }
}

TEST(Seed, WrongSeedIsDroppedAndTheBoardFallsBack) {
  FakeBoard b = seededBoard();
  SeedRun r;
  r.first_centre_us = 700000;
  r.seed_error_us = -300000;  // the host's phase is 0.3 periods early
  r.run(&b, 10000000);        // 10 passages
  ASSERT_TRUE(r.dropped);
  // The offset of the first passage's centre (observed - predicted): +300 ms, to a frame.
  const std::string& line = r.replies.back();
  ASSERT_EQ(line.rfind("SEED dropped ", 0), 0u) << line;
  const long off = std::stol(line.substr(13));
  EXPECT_NEAR(off, 300000, 4000) << line;
  // One seeded shot (at the seeded crossing 0.4 s - 80 ms) before the first passage proved the
  // seed wrong; that passage and the next four are reactive (learned P needs K = 4 periods),
  // then learned predictions.
  const std::string m = modes(r.evts);
  EXPECT_EQ(m, "PRRRRRPPPPP") << m;
  EXPECT_NEAR(static_cast<double>(r.rises[0]), 400000.0 - 80000.0, 100.0);
  for (size_t k = 1; k < 6; ++k) {
    // reactive: at the confirming frame, 4 ms after the entry
    EXPECT_NEAR(static_cast<double>(r.rises[k]), r.centre(k - 1) - r.dwell_us / 2 + 4000, 4000.0)
        << k;
  }
  EXPECT_FALSE(b.ctl.seeded());
  EXPECT_NE(b.command("STATUS").find(" seed=0\n"), std::string::npos);
}

TEST(Seed, WrongPeriodIsDroppedAtTheFirstPassageThatDisagrees) {
  FakeBoard b = seededBoard();
  SeedRun r;
  r.seed_period_us = 900000;  // 10 % short: the error grows by 100 ms per pass
  r.reseed_us = 0;            // seeded once (re-seeding would restart the phase every 0.5 s)
  r.run(&b, 1480000);         // within the TTL (the passage ends a hold-off after it is confirmed)
  ASSERT_TRUE(r.dropped) << modes(r.evts);
  const long off = std::stol(r.replies.back().substr(13));
  EXPECT_NEAR(off, 100000, 4000) << r.replies.back();  // passage 1: 1.3 s vs predicted 1.2 s
}

TEST(Seed, ExpiredSeedStopsFiring) {
  // Seeded once, never re-sent (a host that died, or stopped trusting the estimate), and no blade
  // in the beam: seeded shots for kSeedTtlMs, then nothing.
  FakeBoard b = seededBoard();
  SeedRun r;
  r.blades = false;
  r.period_us = 300000;
  r.reseed_us = 0;
  r.run(&b, 4000000);
  const int64_t ttl_us = static_cast<int64_t>(trigger::config::kSeedTtlMs) * 1000;
  int expected = 0;
  for (int64_t k = 0; r.centre(k) - 80000 < ttl_us; ++k) ++expected;
  EXPECT_EQ(static_cast<int>(r.rises.size()), expected) << modes(r.evts);
  for (int64_t t : r.rises) EXPECT_LT(t, ttl_us);
  EXPECT_FALSE(b.ctl.seeded());
  EXPECT_NE(b.command("STATUS").find(" seed=0\n"), std::string::npos);
}

TEST(Seed, ReSeedingKeepsTheSeedAliveWithoutDoubleShots) {
  // Re-sends every 20 or 100 ms, alternately 20 ms early and late (an estimate's jitter): the
  // seed stays alive and each crossing gets one shot, never a second one when a re-send moves a
  // crossing whose shot has just fired to a little later (every 20 ms: a re-send 20 ms after a
  // shot moves its crossing 40 ms later, still more than the lag ahead).
  for (const int64_t reseed_us : {20000, 100000})
    for (const bool blades : {false, true}) {
      FakeBoard b = seededBoard();
      SeedRun r;
      r.blades = blades;
      r.reseed_us = reseed_us;
      r.seed_jitter_us = 20000;
      r.run(&b, 5000000);
      EXPECT_FALSE(r.dropped);
      EXPECT_EQ(modes(r.evts), "PPPPP") << "blades " << blades << " reseed_us " << reseed_us;
      for (size_t k = 0; k < r.rises.size(); ++k) {
        const int64_t lead = r.centre(static_cast<int64_t>(k)) - r.rises[k];
        EXPECT_TRUE(lead >= 60000 - 100 && lead <= 100000 + 100) << k << " lead " << lead;
      }
    }
}

TEST(Seed, SeedOffReturnsToTheLearnedMode) {
  FakeBoard b = seededBoard();
  SeedRun r;
  r.run(&b, 2000000);  // 2 seeded shots
  EXPECT_EQ(b.command("SEED OFF"), "OK SEED\n");
  b.lines.clear();
  b.edges.clear();
  SeedRun rest;
  rest.first_centre_us = 300000;  // crossings at 2.3, 3.3, ... s of the first run
  rest.seeding = false;
  rest.run(&b, 7000000);
  // The estimator learned the period from the seeded passages too: predictions resume after it
  // has K = 4 periods (passages 0, 1 seeded; 2, 3, 4 reactive; then P).
  EXPECT_EQ(modes(rest.evts), "RRRPPPP") << modes(rest.evts);
}

TEST(Seed, ModeRAndDisarmFireNoSeededShot) {
  FakeBoard b = seededBoard();
  b.command("MODE R");
  SeedRun r;
  r.run(&b, 3000000);
  EXPECT_EQ(modes(r.evts), "RRR");  // reactive, once per passage
  FakeBoard d = seededBoard();
  d.command("DISARM");
  SeedRun q;
  q.run(&d, 3000000);
  EXPECT_TRUE(q.rises.empty());
  EXPECT_TRUE(d.ctl.seeded());  // disarming does not drop the seed
}

TEST(Seed, LagChangeMovesTheNextShot) {
  FakeBoard b = seededBoard();
  SeedRun r;
  r.blades = false;
  r.run(&b, 1000000);  // the shot for the crossing at 0.3 s; re-seeded at 0.5 s
  ASSERT_EQ(r.rises.size(), 1u);
  b.command("LAG 200");
  SeedRun r2 = r;
  r2.first_centre_us = r.first_centre_us - 1000000;  // the same rotor: next crossing at 0.3 s
  r2.rises.clear();
  r2.seeding = false;  // the seed of 0.5 s is alive until 1.0 s of this run
  b.edges.clear();
  r2.run(&b, 900000);
  ASSERT_EQ(r2.rises.size(), 1u);
  EXPECT_NEAR(static_cast<double>(r2.centre(1) - r2.rises[0]), 200000.0, 100.0);
}
