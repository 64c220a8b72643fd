"""Range finder + trigger firmware at one station.

The gimbal's range-finder stream comes from turbine_sim's `make_rangefinder_stream` (the
simulator's own range-finder model: footprint, noise, dropouts, Benewake frames), with the rotor
phase of the station's arrival time written into a scenario overlay. The shutter pulses come from
the REAL firmware ELF running in simavr (`fw_sim`), fed from that file (no pty), with the distance
window the trigger bridge would send (expected blade distance +- slab + margin).
"""
import math
import os
import subprocess
from dataclasses import dataclass, field
from typing import List

import numpy as np


class FirmwareUnavailable(RuntimeError):
    pass


@dataclass
class StationGeometry:
    """Gimbal ray of a station against the swept disc (turbine frame quantities)."""
    hits: bool
    reason: str
    distance_m: float       # along the ray to the disc mid-plane
    radial_m: float         # where the ray meets the disc, from the hub centre
    aim_angle_deg: float    # clock angle of that point: 0 = up, 90 = toward turbine +y
    cos_incidence: float    # |ray . rotor axis|
    front_side: bool


def station_geometry(turbine, T_world_turbine, T_world_base, gimbal_pitch_rad, tagging):
    """The gimbal ray (camera_trigger's geometry core: `tagging.gimbal_ray`/`intersect_disc`)."""
    origin, direction = tagging.gimbal_ray(T_world_base, [0.0, 0.0, 0.0], 0.0, gimbal_pitch_rad)
    hit = tagging.intersect_disc(turbine, T_world_turbine, origin, direction)
    d_t = np.asarray(T_world_turbine)[:3, :3].T @ (direction / np.linalg.norm(direction))
    cos_inc = abs(float(d_t @ turbine.axis()))
    return StationGeometry(bool(hit.hits), hit.reason, float(hit.distance_m), float(hit.radial_m),
                           math.degrees(hit.blade_angle_rad) if math.isfinite(hit.blade_angle_rad)
                           else float("nan"), cos_inc, bool(hit.front_side))


def trigger_window_cm(distance_m, cos_incidence, rotor_width_m, margin_m=2.0, sensor_min_m=0.3,
                      sensor_max_m=40.0):
    """[min, max] cm the bridge would send with `WIN`: the slab seen along the ray +- margin."""
    if not (math.isfinite(distance_m) and distance_m > 0 and 0 < cos_incidence <= 1.0):
        raise ValueError("no window for distance %r m, incidence cos %r" % (distance_m, cos_incidence))
    half = rotor_width_m / 2.0 / cos_incidence + margin_m
    lo = max(sensor_min_m, distance_m - half)
    hi = min(sensor_max_m, distance_m + half)
    if not lo < hi:
        raise ValueError("blade at %.2f m is outside the range finder's %.1f-%.1f m"
                         % (distance_m, sensor_min_m, sensor_max_m))
    return int(math.floor(lo * 100)), int(math.ceil(hi * 100))


def write_scenario_overlay(path, base_scenario, blade_angle_deg):
    """A turbine_sim scenario file = base + the rotor phase at the stream's t = 0."""
    with open(path, "w") as f:
        f.write("base: %s\nturbine:\n  blade_angle_at_start_deg: %.6f\n"
                % (base_scenario, blade_angle_deg % 360.0))


def make_stream(tool, scenario_file, geometry: StationGeometry, rpm, duration_s, out_bin, out_csv,
                seed, rate_hz=250.0):
    cmd = [tool, "--scenario", scenario_file, "--distance-m", "%.4f" % geometry.distance_m,
           "--radial-m", "%.4f" % geometry.radial_m, "--rpm", "%.4f" % rpm,
           "--duration-s", "%.3f" % duration_s, "--rate-hz", "%.1f" % rate_hz,
           "--aim-angle-deg", "%.3f" % geometry.aim_angle_deg, "--out", out_bin, "--csv", out_csv,
           "--seed", str(int(seed))]
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if res.returncode != 0:
        raise RuntimeError("make_rangefinder_stream failed (%d): %s" % (res.returncode,
                                                                        res.stderr.strip()))
    return res.stderr.strip().splitlines()[-1] if res.stderr.strip() else ""


def read_stream_csv(path):
    """t_s, distance_m, strength, blade_present columns as numpy arrays."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {k: np.atleast_1d(data[k]) for k in data.dtype.names}


@dataclass
class Pulse:
    seq: int
    board_time_us: int
    distance_cm: int
    mode: str
    t_sim_s: float  # simulated time (s since power-on) of the pin-8 rising edge


@dataclass
class FirmwareRun:
    pulses: List[Pulse] = field(default_factory=list)
    status: str = ""
    errors: List[str] = field(default_factory=list)
    backend: str = ""  # "simavr" (the AVR ELF in fw_sim) or "host" (lib/trigger built for the host)
    lines: List = field(default_factory=list)  # every board line: (t_us simulated, text)
    pings_s: List[float] = field(default_factory=list)  # simulated send times of the PINGs


def parse_uart0(lines):
    """EVT lines (with their simulated time) and the last STATUS / ERR lines of fw_sim's
    --uart0-out file (`<t_us> <line>`)."""
    evts, status, errors = [], "", []
    for raw in lines:
        parts = raw.strip().split(" ", 1)
        if len(parts) != 2 or not parts[0].isdigit():
            continue
        t_us, line = int(parts[0]), parts[1]
        tok = line.split()
        if tok and tok[0] == "EVT" and len(tok) == 5 and tok[1].isdigit():
            evts.append((t_us, int(tok[1]), int(tok[2]), int(tok[3]), tok[4]))
        elif tok and tok[0] == "STATUS":
            status = line
        elif tok and tok[0] == "ERR":
            errors.append(line)
    return evts, status, errors


def parse_pin8(path):
    rises = []
    with open(path) as f:
        next(f, None)
        for row in f:
            t, level = row.strip().split(",")
            if int(level) == 1:
                rises.append(int(t))
    return rises


def firmware_command(backend, fw_sim, elf, fw_host):
    """The harness command prefix for a backend: "simavr" (fw_sim + the ELF), "host" (fw_host:
    firmware/lib/trigger compiled for the host) or "auto" (simavr if available, else host)."""
    sim_ok = bool(fw_sim and os.path.isfile(fw_sim) and elf and os.path.isfile(elf))
    host_ok = bool(fw_host and os.path.isfile(fw_host))
    if backend not in ("auto", "simavr", "host"):
        raise ValueError("firmware backend must be auto, simavr or host, got %r" % backend)
    if backend in ("auto", "simavr") and sim_ok:
        return "simavr", [fw_sim, "--elf", elf]
    if backend in ("auto", "host") and host_ok:
        return "host", [fw_host]
    raise FirmwareUnavailable(
        "no firmware harness for backend %s: fw_sim '%s' / ELF '%s'%s, fw_host '%s'%s "
        "(make -C firmware all sim; build turbine_inspection)"
        % (backend, fw_sim, elf, "" if sim_ok else " missing", fw_host,
           "" if host_ok else " missing"))


# The trigger bridge's default ping period (camera_trigger/config/trigger_bridge.yaml ping_period_s).
PING_PERIOD_S = 1.0


def host_schedule(window_cm, duration_s, uart1_start_s=0.5, extra=()):
    """The host lines of a station, `(t_s simulated, line)` in time order: as the bridge does at a
    station, the window for the expected blade distance, then ARM, then a PING every
    PING_PERIOD_S (the bridge's clock-mapping round trip, which is also the keep-alive of the
    firmware's host-silence watchdog: without it the board disarms itself), STATUS at the end;
    `extra` lines (LAG, MODE, SEED) merged in. Lines closer than 10 ms are spaced out (in the
    order given) so that none is sent while the previous one is still on the wire."""
    lines = [(uart1_start_s - 0.3, "WIN %d %d" % (window_cm[0], window_cm[1])),
             (uart1_start_s - 0.2, "ARM")]
    t = uart1_start_s - 0.2 + PING_PERIOD_S
    while t < uart1_start_s + duration_s:
        lines.append((t, "PING"))
        t += PING_PERIOD_S
    lines += list(extra)
    lines.append((uart1_start_s + duration_s, "STATUS"))
    lines = sorted(enumerate(lines), key=lambda kl: (kl[1][0], kl[0]))
    out, last = [], -1.0
    for _, (t, line) in lines:
        t = max(t, last + 0.01)
        out.append((t, line))
        last = t
    return out


def run_firmware(fw_sim, elf, stream_bin, window_cm, duration_s, workdir, uart1_start_s=0.5,
                 rate_hz=250.0, fw_host=None, backend="auto", extra_host_lines=(), tag=""):
    """The firmware on that stream (the real ELF in simavr, or its library built for the host);
    the shutter pulses (pin 8 rising edges paired with the EVT lines in order). extra_host_lines:
    `(t_s simulated, line)` sent besides the station's own (host_schedule); tag: a suffix of the
    work files (a second run on the same stream)."""
    name, prefix = firmware_command(backend, fw_sim, elf, fw_host)
    cmds = os.path.join(workdir, "uart0_in%s.txt" % tag)
    schedule = host_schedule(window_cm, duration_s, uart1_start_s, extra_host_lines)
    with open(cmds, "w") as f:
        for t, line in schedule:
            f.write("%.4f %s\n" % (t, line))
    out0 = os.path.join(workdir, "uart0_out%s.txt" % tag)
    pin8 = os.path.join(workdir, "pin8%s.csv" % tag)
    cmd = prefix + ["--uart1-in", stream_bin, "--uart1-rate-hz", "%.1f" % rate_hz,
                    "--uart1-start-s", "%.3f" % uart1_start_s, "--uart0-in", cmds,
                    "--uart0-out", out0, "--pin8-csv", pin8, "--duration-s",
                    "%.3f" % (uart1_start_s + duration_s + 0.1)]
    if name == "simavr":
        cmd.append("--quiet")
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if res.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (os.path.basename(prefix[0]), res.returncode,
                                                   res.stderr.strip()))
    with open(out0) as f:
        raw = f.readlines()
    evts, status, errors = parse_uart0(raw)
    rises = parse_pin8(pin8)
    run = FirmwareRun(status=status, errors=errors, backend=name,
                      pings_s=[t for t, line in schedule if line == "PING"])
    for r in raw:
        parts = r.strip().split(" ", 1)
        if len(parts) == 2 and parts[0].isdigit():
            run.lines.append((int(parts[0]), parts[1]))
    # one EVT per rising edge, in order; an EVT still queued at the end has no line yet
    for k, t_rise in enumerate(rises):
        e = evts[k] if k < len(evts) else None
        run.pulses.append(Pulse(seq=e[1] if e else k, board_time_us=e[2] if e else -1,
                                distance_cm=e[3] if e else -1, mode=e[4] if e else "R",
                                t_sim_s=t_rise / 1e6))
    return run
