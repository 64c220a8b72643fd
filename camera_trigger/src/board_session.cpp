#include "camera_trigger/board_session.h"

#include <cmath>
#include <cstdio>

namespace camera_trigger {

std::string validate(const BoardSettings& b) {
  for (int v : {b.n_frames, b.m_frames}) {
    if (v == 0 || v > 255) return "board/n_frames and board/m_frames must be -1 or in [1, 255]";
  }
  for (int v : {b.hold_ms, b.pulse_ms, b.lag_ms}) {
    if (v > 60000) return "board/hold_ms, pulse_ms, lag_ms must be -1 or in [0, 60000] ms";
  }
  if (b.pulse_ms == 0) return "board/pulse_ms must be > 0 (or -1)";
  if (!b.mode.empty() && b.mode != "R" && b.mode != "P") return "board/mode must be '', 'R' or 'P'";
  return "";
}

BoardSession::BoardSession(const ClockMappingConfig& clock, const BoardSettings& settings, int baud,
                           Logger logger)
    : settings_(settings),
      byte_time_s_(10.0 / (baud > 0 ? baud : 115200)),  // 8N1: 10 bits per byte
      logger_(std::move(logger)),
      clock_(clock) {
  fallback_mode_ = settings_.mode.empty() ? 0 : settings_.mode[0];
  s_.desired_mode = fallback_mode_;
}

void BoardSession::onConnected() {
  std::lock_guard<std::mutex> lock(mutex_);
  assembler_.reset();
  clock_.reset();
  ping_outstanding_ = false;
  have_last_seq_ = false;
  epoch_pending_ = true;  // the board may have restarted while we were away
  s_.connected = true;
  ++s_.connections;
  s_.have_status = false;
  s_.clock_valid = false;
  s_.seeding = false;  // a (re)opened board holds no seed; the next rotor state seeds again
  s_.desired_mode = fallback_mode_;
  outbox_.clear();
  queueFullStateLocked();
}

void BoardSession::onDisconnected() {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.connected = false;
  outbox_.clear();
  ping_outstanding_ = false;
}

// Everything the board should hold, in order: settings, window, arming, then a STATUS to verify.
void BoardSession::queueFullStateLocked() {
  const BoardSettings& b = settings_;
  if (b.n_frames > 0) outbox_.push_back(formatValue("N", b.n_frames));
  if (b.m_frames > 0) outbox_.push_back(formatValue("M", b.m_frames));
  if (b.hold_ms >= 0) outbox_.push_back(formatValue("HOLD", b.hold_ms));
  if (b.pulse_ms > 0) outbox_.push_back(formatValue("PULSE", b.pulse_ms));
  if (b.lag_ms >= 0) outbox_.push_back(formatValue("LAG", b.lag_ms));
  if (s_.desired_mode != 0) outbox_.push_back(formatMode(s_.desired_mode));
  if (s_.desired_window_cm) {
    outbox_.push_back(formatWindow(s_.desired_window_cm->first, s_.desired_window_cm->second));
  }
  outbox_.push_back(s_.desired_armed ? formatArm() : formatDisarm());
  outbox_.push_back(formatStatusRequest());
}

std::deque<std::string> BoardSession::takeOutbox() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<std::string> out;
  out.swap(outbox_);
  return out;
}

void BoardSession::onSent(const std::string& command, double t_send_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (command == formatPing()) {
    ping_outstanding_ = true;
    ping_sent_s_ = t_send_s;
  }
}

void BoardSession::setDesiredArmed(bool armed) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (armed == s_.desired_armed) return;
  s_.desired_armed = armed;
  if (s_.connected) outbox_.push_back(armed ? formatArm() : formatDisarm());
}

uint64_t BoardSession::disarmForShutdown() {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.desired_armed = false;
  if (s_.connected) outbox_.push_back(formatDisarm());
  return s_.disarms_confirmed;
}

void BoardSession::setDesiredWindow(uint32_t min_cm, uint32_t max_cm) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto w = std::make_pair(min_cm, max_cm);
  if (s_.desired_window_cm == w) return;
  s_.desired_window_cm = w;
  if (s_.connected) outbox_.push_back(formatWindow(min_cm, max_cm));
}

void BoardSession::requestPing() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (s_.connected) outbox_.push_back(formatPing());
}

void BoardSession::requestStatus() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (s_.connected) outbox_.push_back(formatStatusRequest());
}

bool BoardSession::sendSeed(double crossing_host_s, double period_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  uint32_t t_us = 0;
  if (!s_.connected || !clock_.toBoard(crossing_host_s, &t_us) || !(period_s > 0.0)) return false;
  // The board's rate differs from the host's by the fitted drift: the period in board us.
  const double period_us = period_s * 1e6 / (1.0 + clock_.driftPpm() * 1e-6);
  if (!(period_us >= 1.0 && period_us < 4.0e9)) return false;
  if (s_.desired_mode != 'P') {
    s_.desired_mode = 'P';
    outbox_.push_back(formatMode('P'));
  }
  outbox_.push_back(formatSeed(t_us, static_cast<uint32_t>(std::llround(period_us))));
  s_.seeding = true;
  ++s_.seeds_sent;
  return true;
}

void BoardSession::stopSeed() {
  std::lock_guard<std::mutex> lock(mutex_);
  s_.seeding = false;
  const char mode = fallback_mode_ != 0 ? fallback_mode_ : 'R';
  s_.desired_mode = mode;
  if (!s_.connected) return;
  outbox_.push_back(formatSeedOff());
  outbox_.push_back(formatMode(mode));
}

SessionSnapshot BoardSession::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return s_;
}

void BoardSession::onBytes(const char* data, std::size_t size, double t_recv_s,
                           std::vector<ShotRecord>* shots) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> lines;
  assembler_.feed(data, size, &lines);
  for (const std::string& l : lines) handleLineLocked(l, t_recv_s, shots);
}

void BoardSession::handleLineLocked(const std::string& raw, double t_recv_s,
                                    std::vector<ShotRecord>* shots) {
  BoardLine line;
  std::string err;
  if (!parseBoardLine(raw, &line, &err)) {
    ++s_.parse_errors;
    log(LogLevel::kWarn, "parse",
        "unparseable board line (" + err + "): '" + raw.substr(0, 40) + "'");
    return;
  }
  const std::size_t line_bytes = raw.size() + 1;
  switch (line.type) {
    case LineType::kHello:
      onHelloLocked(line);
      break;
    case LineType::kPong:
      onPongLocked(line, t_recv_s, line_bytes);
      break;
    case LineType::kEvent:
      shots->push_back(onEventLocked(line.event, t_recv_s, line_bytes));
      break;
    case LineType::kStatus:
      onStatusLocked(line.status);
      break;
    case LineType::kSeedDropped:
      onSeedDroppedLocked(line);
      break;
    case LineType::kOk:
      if (line.text == "DISARM") ++s_.disarms_confirmed;
      log(LogLevel::kDebug, "ok", "board: OK " + line.text);
      break;
    case LineType::kErr:
      onErrLocked(line);
      break;
  }
}

void BoardSession::onHelloLocked(const BoardLine& line) {
  clock_.reset();
  ping_outstanding_ = false;
  have_last_seq_ = false;
  epoch_pending_ = true;
  ++s_.hellos;
  s_.firmware = line.text;
  s_.have_status = false;
  s_.clock_valid = false;
  s_.seeding = false;  // the board lost its seed; seeding resumes with the next rotor state
  s_.desired_mode = fallback_mode_;
  log(LogLevel::kInfo, "hello",
      "trigger board booted (firmware " + line.text + "): sending its configuration");
  queueFullStateLocked();
}

void BoardSession::onPongLocked(const BoardLine& line, double t_recv_s, std::size_t line_bytes) {
  if (!ping_outstanding_) return;
  ping_outstanding_ = false;
  // The PONG line is longer than "PING\n": that part of the return delay is known.
  const double asymmetry_s =
      (static_cast<double>(line_bytes) - static_cast<double>(formatPing().size())) * byte_time_s_;
  if (!clock_.addSample(ping_sent_s_, t_recv_s, line.pong_t_us, asymmetry_s)) {
    ++s_.clock_rejected;
  }
  s_.clock_valid = clock_.valid();
  s_.clock_drift_ppm = clock_.driftPpm();
  s_.clock_uncertainty_s = clock_.uncertaintyS();
  s_.clock_resets = clock_.resets();
  s_.last_round_trip_s = t_recv_s - ping_sent_s_;
}

ShotRecord BoardSession::onEventLocked(const EventLine& e, double t_recv_s,
                                       std::size_t line_bytes) {
  ShotRecord r;
  r.seq = e.seq;
  r.board_time_us = e.t_us;
  r.dist_cm = e.dist_cm;
  r.mode = e.mode;
  stampShotLocked(e, t_recv_s, line_bytes, &r);
  countShotLocked(e);
  r.boot_count = s_.boot_count;
  ++s_.shots;
  return r;
}

void BoardSession::stampShotLocked(const EventLine& e, double t_recv_s, std::size_t line_bytes,
                                   ShotRecord* r) {
  // Causality: the shot happened before its line had been transmitted.
  const double latest = t_recv_s - static_cast<double>(line_bytes) * byte_time_s_;
  double host_s = 0.0;
  if (clock_.toHost(e.t_us, &host_s)) {
    r->mapped = true;
    r->uncertainty_s = clock_.uncertaintyS();
    r->stamp_s = host_s;
    if (host_s > latest) {
      // Only when the board clock's rate changes faster than the fit follows (a loaded
      // simulator).
      char b[96];
      std::snprintf(b, sizeof(b), "shot %u mapped %.1f ms after its arrival: clamped", e.seq,
                    (host_s - latest) * 1e3);
      log(LogLevel::kWarn, "clamp", b);
      r->stamp_s = latest;
      r->clamped = true;
      ++s_.stamps_clamped;
    }
  } else {
    // No clock mapping yet (right after boot): the line's transmission time is known, the
    // board's print latency is not.
    r->stamp_s = latest;
    r->uncertainty_s = kUnmappedUncertaintyS;
    log(LogLevel::kWarn, "unmapped",
        "shot " + std::to_string(e.seq) + " stamped at reception: board clock not mapped yet");
  }
}

void BoardSession::countShotLocked(const EventLine& e) {
  // (boot_count, seq) identifies a shot: a new count starts at the first shot after a
  // connect or a HELLO (the board's seq restarts at boot), or when seq goes back.
  if (epoch_pending_) {
    ++s_.boot_count;
    epoch_pending_ = false;
  } else if (have_last_seq_ && e.seq <= last_seq_) {
    ++s_.boot_count;
    log(LogLevel::kWarn, "seq_back",
        "shot seq went back (" + std::to_string(last_seq_) + " -> " + std::to_string(e.seq) +
            "): board reset without HELLO?");
  } else if (have_last_seq_ && e.seq != last_seq_ + 1) {
    s_.shots_lost += e.seq - last_seq_ - 1;
    log(LogLevel::kWarn, "lost",
        std::to_string(e.seq - last_seq_ - 1) + " shot event(s) lost on the link before seq " +
            std::to_string(e.seq));
  }
  have_last_seq_ = true;
  last_seq_ = e.seq;
}

void BoardSession::onStatusLocked(const StatusLine& st) {
  s_.status = st;
  s_.have_status = true;
  // Reconcile: whatever the board lost (reset, garbled line) is sent again.
  if (st.armed != s_.desired_armed) {
    log(LogLevel::kInfo, "resend_arm",
        std::string("board ") + (st.armed ? "armed" : "disarmed") + ", want " +
            (s_.desired_armed ? "armed" : "disarmed") + ": resending");
    outbox_.push_back(s_.desired_armed ? formatArm() : formatDisarm());
  }
  if (s_.desired_window_cm && (st.win_min_cm != s_.desired_window_cm->first ||
                               st.win_max_cm != s_.desired_window_cm->second)) {
    log(LogLevel::kInfo, "resend_win",
        "board window " + std::to_string(st.win_min_cm) + "-" + std::to_string(st.win_max_cm) +
            " cm differs from the wanted one: resending");
    outbox_.push_back(formatWindow(s_.desired_window_cm->first, s_.desired_window_cm->second));
  }
  if (s_.desired_mode != 0 && st.mode != s_.desired_mode) {
    log(LogLevel::kInfo, "resend_mode",
        std::string("board mode ") + st.mode + ", want " + s_.desired_mode + ": resending");
    outbox_.push_back(formatMode(s_.desired_mode));
  }
}

void BoardSession::onSeedDroppedLocked(const BoardLine& line) {
  ++s_.seed_drops;
  s_.last_seed_drop_offset_us = line.seed_offset_us;
  s_.seeding = false;
  char b[160];
  std::snprintf(b, sizeof(b),
                "board DROPPED the seed: a blade passage came %+.1f ms from the seeded "
                "crossing (the rotor state disagrees with the range finder)",
                line.seed_offset_us * 1e-3);
  log(LogLevel::kWarn, "seed_dropped", b);
}

void BoardSession::onErrLocked(const BoardLine& line) {
  ++s_.board_errors;
  s_.last_board_error = line.text;
  if (line.text.rfind(kHostSilentError, 0) == 0) {
    // The firmware's host-silence watchdog (firmware/lib/trigger/config.h kHostTimeoutMs):
    // our lines did not reach it for seconds. The STATUS reconciliation re-arms it.
    ++s_.watchdog_disarms;
    log(LogLevel::kWarn, "watchdog",
        "board disarmed itself: it heard no host line for its timeout (ERR " + line.text +
            "); re-arming from STATUS if the policy wants it");
  } else {
    log(LogLevel::kWarn, "err", "board rejected a command: ERR " + line.text);
  }
}

}  // namespace camera_trigger
