#include "line_io.h"

namespace trigger {

LineAssembler::Result LineAssembler::feed(uint8_t byte) {
  if (byte == '\n') {
    Result r = overflow_ ? Result::kTooLong : (bad_char_ ? Result::kBadChar : Result::kLine);
    buf_[len_] = '\0';
    len_ = 0;
    overflow_ = false;
    bad_char_ = false;
    return r;
  }
  if (byte == '\r') return Result::kNone;
  if (overflow_) return Result::kNone;
  if (len_ >= config::kMaxLineChars) {
    overflow_ = true;
    return Result::kNone;
  }
  if (byte < 0x20 || byte > 0x7E) {
    if (byte != '\t') bad_char_ = true;
    byte = ' ';
  }
  buf_[len_++] = static_cast<char>(byte);
  return Result::kNone;
}

bool OutQueue::pushLine(const char* text, uint16_t reserve) {
  size_t n = 0;
  while (text[n] != '\0') ++n;
  if (n + 1 + reserve > static_cast<size_t>(config::kOutQueueBytes - size())) {
    ++dropped_;
    return false;
  }
  for (size_t i = 0; i < n; ++i) buf_[head_++ & kMask] = static_cast<uint8_t>(text[i]);
  buf_[head_++ & kMask] = '\n';
  return true;
}

bool OutQueue::pop(uint8_t* byte) {
  if (head_ == tail_) return false;
  *byte = buf_[tail_++ & kMask];
  return true;
}

TextBuilder& TextBuilder::chr(char c) {
  if (len_ + 1 < cap_) {
    buf_[len_++] = c;
    buf_[len_] = '\0';
  }
  return *this;
}

TextBuilder& TextBuilder::str(const char* s) {
  while (*s != '\0') chr(*s++);
  return *this;
}

TextBuilder& TextBuilder::u32(uint32_t v) {
  char digits[10];
  uint8_t n = 0;
  do {
    digits[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0);
  while (n > 0) chr(digits[--n]);
  return *this;
}

}  // namespace trigger

namespace trigger {

TextBuilder& TextBuilder::i32(int32_t v) {
  if (v >= 0) return u32(static_cast<uint32_t>(v));
  chr('-');
  // -(INT32_MIN) does not fit an int32: negate in unsigned arithmetic.
  return u32(0u - static_cast<uint32_t>(v));
}

}  // namespace trigger
