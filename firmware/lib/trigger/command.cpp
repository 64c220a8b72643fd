#include "command.h"

#include "config.h"

namespace trigger {
namespace {

struct Token {
  const char* p = nullptr;
  uint8_t len = 0;
};

struct Spec {
  const char* name;
  CommandType type;
  uint8_t args;
  uint32_t lo;
  uint32_t hi;
};

constexpr Spec kSpecs[] = {
    {"ARM", CommandType::kArm, 0, 0, 0},
    {"DISARM", CommandType::kDisarm, 0, 0, 0},
    {"WIN", CommandType::kWin, 2, config::kWinMinLimitCm, config::kWinMaxLimitCm},
    {"N", CommandType::kEnterFrames, 1, config::kEnterFramesMin, config::kEnterFramesMax},
    {"M", CommandType::kClearFrames, 1, config::kClearFramesMin, config::kClearFramesMax},
    {"HOLD", CommandType::kHold, 1, 0, config::kHoldoffMaxMs},
    {"PULSE", CommandType::kPulse, 1, config::kPulseMinMs, config::kPulseMaxMs},
    {"MODE", CommandType::kMode, 1, 0, 0},
    {"LAG", CommandType::kLag, 1, 0, config::kLagMaxMs},
    {"STATUS", CommandType::kStatus, 0, 0, 0},
    {"PING", CommandType::kPing, 0, 0, 0},
    {"STRENGTH", CommandType::kStrength, 1, 0, config::kStrengthMaxLimit},
    // SEED <t_us> <period_us> (the range is the period's; SEED OFF is handled apart)
    {"SEED", CommandType::kSeed, 2, config::kPeriodMinUs, config::kPeriodMaxUs},
};

char upper(char c) {
  return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c;
}

bool equalsKeyword(const Token& t, const char* name) {
  uint8_t i = 0;
  for (; i < t.len; ++i) {
    if (name[i] == '\0' || upper(t.p[i]) != name[i]) return false;
  }
  return name[i] == '\0';
}

// Decimal digits only, at most 10 of them, no sign; false above 4294967295 (no overflow).
bool parseU32(const Token& t, uint32_t* v) {
  if (t.len == 0 || t.len > 10) return false;
  uint32_t x = 0;
  for (uint8_t i = 0; i < t.len; ++i) {
    if (t.p[i] < '0' || t.p[i] > '9') return false;
    const uint32_t d = static_cast<uint32_t>(t.p[i] - '0');
    if (x > 429496729UL || (x == 429496729UL && d > 5)) return false;
    x = x * 10 + d;
  }
  *v = x;
  return true;
}

}  // namespace

const char* commandName(CommandType type) {
  for (const Spec& s : kSpecs) {
    if (s.type == type) return s.name;
  }
  return "?";
}

const char* parseCommand(const char* line, Command* out) {
  constexpr uint8_t kMaxTokens = 4;
  Token tok[kMaxTokens];
  uint8_t n = 0;
  const char* p = line;
  while (*p != '\0') {
    while (*p == ' ' || *p == '\t') ++p;
    if (*p == '\0') break;
    if (n == kMaxTokens) return "too many arguments";
    tok[n].p = p;
    while (*p != '\0' && *p != ' ' && *p != '\t') ++p;
    const long len = p - tok[n].p;
    tok[n].len = static_cast<uint8_t>(len > 255 ? 255 : len);
    ++n;
  }
  if (n == 0) return "empty command";
  const Spec* spec = nullptr;
  for (const Spec& s : kSpecs) {
    if (equalsKeyword(tok[0], s.name)) {
      spec = &s;
      break;
    }
  }
  if (spec == nullptr) return "unknown command";
  Command cmd;
  cmd.type = spec->type;
  if (spec->type == CommandType::kSeed && n == 2 && equalsKeyword(tok[1], "OFF")) {
    cmd.off = true;
    *out = cmd;
    return nullptr;
  }
  if (n - 1 != spec->args) return "wrong number of arguments";
  if (spec->type == CommandType::kSeed) {
    // t_us: any board time (wraps); period_us: a blade-pass period the estimator would accept.
    if (!parseU32(tok[1], &cmd.a) || !parseU32(tok[2], &cmd.b)) return "bad number";
    if (cmd.b < spec->lo || cmd.b > spec->hi) return "out of range";
  } else if (spec->type == CommandType::kMode) {
    if (tok[1].len != 1 || (upper(tok[1].p[0]) != 'R' && upper(tok[1].p[0]) != 'P')) {
      return "mode must be R or P";
    }
    cmd.mode = upper(tok[1].p[0]);
  } else if (spec->args >= 1) {
    if (!parseU32(tok[1], &cmd.a)) return "bad number";
    if (cmd.a < spec->lo || cmd.a > spec->hi) return "out of range";
    if (spec->args == 2) {
      if (!parseU32(tok[2], &cmd.b)) return "bad number";
      if (cmd.b < spec->lo || cmd.b > spec->hi) return "out of range";
      if (cmd.a >= cmd.b) return "min must be below max";
    }
  }
  *out = cmd;
  return nullptr;
}

}  // namespace trigger
