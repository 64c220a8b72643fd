#!/usr/bin/env python3
"""A small stand-in for the trigger board on a pseudo-terminal (docs/CONTRACTS.md section 6).

Used by the bridge test when firmware/build/fw_sim is not available. It speaks the host line
protocol with the same CLI shape as fw_sim (--pty PATH, SIGTERM to stop, SIGUSR1 to reset) and fires
one EVT per blade pass of a fixed pattern, gated by ARM and WIN like the firmware, with its own
micros() (offset and drift against the host clock, 32-bit wrap).

Like the firmware (firmware/lib/trigger/controller.cpp) it has the host-silence watchdog: once a
valid command arrived, an armed board that hears no valid host line for kHostTimeoutMs (read from
firmware/lib/trigger/config.h, the one place it is defined) disarms itself, answers nothing but
`ERR host silent, disarmed` and logs `WATCHDOG` to --event-log.
"""
import argparse
import os
import re
import select
import signal
import sys
import time
import tty


CONFIG_H = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "firmware",
                        "lib", "trigger", "config.h")


def firmware_host_timeout_ms():
    """kHostTimeoutMs from the firmware's config header (fails loudly if it is not there)."""
    with open(CONFIG_H) as f:
        m = re.search(r"constexpr\s+uint32_t\s+kHostTimeoutMs\s*=\s*(\d+)", f.read())
    if not m:
        raise SystemExit("fake_board: no kHostTimeoutMs in %s" % CONFIG_H)
    return int(m.group(1))


class Board:
    def __init__(self, args):
        self.args = args
        self.log = open(args.event_log, "a", buffering=1) if args.event_log else None
        self.boot()

    def event(self, text):
        """One line `<CLOCK_MONOTONIC s> <text>` in --event-log (what the board did, for tests)."""
        if self.log is not None:
            self.log.write("%.6f %s\n" % (time.monotonic(), text))

    def boot(self):
        self.boot_host = time.monotonic()
        self.event("BOOT disarmed")
        self.armed = False
        self.win = (300, 2500)
        self.seq = 0
        self.shots = 0
        self.rx = b""
        self.next_pass = 0
        self.last_host = None  # monotonic time of the last valid host command (None: no host yet)

    def watchdog(self, now):
        """The firmware's host-silence watchdog; returns the line to send, or None."""
        timeout_s = self.args.host_timeout_ms * 1e-3
        if (self.armed and self.last_host is not None and timeout_s > 0
                and now - self.last_host >= timeout_s):
            self.armed = False
            self.event("WATCHDOG %.3f" % (now - self.last_host))
            return "ERR host silent, disarmed"
        return None

    def micros(self, host=None):
        host = time.monotonic() if host is None else host
        us = (host - self.boot_host) * (1.0 + self.args.drift_ppm * 1e-6) * 1e6 + self.args.start_us
        return int(us) & 0xFFFFFFFF

    def status(self):
        return ("STATUS armed=%d win_cm=%d-%d n=2 m=3 hold_ms=150 pulse_ms=30 mode=R lag_ms=0 "
                "period_us=0 shots=%d frames=0 bad=0" % (self.armed, self.win[0], self.win[1],
                                                         self.shots))

    def command(self, line):
        parts = line.split()
        if not parts:
            return "ERR empty"
        kw = parts[0]
        if kw == "PING" and len(parts) == 1:
            return "PONG %d" % self.micros()
        if kw == "ARM" and len(parts) == 1:
            if not self.armed:
                self.event("ARM")
            self.armed = True
        elif kw == "DISARM" and len(parts) == 1:
            if self.armed:
                self.event("DISARM")
            self.armed = False
        elif kw == "STATUS" and len(parts) == 1:
            return self.status()
        elif kw == "WIN" and len(parts) == 3 and all(p.isdigit() for p in parts[1:]):
            lo, hi = int(parts[1]), int(parts[2])
            if not lo < hi:
                return "ERR bad window"
            self.win = (lo, hi)
        elif kw == "LAG" and len(parts) == 2 and parts[1].isdigit():
            pass  # the bridge sends its shutter_lag_ms; this board has no predictive mode
        else:
            return "ERR unknown command"
        return "OK " + line

    def passes_due(self, now):
        """Blade passes (period, distance list) whose time has come: returns the events."""
        out = []
        period = self.args.period_s
        dists = [float(d) for d in self.args.distances_m.split(",")]
        while True:
            k = self.next_pass
            t = self.boot_host + 0.5 + (k // len(dists)) * period + (k % len(dists)) * period / len(dists)
            if t > now:
                break
            self.next_pass += 1
            d_cm = int(round(dists[k % len(dists)] * 100))
            if self.armed and self.win[0] <= d_cm <= self.win[1]:
                out.append("EVT %d %d %d R" % (self.seq, self.micros(t), d_cm))
                self.event("EVT %d" % self.seq)
                self.seq += 1
                self.shots += 1
        return out


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--pty", required=True)
    ap.add_argument("--period-s", type=float, default=1.0)
    ap.add_argument("--distances-m", default="20.0,10.0")
    ap.add_argument("--drift-ppm", type=float, default=200.0)
    ap.add_argument("--start-us", type=float, default=4294967296.0 - 20e6)  # wraps after 20 s
    ap.add_argument("--event-log", default="",
                    help="append '<monotonic s> BOOT|ARM|DISARM|EVT <seq>' lines to this file")
    ap.add_argument("--host-timeout-ms", type=int, default=None,
                    help="host-silence watchdog (default: kHostTimeoutMs of firmware/lib/trigger/"
                    "config.h; 0 = off)")
    args = ap.parse_args()
    if args.host_timeout_ms is None:
        args.host_timeout_ms = firmware_host_timeout_ms()

    master, slave = os.openpty()
    tty.setraw(slave)
    name = os.ttyname(slave)
    if os.path.lexists(args.pty):
        os.unlink(args.pty)
    os.symlink(name, args.pty)
    board = Board(args)
    state = {"stop": False, "reset": False}
    signal.signal(signal.SIGTERM, lambda *_: state.update(stop=True))
    signal.signal(signal.SIGINT, lambda *_: state.update(stop=True))
    signal.signal(signal.SIGUSR1, lambda *_: state.update(reset=True))

    def send(line):
        os.write(master, (line + "\n").encode())

    send("HELLO camera_trigger fake-0.1")
    try:
        while not state["stop"]:
            if state["reset"]:
                state["reset"] = False
                board.boot()
                send("HELLO camera_trigger fake-0.1")
            r, _, _ = select.select([master], [], [], 0.005)
            if r:
                try:
                    data = os.read(master, 256)
                except OSError:
                    data = b""
                board.rx += data
                while b"\n" in board.rx:
                    raw, board.rx = board.rx.split(b"\n", 1)
                    line = raw.decode("ascii", "replace").strip()
                    if len(line) > 63:
                        send("ERR too long")
                    else:
                        reply = board.command(line)
                        if not reply.startswith("ERR"):
                            board.last_host = time.monotonic()
                        send(reply)
            wd = board.watchdog(time.monotonic())
            if wd:
                send(wd)
            for evt in board.passes_due(time.monotonic()):
                send(evt)
    finally:
        if os.path.islink(args.pty):
            os.unlink(args.pty)
        os.close(master)
        os.close(slave)
    return 0


if __name__ == "__main__":
    sys.exit(main())
