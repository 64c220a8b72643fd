// Prints how well ClockMapping maps board micros() to host time on a simulated USB serial link,
// against a baseline in the same run: an ordinary least-squares line through all round-trip
// midpoints. Not a test (no pass/fail).
// Usage: clock_benchmark [runs] [up_jitter_mean_ms] [down_jitter_mean_ms]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "camera_trigger/clock_mapping.h"
#include "param_loader/strict_cli.h"

namespace {

struct Errors {
  double sum_sq = 0.0;
  double worst = 0.0;
  int n = 0;
  void add(double e) {
    sum_sq += e * e;
    worst = std::max(worst, std::fabs(e));
    ++n;
  }
  double rms() const { return n ? std::sqrt(sum_sq / n) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  namespace cli = param_loader::cli;
  int runs = 20;
  double up_ms = 4.0, down_ms = 4.0;
  try {
    if (argc > 4) throw cli::UsageError("too many arguments");
    if (argc > 1) runs = static_cast<int>(cli::toInteger("runs", argv[1], 1, 100000));
    if (argc > 2)
      up_ms = down_ms =
          cli::toNumber("up_jitter_mean_ms", argv[2], param_loader::Range::above(0.0));
    if (argc > 3)
      down_ms = cli::toNumber("down_jitter_mean_ms", argv[3], param_loader::Range::above(0.0));
  } catch (const cli::UsageError& e) {
    return cli::usageError("clock_benchmark", e,
                           "usage: clock_benchmark [runs] [up_jitter_mean_ms] "
                           "[down_jitter_mean_ms]\n");
  }
  const double drift = 150e-6;  // board crystal 150 ppm fast
  Errors ours, baseline;
  for (int run = 0; run < runs; ++run) {
    std::mt19937 rng(1000 + run);
    std::exponential_distribution<double> queue_up(1.0 / (up_ms * 1e-3));
    std::exponential_distribution<double> queue_down(1.0 / (down_ms * 1e-3));
    camera_trigger::ClockMapping mapping;
    std::vector<double> xs, ys;  // baseline samples: board s, host midpoint s
    const double boot = 1.7e9;
    const double start_us = 4294967296.0 - 100e6;  // the 32-bit wrap comes after 100 s
    auto micros = [&](double host) {
      return static_cast<uint32_t>(
          static_cast<uint64_t>(std::llround((host - boot) * (1 + drift) * 1e6 + start_us)) &
          0xffffffffull);
    };
    for (int i = 0; i < 300; ++i) {  // one PING per second for 5 min
      const double t = boot + 1.0 + i;
      const double up = 0.0008 + queue_up(rng), down = 0.0008 + queue_down(rng);
      mapping.addSample(t, t + up + down, micros(t + up));
      xs.push_back((t + up - boot) * (1 + drift));  // unwrapped board seconds
      ys.push_back(t + 0.5 * (up + down) - boot);
      if (i < 30) continue;
      // Baseline: least squares through every midpoint so far.
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      const double n = static_cast<double>(xs.size());
      for (std::size_t k = 0; k < xs.size(); ++k) {
        sx += xs[k];
        sy += ys[k];
        sxx += xs[k] * xs[k];
        sxy += xs[k] * ys[k];
      }
      const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
      const double a = (sy - b * sx) / n;
      const double t_evt = t + 0.3;
      double mapped = 0;
      mapping.toHost(micros(t_evt), &mapped);
      ours.add(mapped - t_evt);
      baseline.add(boot + a + b * (t_evt - boot) * (1 + drift) - t_evt);
    }
  }
  std::printf(
      "clock mapping, %d runs x 270 events, exponential queueing jitter mean %.1f ms up, "
      "%.1f ms down\n",
      runs, up_ms, down_ms);
  std::printf("  min-delay segments (ours): rms %.3f ms, worst %.3f ms\n", ours.rms() * 1e3,
              ours.worst * 1e3);
  std::printf("  OLS through all midpoints: rms %.3f ms, worst %.3f ms\n", baseline.rms() * 1e3,
              baseline.worst * 1e3);
  std::printf("  ratio baseline/ours: rms %.1fx, worst %.1fx\n", baseline.rms() / ours.rms(),
              baseline.worst / ours.worst);
  return 0;
}
