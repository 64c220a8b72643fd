#include "controller.h"

namespace trigger {
namespace {

DetectorConfig detectorConfig(const Settings& s) {
  DetectorConfig c;
  c.min_cm = s.min_cm;
  c.max_cm = s.max_cm;
  c.strength_min = s.strength_min;
  c.enter_frames = s.enter_frames;
  c.clear_frames = s.clear_frames;
  c.holdoff_us = static_cast<uint32_t>(s.hold_ms) * 1000UL;
  return c;
}

PeriodConfig periodConfig() {
  PeriodConfig c;
  c.history = config::kPeriodHistory;
  c.tol_pct = config::kPeriodTolPct;
  c.min_us = config::kPeriodMinUs;
  c.max_us = config::kPeriodMaxUs;
  return c;
}

// a - b as a signed interval (uint32 micros wrap every ~71 min).
int32_t diffUs(uint32_t a, uint32_t b) {
  return static_cast<int32_t>(a - b);
}

}  // namespace

Controller::Controller(PinWriteFn pin_write, void* ctx)
    : detector_(detectorConfig(settings_)), period_(periodConfig()), shutter_(pin_write, ctx) {}

void Controller::begin(uint32_t /*now_us*/) {
  char buf[48];
  TextBuilder t(buf, sizeof(buf));
  t.str("HELLO camera_trigger ").str(config::kVersion);
  out_.pushLine(t.c_str(), config::kEventReserveBytes);
}

void Controller::onRangeByte(uint8_t byte, uint32_t now_us) {
  if (parser_.feed(byte)) onFrame(parser_.frame(), now_us);
}

void Controller::onFrame(const Frame& frame, uint32_t now_us) {
  const bool confirmed = detector_.update(frame, now_us);
  // One update can end a passage and confirm the next: check the ended one first.
  if (detector_.passageEnded() && seed_) checkSeed(detector_.endedEntryUs(), detector_.exitUs());
  if (confirmed) onPassage(detector_.entryUs(), detector_.distCm(), now_us);
}

void Controller::onPassage(uint32_t entry_us, uint16_t dist_cm, uint32_t now_us) {
  period_.addPassage(entry_us);  // learned even while seeded: the fallback is ready at once
  last_dist_cm_ = dist_cm;
  if (seed_) {
    pending_ = false;  // the seed replaces the learned schedule
    covered_ = false;
    // The seeded shot stands for this passage when its entry is near a seeded crossing whose
    // shot fired, or is still to come (a lag shorter than half the blade's dwell).
    const int32_t off = seedOffsetUs(entry_us);
    const uint32_t centre = entry_us - static_cast<uint32_t>(off);
    const uint32_t tol = seedToleranceUs();
    const bool near =
        (off < 0 ? 0u - static_cast<uint32_t>(off) : static_cast<uint32_t>(off)) <= tol;
    const bool shot = centre == seed_next_us_ || (seed_fired_ && centre == seed_fired_us_);
    const bool covered = settings_.mode == 'P' && near && shot;
    if (settings_.armed && !covered) fire(now_us, dist_cm, 'R');
    return;
  }
  const bool covered = covered_ && diffUs(entry_us, cover_until_us_) <= 0;
  covered_ = false;
  pending_ = false;  // a blade that comes before its predicted shot is fired reactively
  if (settings_.armed && !covered) fire(now_us, dist_cm, 'R');
  if (settings_.mode != 'P') return;
  const uint32_t period_us = period_.periodUs();
  if (period_us == 0) return;  // unknown or unstable: reactive only
  const uint32_t lag_us = static_cast<uint32_t>(settings_.lag_ms) * 1000UL;
  const uint32_t predicted_entry_us = entry_us + period_us;
  const uint32_t fire_us = predicted_entry_us - lag_us;
  if (lag_us >= period_us || diffUs(fire_us, now_us) <= 0) return;  // too late to predict
  pending_ = true;
  pending_us_ = fire_us;
  pending_dist_cm_ = dist_cm;
  cover_until_us_ = predicted_entry_us + period_us / 4;
}

int32_t Controller::seedOffsetUs(uint32_t t_us) const {
  const int32_t p = static_cast<int32_t>(seed_period_us_);  // <= kPeriodMaxUs < 2^31
  int32_t r = diffUs(t_us, seed_t0_us_) % p;                // |t - t0| < 2^31: seeds expire
  if (r > p / 2) r -= p;
  if (r <= -p / 2) r += p;
  return r;
}

uint32_t Controller::seedCentreAtOrAfter(uint32_t t_us) const {
  const int32_t p = static_cast<int32_t>(seed_period_us_);
  int32_t r = diffUs(t_us, seed_t0_us_) % p;
  if (r < 0) r += p;  // t - (crossing at or before t), in [0, p)
  return r == 0 ? t_us : t_us + static_cast<uint32_t>(p - r);
}

uint32_t Controller::seedToleranceUs() const {
  return seed_period_us_ / 100UL * config::kSeedTolerancePct;  // no overflow for any period
}

bool Controller::applySeed(const Command& cmd, uint32_t now_us) {
  if (cmd.off) {
    seed_ = false;
    seed_fired_ = false;
    return true;
  }
  const int32_t ahead = diffUs(cmd.a, now_us);
  const int32_t period = static_cast<int32_t>(cmd.b);
  if (ahead < -period || ahead > config::kSeedMaxAheadPeriods * period) {
    sendError("seed out of range");
    return false;
  }
  // A crossing whose shot already fired under the previous seed must not fire again when the
  // new seed moves it by a little (every re-send moves it by the estimate's jitter).
  const bool had_fired = seed_ && seed_fired_;
  const uint32_t fired_us = seed_fired_us_;
  seed_ = true;
  seed_t0_us_ = cmd.a;
  seed_period_us_ = cmd.b;
  seed_since_us_ = now_us;
  seed_fired_ = false;
  pending_ = false;  // the learned schedule stops while seeded
  covered_ = false;
  const uint32_t lag_us = static_cast<uint32_t>(settings_.lag_ms) * 1000UL;
  seed_next_us_ = seedCentreAtOrAfter(now_us + lag_us);
  if (had_fired) {
    const int32_t off = seedOffsetUs(fired_us);
    const uint32_t same = fired_us - static_cast<uint32_t>(off);  // the fired crossing, re-seeded
    if ((off < 0 ? 0u - static_cast<uint32_t>(off) : static_cast<uint32_t>(off)) <=
        seedToleranceUs()) {
      seed_fired_ = true;
      seed_fired_us_ = same;
      if (seed_next_us_ == same) seed_next_us_ = same + seed_period_us_;
    }
  }
  return true;
}

void Controller::pollSeed(uint32_t now_us) {
  if (diffUs(now_us, seed_since_us_) >= static_cast<int32_t>(config::kSeedTtlMs * 1000UL)) {
    seed_ = false;  // expired: the host stopped re-sending it
    seed_fired_ = false;
    return;
  }
  const uint32_t lag_us = static_cast<uint32_t>(settings_.lag_ms) * 1000UL;
  if (diffUs(now_us, seed_next_us_ - lag_us) < 0) return;
  // The shot for the crossing seed_next_us_ is due (also when disarmed or in mode R: the
  // schedule moves on, nothing fires).
  if (settings_.armed && settings_.mode == 'P' && fire(now_us, last_dist_cm_, 'P')) {
    seed_fired_ = true;
    seed_fired_us_ = seed_next_us_;
  }
  seed_next_us_ += seed_period_us_;
  if (diffUs(seed_next_us_ - lag_us, now_us) < 0)
    seed_next_us_ = seedCentreAtOrAfter(now_us + lag_us);
}

void Controller::checkSeed(uint32_t entry_us, uint32_t exit_us) {
  const uint32_t centre = entry_us + (exit_us - entry_us) / 2;
  const int32_t off = seedOffsetUs(centre);
  const uint32_t mag = off < 0 ? 0u - static_cast<uint32_t>(off) : static_cast<uint32_t>(off);
  if (mag <= seedToleranceUs()) return;
  seed_ = false;
  seed_fired_ = false;
  char buf[32];
  TextBuilder t(buf, sizeof(buf));
  t.str("SEED dropped ").i32(off);
  out_.pushLine(t.c_str(), config::kEventReserveBytes);
}

void Controller::poll(uint32_t now_us) {
  shutter_.poll(now_us);
  if (seed_) pollSeed(now_us);
  // Only while armed: the interval is then at most kHostTimeoutMs since the ARM (a host line
  // itself), far below the 35 min where a signed uint32 micros() difference would wrap.
  if (host_seen_ && settings_.armed &&
      diffUs(now_us, last_host_us_) >= static_cast<int32_t>(config::kHostTimeoutMs * 1000UL)) {
    settings_.armed = false;
    pending_ = false;
    sendError("host silent, disarmed");
  }
  if (pending_ && diffUs(now_us, pending_us_) >= 0) {
    pending_ = false;
    // Only a shot that really fired covers the coming passage.
    if (settings_.armed && settings_.mode == 'P') covered_ = fire(now_us, pending_dist_cm_, 'P');
  }
}

bool Controller::fire(uint32_t now_us, uint16_t dist_cm, char mode) {
  const uint32_t width_us = static_cast<uint32_t>(settings_.pulse_ms) * 1000UL;
  uint32_t edge_us = 0;
  if (!shutter_.fire(now_us, width_us, &edge_us)) return false;  // previous pulse still running
  char buf[48];
  TextBuilder t(buf, sizeof(buf));
  t.str("EVT ").u32(seq_).chr(' ').u32(edge_us).chr(' ').u32(dist_cm).chr(' ').chr(mode);
  out_.pushLine(t.c_str());
  ++seq_;
  return true;
}

void Controller::onHostByte(uint8_t byte, uint32_t now_us) {
  switch (host_line_.feed(byte)) {
    case LineAssembler::Result::kNone:
      return;
    case LineAssembler::Result::kTooLong:
      sendError("too long");
      return;
    case LineAssembler::Result::kBadChar:
      sendError("bad character");
      return;
    case LineAssembler::Result::kLine:
      break;
  }
  const char* p = host_line_.line();
  while (*p == ' ' || *p == '\t') ++p;
  if (*p == '\0') return;  // blank lines (e.g. a bare "\r\n") are ignored
  Command cmd;
  const char* err = parseCommand(p, &cmd);
  if (err != nullptr) {
    sendError(err);
    return;
  }
  host_seen_ = true;  // only a valid command proves a host is there (noise does not)
  last_host_us_ = now_us;
  execute(cmd, now_us);
}

void Controller::execute(const Command& cmd, uint32_t now_us) {
  char buf[48];
  TextBuilder ok(buf, sizeof(buf));
  ok.str("OK ").str(commandName(cmd.type));
  switch (cmd.type) {
    case CommandType::kArm:
      settings_.armed = true;
      break;
    case CommandType::kDisarm:
      settings_.armed = false;
      pending_ = false;
      break;
    case CommandType::kWin:
      settings_.min_cm = static_cast<uint16_t>(cmd.a);
      settings_.max_cm = static_cast<uint16_t>(cmd.b);
      applyDetectorSettings();
      ok.chr(' ').u32(cmd.a).chr(' ').u32(cmd.b);
      break;
    case CommandType::kEnterFrames:
      settings_.enter_frames = static_cast<uint8_t>(cmd.a);
      applyDetectorSettings();
      ok.chr(' ').u32(cmd.a);
      break;
    case CommandType::kClearFrames:
      settings_.clear_frames = static_cast<uint8_t>(cmd.a);
      applyDetectorSettings();
      ok.chr(' ').u32(cmd.a);
      break;
    case CommandType::kHold:
      settings_.hold_ms = static_cast<uint16_t>(cmd.a);
      applyDetectorSettings();
      ok.chr(' ').u32(cmd.a);
      break;
    case CommandType::kPulse:
      settings_.pulse_ms = static_cast<uint16_t>(cmd.a);
      ok.chr(' ').u32(cmd.a);
      break;
    case CommandType::kMode:
      settings_.mode = cmd.mode;
      pending_ = false;
      covered_ = false;
      ok.chr(' ').chr(cmd.mode);
      break;
    case CommandType::kLag:
      settings_.lag_ms = static_cast<uint16_t>(cmd.a);
      if (seed_) {  // the next seeded shot moves with the lag
        const uint32_t lag_us = static_cast<uint32_t>(settings_.lag_ms) * 1000UL;
        uint32_t next = seedCentreAtOrAfter(now_us + lag_us);
        if (seed_fired_ && next == seed_fired_us_) next += seed_period_us_;
        seed_next_us_ = next;
      }
      ok.chr(' ').u32(cmd.a);
      break;
    case CommandType::kSeed:
      if (!applySeed(cmd, now_us)) return;
      break;
    case CommandType::kStatus:
      sendStatus();
      break;
    case CommandType::kPing: {
      char pong[24];
      TextBuilder t(pong, sizeof(pong));
      t.str("PONG ").u32(now_us);
      out_.pushLine(t.c_str(), config::kEventReserveBytes);
      break;
    }
    case CommandType::kStrength:
      settings_.strength_min = static_cast<uint16_t>(cmd.a);
      applyDetectorSettings();
      ok.chr(' ').u32(cmd.a);
      break;
  }
  out_.pushLine(ok.c_str(), config::kEventReserveBytes);
}

void Controller::applyDetectorSettings() {
  detector_.configure(detectorConfig(settings_));
  pending_ = false;
  covered_ = false;
}

void Controller::sendStatus() {
  char buf[224];
  TextBuilder t(buf, sizeof(buf));
  t.str("STATUS armed=").u32(settings_.armed ? 1 : 0);
  t.str(" win_cm=").u32(settings_.min_cm).chr('-').u32(settings_.max_cm);
  t.str(" n=").u32(settings_.enter_frames).str(" m=").u32(settings_.clear_frames);
  t.str(" hold_ms=").u32(settings_.hold_ms).str(" pulse_ms=").u32(settings_.pulse_ms);
  t.str(" mode=").chr(settings_.mode).str(" lag_ms=").u32(settings_.lag_ms);
  t.str(" period_us=").u32(period_.periodUs()).str(" shots=").u32(seq_);
  t.str(" frames=").u32(parser_.goodFrames()).str(" bad=").u32(parser_.badFrames());
  // Extensions (after the contract's fields, see firmware/README.md).
  t.str(" str_min=").u32(settings_.strength_min).str(" dropped=").u32(out_.dropped());
  t.str(" seed=").u32(seed_ ? 1 : 0);
  out_.pushLine(t.c_str(), config::kEventReserveBytes);
}

void Controller::sendError(const char* reason) {
  char buf[48];
  TextBuilder t(buf, sizeof(buf));
  t.str("ERR ").str(reason);
  out_.pushLine(t.c_str(), config::kEventReserveBytes);
}

}  // namespace trigger
