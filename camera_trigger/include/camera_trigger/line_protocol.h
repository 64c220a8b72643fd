// Host side of the trigger board's line protocol (docs/CONTRACTS.md section 6). ROS-free.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace camera_trigger {

enum class LineType { kHello, kEvent, kOk, kErr, kStatus, kPong, kSeedDropped };

/// The ERR reason of the firmware's host-silence watchdog (docs/CONTRACTS.md section 6): the board
/// was armed, heard no valid host line for its timeout and disarmed itself.
constexpr const char* kHostSilentError = "host silent, disarmed";

/// `EVT <seq> <t_us> <dist_cm> <mode>`.
struct EventLine {
  uint32_t seq = 0;
  uint32_t t_us = 0;     ///< board micros() at the shutter's rising edge (wraps)
  uint32_t dist_cm = 0;  ///< range-finder distance that confirmed the blade, cm
  char mode = 'R';       ///< 'R' reactive, 'P' predictive
};

/// `STATUS armed=.. win_cm=min-max n=.. m=.. hold_ms=.. pulse_ms=.. mode=.. lag_ms=.. period_us=..
/// shots=.. frames=.. bad=..`. `armed` and `win_cm` are required; other keys default to 0 / 'R'
/// when absent and unknown keys are ignored (forward compatible).
struct StatusLine {
  bool armed = false;
  uint32_t win_min_cm = 0;
  uint32_t win_max_cm = 0;
  uint32_t n = 0;
  uint32_t m = 0;
  uint32_t hold_ms = 0;
  uint32_t pulse_ms = 0;
  char mode = 'R';
  uint32_t lag_ms = 0;
  uint32_t period_us = 0;
  uint32_t shots = 0;
  uint32_t frames = 0;
  uint32_t bad = 0;
  bool seed = false;  ///< `seed=1`: the board holds a SEED (firmware with seeded prediction)
};

/// One parsed board -> host line. Only the member matching `type` is meaningful.
struct BoardLine {
  LineType type = LineType::kOk;
  std::string text;  ///< HELLO: firmware version; OK: the command echoed; ERR: the reason
  EventLine event;
  StatusLine status;
  uint32_t pong_t_us = 0;
  int32_t seed_offset_us = 0;  ///< `SEED dropped <offset_us>`: observed - predicted passage centre
};

/// Parses one line (without or with a trailing "\r"/"\n"). Returns false and sets `*error` for
/// anything that is not a well-formed board line: unknown keyword, missing or extra fields,
/// non-numeric or out-of-range (> 2^32-1) numbers, bad mode letters.
bool parseBoardLine(const std::string& line, BoardLine* out, std::string* error);

/// Host -> board command lines, each terminated by "\n".
std::string formatArm();
std::string formatDisarm();
std::string formatPing();
std::string formatStatusRequest();
std::string formatWindow(uint32_t min_cm, uint32_t max_cm);
/// Single-integer commands: `N`, `M`, `HOLD`, `PULSE`, `LAG`.
std::string formatValue(const std::string& keyword, uint32_t value);
/// `MODE R|P`; any other letter is rejected (returns an empty string).
std::string formatMode(char mode);
/// `SEED <t_us> <period_us>` (seeded prediction: a blade-centre crossing at board time t_us and
/// every period_us after it) and `SEED OFF`.
std::string formatSeed(uint32_t t_us, uint32_t period_us);
std::string formatSeedOff();

/// Splits a byte stream into lines. Bytes of an over-long line (> max_line_length) are dropped up
/// to the next newline and counted; "\r" is stripped; NUL bytes are treated as garbage of the line.
class LineAssembler {
 public:
  explicit LineAssembler(std::size_t max_line_length = 255) : max_len_(max_line_length) {}
  /// Appends bytes; complete lines are appended to `*lines`.
  void feed(const char* data, std::size_t size, std::vector<std::string>* lines);
  void reset();
  std::size_t overlongLines() const { return overlong_; }

 private:
  std::size_t max_len_;
  std::string partial_;
  bool discarding_ = false;
  std::size_t overlong_ = 0;
};

}  // namespace camera_trigger
