#include <gtest/gtest.h>

#include <random>
#include <string>

#include "command.h"
#include "fake_board.h"
#include "line_io.h"

using trigger_test::FakeBoard;

TEST(Commands, HelloAtBoot) {
  FakeBoard b;
  ASSERT_EQ(b.lines.size(), 1u);
  EXPECT_EQ(b.lines[0], "HELLO camera_trigger 1.0.0");
}

TEST(Commands, StatusAtBootShowsTheBoardDefaults) {
  FakeBoard b;
  EXPECT_EQ(b.command("STATUS"),
            "STATUS armed=1 win_cm=300-2500 n=2 m=3 hold_ms=150 pulse_ms=30 mode=R lag_ms=50 "
            "period_us=0 shots=0 frames=0 bad=0 str_min=100 dropped=0 seed=0\nOK STATUS\n");
}

TEST(Commands, EverySettingIsAcceptedAndShownInStatus) {
  FakeBoard b;
  EXPECT_EQ(b.command("DISARM"), "OK DISARM\n");
  EXPECT_EQ(b.command("WIN 500 1800"), "OK WIN 500 1800\n");
  EXPECT_EQ(b.command("N 3"), "OK N 3\n");
  EXPECT_EQ(b.command("M 5"), "OK M 5\n");
  EXPECT_EQ(b.command("HOLD 200"), "OK HOLD 200\n");
  EXPECT_EQ(b.command("PULSE 20"), "OK PULSE 20\n");
  EXPECT_EQ(b.command("MODE P"), "OK MODE P\n");
  EXPECT_EQ(b.command("LAG 80"), "OK LAG 80\n");
  EXPECT_EQ(b.command("STRENGTH 150"), "OK STRENGTH 150\n");
  EXPECT_EQ(b.command("STATUS"),
            "STATUS armed=0 win_cm=500-1800 n=3 m=5 hold_ms=200 pulse_ms=20 mode=P lag_ms=80 "
            "period_us=0 shots=0 frames=0 bad=0 str_min=150 dropped=0 seed=0\nOK STATUS\n");
  EXPECT_EQ(b.command("ARM"), "OK ARM\n");
}

TEST(Commands, KeywordsAreCaseInsensitiveAndSpacesAndCrTolerated) {
  FakeBoard b;
  EXPECT_EQ(b.command("  win   400\t2000 \r"), "OK WIN 400 2000\n");
  EXPECT_EQ(b.command("mode p"), "OK MODE P\n");
  EXPECT_EQ(b.command(""), "");  // blank line: ignored
  EXPECT_EQ(b.command("\r"), "");
}

TEST(Commands, PingAnswersWithTheBoardTime) {
  FakeBoard b;
  b.now_us = 123456789;
  EXPECT_EQ(b.command("PING"), "PONG 123456789\nOK PING\n");
}

TEST(Commands, MalformedAndOutOfRange) {
  FakeBoard b;
  const std::pair<const char*, const char*> cases[] = {
      {"FIRE", "ERR unknown command\n"},
      {"ARM 1", "ERR wrong number of arguments\n"},
      {"WIN 300", "ERR wrong number of arguments\n"},
      {"WIN 2500 300", "ERR min must be below max\n"},
      {"WIN 300 300", "ERR min must be below max\n"},
      {"WIN 0 300", "ERR out of range\n"},
      {"WIN 300 65535", "ERR out of range\n"},
      {"WIN -3 300", "ERR bad number\n"},
      {"WIN 3.0 25.0", "ERR bad number\n"},
      {"N 1", "ERR out of range\n"},  // a single frame could fire on a spike
      {"N 17", "ERR out of range\n"},
      {"N x", "ERR bad number\n"},
      {"N 99999999999", "ERR bad number\n"},
      {"M 0", "ERR out of range\n"},
      {"M 65", "ERR out of range\n"},
      {"HOLD 10001", "ERR out of range\n"},
      {"PULSE 0", "ERR out of range\n"},
      {"PULSE 1001", "ERR out of range\n"},
      {"LAG 2001", "ERR out of range\n"},
      {"MODE X", "ERR mode must be R or P\n"},
      {"MODE RP", "ERR mode must be R or P\n"},
      {"STATUS now please", "ERR wrong number of arguments\n"},
      {"WIN 1 2 3 4", "ERR too many arguments\n"},
      {"WIN 1 2 3", "ERR wrong number of arguments\n"},
  };
  for (const auto& c : cases) EXPECT_EQ(b.command(c.first), c.second) << c.first;
  // Nothing was changed by the rejected commands.
  EXPECT_EQ(b.ctl.settings().min_cm, 300);
  EXPECT_EQ(b.ctl.settings().enter_frames, 2);
  EXPECT_EQ(b.ctl.settings().mode, 'R');
}

TEST(Commands, LineOf63CharsIsParsedLongerIsDiscarded) {
  FakeBoard b;
  std::string ok = "WIN 300 2500";
  ok += std::string(63 - ok.size(), ' ');
  ASSERT_EQ(ok.size(), 63u);
  EXPECT_EQ(b.command(ok), "OK WIN 300 2500\n");
  EXPECT_EQ(b.command(ok + " "), "ERR too long\n");
  EXPECT_EQ(b.command(std::string(5000, 'A')), "ERR too long\n");
  EXPECT_EQ(b.command("PING").substr(0, 5), "PONG ");  // the link recovered
}

TEST(Commands, BinaryGarbageGetsAnErrorNeverAHang) {
  const unsigned seed = 99;
  std::mt19937 rng(seed);
  FakeBoard b;
  for (int i = 0; i < 2000; ++i) {
    b.ctl.onHostByte(static_cast<uint8_t>(rng()), b.now_us);
    b.drain();
  }
  b.command("");  // terminate whatever line was open
  EXPECT_EQ(b.command("STATUS").substr(0, 15), "STATUS armed=1 ") << "seed=" << seed;
  for (const std::string& l : b.lines) {
    const bool known = l.rfind("ERR ", 0) == 0 || l.rfind("OK ", 0) == 0 ||
                       l.rfind("STATUS ", 0) == 0 || l.rfind("PONG ", 0) == 0 ||
                       l.rfind("HELLO ", 0) == 0 || l.rfind("SEED dropped ", 0) == 0;
    EXPECT_TRUE(known) << l << " seed=" << seed;
  }
}

TEST(Commands, ControlCharactersAreRejected) {
  FakeBoard b;
  EXPECT_EQ(b.command(std::string("AR\x01M")), "ERR bad character\n");
  EXPECT_EQ(b.command(std::string("ARM\x7f")), "ERR bad character\n");
}

TEST(Commands, SettingsChangeTheDetector) {
  FakeBoard b;
  b.command("WIN 1000 1100");
  b.clear(5);
  b.frames(5, 1200);  // outside the new window
  EXPECT_TRUE(b.rising().empty());
  b.clear(5);
  b.frames(5, 1050);
  EXPECT_EQ(b.rising().size(), 1u);
  b.command("N 4");
  b.clear(50);
  b.frames(3, 1050);
  EXPECT_EQ(b.rising().size(), 1u);
  b.frames(1, 1050);
  EXPECT_EQ(b.rising().size(), 2u);
}

TEST(Commands, DisarmedBoardNeverFiresButStillCountsFrames) {
  FakeBoard b;
  b.command("DISARM");
  for (int i = 0; i < 5; ++i) {
    b.frames(10, 1200);
    b.clear(100);
  }
  EXPECT_TRUE(b.rising().empty());
  const std::string st = b.command("STATUS");
  EXPECT_NE(st.find(" shots=0 frames=550 bad=0 "), std::string::npos) << st;
}

TEST(Shots, EventLineAndPulseWidth) {
  FakeBoard b;
  b.command("PULSE 25");
  b.clear(5);
  const uint32_t entry = b.now_us;
  b.frames(10, 1234);
  b.clear(20);
  b.drain();
  ASSERT_EQ(b.edges.size(), 2u);
  EXPECT_TRUE(b.edges[0].active);
  EXPECT_EQ(b.edges[0].t_us, entry + 4000u);  // at the second (confirming) frame
  EXPECT_EQ(b.edges[1].t_us - b.edges[0].t_us, 25000u);
  const auto evts = b.events();
  ASSERT_EQ(evts.size(), 1u);
  EXPECT_EQ(evts[0], "EVT 0 " + std::to_string(entry + 4000u) + " 1234 R");
}

TEST(Shots, SequenceNumbersCountUp) {
  FakeBoard b;
  for (int i = 0; i < 5; ++i) {
    b.frames(5, 1200);
    b.clear(60);
  }
  b.drain();
  const auto evts = b.events();
  ASSERT_EQ(evts.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(evts[i].substr(0, 6), "EVT " + std::to_string(i) + " ");
}

TEST(OutQueue, FullQueueDropsWholeLines) {
  trigger::OutQueue q;
  int pushed = 0;
  while (q.pushLine("EVT 123 4567890 1200 R")) ++pushed;  // 23 bytes per line
  EXPECT_EQ(pushed, 256 / 23);
  EXPECT_EQ(q.dropped(), 1u);
  std::string all;
  uint8_t c;
  while (q.pop(&c)) all.push_back(static_cast<char>(c));
  EXPECT_EQ(all.size(), static_cast<size_t>(pushed) * 23);
  EXPECT_EQ(all.back(), '\n');
}

TEST(TextBuilder, FormatsAndTruncates) {
  char buf[12];
  trigger::TextBuilder t(buf, sizeof(buf));
  t.u32(4294967295u).str("xyz");
  EXPECT_STREQ(t.c_str(), "4294967295x");
  char small[4];
  trigger::TextBuilder s(small, sizeof(small));
  s.u32(0).str("abcdef");
  EXPECT_STREQ(s.c_str(), "0ab");
}

TEST(OutQueue, RepliesNeverCrowdOutShotEvents) {
  // A host flooding STATUS while the UART is slow (nothing drained): replies stop at the reserve,
  // the EVT line of the next shot still fits.
  FakeBoard b;
  for (int i = 0; i < 20; ++i) {
    for (char c : std::string("STATUS\n")) b.ctl.onHostByte(static_cast<uint8_t>(c), b.now_us);
  }
  EXPECT_GT(b.ctl.out().dropped(), 0u);
  b.clear(3);
  b.frames(3, 1200);
  b.drain();
  ASSERT_EQ(b.events().size(), 1u);
  EXPECT_EQ(b.events()[0].substr(0, 6), "EVT 0 ");
}
