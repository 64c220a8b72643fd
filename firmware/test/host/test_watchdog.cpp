// The host-silence watchdog (config::kHostTimeoutMs): a board armed by a host that then goes
// silent (a crashed or killed bridge) disarms itself and says so; a pinging host keeps it armed.
#include <gtest/gtest.h>

#include <string>

#include "config.h"
#include "fake_board.h"

using trigger_test::FakeBoard;

namespace {

constexpr uint32_t kTimeoutUs = trigger::config::kHostTimeoutMs * 1000UL;

// One blade passage (5 in-window frames, then 10 clear): 60 ms of frames.
void passage(FakeBoard* b) {
  b->frames(5, 1200);
  b->clear(10);
}

int count(const std::vector<std::string>& lines, const std::string& text) {
  int n = 0;
  for (const std::string& l : lines) n += l == text ? 1 : 0;
  return n;
}

}  // namespace

TEST(Watchdog, TimeoutIsWellAboveTheBridgePingPeriod) {
  // trigger_bridge PINGs every ping_period_s (1 s by default, at most 1.5 s: its loader refuses
  // more): at least two pings must be able to get lost before the board disarms.
  EXPECT_GE(trigger::config::kHostTimeoutMs, 3000u);
}

TEST(Watchdog, ArmedAndHostSilentDisarmsAfterTheTimeout) {
  FakeBoard b;
  ASSERT_EQ(b.command("ARM"), "OK ARM\n");
  const uint32_t t_arm = b.now_us;
  b.advance(kTimeoutUs - 1000);  // 1 ms before the timeout: still armed
  b.drain();
  EXPECT_TRUE(b.ctl.settings().armed);
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 0);
  b.advance(2000);
  b.drain();
  EXPECT_FALSE(b.ctl.settings().armed);
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 1);
  // Said once, not on every poll.
  b.advance(kTimeoutUs * 2);
  b.drain();
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 1);
  // No shot while the host is away.
  passage(&b);
  b.drain();
  EXPECT_TRUE(b.events().empty());
  EXPECT_TRUE(b.rising().empty());
  EXPECT_GT(b.now_us - t_arm, kTimeoutUs);
  EXPECT_NE(b.command("STATUS").find("STATUS armed=0 "), std::string::npos);
}

TEST(Watchdog, PingingHostKeepsTheBoardArmedAndShooting) {
  FakeBoard b;
  ASSERT_EQ(b.command("ARM"), "OK ARM\n");
  for (int i = 0; i < 20; ++i) {  // 20 s, a PING every second, a blade passage every second
    passage(&b);
    b.advance(1000000 - 15 * FakeBoard::kFramePeriodUs);
    b.command("PING");
  }
  b.drain();
  EXPECT_TRUE(b.ctl.settings().armed);
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 0);
  EXPECT_EQ(b.events().size(), 20u);
}

TEST(Watchdog, InvalidLinesDoNotCountAsAHost) {
  FakeBoard b;
  ASSERT_EQ(b.command("ARM"), "OK ARM\n");
  for (int i = 0; i < 8; ++i) {  // line noise every 0.5 s, no valid command
    b.advance(500000);
    b.command("FIRE");
    b.command("\x01\x02");
  }
  b.drain();
  EXPECT_FALSE(b.ctl.settings().armed);
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 1);
}

TEST(Watchdog, ABoardWithoutAHostStaysAsItBooted) {
  FakeBoard b;  // boots armed (kArmedAtBoot); no host line ever
  EXPECT_FALSE(b.ctl.hostSeen());
  b.advance(kTimeoutUs * 3);
  passage(&b);
  b.drain();
  EXPECT_EQ(b.ctl.settings().armed, trigger::config::kArmedAtBoot);
  EXPECT_EQ(b.events().size(), trigger::config::kArmedAtBoot ? 1u : 0u);
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 0);
}

TEST(Watchdog, TheHostReArmsAfterAWatchdogDisarm) {
  FakeBoard b;
  ASSERT_EQ(b.command("ARM"), "OK ARM\n");
  b.advance(kTimeoutUs + 1000);
  ASSERT_FALSE(b.ctl.settings().armed);
  b.drain();
  EXPECT_EQ(b.command("ARM"), "OK ARM\n");  // a new bridge connects and arms
  passage(&b);
  b.drain();
  EXPECT_TRUE(b.ctl.settings().armed);
  EXPECT_EQ(b.events().size(), 1u);
}

TEST(Watchdog, ADisarmedBoardSaysNothing) {
  FakeBoard b;
  ASSERT_EQ(b.command("DISARM"), "OK DISARM\n");
  b.advance(kTimeoutUs * 2);
  b.drain();
  EXPECT_EQ(count(b.lines, "ERR host silent, disarmed"), 0);
}
