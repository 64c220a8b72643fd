// fw_sim: runs the real camera_trigger ELF in simavr's ATmega2560 at 16 MHz.
// Feeds UART1 (range finder) from a file at the UART byte timing, records pin 8 (PH5) edges and
// UART0 lines with the simulated time, sends host commands to UART0 from a file or bridges UART0 to
// a pseudo-terminal paced to wall-clock time. The CLI is documented in firmware/README.md.
#define _GNU_SOURCE
#include <avr_ioport.h>
#include <avr_uart.h>
#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <sim_avr.h>
#include <sim_elf.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#define MCU_NAME "atmega2560"
#define FREQ_HZ 16000000UL
#define UART_BAUD 115200UL
#define LINE_MAX_CHARS 1024

typedef struct {
  uint8_t* data;
  size_t len;
} blob_t;

// Bytes waiting to go into a UART, each not before a given cycle.
typedef struct {
  uint8_t* bytes;
  avr_cycle_count_t* not_before;
  size_t len, cap, head;
} byte_queue_t;

typedef struct {
  avr_t* avr;
  avr_irq_t* in_irq;
  avr_cycle_count_t byte_cycles;
  // UART1 file feeding
  blob_t data;
  size_t chunk;
  double rate_hz;
  avr_cycle_count_t start_cycle;
  int loop;
  size_t pos;          // next byte index in data
  uint64_t chunk_idx;  // chunks sent so far (counts loops too)
  FILE* log;
} uart1_feed_t;

typedef struct {
  avr_t* avr;
  avr_irq_t* in_irq;
  avr_cycle_count_t byte_cycles;
  byte_queue_t q;
} uart0_feed_t;

typedef struct {
  avr_t* avr;
  char line[LINE_MAX_CHARS];
  size_t len;
  FILE* out;
  int pty_master;
  uint64_t lines;
} uart0_sink_t;

typedef struct {
  avr_t* avr;
  FILE* csv;
  int level;
  uint64_t edges;
} pin_probe_t;

static volatile sig_atomic_t g_stop = 0;
static volatile sig_atomic_t g_reset = 0;
static void on_stop(int sig) {
  (void)sig;
  g_stop = 1;
}
static void on_reset(int sig) {
  (void)sig;
  g_reset = 1;
}

static int g_quiet = 0;
static void info(const char* fmt, ...) {
  if (g_quiet) return;
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "fw_sim: ");
  vfprintf(stderr, fmt, ap);
  fprintf(stderr, "\n");
  va_end(ap);
}
static void die(int code, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fprintf(stderr, "fw_sim: error: ");
  vfprintf(stderr, fmt, ap);
  fprintf(stderr, "\n");
  va_end(ap);
  exit(code);
}

static uint64_t cycles_to_us(avr_cycle_count_t c) {
  return (uint64_t)(c / (FREQ_HZ / 1000000UL));
}

static blob_t read_file(const char* path) {
  blob_t b = {NULL, 0};
  FILE* f = fopen(path, "rb");
  if (!f) die(1, "cannot open %s: %s", path, strerror(errno));
  size_t cap = 0;
  for (;;) {
    if (b.len == cap) {
      cap = cap ? cap * 2 : 65536;
      b.data = realloc(b.data, cap);
      if (!b.data) die(1, "out of memory reading %s", path);
    }
    size_t n = fread(b.data + b.len, 1, cap - b.len, f);
    if (n == 0) break;
    b.len += n;
  }
  if (ferror(f)) die(1, "cannot read %s", path);
  fclose(f);
  return b;
}

static FILE* open_out(const char* path) {
  FILE* f = fopen(path, "w");
  if (!f) die(2, "cannot write %s: %s", path, strerror(errno));
  return f;
}

static void queue_push(byte_queue_t* q, uint8_t b, avr_cycle_count_t not_before) {
  if (q->len == q->cap) {
    q->cap = q->cap ? q->cap * 2 : 4096;
    q->bytes = realloc(q->bytes, q->cap);
    q->not_before = realloc(q->not_before, q->cap * sizeof(*q->not_before));
    if (!q->bytes || !q->not_before) die(1, "out of memory");
  }
  q->bytes[q->len] = b;
  q->not_before[q->len] = not_before;
  q->len++;
}

// --- UART1: the range finder stream ---------------------------------------------------------
static avr_cycle_count_t chunk_start_cycle(const uart1_feed_t* f, uint64_t k) {
  return f->start_cycle + (avr_cycle_count_t)((double)k * (double)FREQ_HZ / f->rate_hz + 0.5);
}

static avr_cycle_count_t uart1_tick(avr_t* avr, avr_cycle_count_t when, void* param) {
  uart1_feed_t* f = (uart1_feed_t*)param;
  (void)when;
  if (f->pos >= f->data.len) {
    if (!f->loop || f->data.len == 0) return 0;
    f->pos = 0;
  }
  size_t in_chunk = f->pos % f->chunk;
  avr_raise_irq(f->in_irq, f->data.data[f->pos]);
  f->pos++;
  int last_of_chunk = (in_chunk + 1 == f->chunk) || f->pos >= f->data.len;
  if (last_of_chunk) {
    if (f->log) {
      fprintf(f->log, "%llu,%llu\n", (unsigned long long)f->chunk_idx,
              (unsigned long long)cycles_to_us(avr->cycle + f->byte_cycles));
    }
    f->chunk_idx++;
    if (f->rate_hz > 0) {
      avr_cycle_count_t next = chunk_start_cycle(f, f->chunk_idx);
      avr_cycle_count_t earliest = avr->cycle + f->byte_cycles;
      return next > earliest ? next : earliest;
    }
  }
  return avr->cycle + f->byte_cycles;
}

// --- UART0: host commands in, board lines out -----------------------------------------------
static avr_cycle_count_t uart0_tick(avr_t* avr, avr_cycle_count_t when, void* param) {
  uart0_feed_t* f = (uart0_feed_t*)param;
  (void)when;
  byte_queue_t* q = &f->q;
  if (q->head < q->len && q->not_before[q->head] <= avr->cycle) {
    avr_raise_irq(f->in_irq, q->bytes[q->head]);
    q->head++;
    if (q->head == q->len) q->head = q->len = 0;
  }
  return avr->cycle + f->byte_cycles;
}

// avr_reset() drops every cycle timer, ours included: schedule the feeds again where they were.
static void rearm_feeds(avr_t* avr, uart1_feed_t* u1, uart0_feed_t* u0) {
  avr_cycle_timer_cancel(avr, uart0_tick, u0);
  avr_cycle_timer_register(avr, u0->byte_cycles, uart0_tick, u0);
  if (u1->data.len == 0) return;
  avr_cycle_timer_cancel(avr, uart1_tick, u1);
  avr_cycle_count_t next = avr->cycle + u1->byte_cycles;
  if (u1->rate_hz > 0 && u1->pos % u1->chunk == 0) {
    const avr_cycle_count_t slot = chunk_start_cycle(u1, u1->chunk_idx);
    if (slot > next) next = slot;
  }
  avr_cycle_timer_register(avr, next - avr->cycle, uart1_tick, u1);
}

static void on_uart0_byte(struct avr_irq_t* irq, uint32_t value, void* param) {
  uart0_sink_t* s = (uart0_sink_t*)param;
  (void)irq;
  uint8_t c = (uint8_t)value;
  if (s->pty_master >= 0) {
    ssize_t n = write(s->pty_master, &c, 1);  // non-blocking: dropped if nobody reads
    (void)n;
  }
  if (c == '\n') {
    s->line[s->len] = '\0';
    if (s->out) {
      fprintf(s->out, "%llu %s\n", (unsigned long long)cycles_to_us(s->avr->cycle), s->line);
      fflush(s->out);
    }
    s->lines++;
    s->len = 0;
  } else if (c != '\r' && s->len + 1 < sizeof(s->line)) {
    s->line[s->len++] = (char)c;
  }
}

static void pin_changed(struct avr_irq_t* irq, uint32_t value, void* param) {
  pin_probe_t* p = (pin_probe_t*)param;
  (void)irq;
  int level = value ? 1 : 0;
  if (level == p->level) return;
  p->level = level;
  p->edges++;
  if (p->csv) {
    fprintf(p->csv, "%llu,%d\n", (unsigned long long)cycles_to_us(p->avr->cycle), level);
    fflush(p->csv);
  }
}

static void load_commands(const char* path, byte_queue_t* q) {
  FILE* f = fopen(path, "r");
  if (!f) die(1, "cannot open %s: %s", path, strerror(errno));
  char buf[4096];
  int lineno = 0;
  double last_t = -1.0;
  while (fgets(buf, sizeof(buf), f)) {
    lineno++;
    char* p = buf;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0' || *p == '\n' || *p == '#') continue;
    char* end = NULL;
    double t = strtod(p, &end);
    if (end == p || t < 0 || (*end != ' ' && *end != '\t'))
      die(1, "%s:%d: expected '<t_s> <command>'", path, lineno);
    if (t < last_t) die(1, "%s:%d: times must not decrease", path, lineno);
    last_t = t;
    end++;  // exactly one separator; the rest (spaces included) is sent as is
    size_t n = strcspn(end, "\r\n");
    avr_cycle_count_t at = (avr_cycle_count_t)(t * (double)FREQ_HZ + 0.5);
    for (size_t i = 0; i < n; i++) queue_push(q, (uint8_t)end[i], i == 0 ? at : 0);
    queue_push(q, '\n', 0);
  }
  fclose(f);
}

static int open_pty(const char* link_path) {
  int m = posix_openpt(O_RDWR | O_NOCTTY | O_NONBLOCK);
  if (m < 0 || grantpt(m) != 0 || unlockpt(m) != 0)
    die(1, "cannot create a pty: %s", strerror(errno));
  const char* slave = ptsname(m);
  if (!slave) die(1, "ptsname failed");
  // Keep one slave fd open ourselves: the master never sees EIO/HUP while clients come and go,
  // and the line is raw until a client sets its own termios.
  int s = open(slave, O_RDWR | O_NOCTTY);
  if (s < 0) die(1, "cannot open %s: %s", slave, strerror(errno));
  struct termios tio;
  if (tcgetattr(s, &tio) == 0) {
    cfmakeraw(&tio);
    cfsetispeed(&tio, B115200);
    cfsetospeed(&tio, B115200);
    tcsetattr(s, TCSANOW, &tio);
  }
  unlink(link_path);
  if (symlink(slave, link_path) != 0)
    die(1, "cannot create symlink %s: %s", link_path, strerror(errno));
  info("UART0 on %s -> %s", link_path, slave);
  return m;
}

static double wall_s(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

static void usage(FILE* f) {
  fprintf(
      f,
      "usage: fw_sim --elf FILE.elf [--duration-s S] [--uart1-in FILE] [--uart1-rate-hz HZ]\n"
      "              [--uart1-chunk K] [--uart1-start-s S] [--uart1-loop] [--uart1-log CSV]\n"
      "              [--uart0-in FILE] [--uart0-out FILE] [--pin8-csv CSV] [--pty PATH] [--quiet]\n"
      "see firmware/README.md\n");
}

/* Strict: the whole text, a finite number >= lo ("5x", " 5", "nan", "inf", "1e999" refused). */
static double parse_double(const char* opt, const char* s, double lo) {
  char* end = NULL;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0' || s[0] == ' ' || s[0] == '\t' || errno == ERANGE || !isfinite(v) ||
      v < lo) {
    fprintf(stderr, "fw_sim: error: bad value for --%s: '%s' (a finite number >= %g)\n", opt, s,
            lo);
    exit(2);
  }
  return v;
}

/* Strict: the whole text, a base-10 integer in [lo, hi]. */
static long parse_long(const char* opt, const char* s, long lo, long hi) {
  char* end = NULL;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || s[0] == ' ' || s[0] == '\t' || errno == ERANGE || v < lo ||
      v > hi) {
    fprintf(stderr, "fw_sim: error: bad value for --%s: '%s' (an integer in [%ld, %ld])\n", opt, s,
            lo, hi);
    exit(2);
  }
  return v;
}

// --- the command line ------------------------------------------------------------------------
typedef struct {
  const char *elf, *uart1_in, *uart1_log, *uart0_in, *uart0_out, *pin_csv, *pty_path;
  double duration_s, rate_hz, start_s;
  long chunk;
  int loop;
} options_t;

/* Exits 0 after --help and 2 (with the usage) on a bad command line. */
static options_t parse_args(int argc, char** argv) {
  options_t o = {NULL, NULL, NULL, NULL, NULL, NULL, NULL, 10.0, 250.0, 0.5, 9, 0};
  enum {
    O_ELF = 1,
    O_DUR,
    O_U1IN,
    O_U1RATE,
    O_U1CHUNK,
    O_U1START,
    O_U1LOOP,
    O_U1LOG,
    O_U0IN,
    O_U0OUT,
    O_PIN,
    O_PTY,
    O_QUIET
  };
  static const struct option opts[] = {{"elf", required_argument, 0, O_ELF},
                                       {"duration-s", required_argument, 0, O_DUR},
                                       {"uart1-in", required_argument, 0, O_U1IN},
                                       {"uart1-rate-hz", required_argument, 0, O_U1RATE},
                                       {"uart1-chunk", required_argument, 0, O_U1CHUNK},
                                       {"uart1-start-s", required_argument, 0, O_U1START},
                                       {"uart1-loop", no_argument, 0, O_U1LOOP},
                                       {"uart1-log", required_argument, 0, O_U1LOG},
                                       {"uart0-in", required_argument, 0, O_U0IN},
                                       {"uart0-out", required_argument, 0, O_U0OUT},
                                       {"pin8-csv", required_argument, 0, O_PIN},
                                       {"pty", required_argument, 0, O_PTY},
                                       {"quiet", no_argument, 0, O_QUIET},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  int c;
  while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
    switch (c) {
      case O_ELF:
        o.elf = optarg;
        break;
      case O_DUR:
        o.duration_s = parse_double("duration-s", optarg, 0.0);
        break;
      case O_U1IN:
        o.uart1_in = optarg;
        break;
      case O_U1RATE:
        o.rate_hz = parse_double("uart1-rate-hz", optarg, 0.0);
        break;
      case O_U1CHUNK:
        o.chunk = parse_long("uart1-chunk", optarg, 1, 1000000);
        break;
      case O_U1START:
        o.start_s = parse_double("uart1-start-s", optarg, 0.0);
        break;
      case O_U1LOOP:
        o.loop = 1;
        break;
      case O_U1LOG:
        o.uart1_log = optarg;
        break;
      case O_U0IN:
        o.uart0_in = optarg;
        break;
      case O_U0OUT:
        o.uart0_out = optarg;
        break;
      case O_PIN:
        o.pin_csv = optarg;
        break;
      case O_PTY:
        o.pty_path = optarg;
        break;
      case O_QUIET:
        g_quiet = 1;
        break;
      case 'h':
        usage(stdout);
        exit(0);
      default:
        usage(stderr);
        exit(2);
    }
  }
  if (optind < argc) {
    fprintf(stderr, "fw_sim: error: unexpected argument '%s'\n", argv[optind]);
    usage(stderr);
    exit(2);
  }
  if (!o.elf) {
    fprintf(stderr, "fw_sim: error: --elf is required\n");
    usage(stderr);
    exit(2);
  }
  if (o.duration_s == 0.0 && !o.pty_path && !o.loop)
    info("--duration-s 0 without --pty: runs until SIGINT/SIGTERM");
  return o;
}

// --- set-up ---------------------------------------------------------------------------------
// The MCU and everything wired to it (static storage: simavr keeps pointers to them).
typedef struct {
  avr_t* avr;
  avr_cycle_count_t byte_cycles;  // one UART byte (10 bits) at UART_BAUD
  uart0_sink_t sink;
  pin_probe_t pin;
  uart1_feed_t u1;
  uart0_feed_t u0;
} harness_t;

/* The ELF into an ATmega2560 at 16 MHz; exits 1 on a missing or bad file. */
static avr_t* load_mcu(const char* elf) {
  // Check the ELF ourselves: simavr's loader is not chatty about bad files.
  FILE* f = fopen(elf, "rb");
  if (!f) die(1, "cannot open ELF %s: %s", elf, strerror(errno));
  unsigned char magic[4] = {0};
  size_t n = fread(magic, 1, 4, f);
  fclose(f);
  if (n != 4 || memcmp(magic,
                       "\x7f"
                       "ELF",
                       4) != 0)
    die(1, "%s is not an ELF file", elf);
  elf_firmware_t fw;
  memset(&fw, 0, sizeof(fw));
  if (elf_read_firmware(elf, &fw) != 0 || fw.flashsize == 0)
    die(1, "cannot load firmware from %s", elf);
  avr_t* avr = avr_make_mcu_by_name(MCU_NAME);
  if (!avr) die(1, "simavr has no %s core", MCU_NAME);
  avr_init(avr);
  fw.frequency = FREQ_HZ;
  avr_load_firmware(avr, &fw);
  avr->frequency = FREQ_HZ;
  avr->log = 0;
  // UARTs: no console echo, no sleeping in polled reads (it would distort the timing).
  for (char u = '0'; u <= '1'; u++) {
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS(u), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS(u), &flags);
  }
  return avr;
}

/* The recorders: UART0 lines (--uart0-out) and pin-8 edges (--pin8-csv). */
static void attach_probes(harness_t* h, const options_t* o) {
  memset(&h->sink, 0, sizeof(h->sink));
  h->sink.avr = h->avr;
  h->sink.pty_master = -1;
  if (o->uart0_out) h->sink.out = open_out(o->uart0_out);
  avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT),
                          on_uart0_byte, &h->sink);
  memset(&h->pin, 0, sizeof(h->pin));
  h->pin.avr = h->avr;
  if (o->pin_csv) {
    h->pin.csv = open_out(o->pin_csv);
    fprintf(h->pin.csv, "t_us,level\n");
  }
  avr_irq_register_notify(avr_io_getirq(h->avr, AVR_IOCTL_IOPORT_GETIRQ('H'), 5), pin_changed,
                          &h->pin);
}

/* The range finder stream into UART1 (--uart1-*), if any. */
static void attach_uart1(harness_t* h, const options_t* o) {
  uart1_feed_t* u1 = &h->u1;
  memset(u1, 0, sizeof(*u1));
  if (!o->uart1_in) {
    if (o->uart1_log) die(2, "--uart1-log needs --uart1-in");
    return;
  }
  u1->avr = h->avr;
  u1->in_irq = avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('1'), UART_IRQ_INPUT);
  u1->byte_cycles = h->byte_cycles;
  u1->data = read_file(o->uart1_in);
  u1->chunk = (size_t)o->chunk;
  u1->rate_hz = o->rate_hz;
  u1->loop = o->loop;
  u1->start_cycle = (avr_cycle_count_t)(o->start_s * FREQ_HZ + 0.5);
  if (o->uart1_log) {
    u1->log = open_out(o->uart1_log);
    fprintf(u1->log, "index,t_end_us\n");
  }
  if (o->rate_hz > 0 && (double)o->chunk * h->byte_cycles > (double)FREQ_HZ / o->rate_hz)
    info("warning: %ld bytes per chunk do not fit in 1/%.1f s at %lu baud", o->chunk, o->rate_hz,
         (unsigned long)UART_BAUD);
  if (u1->data.len > 0) avr_cycle_timer_register(h->avr, u1->start_cycle, uart1_tick, u1);
  info("UART1: %zu bytes from %s, %ld-byte chunks at %.1f Hz from t=%.3f s%s", u1->data.len,
       o->uart1_in, o->chunk, o->rate_hz, o->start_s, o->loop ? ", looped" : "");
}

/* Host commands into UART0: from --uart0-in at their times, and later from the pty. */
static void attach_uart0(harness_t* h, const options_t* o) {
  uart0_feed_t* u0 = &h->u0;
  memset(u0, 0, sizeof(*u0));
  u0->avr = h->avr;
  u0->in_irq = avr_io_getirq(h->avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT);
  u0->byte_cycles = h->byte_cycles;
  if (o->uart0_in) load_commands(o->uart0_in, &u0->q);
  avr_cycle_timer_register(h->avr, h->byte_cycles, uart0_tick, u0);
}

/* SIGINT/SIGTERM stop, SIGUSR1 resets the MCU (a board reset), SIGPIPE ignored. */
static void install_signals(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof(sa));
  sa.sa_handler = on_stop;
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  sa.sa_handler = on_reset;
  sigaction(SIGUSR1, &sa, NULL);
  signal(SIGPIPE, SIG_IGN);
}

// --- the run --------------------------------------------------------------------------------
/* Every 1 ms of simulated time: a pending reset, the pty's bytes into UART0 and, with a pty, the
   simulation held back to wall-clock time. */
static void service(harness_t* h, double wall0) {
  avr_t* avr = h->avr;
  if (g_reset) {
    g_reset = 0;
    info("reset at t=%.6f s", (double)avr->cycle / FREQ_HZ);
    avr_reset(avr);
    rearm_feeds(avr, &h->u1, &h->u0);
    h->sink.len = 0;
  }
  if (h->sink.pty_master < 0) return;
  uint8_t buf[256];
  ssize_t n;
  while ((n = read(h->sink.pty_master, buf, sizeof(buf))) > 0) {
    for (ssize_t i = 0; i < n; i++) queue_push(&h->u0.q, buf[i], 0);
  }
  double ahead = (double)avr->cycle / FREQ_HZ - (wall_s() - wall0);
  if (ahead > 0.0005) {
    struct timespec ts = {(time_t)ahead, (long)((ahead - (double)(time_t)ahead) * 1e9)};
    nanosleep(&ts, NULL);
  }
}

/* Runs until --duration-s, a signal or the MCU stops; 1 if it crashed, else 0. */
static int run(harness_t* h, double duration_s, double wall0) {
  avr_t* avr = h->avr;
  const avr_cycle_count_t end_cycle =
      duration_s > 0 ? (avr_cycle_count_t)(duration_s * FREQ_HZ + 0.5) : (avr_cycle_count_t)-1;
  const avr_cycle_count_t service_cycles = FREQ_HZ / 1000;  // 1 ms of simulated time
  avr_cycle_count_t next_service = service_cycles;
  while (!g_stop) {
    int state = avr_run(avr);
    if (state == cpu_Done) break;
    if (state == cpu_Crashed) {
      fprintf(stderr, "fw_sim: error: the simulated MCU crashed at t=%.6f s\n",
              (double)avr->cycle / FREQ_HZ);
      return 1;
    }
    if (avr->cycle >= end_cycle) break;
    if (avr->cycle < next_service) continue;
    next_service = avr->cycle + service_cycles;
    service(h, wall0);
  }
  return 0;
}

// --- the report -----------------------------------------------------------------------------
/* One line of figures, then every output closed and the pty link removed. */
static void finish(harness_t* h, const options_t* o, double wall0) {
  double sim_s = (double)h->avr->cycle / FREQ_HZ, wall = wall_s() - wall0;
  info("stopped at t=%.3f s simulated (%.2f s wall, x%.2f): %llu pin-8 edges, %llu UART0 lines%s",
       sim_s, wall, wall > 0 ? sim_s / wall : 0.0, (unsigned long long)h->pin.edges,
       (unsigned long long)h->sink.lines, g_stop ? " (signal)" : "");
  if (h->sink.out) fclose(h->sink.out);
  if (h->pin.csv) fclose(h->pin.csv);
  if (h->u1.log) fclose(h->u1.log);
  if (o->pty_path) unlink(o->pty_path);
  avr_terminate(h->avr);
}

int main(int argc, char** argv) {
  const options_t opt = parse_args(argc, argv);
  static harness_t h;
  h.avr = load_mcu(opt.elf);
  h.byte_cycles = (avr_cycle_count_t)(10.0 * FREQ_HZ / UART_BAUD + 0.5);
  attach_probes(&h, &opt);
  attach_uart1(&h, &opt);
  attach_uart0(&h, &opt);
  if (opt.pty_path) h.sink.pty_master = open_pty(opt.pty_path);
  install_signals();
  const double wall0 = wall_s();
  const int rc = run(&h, opt.duration_s, wall0);
  finish(&h, &opt, wall0);
  return rc;
}
