// fw_host: the trigger firmware's portable library (firmware/lib/trigger, the code the AVR ELF
// runs) compiled for the host, driven on a simulated clock with the same file interface as
// firmware/sim/fw_sim (minus --elf). The mission's fallback when simavr or the ELF is missing.
//
//   fw_host --uart1-in FILE.bin [--uart1-rate-hz 250] [--uart1-chunk 9] [--uart1-start-s 0.5]
//           [--uart0-in CMDS.txt] [--uart0-out OUT.txt] [--pin8-csv PIN8.csv] [--duration-s 10]
//
// UART1 chunk k starts at start + k / rate; its bytes follow each other at the UART byte time
// (10 bits at 115200 baud). Host commands `<t_s> <command>` are sent byte-paced at t_s. The
// loop runs every 10 us of simulated time; the board's micros() is the simulated time (no
// instruction timing: the AVR's loop latency is not modelled). Output lines `<t_us> <line>`,
// pin edges `t_us,level`. Exit 0, 1 for an unreadable input, 2 for a usage error or an unwritable
// output (checked before the run). Numbers are parsed whole and must be finite.
#include <config.h>
#include <controller.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "param_loader/strict_cli.h"

namespace {

constexpr double kByteUs = 10.0 * 1e6 / 115200.0;
constexpr uint32_t kTickUs = 10;

struct Probe {
  FILE* csv = nullptr;
  uint32_t now_us = 0;
  int level = -1;
};

uint32_t writePin(bool active, uint32_t now_us, void* ctx) {
  auto* p = static_cast<Probe*>(ctx);
  const int level = (active == trigger::config::kShutterActiveHigh) ? 1 : 0;
  if (level != p->level && p->csv != nullptr) {
    std::fprintf(p->csv, "%u,%d\n", now_us, level);
  }
  p->level = level;
  return now_us;
}

int usage(const char* msg) {
  std::cerr << "fw_host: " << msg
            << "\nusage: fw_host --uart1-in FILE [--uart1-rate-hz HZ] [--uart1-chunk K] "
               "[--uart1-start-s S] [--uart0-in FILE] [--uart0-out FILE] [--pin8-csv FILE] "
               "[--duration-s S]\n";
  return 2;
}

/// Strict: the whole text, a finite number ("5x", "nan", "inf" are refused).
bool parseDouble(const char* s, double* out) {
  return param_loader::cli::parseDouble(s, out);
}

struct Options {
  std::string uart1_in, uart0_in, uart0_out, pin8_csv;
  double rate_hz = 250.0, start_s = 0.5, duration_s = 10.0;
  size_t chunk = 9;
};

/// The command line into `o`; -1 to go on, else the exit code (0 after --help, 2 on a usage error
/// or an unwritable output, said on stderr).
int parseArgs(int argc, char** argv, Options* o) {
  double chunk_d = 9.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage("help");
      return 0;
    }
    if (i + 1 >= argc) return usage(("missing value for " + a).c_str());
    const char* v = argv[++i];
    bool ok = true;
    if (a == "--uart1-in") {
      o->uart1_in = v;
    } else if (a == "--uart0-in") {
      o->uart0_in = v;
    } else if (a == "--uart0-out") {
      o->uart0_out = v;
    } else if (a == "--pin8-csv") {
      o->pin8_csv = v;
    } else if (a == "--uart1-rate-hz") {
      ok = parseDouble(v, &o->rate_hz) && o->rate_hz >= 0;
    } else if (a == "--uart1-start-s") {
      ok = parseDouble(v, &o->start_s) && o->start_s >= 0;
    } else if (a == "--duration-s") {
      ok = parseDouble(v, &o->duration_s) && o->duration_s > 0 && o->duration_s < 4000;
    } else if (a == "--uart1-chunk") {
      long long chunk_i = 0;
      ok = param_loader::cli::parseInt(v, &chunk_i) && chunk_i >= 1 && chunk_i <= 1000000;
      chunk_d = static_cast<double>(chunk_i);
    } else {
      return usage(("unknown option " + a).c_str());
    }
    if (!ok) return usage(("bad value for " + a).c_str());
  }
  if (o->uart1_in.empty()) return usage("--uart1-in is required");
  for (const std::string* path : {&o->uart0_out, &o->pin8_csv}) {
    const std::string why = path->empty() ? "" : param_loader::cli::cannotWrite(*path);
    if (!why.empty()) {
      std::cerr << "fw_host: cannot write '" << *path << "': " << why << "\n";
      return 2;
    }
  }
  o->chunk = static_cast<size_t>(chunk_d);
  return -1;
}

/// (time us, byte) of every byte, in order: when it is complete (its stop bit) in the board.
using ByteSchedule = std::vector<std::pair<uint32_t, uint8_t>>;

/// The range finder stream: chunk k starts at start + k / rate, its bytes back to back at the UART
/// byte time. False (said on stderr) when the file cannot be read.
bool uart1Schedule(const Options& o, ByteSchedule* rx1) {
  std::ifstream f1(o.uart1_in, std::ios::binary);
  if (!f1) {
    std::cerr << "fw_host: cannot read " << o.uart1_in << "\n";
    return false;
  }
  const std::vector<uint8_t> data((std::istreambuf_iterator<char>(f1)),
                                  std::istreambuf_iterator<char>());
  rx1->reserve(data.size());
  double t_prev_end = 0.0;
  for (size_t k = 0; k < data.size(); ++k) {
    const size_t c = k / o.chunk;
    double t = (o.rate_hz > 0) ? o.start_s * 1e6 + c * 1e6 / o.rate_hz : o.start_s * 1e6;
    t = std::max(t, t_prev_end);
    t_prev_end = t + kByteUs;
    rx1->emplace_back(static_cast<uint32_t>(t_prev_end), data[k]);  // complete at its stop bit
  }
  return true;
}

/// Host commands `<t_s> <command>` (lines starting with # skipped), byte-paced from t_s on.
/// False (said on stderr) when the file cannot be read.
bool uart0Schedule(const std::string& path, ByteSchedule* rx0) {
  std::ifstream f0(path);
  if (!f0) {
    std::cerr << "fw_host: cannot read " << path << "\n";
    return false;
  }
  std::string line;
  double t_end = 0.0;
  while (std::getline(f0, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    double t_s = 0;
    if (!(ss >> t_s)) continue;
    std::string cmd;
    std::getline(ss, cmd);
    const size_t b = cmd.find_first_not_of(" \t");
    cmd = (b == std::string::npos) ? "" : cmd.substr(b);
    cmd += '\n';
    double t = std::max(t_s * 1e6, t_end);
    for (char ch : cmd) {
      t += kByteUs;
      rx0->emplace_back(static_cast<uint32_t>(t), static_cast<uint8_t>(ch));
    }
    t_end = t;
  }
  return true;
}

/// The controller every kTickUs up to end_us: range finder bytes, poll, host bytes, then its
/// output lines into out0 (`<t_us> <line>`) and the pin edges into probe's CSV.
void run(const ByteSchedule& rx1, const ByteSchedule& rx0, uint32_t end_us, FILE* out0,
         Probe* probe) {
  trigger::Controller ctl(&writePin, probe);
  writePin(false, 0, probe);
  ctl.begin(0);
  std::string line;
  size_t i1 = 0, i0 = 0;
  for (uint32_t t = 0; t <= end_us; t += kTickUs) {
    while (i1 < rx1.size() && rx1[i1].first <= t) ctl.onRangeByte(rx1[i1++].second, t);
    ctl.poll(t);
    while (i0 < rx0.size() && rx0[i0].first <= t) ctl.onHostByte(rx0[i0++].second, t);
    uint8_t b = 0;
    while (ctl.out().pop(&b)) {
      if (b == '\n') {
        if (out0 != nullptr) std::fprintf(out0, "%u %s\n", t, line.c_str());
        line.clear();
      } else {
        line.push_back(static_cast<char>(b));
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  const int rc = parseArgs(argc, argv, &opt);
  if (rc >= 0) return rc;
  ByteSchedule rx1, rx0;
  if (!uart1Schedule(opt, &rx1)) return 1;
  if (!opt.uart0_in.empty() && !uart0Schedule(opt.uart0_in, &rx0)) return 1;
  FILE* out0 = opt.uart0_out.empty() ? nullptr : std::fopen(opt.uart0_out.c_str(), "w");
  Probe probe;
  probe.csv = opt.pin8_csv.empty() ? nullptr : std::fopen(opt.pin8_csv.c_str(), "w");
  if ((!opt.uart0_out.empty() && out0 == nullptr) ||
      (!opt.pin8_csv.empty() && probe.csv == nullptr)) {
    std::cerr << "fw_host: cannot write the output files\n";
    return 2;
  }
  if (probe.csv != nullptr) std::fprintf(probe.csv, "t_us,level\n");
  run(rx1, rx0, static_cast<uint32_t>(opt.duration_s * 1e6), out0, &probe);
  if (out0 != nullptr) std::fclose(out0);
  if (probe.csv != nullptr) std::fclose(probe.csv);
  return 0;
}
