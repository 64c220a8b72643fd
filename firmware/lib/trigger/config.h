// All pins, rates and defaults of the camera trigger in one place (the board's contract; see
// firmware/README.md). Portable: no Arduino include, used by the sketch and the host tests.
#pragma once

#include <stdint.h>

namespace trigger {
namespace config {

constexpr const char* kVersion = "1.0.0";

// --- wiring and links ---
constexpr uint8_t kShutterPin = 8;  // Mega 2560 digital pin 8 = PH5, drives the optocoupler
constexpr bool kShutterActiveHigh = true;
constexpr uint32_t kHostBaud = 115200;         // Serial (USB), line protocol, 8N1
constexpr uint32_t kRangefinderBaud = 115200;  // Serial1 (RX1 = pin 19), Benewake 9-byte frames

// --- detector defaults ---
constexpr uint16_t kWindowMinCm = 300;   // 3.0 m
constexpr uint16_t kWindowMaxCm = 2500;  // 25.0 m
constexpr uint8_t kEnterFrames = 2;      // N: consecutive in-window frames that confirm a blade
constexpr uint8_t kClearFrames = 3;      // M: consecutive clear frames before re-arming
constexpr uint16_t kHoldoffMs = 150;     // minimum time from a confirmation to the re-arm
constexpr uint16_t kStrengthMin = 100;   // Benewake: strength < 100 is unreliable -> no return

// --- shutter ---
constexpr uint16_t kPulseMs = 30;  // pulse width
constexpr bool kArmedAtBoot = true;
// Host-silence watchdog: once a host has sent a valid command since boot, an armed board that
// receives no valid host line for this long disarms itself and says "ERR host silent, disarmed"
// (a crashed or killed bridge: nobody would stamp or tag the shots). The bridge PINGs every
// ping_period_s (1 s, camera_trigger/config/trigger_bridge.yaml, at most 1.5 s): 3x margin.
// Before the first valid host line (a board used without a host) the board stays as it booted.
constexpr uint32_t kHostTimeoutMs = 3000;

// --- predictive mode ---
constexpr char kModeAtBoot = 'R';            // 'R' reactive, 'P' predictive
constexpr uint16_t kLagMs = 50;              // camera shutter lag subtracted from the prediction
constexpr uint8_t kPeriodHistory = 4;        // K: periods that must agree before predicting
constexpr uint8_t kPeriodTolPct = 10;        // X: stable if (max - min) <= X % of the mean of the K
constexpr uint32_t kPeriodMinUs = 200000UL;  // blade-pass periods outside [min, max] reset the
constexpr uint32_t kPeriodMaxUs = 10000000UL;  // history (a missed or spurious pass)

// --- seeded prediction (SEED <t_us> <period_us>, docs/CONTRACTS.md section 6) ---
// A seed lives this long after it arrived unless a new SEED replaces it. The host re-sends it at
// its rotor-state rate (>= 2 Hz, every <= 500 ms): 3x margin, and a host that stops trusting the
// estimate (or dies) leaves no stale seed firing for more than this.
constexpr uint32_t kSeedTtlMs = 1500;
// A confirmed passage whose centre ((entry + exit) / 2) lies more than this % of the period from
// the nearest seeded blade-centre crossing drops the seed ("SEED dropped <offset_us>"). 10 % of
// a blade-pass period is 12 deg of rotor azimuth (the rotor estimate promises <= 5 deg); the same
// window decides at a passage's entry whether the seeded shot stands for it (no reactive shot).
constexpr uint8_t kSeedTolerancePct = 10;
// SEED's t_us may lie up to one period in the past (transport latency) and up to this many
// periods ahead of the board's micros() (a host's clock mapping a little ahead of the board).
constexpr uint8_t kSeedMaxAheadPeriods = 2;

// --- accepted ranges of the host commands (inclusive) ---
constexpr uint16_t kWinMinLimitCm = 1;
constexpr uint16_t kWinMaxLimitCm = 65534;  // 0 and 0xFFFF mean "no return"
constexpr uint8_t kEnterFramesMin = 2;      // >= 2: a single-frame spike can never fire
constexpr uint8_t kEnterFramesMax = 16;
constexpr uint8_t kClearFramesMin = 1;
constexpr uint8_t kClearFramesMax = 64;
constexpr uint16_t kHoldoffMaxMs = 10000;
constexpr uint16_t kPulseMinMs = 1;
constexpr uint16_t kPulseMaxMs = 1000;
constexpr uint16_t kLagMaxMs = 2000;
constexpr uint16_t kStrengthMaxLimit = 65535;

// --- buffers ---
constexpr uint8_t kMaxLineChars = 63;     // longer host lines are discarded with "ERR too long"
constexpr uint16_t kOutQueueBytes = 256;  // board -> host bytes waiting for the UART (power of 2)
constexpr uint16_t kEventReserveBytes = 64;  // kept free for EVT lines: replies never take it

}  // namespace config
}  // namespace trigger
