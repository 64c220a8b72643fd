// Board clock (32-bit micros(), wraps every 4294.97 s) -> host (ROS) time. ROS-free.
//
// Model: host_s = host_ref + offset_s + (1 + drift) * (board_s - board_ref), fitted to PING/PONG
// round trips. A round trip bounds where the board read its clock: between the host's send time and
// its receive time. Queueing on the USB/serial link only ever adds delay, so the samples with the
// smallest round trip carry the truth: the window of samples is cut into segments along the board
// time, the minimum-round-trip sample of each segment is kept, and a line is fitted through those
// (the idea of NTP's minimum-delay filter; see Paxson, "On calibrating measurements of packet
// transit times", SIGMETRICS 1998). A board reset (HELLO, or samples that stop fitting) restarts
// the fit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

namespace camera_trigger {

struct ClockMappingConfig {
  double window_s = 300.0;         ///< host seconds of samples kept for the fit
  std::size_t segments = 8;        ///< minimum-delay samples picked per window (one per segment)
  double min_drift_span_s = 20.0;  ///< below this board-time span only the offset is estimated
  double max_drift_ppm = 5000.0;   ///< |drift| is clamped to this, ppm; < 1e6 (a loaded simulator
                                   ///< runs slower than real time)
  double max_residual_s = 0.05;    ///< a sample further than this from the fit is an outlier, s
  std::size_t reset_after_outliers = 3;  ///< consecutive outliers that mean the board clock jumped
  double max_round_trip_s = 0.5;         ///< longer round trips are not used at all, s
};

/// Returns "" when the config is usable, otherwise the reason.
std::string validate(const ClockMappingConfig& c);

/// Extends a wrapping 32-bit microsecond counter to 64 bits, relative to the last value seen.
/// Values within +-2^31 us (35.8 min) of the last one are placed correctly, older or newer.
class MicrosUnwrapper {
 public:
  int64_t unwrap(uint32_t raw_us);
  void reset() { have_ = false; }

 private:
  bool have_ = false;
  uint32_t last_raw_ = 0;
  int64_t last_ext_ = 0;
};

class ClockMapping {
 public:
  explicit ClockMapping(const ClockMappingConfig& config = ClockMappingConfig());

  /// A PING sent at host time `host_send_s` answered with `PONG board_us` received at
  /// `host_recv_s`. `asymmetry_s`: known part of (return path delay - outgoing path delay), e.g.
  /// the longer PONG line at the baud rate; the board read its clock at mid-round-trip minus
  /// asymmetry/2. Returns false if the sample was not used (too long, non-causal) or caused a
  /// reset.
  bool addSample(double host_send_s, double host_recv_s, uint32_t board_us,
                 double asymmetry_s = 0.0);

  /// Maps a board time to host time. False until at least one sample has been accepted.
  bool toHost(uint32_t board_us, double* host_s) const;

  /// The inverse: the board's micros() (mod 2^32) at host time host_s. False until valid.
  bool toBoard(double host_s, uint32_t* board_us) const;

  /// Forget everything (board reset seen as HELLO).
  void reset();

  bool valid() const { return valid_; }
  double driftPpm() const { return drift_ * 1e6; }
  /// Half of the best round trip in the fit: a bound on the mapping's error at the fit's samples,
  /// s.
  double uncertaintyS() const { return uncertainty_s_; }
  std::size_t samples() const { return samples_.size(); }
  std::size_t resets() const { return resets_; }

 private:
  struct Sample {
    double host_mid_s;  // host time at which the board most likely read its clock
    double round_trip_s;
    int64_t board_us;  // unwrapped
  };
  void refit();
  double predict(int64_t board_us) const;

  ClockMappingConfig config_;
  mutable MicrosUnwrapper unwrapper_;
  std::deque<Sample> samples_;
  bool valid_ = false;
  double host_ref_s_ = 0.0;
  int64_t board_ref_us_ = 0;
  double offset_s_ = 0.0;
  double drift_ = 0.0;
  double uncertainty_s_ = 0.0;
  std::size_t consecutive_outliers_ = 0;
  std::size_t resets_ = 0;
};

}  // namespace camera_trigger
