// The whole trigger loop, hardware-free: the sketch hands it range-finder bytes, host bytes and
// micros() and drains its output queue; the shutter pin is written through a callback.
//
// Reactive mode (R): a confirmed blade (Detector) fires the shutter at once.
// Predictive mode (P): when the blade-pass period is stable (PeriodEstimator), each confirmed
// passage schedules a shot at entry + period - lag; the next passage, if it enters no later than a
// quarter period after its predicted entry, is then "covered" and not fired again. Without a
// stable period (or when lag leaves no time), P falls back to reactive shots (mode R in EVT).
// Seeded prediction (SEED <t_us> <period_us>, from the host's rotor estimate): while a seed is
// alive, P fires at every seeded blade-centre crossing minus the lag from the first pass on (no
// warm-up passes) instead of the learned schedule; a passage whose entry lies within the
// tolerance of a seeded crossing whose shot fired (or is still to come) is not fired reactively.
// Every confirmed passage checks the seed: its centre more than kSeedTolerancePct % of the period
// off the nearest crossing drops the seed ("SEED dropped <offset_us>"); the seed also ends with
// SEED OFF and kSeedTtlMs after it arrived. Without a seed P is the learned mode above.
#pragma once

#include <stdint.h>

#include "command.h"
#include "config.h"
#include "detector.h"
#include "frame_parser.h"
#include "line_io.h"
#include "period_estimator.h"
#include "shutter.h"

namespace trigger {

struct Settings {
  bool armed = config::kArmedAtBoot;
  uint16_t min_cm = config::kWindowMinCm;
  uint16_t max_cm = config::kWindowMaxCm;
  uint8_t enter_frames = config::kEnterFrames;
  uint8_t clear_frames = config::kClearFrames;
  uint16_t hold_ms = config::kHoldoffMs;
  uint16_t pulse_ms = config::kPulseMs;
  char mode = config::kModeAtBoot;
  uint16_t lag_ms = config::kLagMs;
  uint16_t strength_min = config::kStrengthMin;
};

class Controller {
 public:
  Controller(PinWriteFn pin_write, void* ctx);

  // Queues "HELLO camera_trigger <version>"; call once after the links are up.
  void begin(uint32_t now_us);
  void onRangeByte(uint8_t byte, uint32_t now_us);
  void onHostByte(uint8_t byte, uint32_t now_us);
  // Ends pulses, fires scheduled predictive shots and runs the host-silence watchdog
  // (config::kHostTimeoutMs); call every loop iteration.
  void poll(uint32_t now_us);

  OutQueue& out() { return out_; }
  const Settings& settings() const { return settings_; }
  const FrameParser& parser() const { return parser_; }
  const PeriodEstimator& period() const { return period_; }
  bool shutterActive() const { return shutter_.active(); }
  uint32_t shots() const { return seq_; }
  bool predictionPending() const { return pending_; }
  uint32_t pendingFireUs() const { return pending_us_; }
  // A valid host command arrived since boot: the host-silence watchdog is active.
  bool hostSeen() const { return host_seen_; }
  bool seeded() const { return seed_; }
  // The seeded blade-centre crossing whose shot (at it minus the lag) comes next.
  uint32_t seedNextCentreUs() const { return seed_next_us_; }

 private:
  void onFrame(const Frame& frame, uint32_t now_us);
  void onPassage(uint32_t entry_us, uint16_t dist_cm, uint32_t now_us);
  // Starts a pulse and queues its EVT line; false if the previous pulse is still running.
  bool fire(uint32_t now_us, uint16_t dist_cm, char mode);
  void execute(const Command& cmd, uint32_t now_us);
  // SEED <t_us> <period_us>: false (and an ERR line) when t_us is too far from now_us.
  bool applySeed(const Command& cmd, uint32_t now_us);
  // t minus the seeded crossing nearest to it, in (-period/2, period/2].
  int32_t seedOffsetUs(uint32_t t_us) const;
  // The first seeded crossing at or after t_us.
  uint32_t seedCentreAtOrAfter(uint32_t t_us) const;
  uint32_t seedToleranceUs() const;
  void pollSeed(uint32_t now_us);
  void checkSeed(uint32_t entry_us, uint32_t exit_us);
  void applyDetectorSettings();
  void sendStatus();
  void sendError(const char* reason);

  Settings settings_;
  FrameParser parser_;
  Detector detector_;
  PeriodEstimator period_;
  Shutter shutter_;
  LineAssembler host_line_;
  OutQueue out_;
  uint32_t seq_ = 0;
  // predictive state
  bool pending_ = false;
  uint32_t pending_us_ = 0;
  uint16_t pending_dist_cm_ = 0;
  bool covered_ = false;  // a predictive shot fired for the passage expected next
  uint32_t cover_until_us_ = 0;
  uint16_t last_dist_cm_ = 0;  // of the last confirmed passage (the EVT of a seeded shot)
  // seeded prediction
  bool seed_ = false;
  uint32_t seed_t0_us_ = 0;      // a seeded blade-centre crossing (the SEED's t_us)
  uint32_t seed_period_us_ = 0;  // blade-pass period
  uint32_t seed_since_us_ = 0;   // arrival of the seed (expiry)
  uint32_t seed_next_us_ = 0;    // the crossing whose shot comes next
  bool seed_fired_ = false;      // a seeded shot fired for the crossing seed_fired_us_
  uint32_t seed_fired_us_ = 0;
  // host-silence watchdog
  bool host_seen_ = false;
  uint32_t last_host_us_ = 0;  // micros() of the last valid host command
};

}  // namespace trigger
