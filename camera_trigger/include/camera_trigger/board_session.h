// The host's side of one trigger board: what the board should hold, what it reported, the clock
// mapping, shot numbering. ROS-free and transport-free: the caller feeds received bytes with their
// host time, takes the commands to write, and reports connects and disconnects. Thread-safe (one
// mutex): an I/O thread and timer callbacks may call it concurrently.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "camera_trigger/clock_mapping.h"
#include "camera_trigger/line_protocol.h"

namespace camera_trigger {

/// Board settings sent after every connect and boot; negative (or an empty mode) keeps the
/// firmware's own default.
struct BoardSettings {
  int n_frames = -1;
  int m_frames = -1;
  int hold_ms = -1;
  int pulse_ms = -1;
  int lag_ms = -1;
  std::string mode;
};

std::string validate(const BoardSettings& b);

/// One shot, stamped in host time.
struct ShotRecord {
  uint32_t seq = 0;
  uint32_t board_time_us = 0;
  uint32_t boot_count = 0;  ///< session: +1 at the first shot after a connect/HELLO or a seq reset
  uint32_t dist_cm = 0;
  char mode = 'R';
  double stamp_s = 0.0;        ///< host time of the rising edge
  double uncertainty_s = 0.0;  ///< clock mapping bound, or kUnmappedUncertaintyS
  bool mapped = false;         ///< false: stamped at reception (no clock mapping yet)
  bool clamped = false;        ///< the mapping put it after its arrival: clamped to the arrival
};

struct SessionSnapshot {
  bool connected = false;
  unsigned connections = 0;
  unsigned hellos = 0;
  unsigned boot_count = 0;
  std::string firmware;
  bool desired_armed = false;
  std::optional<std::pair<uint32_t, uint32_t>> desired_window_cm;
  bool have_status = false;
  StatusLine status;
  uint64_t shots = 0;
  uint64_t shots_lost = 0;
  uint64_t stamps_clamped = 0;
  uint64_t parse_errors = 0;
  uint64_t board_errors = 0;
  std::string last_board_error;
  bool clock_valid = false;
  double clock_drift_ppm = 0.0;
  double clock_uncertainty_s = 0.0;
  std::size_t clock_resets = 0;
  uint64_t clock_rejected = 0;
  double last_round_trip_s = 0.0;
  uint64_t disarms_confirmed = 0;  ///< `OK DISARM` lines received (all sessions)
  uint64_t watchdog_disarms = 0;   ///< `ERR host silent, disarmed`: the board's watchdog fired
  bool seeding = false;            ///< the host seeds the board (mode P while it does)
  uint64_t seeds_sent = 0;         ///< SEED lines queued (all sessions)
  uint64_t seed_drops = 0;         ///< `SEED dropped` lines received (all sessions)
  int32_t last_seed_drop_offset_us = 0;
  char desired_mode = 0;  ///< the mode the host wants ('R', 'P'; 0: the firmware's default)
};

enum class LogLevel { kDebug, kInfo, kWarn };

class BoardSession {
 public:
  static constexpr double kUnmappedUncertaintyS = 0.05;
  /// key: a stable identifier of the message kind (for throttling), text: the message.
  using Logger = std::function<void(LogLevel, const std::string& key, const std::string& text)>;

  BoardSession(const ClockMappingConfig& clock, const BoardSettings& settings, int baud,
               Logger logger = nullptr);

  /// The port was opened: start over (a real Mega resets on open; a new process is a new board)
  /// and queue the whole configuration.
  void onConnected();
  /// The port is gone: drop queued commands.
  void onDisconnected();
  /// Bytes read at host time t_recv_s; decoded shots are appended to *shots.
  void onBytes(const char* data, std::size_t size, double t_recv_s, std::vector<ShotRecord>* shots);

  /// The commands to write now, in order. Call onSent() right after writing each.
  std::deque<std::string> takeOutbox();
  void onSent(const std::string& command, double t_send_s);

  /// What the policy wants; a change is queued at once (if connected) and enforced from STATUS.
  void setDesiredArmed(bool armed);
  void setDesiredWindow(uint32_t min_cm, uint32_t max_cm);
  /// Shutting down: queues DISARM whatever the policy wanted (the board may still be armed from
  /// before) and keeps it disarmed. Returns snapshot().disarms_confirmed before the DISARM: wait
  /// for it to grow. No-op (returns the count) when not connected.
  uint64_t disarmForShutdown();
  void requestPing();
  void requestStatus();
  /// Seeded prediction: maps crossing_host_s into board time (false, nothing sent, while the
  /// clock is not mapped), queues `SEED <t_us> <period_us>` and MODE P when it was not the mode.
  bool sendSeed(double crossing_host_s, double period_s);
  /// Queues `SEED OFF` and the configured mode again (board/mode, or R).
  void stopSeed();

  SessionSnapshot snapshot() const;

 private:
  void queueFullStateLocked();
  void handleLineLocked(const std::string& raw, double t_recv_s, std::vector<ShotRecord>* shots);
  // One per board line type (handleLineLocked dispatches); line_bytes = the line with its '\n'.
  void onHelloLocked(const BoardLine& line);
  void onPongLocked(const BoardLine& line, double t_recv_s, std::size_t line_bytes);
  ShotRecord onEventLocked(const EventLine& e, double t_recv_s, std::size_t line_bytes);
  /// The host stamp of a shot: the clock mapping, clamped to its line's transmission start.
  void stampShotLocked(const EventLine& e, double t_recv_s, std::size_t line_bytes, ShotRecord* r);
  /// (boot_count, seq): a new boot count after a connect / HELLO or when seq goes back.
  void countShotLocked(const EventLine& e);
  void onStatusLocked(const StatusLine& st);
  void onSeedDroppedLocked(const BoardLine& line);
  void onErrLocked(const BoardLine& line);
  void log(LogLevel level, const std::string& key, const std::string& text) const {
    if (logger_) logger_(level, key, text);
  }

  mutable std::mutex mutex_;
  BoardSettings settings_;
  double byte_time_s_;
  Logger logger_;
  LineAssembler assembler_;
  ClockMapping clock_;
  std::deque<std::string> outbox_;
  bool ping_outstanding_ = false;
  double ping_sent_s_ = 0.0;
  bool have_last_seq_ = false;
  uint32_t last_seq_ = 0;
  bool epoch_pending_ = true;
  char fallback_mode_ = 0;  // board/mode, or 0 (the firmware's default)
  SessionSnapshot s_;
};

}  // namespace camera_trigger
