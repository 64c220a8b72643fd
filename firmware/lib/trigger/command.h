// Host command parser (docs/CONTRACTS.md section 6): ARM, DISARM, WIN <min_cm> <max_cm>,
// N <frames>, M <frames>, HOLD <ms>, PULSE <ms>, MODE R|P, LAG <ms>, STATUS, PING,
// SEED <t_us> <period_us> | SEED OFF, and the extension STRENGTH <min>. Keywords are
// case-insensitive; arguments are decimal integers.
#pragma once

#include <stdint.h>

namespace trigger {

enum class CommandType : uint8_t {
  kArm,
  kDisarm,
  kWin,
  kEnterFrames,
  kClearFrames,
  kHold,
  kPulse,
  kMode,
  kLag,
  kStatus,
  kPing,
  kStrength,
  kSeed,
};

struct Command {
  CommandType type = CommandType::kStatus;
  uint32_t a = 0;  // first argument (WIN: min_cm)
  uint32_t b = 0;  // second argument (WIN: max_cm; SEED: period_us)
  char mode = 'R';
  bool off = false;  // SEED OFF
};

// Parses one line (no '\n'). Returns nullptr and fills *out on success, otherwise a short reason
// for the "ERR <reason>" line. Values are range-checked against config.h (SEED's t_us is any
// uint32; whether it lies near the board's now is checked by the controller).
const char* parseCommand(const char* line, Command* out);

// The canonical text of a command, as echoed in "OK <command>".
const char* commandName(CommandType type);

}  // namespace trigger
