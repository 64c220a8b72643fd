// fw_pty_host: the firmware's portable library (lib/trigger, the code of the ELF) on the host,
// in real time, with its host link on a pseudo-terminal: a board for the ROS bridge's tests that
// never falls behind wall-clock time (fw_sim, the ELF in simavr, does on a loaded machine).
// micros() is CLOCK_REALTIME in us mod 2^32, so board time equals ROS wall time mod 2^32: a test
// knows every blade's board time from the stream's start (written to --start-file).
//
//   fw_pty_host --pty LINK --uart1-in FRAMES.bin [--uart1-rate-hz 250] [--uart1-loop]
//               [--start-file FILE]
// Frames (9 bytes each, docs/CONTRACTS.md 5) are delivered at start + k / rate; the start is the
// first whole second of wall time at least 0.5 s after launch. SIGTERM / SIGINT end it (exit 0).
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "controller.h"

namespace {

volatile sig_atomic_t g_stop = 0;
void onSignal(int) {
  g_stop = 1;
}

int64_t realtimeUs() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

uint32_t pinWrite(bool /*active*/, uint32_t now_us, void* /*ctx*/) {
  return now_us;
}

[[noreturn]] void die(const std::string& msg) {
  std::fprintf(stderr, "fw_pty_host: %s\n", msg.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string link, in_path, start_file;
  double rate_hz = 250.0;
  bool loop = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) die("missing value for " + a);
      return argv[++i];
    };
    if (a == "--pty") {
      link = value();
    } else if (a == "--uart1-in") {
      in_path = value();
    } else if (a == "--uart1-rate-hz") {
      char* end = nullptr;
      const std::string v = value();
      rate_hz = std::strtod(v.c_str(), &end);
      if (end == v.c_str() || *end != '\0' || !(rate_hz > 0 && rate_hz <= 10000))
        die("bad value for --uart1-rate-hz: " + v);
    } else if (a == "--uart1-loop") {
      loop = true;
    } else if (a == "--start-file") {
      start_file = value();
    } else {
      die("unknown argument " + a);
    }
  }
  if (link.empty() || in_path.empty()) die("--pty and --uart1-in are required");
  std::ifstream in(in_path, std::ios::binary);
  if (!in) die("cannot open " + in_path);
  const std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (data.size() < 9 || data.size() % 9 != 0) die(in_path + ": not whole 9-byte frames");
  const size_t frames = data.size() / 9;

  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) die("no pseudo-terminal");
  termios t;
  tcgetattr(master, &t);
  cfmakeraw(&t);
  tcsetattr(master, TCSANOW, &t);
  fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
  unlink(link.c_str());
  if (symlink(ptsname(master), link.c_str()) != 0) die("cannot create the link " + link);
  // Keep the slave open ourselves: the master then never sees EOF/EIO between clients.
  const int keep = open(ptsname(master), O_RDWR | O_NOCTTY);
  signal(SIGTERM, onSignal);
  signal(SIGINT, onSignal);

  trigger::Controller ctl(&pinWrite, nullptr);
  auto now32 = []() { return static_cast<uint32_t>(static_cast<uint64_t>(realtimeUs())); };
  ctl.begin(now32());
  const int64_t start_us = (realtimeUs() + 500000 + 999999) / 1000000 * 1000000;
  if (!start_file.empty()) {
    FILE* f = std::fopen(start_file.c_str(), "w");
    if (!f) die("cannot write " + start_file);
    std::fprintf(f, "%lld\n", static_cast<long long>(start_us));
    std::fclose(f);
  }
  const double frame_us = 1e6 / rate_hz;
  uint64_t next = 0;  // frames delivered
  while (!g_stop) {
    const int64_t now = realtimeUs();
    while (now >= start_us && (loop || next < frames)) {
      const int64_t due = start_us + static_cast<int64_t>(std::llround(next * frame_us));
      if (due > now) break;
      const uint8_t* f = &data[9 * (next % frames)];
      for (int k = 0; k < 9; ++k) ctl.onRangeByte(f[k], now32());
      ++next;
    }
    uint8_t buf[64];
    const ssize_t n = read(master, buf, sizeof(buf));
    for (ssize_t k = 0; k < n; ++k) ctl.onHostByte(buf[k], now32());
    ctl.poll(now32());
    uint8_t out[256];
    size_t m = 0;
    while (m < sizeof(out) && ctl.out().pop(&out[m])) ++m;
    if (m > 0 && write(master, out, m) < 0 && errno != EAGAIN) break;
    usleep(100);
  }
  if (keep >= 0) close(keep);
  close(master);
  unlink(link.c_str());
  return 0;
}
