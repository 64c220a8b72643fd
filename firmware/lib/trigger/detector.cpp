#include "detector.h"

namespace trigger {

void Detector::configure(const DetectorConfig& cfg) {
  cfg_ = cfg;
  reset();
}

void Detector::reset() {
  state_ = State::kSearching;
  hits_ = 0;
  clears_ = 0;
}

bool Detector::isHit(const Frame& f) const {
  if (f.dist_cm == 0 || f.dist_cm == 0xFFFF || f.strength < cfg_.strength_min) return false;
  return f.dist_cm >= cfg_.min_cm && f.dist_cm <= cfg_.max_cm;
}

void Detector::endPassage() {
  ended_ = true;
  exit_us_ = last_hit_us_;
  ended_entry_us_ = entry_us_;
  reset();
}

bool Detector::update(const Frame& frame, uint32_t t_us) {
  ended_ = false;
  const bool hit = isHit(frame);
  if (state_ == State::kPresent) {
    const bool held = static_cast<uint32_t>(t_us - confirm_us_) >= cfg_.holdoff_us;
    if (!hit) {
      if (clears_ < 0xFF) ++clears_;
      if (clears_ >= cfg_.clear_frames && held) endPassage();
      return false;
    }
    // A hit: the same blade still in the beam, unless the beam was already clear long enough and
    // only the hold-off kept us from re-arming; then this hit starts a new passage.
    if (!(clears_ >= cfg_.clear_frames && held)) {
      clears_ = 0;
      last_hit_us_ = t_us;
      return false;
    }
    endPassage();
  }
  if (!hit) {
    hits_ = 0;
    return false;
  }
  if (hits_ == 0) entry_us_ = t_us;
  if (hits_ < 0xFF) ++hits_;
  if (hits_ < cfg_.enter_frames) return false;
  state_ = State::kPresent;
  clears_ = 0;
  confirm_us_ = t_us;
  last_hit_us_ = t_us;
  dist_cm_ = frame.dist_cm;
  return true;
}

}  // namespace trigger
