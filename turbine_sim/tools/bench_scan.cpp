// bench_scan: CPU time per scan of the simulator (per-column pose and blade time) against the
// naive baseline in the same run (one pose and one blade angle per scan), and how far the naive
// model would put the blade points. ROS-free; prints figures, never fails on them.
//
//   bench_scan [--scenario-dir DIR] [--scenario NAME] [--scans N]
#include <time.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "param_loader/strict_cli.h"
#include "turbine_sim/simulation.h"

namespace {
double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
}  // namespace

int main(int argc, char** argv) {
  std::string dir = TURBINE_SIM_SOURCE_DIR "/scenarios", name = "paper_os1_64";
  int scans = 40;
  const char* usage = "usage: bench_scan [--scenario-dir DIR] [--scenario NAME] [--scans N]\n";
  try {
    param_loader::cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("--scenario-dir")) {
        dir = args.text();
      } else if (args.is("--scenario")) {
        name = args.text();
      } else if (args.is("--scans")) {
        scans = static_cast<int>(args.integer(1, 1000000));
      } else {
        args.unknown();
      }
    }
  } catch (const param_loader::cli::UsageError& e) {
    return param_loader::cli::usageError("bench_scan", e, usage);
  }
  turbine_sim::Scenario sc;
  try {
    sc = turbine_sim::loadScenario(name, dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_scan: %s\n", e.what());
    return 1;
  }
  const turbine_sim::Simulation sim(sc);
  const Eigen::Isometry3d T_turbine_world = sim.T_world_turbine().inverse();
  const turbine_sim::SensorPoseFn pose = [&](double t) {
    return T_turbine_world * sim.T_world_base_true(t) * sim.T_base_sensor();
  };
  turbine_sim::ScanNoise noise;
  noise.range_noise_m = sc.lidar.range_noise_m;
  noise.dropout_prob = sc.lidar.dropout_prob;
  // Scans spread over the whole flight (low, climbing, hovering).
  const size_t n_total = sim.numScans();
  double cpu[2] = {0, 0};
  double naive_err_sum = 0, naive_err_max = 0;
  size_t blade_points = 0, points = 0;
  turbine_sim::Scan scan;
  for (int mode = 0; mode < 2; ++mode) {
    const auto timing =
        mode == 0 ? turbine_sim::ScanTiming::kPerColumn : turbine_sim::ScanTiming::kFrozen;
    for (int i = 0; i < scans; ++i) {
      const size_t k = (n_total - 1) * i / std::max(1, scans - 1);
      const double t0 = k * sim.lidar().scan_period_s;
      const double c0 = cpuNow();
      turbine_sim::generateScan(sim.world(), sim.lidar(), noise, pose, t0, k, &scan, timing);
      cpu[mode] += cpuNow() - c0;
      if (mode != 0) continue;
      points += scan.valid_count;
      for (const turbine_sim::ScanPoint& p : scan.points) {
        if (!p.valid || p.surface != turbine_sim::Surface::kBlade) continue;
        // The true blade point, seen by a consumer that assumes the scan happened at its stamp.
        const double t = t0 + p.t_ns * 1e-9;
        const Eigen::Vector3d q = pose(t) * Eigen::Vector3d(p.x, p.y, p.z);
        const double e = sim.world().distanceToBlades(q, t0);
        naive_err_sum += e;
        naive_err_max = std::max(naive_err_max, e);
        ++blade_points;
      }
    }
  }
  std::printf("bench_scan: %s (%s), %d scans spread over the %.1f s flight, %.0f points/scan\n",
              sc.name.c_str(), sim.lidar().name.c_str(), scans, sim.flight().duration(),
              static_cast<double>(points) / scans);
  std::printf("  per-column timing (simulator): %.2f ms CPU/scan\n", 1e3 * cpu[0] / scans);
  std::printf("  frozen timing (baseline):      %.2f ms CPU/scan\n", 1e3 * cpu[1] / scans);
  std::printf("  ratio per-column / frozen:     %.3f\n", cpu[0] / cpu[1]);
  if (blade_points > 0) {
    std::printf(
        "  blade points: %zu; distance to the blades at the scan stamp: mean %.2f m, "
        "max %.2f m (what ignoring the column times would cost)\n",
        blade_points, naive_err_sum / blade_points, naive_err_max);
  }
  return 0;
}
