#include "camera_trigger/clock_mapping.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace camera_trigger {

std::string validate(const ClockMappingConfig& c) {
  if (!(c.window_s > 0.0)) return "clock.window_s must be > 0";
  if (c.segments < 1) return "clock.segments must be >= 1";
  if (!(c.min_drift_span_s > 0.0)) return "clock.min_drift_span_s must be > 0";
  if (!(c.max_drift_ppm >= 0.0) || !(c.max_drift_ppm < 1e6)) {
    return "clock.max_drift_ppm must be in [0, 1e6)";
  }
  if (!(c.max_residual_s > 0.0)) return "clock.max_residual_s must be > 0";
  if (c.reset_after_outliers < 1) return "clock.reset_after_outliers must be >= 1";
  if (!(c.max_round_trip_s > 0.0)) return "clock.max_round_trip_s must be > 0";
  return "";
}

int64_t MicrosUnwrapper::unwrap(uint32_t raw_us) {
  if (!have_) {
    have_ = true;
    last_raw_ = raw_us;
    last_ext_ = raw_us;
    return last_ext_;
  }
  // Signed difference modulo 2^32: correct across the wrap in both directions.
  const int32_t delta = static_cast<int32_t>(raw_us - last_raw_);
  const int64_t ext = last_ext_ + delta;
  if (delta > 0) {  // only move the reference forward
    last_raw_ = raw_us;
    last_ext_ = ext;
  }
  return ext;
}

ClockMapping::ClockMapping(const ClockMappingConfig& config) : config_(config) {}

void ClockMapping::reset() {
  unwrapper_.reset();
  samples_.clear();
  valid_ = false;
  offset_s_ = 0.0;
  drift_ = 0.0;
  uncertainty_s_ = 0.0;
  consecutive_outliers_ = 0;
  ++resets_;
}

double ClockMapping::predict(int64_t board_us) const {
  const double board_s = static_cast<double>(board_us - board_ref_us_) * 1e-6;
  return host_ref_s_ + offset_s_ + (1.0 + drift_) * board_s;
}

bool ClockMapping::addSample(double host_send_s, double host_recv_s, uint32_t board_us,
                             double asymmetry_s) {
  if (!std::isfinite(host_send_s) || !std::isfinite(host_recv_s) || !std::isfinite(asymmetry_s)) {
    return false;
  }
  const double rtt = host_recv_s - host_send_s;
  if (rtt < 0.0 || rtt > config_.max_round_trip_s) return false;
  Sample s;
  s.round_trip_s = rtt;
  s.host_mid_s = 0.5 * (host_send_s + host_recv_s) - 0.5 * asymmetry_s;
  s.board_us = unwrapper_.unwrap(board_us);

  if (valid_) {
    // A sample whose round-trip interval cannot contain the predicted time is an outlier; several
    // in a row mean the board clock restarted (reset without a HELLO seen) or jumped.
    const double residual = std::fabs(predict(s.board_us) - s.host_mid_s) - 0.5 * rtt;
    if (residual > config_.max_residual_s) {
      if (++consecutive_outliers_ >= config_.reset_after_outliers) {
        reset();
        s.board_us = unwrapper_.unwrap(board_us);
        samples_.push_back(s);
        refit();
      }
      return false;
    }
  }
  consecutive_outliers_ = 0;
  samples_.push_back(s);
  while (!samples_.empty() &&
         samples_.back().host_mid_s - samples_.front().host_mid_s > config_.window_s) {
    samples_.pop_front();
  }
  refit();
  return true;
}

void ClockMapping::refit() {
  if (samples_.empty()) {
    valid_ = false;
    return;
  }
  const int64_t b0 = samples_.front().board_us;
  const int64_t b1 = samples_.back().board_us;
  const double span_s = static_cast<double>(b1 - b0) * 1e-6;
  const std::size_t nseg = std::max<std::size_t>(1, config_.segments);

  // Minimum round trip per segment of board time.
  std::vector<const Sample*> best(nseg, nullptr);
  for (const Sample& s : samples_) {
    std::size_t k = 0;
    if (span_s > 0.0) {
      k = static_cast<std::size_t>(static_cast<double>(s.board_us - b0) * 1e-6 / span_s * nseg);
      k = std::min(k, nseg - 1);
    }
    if (!best[k] || s.round_trip_s < best[k]->round_trip_s) best[k] = &s;
  }
  std::vector<const Sample*> pts;
  for (const Sample* p : best) {
    if (p) pts.push_back(p);
  }
  host_ref_s_ = pts.front()->host_mid_s;
  board_ref_us_ = pts.front()->board_us;
  double min_rtt = std::numeric_limits<double>::infinity();
  for (const Sample* p : pts) min_rtt = std::min(min_rtt, p->round_trip_s);
  uncertainty_s_ = 0.5 * min_rtt;

  double drift = 0.0;
  if (pts.size() >= 2 && span_s >= config_.min_drift_span_s) {
    // Least squares of (host - host_ref) = offset + (1 + drift) * (board - board_ref).
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(pts.size());
    for (const Sample* p : pts) {
      const double x = static_cast<double>(p->board_us - board_ref_us_) * 1e-6;
      const double y = (p->host_mid_s - host_ref_s_) - x;  // residual after the nominal rate
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
    }
    const double den = n * sxx - sx * sx;
    if (den > 0.0) drift = (n * sxy - sx * sy) / den;
    const double lim = config_.max_drift_ppm * 1e-6;
    drift = std::clamp(drift, -lim, lim);
  }
  // Offset: mean residual of the picked samples given the drift.
  double off = 0.0;
  for (const Sample* p : pts) {
    const double x = static_cast<double>(p->board_us - board_ref_us_) * 1e-6;
    off += (p->host_mid_s - host_ref_s_) - (1.0 + drift) * x;
  }
  offset_s_ = off / static_cast<double>(pts.size());
  drift_ = drift;
  valid_ = true;
}

bool ClockMapping::toHost(uint32_t board_us, double* host_s) const {
  if (!valid_) return false;
  *host_s = predict(unwrapper_.unwrap(board_us));
  return true;
}

bool ClockMapping::toBoard(double host_s, uint32_t* board_us) const {
  if (!valid_ || !std::isfinite(host_s)) return false;
  // host = host_ref + offset + (1 + drift) * (board - board_ref) solved for board.
  const double board_s = (host_s - host_ref_s_ - offset_s_) / (1.0 + drift_);
  const int64_t ext = board_ref_us_ + static_cast<int64_t>(std::llround(board_s * 1e6));
  *board_us = static_cast<uint32_t>(static_cast<uint64_t>(ext));  // mod 2^32 (micros() wraps)
  return true;
}

}  // namespace camera_trigger
