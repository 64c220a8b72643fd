// Blade detector on the range-finder frames: N consecutive in-window frames confirm a blade (one
// shot per passage); re-arming needs M consecutive clear frames and the hold-off since the
// confirmation. A frame is "in window" when it is a valid return (strength >= strength_min,
// distance not 0 / 0xFFFF) with min_cm <= distance <= max_cm; everything else is "clear".
#pragma once

#include <stdint.h>

#include "frame_parser.h"

namespace trigger {

struct DetectorConfig {
  uint16_t min_cm;
  uint16_t max_cm;
  uint16_t strength_min;
  uint8_t enter_frames;  // N >= 1 (the command layer enforces N >= 2)
  uint8_t clear_frames;  // M >= 1
  uint32_t holdoff_us;
};

class Detector {
 public:
  explicit Detector(const DetectorConfig& cfg) { configure(cfg); }
  // Replaces the configuration and starts searching again (no blade assumed).
  void configure(const DetectorConfig& cfg);
  void reset();

  // Processes one frame received at t_us; returns true when it confirms a blade.
  bool update(const Frame& frame, uint32_t t_us);

  bool isHit(const Frame& frame) const;
  bool present() const { return state_ == State::kPresent; }
  uint32_t entryUs() const { return entry_us_; }  // first in-window frame of the last passage
  // The last in-window frame of the passage that has just ended: valid after an update() that
  // set passageEnded() (the passage ends when the detector re-arms, M clear frames after it, or
  // when a new passage starts).
  uint32_t exitUs() const { return exit_us_; }
  uint32_t endedEntryUs() const { return ended_entry_us_; }
  // True right after the update() that ended a confirmed passage (cleared by the next update()).
  bool passageEnded() const { return ended_; }
  uint16_t distCm() const { return dist_cm_; }  // distance of the confirming frame
  const DetectorConfig& config() const { return cfg_; }

 private:
  enum class State : uint8_t { kSearching, kPresent };
  void endPassage();

  DetectorConfig cfg_{};
  State state_ = State::kSearching;
  uint8_t hits_ = 0;
  uint8_t clears_ = 0;
  uint32_t entry_us_ = 0;
  uint32_t confirm_us_ = 0;
  uint32_t last_hit_us_ = 0;  // the last in-window frame while present
  uint32_t exit_us_ = 0;
  uint32_t ended_entry_us_ = 0;
  bool ended_ = false;
  uint16_t dist_cm_ = 0;
};

}  // namespace trigger
