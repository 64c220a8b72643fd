#include "camera_trigger/line_protocol.h"

#include <cerrno>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace camera_trigger {
namespace {

std::vector<std::string> splitSpaces(const std::string& s) {
  std::vector<std::string> tokens;
  std::string cur;
  for (char c : s) {
    if (c == ' ' || c == '\t') {
      if (!cur.empty()) tokens.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) tokens.push_back(cur);
  return tokens;
}

// Strict unsigned decimal: digits only (no sign, no spaces), at most 2^32-1.
bool parseU32(const std::string& s, uint32_t* value) {
  if (s.empty() || s.size() > 10) return false;
  uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<uint64_t>(c - '0');
  }
  if (v > std::numeric_limits<uint32_t>::max()) return false;
  *value = static_cast<uint32_t>(v);
  return true;
}

bool parseMode(const std::string& s, char* mode) {
  if (s != "R" && s != "P") return false;
  *mode = s[0];
  return true;
}

bool fail(std::string* error, const std::string& msg) {
  if (error) *error = msg;
  return false;
}

bool parseStatus(const std::vector<std::string>& tok, StatusLine* st, std::string* error) {
  bool have_armed = false;
  bool have_win = false;
  for (std::size_t i = 1; i < tok.size(); ++i) {
    const auto eq = tok[i].find('=');
    if (eq == std::string::npos || eq == 0)
      return fail(error, "STATUS field without '=': " + tok[i]);
    const std::string key = tok[i].substr(0, eq);
    const std::string val = tok[i].substr(eq + 1);
    uint32_t* target = nullptr;
    if (key == "armed") {
      if (val != "0" && val != "1") return fail(error, "STATUS armed must be 0 or 1");
      st->armed = val == "1";
      have_armed = true;
      continue;
    } else if (key == "win_cm") {
      const auto dash = val.find('-');
      if (dash == std::string::npos || !parseU32(val.substr(0, dash), &st->win_min_cm) ||
          !parseU32(val.substr(dash + 1), &st->win_max_cm)) {
        return fail(error, "STATUS win_cm must be <min>-<max>: " + val);
      }
      have_win = true;
      continue;
    } else if (key == "mode") {
      if (!parseMode(val, &st->mode)) return fail(error, "STATUS mode must be R or P");
      continue;
    } else if (key == "n") {
      target = &st->n;
    } else if (key == "m") {
      target = &st->m;
    } else if (key == "hold_ms") {
      target = &st->hold_ms;
    } else if (key == "pulse_ms") {
      target = &st->pulse_ms;
    } else if (key == "lag_ms") {
      target = &st->lag_ms;
    } else if (key == "period_us") {
      target = &st->period_us;
    } else if (key == "shots") {
      target = &st->shots;
    } else if (key == "frames") {
      target = &st->frames;
    } else if (key == "bad") {
      target = &st->bad;
    } else if (key == "seed") {
      if (val != "0" && val != "1") return fail(error, "STATUS seed must be 0 or 1");
      st->seed = val == "1";
      continue;
    } else {
      continue;  // unknown key: newer firmware, ignore
    }
    if (!parseU32(val, target)) return fail(error, "STATUS " + key + " is not a number: " + val);
  }
  if (!have_armed || !have_win) return fail(error, "STATUS without armed= or win_cm=");
  return true;
}

}  // namespace

bool parseBoardLine(const std::string& raw, BoardLine* out, std::string* error) {
  // A reset in the middle of a line glues the rest of the old line to the new HELLO
  // ("EVT 3 12HELLO camera_trigger 1.0.0"): the HELLO must not be lost, it tells of the reset.
  const auto hello = raw.find("HELLO camera_trigger");
  if (hello != std::string::npos && hello > 0) return parseBoardLine(raw.substr(hello), out, error);
  std::string line = raw;
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
  for (char c : line) {
    if (static_cast<unsigned char>(c) < 0x20 && c != '\t') return fail(error, "control character");
    if (static_cast<unsigned char>(c) > 0x7e) return fail(error, "non-ASCII byte");
  }
  const std::vector<std::string> tok = splitSpaces(line);
  if (tok.empty()) return fail(error, "empty line");
  BoardLine result;
  const std::string& kw = tok[0];
  if (kw == "EVT") {
    if (tok.size() != 5) return fail(error, "EVT needs 4 fields");
    result.type = LineType::kEvent;
    if (!parseU32(tok[1], &result.event.seq) || !parseU32(tok[2], &result.event.t_us) ||
        !parseU32(tok[3], &result.event.dist_cm) || !parseMode(tok[4], &result.event.mode)) {
      return fail(error, "EVT field malformed");
    }
  } else if (kw == "PONG") {
    if (tok.size() != 2 || !parseU32(tok[1], &result.pong_t_us))
      return fail(error, "PONG malformed");
    result.type = LineType::kPong;
  } else if (kw == "HELLO") {
    if (tok.size() < 2 || tok[1] != "camera_trigger")
      return fail(error, "HELLO from unknown board");
    result.type = LineType::kHello;
    result.text = tok.size() > 2 ? tok[2] : "";
  } else if (kw == "OK" || kw == "ERR") {
    result.type = kw == "OK" ? LineType::kOk : LineType::kErr;
    const auto pos = line.find(kw) + kw.size();
    result.text = line.substr(pos);
    const auto first = result.text.find_first_not_of(" \t");
    result.text = first == std::string::npos ? "" : result.text.substr(first);
  } else if (kw == "SEED") {
    // `SEED dropped <offset_us>`, offset signed.
    if (tok.size() != 3 || tok[1] != "dropped") return fail(error, "SEED line malformed");
    const std::string& v = tok[2];
    const bool neg = !v.empty() && v[0] == '-';
    uint32_t mag = 0;
    if (!parseU32(neg ? v.substr(1) : v, &mag) || mag > 2147483647u) {
      return fail(error, "SEED dropped offset malformed");
    }
    result.type = LineType::kSeedDropped;
    result.seed_offset_us = neg ? -static_cast<int32_t>(mag) : static_cast<int32_t>(mag);
  } else if (kw == "STATUS") {
    result.type = LineType::kStatus;
    if (!parseStatus(tok, &result.status, error)) return false;
  } else {
    return fail(error, "unknown line type: " + kw.substr(0, 16));
  }
  *out = result;
  return true;
}

std::string formatArm() {
  return "ARM\n";
}
std::string formatDisarm() {
  return "DISARM\n";
}
std::string formatPing() {
  return "PING\n";
}
std::string formatStatusRequest() {
  return "STATUS\n";
}

std::string formatWindow(uint32_t min_cm, uint32_t max_cm) {
  return "WIN " + std::to_string(min_cm) + " " + std::to_string(max_cm) + "\n";
}

std::string formatValue(const std::string& keyword, uint32_t value) {
  return keyword + " " + std::to_string(value) + "\n";
}

std::string formatMode(char mode) {
  if (mode != 'R' && mode != 'P') return "";
  return std::string("MODE ") + mode + "\n";
}

std::string formatSeed(uint32_t t_us, uint32_t period_us) {
  return "SEED " + std::to_string(t_us) + " " + std::to_string(period_us) + "\n";
}

std::string formatSeedOff() {
  return "SEED OFF\n";
}

void LineAssembler::feed(const char* data, std::size_t size, std::vector<std::string>* lines) {
  for (std::size_t i = 0; i < size; ++i) {
    const char c = data[i];
    if (c == '\n') {
      if (!discarding_) {
        if (!partial_.empty() && partial_.back() == '\r') partial_.pop_back();
        lines->push_back(partial_);
      }
      partial_.clear();
      discarding_ = false;
      continue;
    }
    if (discarding_) continue;
    partial_ += c;
    if (partial_.size() > max_len_) {
      partial_.clear();
      discarding_ = true;
      ++overlong_;
    }
  }
}

void LineAssembler::reset() {
  partial_.clear();
  discarding_ = false;
}

}  // namespace camera_trigger
