// Host link helpers: a line assembler for incoming bytes (bounded, never blocks), a byte queue
// for outgoing lines (dropped whole when full, so the trigger path never waits on the UART) and a
// small decimal formatter (no printf, no String, no heap).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "config.h"

namespace trigger {

class LineAssembler {
 public:
  enum class Result : uint8_t { kNone, kLine, kTooLong, kBadChar };
  // Feeds one byte. On '\n' returns kLine (line() holds it, NUL-terminated, '\r' removed),
  // kTooLong if it exceeded kMaxLineChars, or kBadChar if it held a non-printable byte.
  Result feed(uint8_t byte);
  const char* line() const { return buf_; }

 private:
  char buf_[config::kMaxLineChars + 1] = {};
  uint8_t len_ = 0;
  bool overflow_ = false;
  bool bad_char_ = false;
};

class OutQueue {
 public:
  // Queues a whole line plus '\n' if it fits with `reserve` bytes still free afterwards; else
  // queues nothing, counts a drop and returns false. Replies use a reserve so that a burst of
  // them can never crowd out an EVT line (pushed with reserve 0).
  bool pushLine(const char* text, uint16_t reserve = 0);
  bool pop(uint8_t* byte);
  uint16_t size() const { return static_cast<uint16_t>(head_ - tail_); }
  uint32_t dropped() const { return dropped_; }

 private:
  static constexpr uint16_t kMask = config::kOutQueueBytes - 1;
  static_assert((config::kOutQueueBytes & kMask) == 0, "kOutQueueBytes must be a power of two");
  uint8_t buf_[config::kOutQueueBytes] = {};
  uint16_t head_ = 0;  // free-running, index with & kMask
  uint16_t tail_ = 0;
  uint32_t dropped_ = 0;
};

// Appends to a fixed char buffer, always NUL-terminated, silently truncating.
class TextBuilder {
 public:
  TextBuilder(char* buf, size_t cap) : buf_(buf), cap_(cap) { buf_[0] = '\0'; }
  TextBuilder& str(const char* s);
  TextBuilder& chr(char c);
  TextBuilder& u32(uint32_t v);
  TextBuilder& i32(int32_t v);  // '-' and the magnitude when negative
  const char* c_str() const { return buf_; }
  size_t length() const { return len_; }

 private:
  char* buf_;
  size_t cap_;
  size_t len_ = 0;
};

}  // namespace trigger
