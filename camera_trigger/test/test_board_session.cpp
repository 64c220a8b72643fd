#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "camera_trigger/board_session.h"

using namespace camera_trigger;

namespace {
const double kByte = 10.0 / 115200.0;

std::vector<ShotRecord> feed(BoardSession* s, const std::string& text, double t) {
  std::vector<ShotRecord> shots;
  s->onBytes(text.data(), text.size(), t, &shots);
  return shots;
}

std::vector<std::string> outbox(BoardSession* s) {
  const auto q = s->takeOutbox();
  return std::vector<std::string>(q.begin(), q.end());
}
}  // namespace

TEST(BoardSession, ConnectSendsTheWholeState) {
  BoardSettings b;
  b.n_frames = 3;
  b.hold_ms = 0;
  b.mode = "P";
  BoardSession s(ClockMappingConfig(), b, 115200);
  s.setDesiredWindow(1700, 2300);  // not connected: nothing queued yet
  s.setDesiredArmed(true);
  s.requestPing();
  EXPECT_TRUE(outbox(&s).empty());
  s.onConnected();
  const std::vector<std::string> expected = {"N 3\n",           "HOLD 0\n", "MODE P\n",
                                             "WIN 1700 2300\n", "ARM\n",    "STATUS\n"};
  EXPECT_EQ(outbox(&s), expected);
  s.setDesiredArmed(true);  // unchanged: nothing
  EXPECT_TRUE(outbox(&s).empty());
  s.setDesiredArmed(false);
  EXPECT_EQ(outbox(&s), std::vector<std::string>{"DISARM\n"});
  s.onDisconnected();
  s.requestStatus();
  EXPECT_TRUE(outbox(&s).empty());
}

TEST(BoardSession, StampsBeforeAndAfterTheClockMapping) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  s.onConnected();
  outbox(&s);
  // No mapping yet: stamped at reception minus the line's transmission time.
  const std::string evt = "EVT 0 4000000 2000 R\n";
  auto shots = feed(&s, evt, 50.0);
  ASSERT_EQ(shots.size(), 1u);
  EXPECT_FALSE(shots[0].mapped);
  EXPECT_NEAR(shots[0].stamp_s, 50.0 - evt.size() * kByte, 1e-9);
  EXPECT_DOUBLE_EQ(shots[0].uncertainty_s, BoardSession::kUnmappedUncertaintyS);
  EXPECT_EQ(shots[0].boot_count, 1u);
  // One round trip: PING at 100.000, PONG 5000000 back at 100.002.
  s.requestPing();
  ASSERT_EQ(outbox(&s), std::vector<std::string>{"PING\n"});
  s.onSent("PING\n", 100.000);
  const std::string pong = "PONG 5000000\n";
  EXPECT_TRUE(feed(&s, pong, 100.002).empty());
  EXPECT_TRUE(s.snapshot().clock_valid);
  // The board read its clock at mid-trip minus half the known extra length of the PONG line.
  const double board_at = 100.001 - 0.5 * (pong.size() - 5.0) * kByte;
  shots = feed(&s, "EVT 1 5500000 2000 P\n", 100.8);
  ASSERT_EQ(shots.size(), 1u);
  EXPECT_TRUE(shots[0].mapped);
  EXPECT_FALSE(shots[0].clamped);
  EXPECT_NEAR(shots[0].stamp_s, board_at + 0.5, 1e-6);
  EXPECT_NEAR(shots[0].uncertainty_s, 0.001, 1e-9);
  EXPECT_EQ(shots[0].mode, 'P');
  EXPECT_EQ(shots[0].dist_cm, 2000u);
  // Mapped after its own arrival: clamped (causality).
  shots = feed(&s, "EVT 2 9000000 2000 R\n", 101.0);
  ASSERT_EQ(shots.size(), 1u);
  EXPECT_TRUE(shots[0].clamped);
  EXPECT_LT(shots[0].stamp_s, 101.0);
  EXPECT_EQ(s.snapshot().stamps_clamped, 1u);
}

TEST(BoardSession, PongWithoutPingIsIgnored) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  s.onConnected();
  feed(&s, "PONG 123\n", 10.0);
  EXPECT_FALSE(s.snapshot().clock_valid);
}

TEST(BoardSession, ReconcilesFromStatus) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  s.onConnected();
  s.setDesiredArmed(true);
  s.setDesiredWindow(1700, 2300);
  outbox(&s);
  feed(&s, "STATUS armed=0 win_cm=300-2500 n=2 m=3\n", 1.0);
  EXPECT_EQ(outbox(&s), (std::vector<std::string>{"ARM\n", "WIN 1700 2300\n"}));
  feed(&s, "STATUS armed=1 win_cm=1700-2300 n=2 m=3\nOK STATUS\n", 2.0);
  EXPECT_TRUE(outbox(&s).empty());
  const SessionSnapshot snap = s.snapshot();
  EXPECT_TRUE(snap.have_status);
  EXPECT_TRUE(snap.status.armed);
}

TEST(BoardSession, BootsSessionsAndLostShots) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  s.onConnected();
  s.setDesiredArmed(true);
  outbox(&s);
  EXPECT_EQ(feed(&s, "EVT 0 1 2000 R\n", 1.0)[0].boot_count, 1u);
  EXPECT_EQ(feed(&s, "EVT 3 2 2000 R\n", 1.1)[0].boot_count, 1u);  // 1 and 2 lost
  EXPECT_EQ(s.snapshot().shots_lost, 2u);
  // A reset with HELLO: the state goes out again, the next shot starts session 2.
  feed(&s, "HELLO camera_trigger 1.0.0\n", 2.0);
  EXPECT_EQ(outbox(&s), (std::vector<std::string>{"ARM\n", "STATUS\n"}));
  EXPECT_EQ(s.snapshot().hellos, 1u);
  EXPECT_EQ(s.snapshot().firmware, "1.0.0");
  EXPECT_EQ(feed(&s, "EVT 0 5 2000 R\n", 2.5)[0].boot_count, 2u);
  // A reset without HELLO: seq goes back.
  EXPECT_EQ(feed(&s, "EVT 1 6 2000 R\n", 2.6)[0].boot_count, 2u);
  EXPECT_EQ(feed(&s, "EVT 0 7 2000 R\n", 2.7)[0].boot_count, 3u);
  // A reconnect is a new session too.
  s.onDisconnected();
  s.onConnected();
  EXPECT_EQ(feed(&s, "EVT 1 8 2000 R\n", 3.0)[0].boot_count, 4u);
  EXPECT_EQ(s.snapshot().connections, 2u);
}

TEST(BoardSession, GarbageAndErrorsAreCountedNotFatal) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  s.onConnected();
  const std::string junk = std::string("\x01\x02\xff garbage\nEVT x y z\n") +
                           std::string(300, 'A') + "\nERR bad window\n";
  EXPECT_TRUE(feed(&s, junk, 1.0).empty());
  const SessionSnapshot snap = s.snapshot();
  EXPECT_EQ(snap.parse_errors, 2u);  // the over-long line is dropped by the assembler
  EXPECT_EQ(snap.board_errors, 1u);
  EXPECT_EQ(snap.last_board_error, "bad window");
}

TEST(BoardSession, ValidatesSettings) {
  BoardSettings b;
  EXPECT_EQ(validate(b), "");
  b.n_frames = 0;
  EXPECT_NE(validate(b), "");
  b = BoardSettings();
  b.pulse_ms = 0;
  EXPECT_NE(validate(b), "");
  b = BoardSettings();
  b.mode = "X";
  EXPECT_NE(validate(b), "");
}

TEST(BoardSession, ShutdownDisarmsEvenWhenThePolicyAlreadyWantedDisarmed) {
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200);
  EXPECT_EQ(s.disarmForShutdown(), 0u);  // not connected: nothing queued
  EXPECT_TRUE(outbox(&s).empty());
  s.onConnected();
  outbox(&s);
  // The board may still be armed (from before this process, or a lost DISARM): always sent.
  const uint64_t before = s.disarmForShutdown();
  EXPECT_EQ(outbox(&s), std::vector<std::string>{"DISARM\n"});
  EXPECT_FALSE(s.snapshot().desired_armed);
  feed(&s, "OK ARM\n", 1.0);
  EXPECT_EQ(s.snapshot().disarms_confirmed, before);
  feed(&s, "OK DISARM\n", 1.01);
  EXPECT_EQ(s.snapshot().disarms_confirmed, before + 1);
  s.setDesiredArmed(false);  // already wanted: nothing more
  EXPECT_TRUE(outbox(&s).empty());
}

TEST(BoardSession, WatchdogDisarmIsCountedAndReArmedFromStatus) {
  std::vector<std::string> warnings;
  BoardSession s(ClockMappingConfig(), BoardSettings(), 115200,
                 [&warnings](LogLevel l, const std::string&, const std::string& t) {
                   if (l == LogLevel::kWarn) warnings.push_back(t);
                 });
  s.onConnected();
  s.setDesiredArmed(true);
  outbox(&s);
  feed(&s, "ERR host silent, disarmed\n", 2.0);
  const SessionSnapshot snap = s.snapshot();
  EXPECT_EQ(snap.watchdog_disarms, 1u);
  EXPECT_EQ(snap.board_errors, 1u);
  EXPECT_EQ(snap.parse_errors, 0u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("disarmed itself"), std::string::npos) << warnings[0];
  feed(&s, "ERR unknown command\n", 2.1);
  EXPECT_EQ(s.snapshot().watchdog_disarms, 1u);
  // The next STATUS shows armed=0 while the policy wants armed: ARM is sent again.
  feed(&s,
       "STATUS armed=0 win_cm=300-2500 n=2 m=3 hold_ms=150 pulse_ms=30 mode=R lag_ms=50 "
       "period_us=0 shots=0 frames=0 bad=0\n",
       2.2);
  const std::vector<std::string> out = outbox(&s);
  EXPECT_NE(std::find(out.begin(), out.end(), "ARM\n"), out.end());
}
