// make_rangefinder_stream: the Benewake byte stream (and its truth CSV) of the gimbal range
// finder hovering in front of the turning rotor (docs/CONTRACTS.md section 5). A thin CLI over
// turbine_sim::simulateRangefinder.
//
//   rosrun turbine_sim make_rangefinder_stream [--scenario S] --distance-m D --radial-m R
//       --rpm RPM --duration-s T --rate-hz 250 --out FILE.bin [--csv FILE.csv] [--seed N]
//       [--aim-angle-deg A] [--corrupt-prob P]
#include <ros/package.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "param_loader/strict_cli.h"
#include "turbine_sim/flight.h"
#include "turbine_sim/rangefinder.h"
#include "turbine_sim/scenario.h"
#include "turbine_sim/world.h"

namespace {
void usage() {
  std::fprintf(stderr,
               "usage: make_rangefinder_stream [--scenario S] --distance-m D --radial-m R "
               "--rpm RPM --duration-s T [--rate-hz HZ] --out FILE.bin [--csv FILE.csv] "
               "[--seed N] [--aim-angle-deg A] [--corrupt-prob P]\n"
               "  D: m in front of the disc; R: m from the hub; A: clock angle of the aim point "
               "(0 up, 90 = 3 o'clock seen from the front, default 90);\n"
               "  P: probability that a frame's checksum byte is corrupted (default 0)\n");
}

std::string scenarioDir() {
  const std::string pkg = ros::package::getPath("turbine_sim");
  return pkg.empty() ? std::string(TURBINE_SIM_SOURCE_DIR "/scenarios") : pkg + "/scenarios";
}

struct Options {
  std::string scenario = "paper_os1_64", out, csv;
  turbine_sim::RangefinderSetup setup;
  double rpm = std::nan(""), rate_hz = std::nan(""), corrupt_prob = 0;  ///< NaN: the scenario's
  long long seed = -1;                                                  ///< -1: the scenario's
  bool help = false;
};

/// Strict: every value whole, finite and in range; the outputs writable. Throws UsageError.
Options parseArgs(int argc, char** argv) {
  namespace cli = param_loader::cli;
  using param_loader::Range;
  Options o;
  bool have_d = false, have_r = false, have_t = false;
  cli::Args args(argc, argv);
  while (args.next()) {
    if (args.is("-h") || args.is("--help")) {
      o.help = true;
      return o;
    } else if (args.is("--scenario")) {
      o.scenario = args.text();
    } else if (args.is("--distance-m")) {
      o.setup.distance_m = args.number(Range::above(0.0));
      have_d = true;
    } else if (args.is("--radial-m")) {
      o.setup.radial_m = args.number(Range::atLeast(0.0));
      have_r = true;
    } else if (args.is("--rpm")) {
      o.rpm = args.number(Range::atLeast(0.0));
    } else if (args.is("--duration-s")) {
      o.setup.duration_s = args.number(Range::above(0.0));
      have_t = true;
    } else if (args.is("--rate-hz")) {
      o.rate_hz = args.number(Range::above(0.0));
    } else if (args.is("--aim-angle-deg")) {
      o.setup.aim_angle_deg = args.number();
    } else if (args.is("--corrupt-prob")) {
      o.corrupt_prob = args.number(Range::halfOpen(0.0, 1.0));
    } else if (args.is("--seed")) {
      o.seed = args.integer(0, std::numeric_limits<int64_t>::max());
    } else if (args.is("--out")) {
      o.out = args.output();
    } else if (args.is("--csv")) {
      o.csv = args.output();
    } else {
      args.unknown();
    }
  }
  if (o.out.empty() || !have_d || !have_r || !have_t)
    throw cli::UsageError("--distance-m, --radial-m, --duration-s and --out are required");
  return o;
}

/// The scenario with the command line's overrides, validated with the set-up. Throws.
turbine_sim::Scenario loadScenario(const Options& o) {
  turbine_sim::Scenario sc = turbine_sim::loadScenario(o.scenario, scenarioDir());
  if (o.seed >= 0) sc.seed = static_cast<uint64_t>(o.seed);
  if (!std::isnan(o.rpm)) sc.turbine.rpm = o.rpm;
  if (!std::isnan(o.rate_hz)) sc.rangefinder.rate_hz = o.rate_hz;
  turbine_sim::validateScenario(sc);
  turbine_sim::validateRangefinderSetup(sc.turbine, o.setup);
  return sc;
}

/// Frames (with the requested checksum corruption) into the .bin, the truth into the CSV; the
/// report line on stdout. 2 when an output cannot be written, else 0.
int writeStream(const Options& o, const turbine_sim::Scenario& sc,
                const std::vector<turbine_sim::RangeSample>& samples) {
  std::ofstream bin(o.out, std::ios::binary);
  std::ofstream table;
  if (!o.csv.empty()) {
    table.open(o.csv);
    table << "t_s,distance_m,strength,blade_present\n";
  }
  if (!bin || (!o.csv.empty() && !table)) {
    std::fprintf(stderr, "make_rangefinder_stream: cannot write '%s' / '%s'\n", o.out.c_str(),
                 o.csv.c_str());
    return 2;
  }
  std::mt19937_64 rng(turbine_sim::mixSeed(sc.seed, 0xBAD));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  size_t blade_frames = 0, corrupted = 0;
  char line[96];
  for (const turbine_sim::RangeSample& s : samples) {
    std::array<uint8_t, 9> f =
        turbine_sim::encodeBenewakeFrame(s.distance_cm, s.strength, sc.rangefinder.temperature_c);
    if (o.corrupt_prob > 0 && uni(rng) < o.corrupt_prob) {
      f[8] = static_cast<uint8_t>(f[8] ^ 0x5A);
      ++corrupted;
    }
    bin.write(reinterpret_cast<const char*>(f.data()), 9);
    if (table.is_open()) {
      std::snprintf(line, sizeof(line), "%.6f,%.2f,%u,%d\n", s.t_s, s.distance_cm / 100.0,
                    static_cast<unsigned>(s.strength), s.blade_present ? 1 : 0);
      table << line;
    }
    blade_frames += s.blade_present ? 1 : 0;
  }
  std::printf(
      "make_rangefinder_stream: %s: %zu frames at %.1f Hz, %zu with a blade in the beam, "
      "%zu corrupted (rpm %.2f, D %.2f m, R %.2f m)\n",
      o.out.c_str(), samples.size(), sc.rangefinder.rate_hz, blade_frames, corrupted,
      sc.turbine.rpm, o.setup.distance_m, o.setup.radial_m);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  namespace cli = param_loader::cli;
  Options opt;
  try {
    opt = parseArgs(argc, argv);
  } catch (const cli::UsageError& e) {
    const int status = cli::usageError("make_rangefinder_stream", e);
    usage();
    return status;
  }
  if (opt.help) {
    usage();
    return 0;
  }
  turbine_sim::Scenario sc;
  try {
    sc = loadScenario(opt);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "make_rangefinder_stream: %s\n", e.what());
    return 1;
  }
  const turbine_sim::World world(sc);
  const std::vector<turbine_sim::RangeSample> samples =
      turbine_sim::simulateRangefinder(world, sc.rangefinder, sc.flight, opt.setup, sc.seed);
  return writeStream(opt, sc, samples);
}
