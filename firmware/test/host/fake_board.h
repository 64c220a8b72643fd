// Test double of the sketch: feeds the controller frames at chosen times, records the pin edges
// and collects the output lines.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "controller.h"
#include "frame_parser.h"

namespace trigger_test {

inline std::vector<uint8_t> frameBytes(uint16_t dist_cm, uint16_t strength = 1000,
                                       uint16_t temp_raw = 2248) {
  std::vector<uint8_t> f = {0x59,
                            0x59,
                            static_cast<uint8_t>(dist_cm & 0xFF),
                            static_cast<uint8_t>(dist_cm >> 8),
                            static_cast<uint8_t>(strength & 0xFF),
                            static_cast<uint8_t>(strength >> 8),
                            static_cast<uint8_t>(temp_raw & 0xFF),
                            static_cast<uint8_t>(temp_raw >> 8),
                            0};
  uint8_t sum = 0;
  for (int i = 0; i < 8; ++i) sum = static_cast<uint8_t>(sum + f[i]);
  f[8] = sum;
  return f;
}

struct Edge {
  bool active;
  uint32_t t_us;
};

class FakeBoard {
 public:
  static constexpr uint32_t kFramePeriodUs = 4000;  // 250 Hz

  FakeBoard() : ctl(&FakeBoard::pinWrite, this) {
    ctl.begin(0);
    drain();
  }

  // One frame whose last byte arrives at now_us; polls the controller at that time.
  void frame(uint16_t dist_cm, uint16_t strength = 1000) {
    for (uint8_t b : frameBytes(dist_cm, strength)) ctl.onRangeByte(b, now_us);
    ctl.poll(now_us);
  }
  // Advances time in 100 us polling steps (the sketch polls far more often). With keepalive_us,
  // a host PINGs that often (as the bridge does), so the host-silence watchdog stays quiet, and
  // reads the output (into `lines`).
  void advance(uint32_t dt_us) {
    const uint32_t end = now_us + dt_us;
    while (static_cast<int32_t>(end - now_us) > 0) {
      const uint32_t step = (end - now_us) < 100 ? (end - now_us) : 100;
      now_us += step;
      if (keepalive_us != 0 && now_us - last_keepalive_us >= keepalive_us) {
        last_keepalive_us = now_us;
        for (char c : std::string("PING\n")) ctl.onHostByte(static_cast<uint8_t>(c), now_us);
        drain();  // the host reads the replies (the 256-byte queue would fill up)
      }
      ctl.poll(now_us);
    }
  }
  // n frames at 250 Hz: frame, then 4 ms.
  void frames(int n, uint16_t dist_cm, uint16_t strength = 1000) {
    for (int i = 0; i < n; ++i) {
      frame(dist_cm, strength);
      advance(kFramePeriodUs);
    }
  }
  void clear(int n) { frames(n, 0, 0); }
  std::string command(const std::string& line) {
    for (char c : line) ctl.onHostByte(static_cast<uint8_t>(c), now_us);
    ctl.onHostByte('\n', now_us);
    return drain();
  }
  // Returns all queued output, and appends each line to `lines`.
  std::string drain() {
    std::string all;
    uint8_t b;
    while (ctl.out().pop(&b)) {
      all.push_back(static_cast<char>(b));
      if (b == '\n') {
        lines.push_back(partial);
        partial.clear();
      } else {
        partial.push_back(static_cast<char>(b));
      }
    }
    return all;
  }
  // The EVT lines received so far (call drain() first).
  std::vector<std::string> events() const {
    std::vector<std::string> r;
    for (const std::string& l : lines)
      if (l.rfind("EVT ", 0) == 0) r.push_back(l);
    return r;
  }
  std::vector<Edge> rising() const {
    std::vector<Edge> r;
    for (const Edge& e : edges)
      if (e.active) r.push_back(e);
    return r;
  }

  trigger::Controller ctl;
  uint32_t now_us = 1000000;
  uint32_t keepalive_us = 0;  // 0: no keep-alive PINGs
  uint32_t last_keepalive_us = 0;
  std::vector<Edge> edges;
  std::vector<std::string> lines;
  std::string partial;

 private:
  static uint32_t pinWrite(bool active, uint32_t t_us, void* ctx) {
    static_cast<FakeBoard*>(ctx)->edges.push_back({active, t_us});
    return t_us;
  }
};

}  // namespace trigger_test
