"""The real camera_trigger ELF in simavr (fw_sim): pin-8 pulses and UART0 lines.

FW_BUILD_DIR (set by firmware/CMakeLists.txt) holds camera_trigger.elf and fw_sim; without it
the test builds both into firmware/build with `make -C firmware elf sim`.
"""
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import termios
import time
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import rangefinder_stream as rs  # noqa: E402

FIRMWARE_DIR = Path(__file__).resolve().parents[2]
RATE_HZ = 250.0
START_S = 0.5  # fw_sim --uart1-start-s default
PULSE_TOL_US = 500
LATENCY_MAX_US = 2000


@pytest.fixture(scope="session")
def build_dir():
    d = os.environ.get("FW_BUILD_DIR")
    if d:
        d = Path(d)
    else:
        d = FIRMWARE_DIR / "build"
        subprocess.run(["make", "-s", "-C", str(FIRMWARE_DIR), "elf", "sim"], check=True,
                       stdout=subprocess.DEVNULL)
    for f in ("camera_trigger.elf", "fw_sim"):
        assert (d / f).exists(), f"{d / f} missing: build with make -C firmware elf sim"
    return d


class SimResult:
    def __init__(self, rc, stderr, edges, lines, chunk_end_us):
        self.rc = rc
        self.stderr = stderr
        self.edges = edges  # [(t_us, level)]
        self.lines = lines  # [(t_us, text)]
        self.chunk_end_us = chunk_end_us  # simulated end of each UART1 chunk (frame)

    def pulses(self):
        """[(rise_us, width_us)] from the pin-8 edges."""
        out = []
        for (t0, l0), (t1, l1) in zip(self.edges[::2], self.edges[1::2]):
            assert (l0, l1) == (1, 0), self.edges
            out.append((t0, t1 - t0))
        assert len(self.edges) % 2 == 0, f"pin 8 left high: {self.edges}"
        return out

    def events(self):
        """[(seq, t_us, dist_cm, mode)] from the EVT lines."""
        evts = []
        for _, text in self.lines:
            if text.startswith("EVT "):
                _, seq, t_us, dist, mode = text.split()
                evts.append((int(seq), int(t_us), int(dist), mode))
        return evts

    def texts(self):
        return [t for _, t in self.lines]


def with_keepalive(cmds, end_s, period_s=1.0):
    """cmds plus a PING every period_s from the first command to end_s: an attached host (the
    bridge pings every second), so the host-silence watchdog (kHostTimeoutMs) stays quiet."""
    t = min(t for t, _ in cmds) + period_s
    out = list(cmds)
    while t < end_s:
        out.append((t, "PING"))
        t += period_s
    return sorted(out)


def host_timeout_s():
    text = (FIRMWARE_DIR / "lib" / "trigger" / "config.h").read_text()
    return int(re.search(r"kHostTimeoutMs\s*=\s*(\d+)", text).group(1)) * 1e-3


def run_sim(build_dir, tmp_path, stream=None, commands=(), duration_s=5.0, extra=()):
    cmd = [str(build_dir / "fw_sim"), "--elf", str(build_dir / "camera_trigger.elf"),
           "--duration-s", str(duration_s), "--uart0-out", str(tmp_path / "uart0.txt"),
           "--pin8-csv", str(tmp_path / "pin8.csv"), "--quiet"]
    if stream is not None:
        (tmp_path / "uart1.bin").write_bytes(stream)
        cmd += ["--uart1-in", str(tmp_path / "uart1.bin"), "--uart1-rate-hz", str(RATE_HZ),
                "--uart1-log", str(tmp_path / "uart1.csv")]
    if commands:
        (tmp_path / "cmds.txt").write_text("".join(f"{t:.6f} {c}\n" for t, c in commands))
        cmd += ["--uart0-in", str(tmp_path / "cmds.txt")]
    cmd += list(extra)
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    edges, lines, chunk_end = [], [], []
    if (tmp_path / "pin8.csv").exists():
        rows = (tmp_path / "pin8.csv").read_text().splitlines()
        assert rows[0] == "t_us,level"
        edges = [(int(a), int(b)) for a, b in (r.split(",") for r in rows[1:])]
    if (tmp_path / "uart0.txt").exists():
        for row in (tmp_path / "uart0.txt").read_text().splitlines():
            t, _, text = row.partition(" ")
            lines.append((int(t), text))
    if (tmp_path / "uart1.csv").exists():
        rows = (tmp_path / "uart1.csv").read_text().splitlines()[1:]
        chunk_end = [int(r.split(",")[1]) for r in rows]
    return SimResult(proc.returncode, proc.stderr, edges, lines, chunk_end)


def check_pulses_against_truth(res, stream, n_enter=2, width_us=30000):
    """One pulse per blade run; rising edge 0..2 ms after the end of the confirming frame."""
    entries = stream.blade_entries()
    pulses = res.pulses()
    assert len(pulses) == len(entries), (pulses, entries, res.texts())
    for (rise, width), entry in zip(pulses, entries):
        confirm_end = res.chunk_end_us[entry + n_enter - 1]
        latency = rise - confirm_end
        assert 0 < latency <= LATENCY_MAX_US, (entry, rise, confirm_end)
        assert abs(width - width_us) <= PULSE_TOL_US, (entry, width)
    return pulses


def check_events(res, pulses, dist_cm, mode="R"):
    evts = res.events()
    assert res.texts()[0] == "HELLO camera_trigger 1.0.0"
    assert [e[0] for e in evts] == list(range(len(pulses)))
    assert all(e[2] == dist_cm and e[3] == mode for e in evts), evts
    # The board's micros() at each rising edge tracks the simulated edge times (same clock, fixed
    # offset): the intervals agree to a few micros() ticks (4 us each).
    for (e0, e1), (p0, p1) in zip(zip(evts, evts[1:]), zip(pulses, pulses[1:])):
        assert abs((e1[1] - e0[1]) - (p1[0] - p0[0])) <= 20, (e0, e1, p0, p1)
    # Each EVT line is on UART0 shortly after its edge (23 bytes at 115200 baud ~ 2 ms).
    evt_times = [t for t, text in res.lines if text.startswith("EVT ")]
    for (rise, _), t_line in zip(pulses, evt_times):
        assert 0 < t_line - rise < 5000


def test_blade_passes_with_spikes_garbage_and_bad_frames(build_dir, tmp_path):
    seed = 11
    rng = random.Random(seed)
    s = rs.Stream(RATE_HZ)
    s.clear(25)
    for k in range(6):
        s.blade(12, 1200)       # a blade (48 ms in the beam)
        s.clear(40)
        s.spike(1200)           # a single-frame spike: never fires
        s.clear(30)
        s.garbage(3, rng)       # line noise
        s.far(20, 4000)         # tower / ground beyond the window
        s.bad(2, 1200)          # two in-window frames with bad checksums: no confirmation
        s.clear(20)
        s.weak(5, 1200, 50)     # weak returns (strength < 100): no return
        s.spike(900)
        s.clear(40)
    stream_s = len(s.slots) / RATE_HZ
    cmds = [(START_S + stream_s + 0.05, "STATUS")]
    res = run_sim(build_dir, tmp_path, s.data(), cmds, duration_s=START_S + stream_s + 0.2)
    assert res.rc == 0, res.stderr
    pulses = check_pulses_against_truth(res, s)
    check_events(res, pulses, 1200)
    status = [t for t in res.texts() if t.startswith("STATUS ")]
    assert len(status) == 1 and "OK STATUS" in res.texts(), res.texts()
    good = sum(1 for _, kind in s.slots if kind not in ("garbage", "bad"))
    fields = dict(kv.split("=") for kv in status[0].split()[1:])
    assert fields["shots"] == "6" and fields["frames"] == str(good), (status, good, f"seed={seed}")
    assert int(fields["bad"]) >= 12, status  # 12 bad-checksum frames (+ false headers in noise)


def test_commands_change_the_board(build_dir, tmp_path):
    s = rs.Stream(RATE_HZ)
    s.clear(100)  # commands go in during these 0.4 s
    s.blade(2, 1500)  # N=3 now: a two-frame blade is not enough
    s.clear(60)
    s.blade(3, 1500)  # fires (pulse 20 ms)
    s.clear(60)
    s.blade(5, 2600)  # outside the new window 5.0-20.0 m
    s.clear(60)
    long_line = "WIN " + "1" * 70
    cmds = [(0.05, "N 3"), (0.06, "PULSE 20"), (0.07, "WIN 500 2000"), (0.08, "PING"),
            (0.09, "win 2000 500"), (0.10, "FIRE"), (0.11, long_line), (0.12, "N 1"),
            (0.13, "STATUS")]
    res = run_sim(build_dir, tmp_path, s.data(), cmds, duration_s=START_S + len(s.slots) / RATE_HZ)
    assert res.rc == 0, res.stderr
    texts = res.texts()
    expected = ["HELLO camera_trigger 1.0.0", "OK N 3", "OK PULSE 20", "OK WIN 500 2000"]
    assert texts[:4] == expected, texts
    assert texts[4].startswith("PONG ") and texts[5] == "OK PING", texts
    assert texts[6:10] == ["ERR min must be below max", "ERR unknown command", "ERR too long",
                           "ERR out of range"], texts
    assert texts[10].startswith("STATUS armed=1 win_cm=500-2000 n=3 m=3 hold_ms=150 pulse_ms=20 "
                                "mode=R "), texts
    assert texts[11] == "OK STATUS"
    pulses = res.pulses()
    assert len(pulses) == 1, (pulses, texts)
    entry = s.blade_entries()[1]
    assert 0 < pulses[0][0] - res.chunk_end_us[entry + 2] <= LATENCY_MAX_US
    assert abs(pulses[0][1] - 20000) <= PULSE_TOL_US
    # PONG carries the board's micros() when PING arrived: between HELLO and the next line.
    pong_us = int(texts[4].split()[1])
    assert 0.075e6 < pong_us < 0.09e6, texts[4]


def test_predictive_mode_fires_ahead_of_the_blade(build_dir, tmp_path):
    period_frames, lag_ms = 250, 40  # 1.0 s blade-pass period (20 rpm), 40 ms camera lag
    s = rs.passes(RATE_HZ, period_frames / RATE_HZ, dwell_frames=10, count=9, lead_frames=25)
    cmds = [(0.1, "MODE P"), (0.11, f"LAG {lag_ms}"), (START_S + len(s.slots) / RATE_HZ, "STATUS")]
    cmds = with_keepalive(cmds, START_S + len(s.slots) / RATE_HZ)
    res = run_sim(build_dir, tmp_path, s.data(), cmds,
                  duration_s=START_S + len(s.slots) / RATE_HZ + 0.1)
    assert res.rc == 0, res.stderr
    entries = s.blade_entries()
    pulses = res.pulses()
    evts = res.events()
    # Passages 0-4 are reactive (4 periods needed), 5-8 predicted, plus the prediction of the
    # 10th passage, whose time (entry 8 + 1 s - lag) lies inside the stream.
    assert [e[3] for e in evts] == ["R"] * 5 + ["P"] * 5, evts
    assert len(pulses) == 10
    for k in range(5, 9):
        # predicted from the entry of passage k-1: its first frame's end + period - lag
        target = res.chunk_end_us[entries[k - 1]] + period_frames * 4000 - lag_ms * 1000
        assert abs(pulses[k][0] - target) <= 1000, (k, pulses[k], target)
        assert pulses[k][0] < res.chunk_end_us[entries[k]]  # ahead of the blade
    status = [t for t in res.texts() if t.startswith("STATUS ")][0]
    assert " mode=P lag_ms=40 period_us=" in status
    period_us = int(status.split("period_us=")[1].split()[0])
    assert abs(period_us - 1000000) <= 100, status


def test_predictive_mode_falls_back_when_unstable(build_dir, tmp_path):
    seed = 5
    s = rs.passes(RATE_HZ, 1.0, dwell_frames=10, count=8, lead_frames=25, jitter_frames=40,
                  seed=seed)
    cmds = with_keepalive([(0.1, "MODE P")], START_S + len(s.slots) / RATE_HZ)
    res = run_sim(build_dir, tmp_path, s.data(), cmds, duration_s=START_S + len(s.slots) / RATE_HZ)
    assert res.rc == 0, res.stderr
    pulses = check_pulses_against_truth(res, s)
    check_events(res, pulses, 1200, mode="R")


def watchdog_stream():
    """A blade every 0.5 s for 8 s (well past the host timeout)."""
    return rs.passes(RATE_HZ, 0.5, dwell_frames=10, count=16, lead_frames=0)


def test_host_silence_watchdog_disarms(build_dir, tmp_path):
    """A host arms the board and goes silent (a killed bridge): the board disarms itself
    kHostTimeoutMs after the host's last line, says so, and fires no more."""
    timeout_s = host_timeout_s()
    s = watchdog_stream()
    end_s = START_S + len(s.slots) / RATE_HZ
    assert end_s > 0.1 + timeout_s + 2.0
    res = run_sim(build_dir, tmp_path, s.data(), [(0.1, "ARM")], duration_s=end_s)
    assert res.rc == 0, res.stderr
    t_ok = [t for t, text in res.lines if text == "OK ARM"]
    t_err = [t for t, text in res.lines if text == "ERR host silent, disarmed"]
    assert len(t_ok) == 1 and len(t_err) == 1, res.texts()
    # "OK ARM" leaves a few bytes after the ARM line was processed; the watchdog runs every loop.
    silent_s = (t_err[0] - t_ok[0]) * 1e-6
    assert timeout_s - 0.01 <= silent_s <= timeout_s + 0.01, silent_s
    pulses = res.pulses()
    entries = s.blade_entries()
    before = [e for e in entries if res.chunk_end_us[e] < t_err[0]]
    assert len(before) >= 5 and len(entries) - len(before) >= 4, (before, entries)
    assert len(pulses) == len(before), (pulses, t_err)  # every passage before, none after
    assert all(rise < t_err[0] for rise, _ in pulses)
    assert len(res.events()) == len(pulses)
    print(f"watchdog: disarmed {silent_s:.4f} s (simulated) after the host's last line "
          f"(kHostTimeoutMs {timeout_s * 1e3:.0f}); {len(pulses)} shots before, 0 after")


def test_pinging_host_keeps_the_board_armed(build_dir, tmp_path):
    s = watchdog_stream()
    end_s = START_S + len(s.slots) / RATE_HZ
    res = run_sim(build_dir, tmp_path, s.data(), with_keepalive([(0.1, "ARM")], end_s),
                  duration_s=end_s)
    assert res.rc == 0, res.stderr
    assert "ERR host silent, disarmed" not in res.texts(), res.texts()
    assert res.texts().count("OK PING") >= 7
    assert len(res.pulses()) == len(s.blade_entries()) == 16
    assert [e[0] for e in res.events()] == list(range(16))


def test_uart1_loop_and_duration(build_dir, tmp_path):
    """--uart1-loop restarts the stream (long --pty runs); --duration-s stops in simulated time."""
    s = rs.passes(RATE_HZ, 0.5, dwell_frames=10, count=2, lead_frames=0)  # 1.0 s of stream
    res = run_sim(build_dir, tmp_path, s.data(), duration_s=START_S + 3.0,
                  extra=["--uart1-loop"])
    assert res.rc == 0, res.stderr
    assert len(res.pulses()) == 6, res.pulses()  # 2 passes per loop, 3 loops
    assert len(res.chunk_end_us) == 750
    assert res.chunk_end_us[-1] <= (START_S + 3.0) * 1e6
    assert [e[0] for e in res.events()] == list(range(6))


def test_elf_has_no_heap_or_printf_and_fits(build_dir):
    """No dynamic allocation, no printf/String in the ELF; static RAM leaves room for the stack."""
    elf = str(build_dir / "camera_trigger.elf")
    syms = subprocess.run(["avr-nm", "-C", elf], capture_output=True, text=True, check=True).stdout
    names = {line.split()[-1] for line in syms.splitlines() if line.strip()}
    assert "setup" in names and "loop" in names  # the symbol table was read
    for bad in ("malloc", "free", "realloc", "vfprintf", "String::String"):
        assert not any(n == bad or n.startswith(bad + "(") for n in names), bad
    size = subprocess.run(["avr-size", "-A", elf], capture_output=True, text=True,
                          check=True).stdout
    sec = {p[0]: int(p[1]) for p in (line.split() for line in size.splitlines()) if len(p) >= 2
           and p[1].isdigit()}
    assert sec[".text"] + sec.get(".data", 0) < 32 * 1024, sec
    assert sec.get(".data", 0) + sec.get(".bss", 0) < 2048, sec  # of 8 KB SRAM


def rangefinder_stream_tool():
    rosrun = shutil.which("rosrun")
    if not rosrun:
        return None
    probe = subprocess.run([rosrun, "turbine_sim", "make_rangefinder_stream", "--help"],
                           capture_output=True, text=True)
    return rosrun if probe.returncode == 0 else None


def frame_ok(chunk):
    return (len(chunk) == 9 and chunk[0] == 0x59 and chunk[1] == 0x59
            and (sum(chunk[:8]) & 0xFF) == chunk[8])


def frame_in_window(chunk, win_cm=(300, 2500), strength_min=100):
    """What the detector sees (board defaults): a valid return inside the distance window."""
    dist = chunk[2] | (chunk[3] << 8)
    strength = chunk[4] | (chunk[5] << 8)
    return win_cm[0] <= dist <= win_cm[1] and dist not in (0, 0xFFFF) and strength >= strength_min


@pytest.mark.parametrize("corrupt_prob", [0.0, 0.1])
def test_simulator_stream(build_dir, tmp_path, corrupt_prob):
    """Blade passes from turbine_sim's range-finder stream (docs/CONTRACTS.md section 5)."""
    rosrun = rangefinder_stream_tool()
    if rosrun is None:
        pytest.skip("rosrun turbine_sim make_rangefinder_stream is not available")
    out, csv = tmp_path / "sim.bin", tmp_path / "sim.csv"
    subprocess.run([rosrun, "turbine_sim", "make_rangefinder_stream", "--distance-m", "12",
                    "--radial-m", "20", "--rpm", "15", "--duration-s", "6", "--rate-hz",
                    str(int(RATE_HZ)), "--out", str(out), "--csv", str(csv), "--seed", "3",
                    "--corrupt-prob", str(corrupt_prob)],
                   check=True, capture_output=True, text=True)
    data = out.read_bytes()
    rows = csv.read_text().splitlines()
    header = rows[0].split(",")
    on_axis = [r.split(",")[header.index("blade_present")] in ("1", "True", "true") for r in rows[1:]]
    assert len(data) == 9 * len(on_axis)
    valid = [frame_ok(data[9 * i:9 * i + 9]) for i in range(len(on_axis))]
    # The truth for the detector is what the sensor reports: the beam has a width, so a blade
    # edge returns a frame or two before/after the CSV's on-axis `blade_present` (turbine_sim
    # README). A corrupted frame keeps its run (the detector skips it), so use the clean distance.
    present = [on_axis[i] or frame_in_window(data[9 * i:9 * i + 9]) for i in range(len(on_axis))]
    assert sum(present) >= sum(on_axis)
    assert (sum(valid) < len(valid)) == (corrupt_prob > 0)
    # Truth: each blade run fires once, on its second valid frame (N = 2; frames with a bad
    # checksum are invisible to the detector). Runs are ~1.3 s apart: M and the hold-off hold.
    confirms, i = [], 0
    while i < len(present):
        if not present[i]:
            i += 1
            continue
        j = i
        while j < len(present) and present[j]:
            j += 1
        good = [k for k in range(i, j) if valid[k]]
        if len(good) >= 2:
            confirms.append(good[1])
        i = j
    assert len(confirms) >= 3, "the stream has too few blade passages: check its parameters"
    res = run_sim(build_dir, tmp_path, data, duration_s=START_S + len(present) / RATE_HZ + 0.1)
    assert res.rc == 0, res.stderr
    pulses = res.pulses()
    assert len(pulses) == len(confirms), (pulses, confirms)
    for (rise, width), k in zip(pulses, confirms):
        assert 0 < rise - res.chunk_end_us[k] <= LATENCY_MAX_US, (rise, k)
        assert abs(width - 30000) <= PULSE_TOL_US
    assert [e[0] for e in res.events()] == list(range(len(confirms)))


def test_bad_inputs_give_a_clear_error(build_dir, tmp_path):
    fw_sim = str(build_dir / "fw_sim")
    bogus = tmp_path / "bogus.elf"
    bogus.write_text("not an elf")
    for args, code, msg in [
        (["--elf", str(bogus)], 1, "not an ELF"),
        (["--elf", str(tmp_path / "missing.elf")], 1, "cannot open ELF"),
        (["--elf", str(build_dir / "camera_trigger.elf"), "--uart1-in", str(tmp_path / "x.bin")],
         1, "cannot open"),
        (["--elf", str(build_dir / "camera_trigger.elf"), "--duration-s", "abc"], 2, "bad value"),
        ([], 2, "--elf is required"),
    ] + [  # strict numbers: no partial parse, no NaN / inf / overflow, no fraction for a count
        (["--elf", str(build_dir / "camera_trigger.elf"), flag, value], 2, "bad value for " + flag)
        for flag, value in (("--duration-s", "5x"), ("--duration-s", "nan"),
                            ("--duration-s", "inf"), ("--duration-s", "1e999"),
                            ("--duration-s", "-1"), ("--uart1-rate-hz", " 250"),
                            ("--uart1-chunk", "2.5"), ("--uart1-chunk", "0"),
                            ("--uart1-start-s", "2abc"))
    ] + [  # an unwritable output: one line, exit 2
        (["--elf", str(build_dir / "camera_trigger.elf"), "--duration-s", "0.1", "--uart0-out",
          str(tmp_path / "no_such_dir" / "out.txt")], 2, "cannot write"),
    ]:
        proc = subprocess.run([fw_sim] + args, capture_output=True, text=True, timeout=30)
        assert proc.returncode == code and msg in proc.stderr, (args, proc.returncode, proc.stderr)
        assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) <= 6
    cmds = tmp_path / "bad_cmds.txt"
    cmds.write_text("ARM\n")
    proc = subprocess.run([fw_sim, "--elf", str(build_dir / "camera_trigger.elf"), "--uart0-in",
                           str(cmds)], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 1 and "expected '<t_s> <command>'" in proc.stderr, proc.stderr


def read_line(fd, deadline):
    buf = b""
    while time.monotonic() < deadline:
        try:
            chunk = os.read(fd, 1)
        except BlockingIOError:
            time.sleep(0.005)
            continue
        if chunk == b"\n":
            return buf.decode()
        buf += chunk
    raise AssertionError(f"no line before the deadline (got {buf!r})")


def expect_line(fd, prefix, timeout_s, seen=None, anywhere=False):
    """Reads lines until one starts with prefix (others, e.g. EVT lines, go to seen).

    anywhere: the prefix may follow the cut-off start of a line (a reset in mid-line)."""
    deadline = time.monotonic() + timeout_s
    while True:
        line = read_line(fd, deadline)
        if line.startswith(prefix) or (anywhere and prefix in line):
            return line
        if seen is not None:
            seen.append(line)


def test_pty_bridge_and_reset(build_dir, tmp_path):
    """UART0 as a pseudo-terminal, paced to wall-clock time (what the ROS bridge tests use)."""
    link = tmp_path / "fw_tty"
    stream = tmp_path / "loop.bin"
    stream.write_bytes(rs.passes(RATE_HZ, 0.5, dwell_frames=10, count=1, lead_frames=0).data())
    proc = subprocess.Popen([str(build_dir / "fw_sim"), "--elf", str(build_dir / "camera_trigger.elf"),
                             "--pty", str(link), "--duration-s", "0", "--uart1-in", str(stream),
                             "--uart1-loop", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 10
        while not link.exists() and time.monotonic() < deadline:
            time.sleep(0.02)
        assert link.is_symlink(), "fw_sim did not create the pty link"
        fd = os.open(str(link), os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
        try:
            attrs = termios.tcgetattr(fd)
            attrs[0] = attrs[1] = attrs[3] = 0  # raw: no echo, no translation
            attrs[2] = termios.CS8 | termios.CREAD | termios.CLOCAL
            attrs[4] = attrs[5] = termios.B115200
            termios.tcsetattr(fd, termios.TCSANOW, attrs)
            assert read_line(fd, time.monotonic() + 10) == "HELLO camera_trigger 1.0.0"
            os.write(fd, b"PING\n")
            pong = expect_line(fd, "PONG ", 5)
            assert expect_line(fd, "OK ", 5) == "OK PING"
            # Paced: simulated time never runs ahead of wall-clock time (it may fall behind on a
            # loaded machine: simavr runs the ATmega2560 at about 1.2-2x real time when idle).
            w0 = time.monotonic()
            time.sleep(0.5)
            os.write(fd, b"PING\n")
            pong2 = expect_line(fd, "PONG ", 5)
            assert expect_line(fd, "OK ", 5) == "OK PING"
            wall_us = (time.monotonic() - w0) * 1e6
            dt_us = int(pong2.split()[1]) - int(pong.split()[1])
            assert 0 < dt_us <= wall_us + 50000, (pong, pong2, wall_us)
            # Shots flow over the pty (a blade every 0.5 s of simulated time).
            assert expect_line(fd, "EVT ", 10).endswith(" 1200 R")
            os.kill(proc.pid, signal.SIGUSR1)  # board reset (the DTR reset): HELLO, seq from 0
            expect_line(fd, "HELLO camera_trigger 1.0.0", 10, anywhere=True)
            assert expect_line(fd, "EVT ", 10).startswith("EVT 0 ")
        finally:
            os.close(fd)
    finally:
        proc.send_signal(signal.SIGTERM)
        rc = proc.wait(timeout=10)
    assert rc == 0, proc.stderr.read()
    assert not link.exists() and not link.is_symlink(), "the pty link was not removed"


# --- seeded prediction (SEED <t_us> <period_us>, docs/CONTRACTS.md section 6) -------------------
# The simulator's rotor (turbine_sim's make_rangefinder_stream) seen by the range finder on the
# real ELF; the host's seed comes from the rotor's kinematics (what the bridge computes from the
# rotor state), the truth of each passage from the stream's CSV (on-axis blade_present runs).
SEED_RPM = 15.0
SEED_RADIAL_M = 20.0
SEED_AIM_DEG = 90.0  # make_rangefinder_stream's default clock angle (3 o'clock from the front)
SEED_LAG_MS = 80
# The pulse leads the centre of each blade passage by the lag within this: the passage's centre
# trails the blade's pitch axis (the kinematic centre line the seed describes) by 0.2 chord
# (turbine_sim's blades: leading edge 0.3 chord ahead of the axis): 1.7 m * 0.2 * cos(15 deg) at
# 31.4 m/s = 10.5 ms here; plus the 4 ms frame grid, the UAV's vertical hover sway (0.1 m: 3 ms)
# and the micros() offset (< 1 ms, asserted).
SEED_LEAD_TOL_US = 20000


def seed_tolerance_pct():
    text = (FIRMWARE_DIR / "lib" / "trigger" / "config.h").read_text()
    return int(re.search(r"kSeedTolerancePct\s*=\s*(\d+)", text).group(1))


def seed_ttl_s():
    text = (FIRMWARE_DIR / "lib" / "trigger" / "config.h").read_text()
    return int(re.search(r"kSeedTtlMs\s*=\s*(\d+)", text).group(1)) * 1e-3


def rotor_stream(tmp_path, duration_s, rosrun):
    """make_rangefinder_stream's frames and the true passage centres (stream seconds)."""
    out, csv = tmp_path / "rotor.bin", tmp_path / "rotor.csv"
    subprocess.run([rosrun, "turbine_sim", "make_rangefinder_stream", "--distance-m", "12",
                    "--radial-m", str(SEED_RADIAL_M), "--rpm", str(SEED_RPM), "--duration-s",
                    str(duration_s), "--rate-hz", str(int(RATE_HZ)), "--out", str(out), "--csv",
                    str(csv), "--seed", "3", "--aim-angle-deg", str(SEED_AIM_DEG)],
                   check=True, capture_output=True, text=True)
    rows = [r.split(",") for r in csv.read_text().splitlines()[1:]]
    t = [float(r[0]) for r in rows]
    present = [r[3] == "1" for r in rows]
    centres, i = [], 0
    while i < len(present):
        if not present[i]:
            i += 1
            continue
        j = i
        while j < len(present) and present[j]:
            j += 1
        centres.append(0.5 * (t[i] + t[j - 1]))
        i = j
    return out.read_bytes(), centres


def kinematic_crossings(duration_s, blade_angle_at_start_deg=0.0):
    """Stream seconds at which a blade's centre line crosses the aim point: blade k at
    blade_angle_at_start + 120 k + 6 * rpm * t deg, clockwise from the front (CONTRACTS 4), the
    aim point at SEED_AIM_DEG on the same clock (paper_os1_64: blade 0 up at the start)."""
    w_deg_s = 6.0 * SEED_RPM
    first = ((SEED_AIM_DEG - blade_angle_at_start_deg) % 120.0) / w_deg_s
    period = 120.0 / w_deg_s
    out, t = [], first
    while t < duration_s:
        out.append(t)
        t += period
    return out, period


def seed_commands(seed_times_s, crossing0_s, period_s, error_s=0.0):
    """A host's SEED lines at the given sim times: each names the first seeded crossing at or
    after the send, in board time (micros() = simulated time, checked by the caller)."""
    cmds = []
    for t in seed_times_s:
        c0 = START_S + crossing0_s + error_s
        k = max(0, int((t - c0) // period_s) + 1) if t > c0 else 0
        c = c0 + k * period_s
        cmds.append((t, f"SEED {int(round(c * 1e6))} {int(round(period_s * 1e6))}"))
    return cmds


def micros_offset_us(res):
    """micros() minus simulated time, from each EVT line and its pin-8 rising edge."""
    offs = [e[1] - p[0] for e, p in zip(res.events(), res.pulses())]
    assert offs and max(offs) - min(offs) <= 20, offs
    return sum(offs) / len(offs)


def seeded_run(build_dir, tmp_path, data, cmds, end_s):
    cmds = with_keepalive([(0.1, "MODE P"), (0.11, f"LAG {SEED_LAG_MS}")] + cmds, end_s)
    res = run_sim(build_dir, tmp_path, data, cmds, duration_s=end_s)
    assert res.rc == 0, res.stderr
    return res


def test_seed_fires_at_the_first_pass_leading_the_blade_by_the_lag(build_dir, tmp_path):
    rosrun = rangefinder_stream_tool()
    if rosrun is None:
        pytest.skip("rosrun turbine_sim make_rangefinder_stream is not available")
    duration_s = 6.0
    data, centres = rotor_stream(tmp_path, duration_s, rosrun)
    crossings, period_s = kinematic_crossings(duration_s)
    assert len(centres) == len(crossings) >= 4, (centres, crossings)
    # The seed's kinematics agree with the simulator's blades (the chord offset: see the tol).
    for c, k in zip(centres, crossings):
        assert 0 <= c - k <= 0.016, (centres, crossings)
    end_s = START_S + duration_s
    # The host re-sends at 2 Hz from 0.2 s (before the stream starts) to the end.
    sends = [0.2 + 0.5 * i for i in range(int((end_s - 0.2) / 0.5) + 1)]
    res = seeded_run(build_dir, tmp_path, data,
                     seed_commands(sends, crossings[0], period_s), end_s)
    assert res.texts().count("OK SEED") == len(sends), res.texts()
    assert not any(t.startswith("SEED dropped") for t in res.texts()), res.texts()
    evts, pulses = res.events(), res.pulses()
    offset = micros_offset_us(res)
    assert abs(offset) < 1000, offset
    # One predictive shot per passage from the first on (no warm-up passes, no reactive shot).
    assert [e[3] for e in evts] == ["P"] * len(centres), evts
    leads = [(START_S + c) * 1e6 - rise for (rise, _), c in zip(pulses, centres)]
    print(f"seeded: {len(pulses)} shots, lead over the passage centre (lag {SEED_LAG_MS} ms): "
          + ", ".join(f"{x / 1000:.1f}" for x in leads) + f" ms; micros offset {offset:.0f} us")
    for lead in leads:
        assert abs(lead - SEED_LAG_MS * 1000) <= SEED_LEAD_TOL_US, (leads, SEED_LEAD_TOL_US)
    # Each shot ends before the blade's centre (the camera exposes at centre - lag + lag).
    assert all(abs(w - 30000) <= PULSE_TOL_US for _, w in pulses)


def test_wrong_seed_is_dropped_and_the_board_falls_back(build_dir, tmp_path):
    rosrun = rangefinder_stream_tool()
    if rosrun is None:
        pytest.skip("rosrun turbine_sim make_rangefinder_stream is not available")
    duration_s = 10.0
    data, centres = rotor_stream(tmp_path, duration_s, rosrun)
    crossings, period_s = kinematic_crossings(duration_s)
    error_s = -0.3 * period_s  # the host's phase is 0.3 periods early
    assert 0.3 * 100 > seed_tolerance_pct()
    end_s = START_S + duration_s
    # One seed, before the first passage (a host stops re-sending once the board drops it).
    res = seeded_run(build_dir, tmp_path, data,
                     seed_commands([0.3], crossings[0], period_s, error_s), end_s)
    texts = res.texts()
    drops = [t for t in texts if t.startswith("SEED dropped ")]
    assert len(drops) == 1, texts
    offset_us = int(drops[0].split()[2])
    assert abs(offset_us - 0.3 * period_s * 1e6) <= 20000, (drops, period_s)
    t_drop = [t for t, x in res.lines if x.startswith("SEED dropped ")][0]
    first_centre_us = (START_S + centres[0]) * 1e6
    assert first_centre_us < t_drop < first_centre_us + 300000, (t_drop, first_centre_us)
    evts, pulses = res.events(), res.pulses()
    modes = "".join(e[3] for e in evts)
    # One seeded shot at the wrong crossing before the first passage, then every passage fires
    # reactively until the board's own estimator has K = 4 periods (passages 0-4), then learned P.
    k_hist = int(re.search(r"kPeriodHistory\s*=\s*(\d+)",
                           (FIRMWARE_DIR / "lib/trigger/config.h").read_text()).group(1))
    n = len(centres)
    assert modes.startswith("P" + "R" * (k_hist + 1)), (modes, n)
    assert modes[1 + k_hist + 1:].count("R") == 0, modes
    wrong_c = (START_S + crossings[0] + error_s) * 1e6
    assert abs((wrong_c - SEED_LAG_MS * 1000) - pulses[0][0]) <= 1000, (pulses[0], wrong_c)
    print(f"wrong seed (0.3 period early): dropped {(t_drop - first_centre_us) / 1000:.0f} ms "
          f"after the first passage's centre, offset {offset_us} us; shots {modes}")


def test_expired_seed_stops_firing(build_dir, tmp_path):
    """Seeded once, never re-sent: seeded shots for kSeedTtlMs, then only the board's own
    (reactive) shots at the passages. And with no blade in the beam: nothing after it."""
    rosrun = rangefinder_stream_tool()
    if rosrun is None:
        pytest.skip("rosrun turbine_sim make_rangefinder_stream is not available")
    duration_s = 6.0
    data, centres = rotor_stream(tmp_path, duration_s, rosrun)
    crossings, period_s = kinematic_crossings(duration_s)
    end_s = START_S + duration_s
    t_seed = START_S + 0.2
    ttl_s = seed_ttl_s()
    res = seeded_run(build_dir, tmp_path, data,
                     seed_commands([t_seed], crossings[0], period_s), end_s)
    evts, pulses = res.events(), res.pulses()
    t_ok = [t for t, x in res.lines if x == "OK SEED"][0] * 1e-6
    before = [c for c in crossings if START_S + c - SEED_LAG_MS * 1e-3 < t_ok + ttl_s]
    after = [c for c in centres if START_S + c - SEED_LAG_MS * 1e-3 >= t_ok + ttl_s]
    assert before and len(after) >= 2, (before, after)
    modes = "".join(e[3] for e in evts)
    assert modes == "P" * len(before) + "R" * len(after), (modes, before, after)
    for (rise, _), c in zip(pulses[len(before):], after):  # reactive: after the entry
        assert 0 < rise - (START_S + c) * 1e6 + 40000 < 40000, (rise, c)
    # The sky: no blade in the beam at all. Seeded shots while the seed lives, then none.
    sky = rs.Stream(RATE_HZ)
    sky.clear(int(duration_s * RATE_HZ))
    res2 = seeded_run(build_dir, tmp_path, sky.data(),
                      seed_commands([t_seed], crossings[0], period_s) + [(end_s - 0.05, "STATUS")],
                      end_s)
    rises = [r for r, _ in res2.pulses()]
    assert len(rises) == len(before), (rises, before)
    assert all(r < (t_ok + ttl_s) * 1e6 for r in rises)
    status = [x for x in res2.texts() if x.startswith("STATUS ")]
    assert status and status[0].endswith(" seed=0"), status
    print(f"expired seed: {len(before)} seeded shots within {ttl_s:.1f} s, then {len(after)} "
          f"reactive; sky: {len(rises)} shots, none after the expiry")
