"""The demo's UAV, ROS-free: an emulator of the LARICS `uav_ros_tracker` TOPP tracker and a
multirotor model that follows its reference with limited velocity and acceleration, a tracking
lag and wind gusts.

TOPP tracker, as its source (scripts/topp_tracker.py, topp_ros generate_toppra_trajectory.py)
behaves:
- status `OFF` without a carrot reference (here: before the initial pose), `ACCEPT` with nothing
  to play, `WAIT` holding a trajectory until enabled when `request_permission` is set, `ACTIVE`
  while playing;
- a new trajectory (or a pose, as a one-point trajectory) REPLACES the one playing: the path
  starts with points every 1 m from the current reference to the first point, the waypoints are
  re-timed from rest to rest under velocity / acceleration limits (TOPP-RA; here the time-optimal
  speed profile along the polyline under the same per-axis velocity limits, a scalar
  acceleration limit and the curvature limit), `time_from_start` of the input is IGNORED,
  repeated points add nothing (a dwell cannot be expressed), and the result is sampled at
  `sampling_frequency`; an empty trajectory or `reset` clears it; a new trajectory clears the
  permission;
- one point is popped per 1/`sampling_frequency` s as the new reference.

UAV model (defaults: a 5 kg multirotor): a PID position loop on the reference (feed-forward of the
reference velocity) whose acceleration command is limited, passes a first-order lag (attitude
response) and adds the aerodynamic drag of the air speed; the velocity is limited. Wind: a mean
wind plus discrete (1 - cos) gusts and Ornstein-Uhlenbeck turbulence, seeded.
"""
import math
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ToppParams:
    sampling_frequency: float = 100.0  # Hz, points popped per second
    request_permission: bool = False
    velocity: tuple = (2.0, 2.0, 2.0)  # m/s per axis (x, y, z)
    acceleration: float = 1.0  # m/s^2 (scalar, applied along the path and across it)
    approach_resolution_m: float = 1.0  # m, spacing of the points from the reference to the first

    def problems(self):
        out = []
        if not self.sampling_frequency > 0:
            out.append("sampling_frequency must be > 0")
        if len(self.velocity) != 3 or not all(v > 0 for v in self.velocity):
            out.append("velocity must be three values > 0 (m/s, x y z)")
        if not self.acceleration > 0:
            out.append("acceleration must be > 0")
        if not self.approach_resolution_m > 0:
            out.append("approach_resolution_m must be > 0")
        return out


GRID_M = 0.05  # m, resolution of the emulator's speed profile


def retime(points, yaws, vel_axis, a_max, f):
    """Rest-to-rest, time-optimal speed along the polyline (forward/backward passes), sampled at
    1/f. Returns (positions (M,3), yaws (M,), velocities (M,3))."""
    p = np.asarray(points, float)
    y = np.unwrap(np.asarray(yaws, float))
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9])
    p, y = p[keep], y[keep]
    if len(p) < 2:
        return p[-1:].copy(), y[-1:].copy(), np.zeros((1, 3))
    # the speed profile on a fine grid along the path (TOPP-RA: n_gridpoints)
    s0 = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    grid = np.union1d(s0, np.arange(0.0, s0[-1], GRID_M))
    p = np.stack([np.interp(grid, s0, p[:, c]) for c in range(3)], axis=1)
    y = np.interp(grid, s0, y)
    # a knot a rounding error off a grid point survives union1d as a ~0 m segment: drop it (its
    # tangent would be 0/0 and the whole retiming NaN)
    keep = np.concatenate([[True], np.linalg.norm(np.diff(p, axis=0), axis=1) > 1e-9])
    p, y = p[keep], y[keep]
    if len(p) < 2:
        return p[-1:].copy(), y[-1:].copy(), np.zeros((1, 3))
    d = np.diff(p, axis=0)
    ds = np.linalg.norm(d, axis=1)
    s = np.concatenate([[0.0], np.cumsum(ds)])
    tang = d / ds[:, None]
    # speed limit at the points: per-axis velocity, curvature (turn angle over the mean length)
    t_pt = np.vstack([tang[:1], (tang[:-1] + tang[1:]) / 2, tang[-1:]])
    vlim = np.full(len(p), np.inf)
    for c in range(3):
        with np.errstate(divide="ignore"):
            vlim = np.minimum(vlim, vel_axis[c] / np.maximum(np.abs(t_pt[:, c]), 1e-9))
    if len(tang) > 1:
        cosang = np.clip(np.sum(tang[:-1] * tang[1:], axis=1), -1.0, 1.0)
        kappa = np.arccos(cosang) / np.maximum((ds[:-1] + ds[1:]) / 2, 1e-9)
        vlim[1:-1] = np.minimum(vlim[1:-1], np.sqrt(a_max / np.maximum(kappa, 1e-12)))
    v = vlim.copy()
    v[0] = v[-1] = 0.0
    for i in range(1, len(p)):
        v[i] = min(v[i], math.sqrt(v[i - 1] ** 2 + 2 * a_max * ds[i - 1]))
    for i in range(len(p) - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] ** 2 + 2 * a_max * ds[i]))
    vm = np.maximum((v[:-1] + v[1:]) / 2, 1e-6)
    t = np.concatenate([[0.0], np.cumsum(ds / vm)])
    tt = np.arange(0.0, t[-1], 1.0 / f)
    tt = np.append(tt, t[-1])
    s_t = np.interp(tt, t, s)
    pos = np.stack([np.interp(s_t, s, p[:, c]) for c in range(3)], axis=1)
    yaw = np.interp(s_t, s, y)
    spd = np.interp(tt, t, v)
    seg = np.clip(np.searchsorted(s, s_t, side="right") - 1, 0, len(tang) - 1)
    vel = tang[seg] * spd[:, None]
    return pos, yaw, vel


class ToppEmulator:
    def __init__(self, params: ToppParams):
        bad = params.problems()
        if bad:
            raise ValueError("invalid TOPP emulator parameters: " + "; ".join(bad))
        self.p = params
        self.ref_pos = None  # the carrot: the current reference
        self.ref_yaw = 0.0
        self.ref_vel = np.zeros(3)
        self.queue_pos = np.zeros((0, 3))
        self.queue_yaw = np.zeros(0)
        self.queue_vel = np.zeros((0, 3))
        self.head = 0
        self.enabled = False
        self.t_next = None
        self.received = 0

    def set_reference(self, pos, yaw):
        self.ref_pos, self.ref_yaw = np.asarray(pos, float).copy(), float(yaw)

    @property
    def remaining(self):
        return len(self.queue_pos) - self.head

    def status(self):
        if self.ref_pos is None:
            return "OFF"
        if self.remaining <= 0:
            return "ACCEPT"
        if self.p.request_permission and not self.enabled:
            return "WAIT"
        return "ACTIVE"

    def reset(self):
        self.queue_pos, self.queue_yaw = np.zeros((0, 3)), np.zeros(0)
        self.queue_vel, self.head = np.zeros((0, 3)), 0
        self.ref_vel = np.zeros(3)

    def enable(self, on):
        self.enabled = bool(on)

    def input_trajectory(self, positions, yaws):
        """A new trajectory (N >= 0 points): replaces whatever is playing."""
        self.received += 1
        positions = np.asarray(positions, float).reshape(-1, 3)
        if len(positions) == 0:
            self.reset()
            return "empty trajectory: reset"
        if self.ref_pos is None:
            self.reset()
            return "trajectory received but no reference (OFF): dropped"
        start, end = self.ref_pos, positions[0]
        dist = float(np.linalg.norm(end - start))
        n = int(round(dist / self.p.approach_resolution_m))
        lam = np.linspace(0.0, 1.0, n, endpoint=False) if n > 0 else np.zeros(1)
        yaw0 = self.ref_yaw
        yaw1 = yaws[0] + 2 * math.pi * round((yaw0 - yaws[0]) / (2 * math.pi))
        pts = np.vstack([start + lam[:, None] * (end - start), positions])
        yw = np.concatenate([yaw0 + lam * (yaw1 - yaw0), np.asarray(yaws, float)])
        pos, yaw, vel = retime(pts, yw, self.p.velocity, self.p.acceleration,
                               self.p.sampling_frequency)
        self.queue_pos, self.queue_yaw, self.queue_vel, self.head = pos, yaw, vel, 0
        self.enabled = False
        return "%d points -> %d samples (%.1f s)" % (len(positions), len(pos),
                                                      len(pos) / self.p.sampling_frequency)

    def step(self, now):
        """Pop the points due by `now` (s). Returns the reference (pos, yaw, vel)."""
        period = 1.0 / self.p.sampling_frequency
        if self.t_next is None:
            self.t_next = now
        while self.t_next <= now:
            self.t_next += period
            if self.status() == "ACTIVE":
                i = self.head
                self.ref_pos = self.queue_pos[i].copy()
                self.ref_yaw = float(self.queue_yaw[i])
                self.ref_vel = self.queue_vel[i].copy()
                self.head += 1
                if self.remaining <= 0:
                    self.ref_vel = np.zeros(3)
            elif self.remaining <= 0:
                self.ref_vel = np.zeros(3)
        return self.ref_pos, self.ref_yaw, self.ref_vel


@dataclass
class UavParams:
    mass_kg: float = 5.0
    drag_area_m2: float = 0.25  # Cd x A, m^2 (frame, arms, payload)
    air_density: float = 1.225  # kg/m^3
    kp: float = 2.0  # 1/s^2, position gain
    kd: float = 2.6  # 1/s, velocity gain
    ki: float = 0.35  # 1/s^3, integral gain (wind compensation)
    lag_s: float = 0.25  # s, first-order lag of the acceleration (attitude response)
    a_max: float = 4.0  # m/s^2, commanded acceleration limit (~22 deg tilt)
    v_max: float = 5.0  # m/s, velocity limit
    yaw_rate_max: float = 1.0  # rad/s
    wind_mean_mps: tuple = (0.0, 0.0, 0.0)  # m/s, world
    gust_amplitude_mps: float = 5.0  # m/s, peak of a discrete gust
    gust_duration_s: tuple = (2.0, 6.0)  # s, uniform range of a gust's length
    gust_interval_s: tuple = (4.0, 12.0)  # s, uniform range between gust starts
    turbulence_sigma_mps: float = 0.5  # m/s, OU turbulence per horizontal axis
    turbulence_tau_s: float = 2.0  # s, OU correlation time
    seed: int = 1

    def problems(self):
        out = []
        for k in ("mass_kg", "drag_area_m2", "air_density", "kp", "kd", "lag_s", "a_max",
                  "v_max", "yaw_rate_max", "turbulence_tau_s"):
            if not getattr(self, k) > 0:
                out.append("%s must be > 0" % k)
        for k in ("ki", "gust_amplitude_mps", "turbulence_sigma_mps"):
            if not getattr(self, k) >= 0:
                out.append("%s must be >= 0" % k)
        for k in ("gust_duration_s", "gust_interval_s"):
            lo, hi = getattr(self, k)
            if not 0 < lo <= hi:
                out.append("%s must be [lo, hi] with 0 < lo <= hi" % k)
        return out


class Wind:
    def __init__(self, p: UavParams):
        self.p = p
        self.rng = np.random.default_rng(p.seed)
        self.turb = np.zeros(3)
        self.gust_t0 = float(self.rng.uniform(*p.gust_interval_s))
        self.gust_len = float(self.rng.uniform(*p.gust_duration_s))
        self.gust_dir = self._dir()
        self.t = 0.0

    def _dir(self):
        a = self.rng.uniform(0, 2 * math.pi)
        return np.array([math.cos(a), math.sin(a), 0.0])

    def step(self, dt):
        p = self.p
        self.t += dt
        k = math.exp(-dt / p.turbulence_tau_s)
        noise = self.rng.standard_normal(3) * p.turbulence_sigma_mps * math.sqrt(1 - k * k)
        noise[2] *= 0.3
        self.turb = k * self.turb + noise
        g = np.zeros(3)
        if self.t >= self.gust_t0:
            x = (self.t - self.gust_t0) / self.gust_len
            if x <= 1.0:
                g = self.gust_dir * p.gust_amplitude_mps * 0.5 * (1 - math.cos(2 * math.pi * x))
            else:
                self.gust_t0 = self.t + float(self.rng.uniform(*p.gust_interval_s))
                self.gust_len = float(self.rng.uniform(*p.gust_duration_s))
                self.gust_dir = self._dir()
        return np.asarray(p.wind_mean_mps, float) + self.turb + g


class UavModel:
    def __init__(self, p: UavParams, pos, yaw):
        bad = p.problems()
        if bad:
            raise ValueError("invalid UAV model parameters: " + "; ".join(bad))
        self.p = p
        self.pos = np.asarray(pos, float).copy()
        self.vel = np.zeros(3)
        self.acc = np.zeros(3)
        self.integ = np.zeros(3)
        self.yaw = float(yaw)
        self.wind = Wind(p)
        self.air = np.zeros(3)

    def step(self, dt, ref_pos, ref_vel, ref_yaw):
        p = self.p
        e = ref_pos - self.pos
        self.integ = np.clip(self.integ + e * dt, -2.0, 2.0)
        a_cmd = p.kp * e + p.kd * (ref_vel - self.vel) + p.ki * self.integ
        n = np.linalg.norm(a_cmd)
        if n > p.a_max:
            a_cmd *= p.a_max / n
        # attitude lag: the thrust vector follows the command with time constant lag_s
        self.acc += (a_cmd - self.acc) * min(1.0, dt / p.lag_s)
        w = self.wind.step(dt)
        self.air = w
        rel = w - self.vel
        drag = 0.5 * p.air_density * p.drag_area_m2 * np.linalg.norm(rel) * rel / p.mass_kg
        self.vel += (self.acc + drag) * dt
        sp = np.linalg.norm(self.vel)
        if sp > p.v_max:
            self.vel *= p.v_max / sp
        self.pos += self.vel * dt
        dy = math.remainder(ref_yaw - self.yaw, 2 * math.pi)
        self.yaw += max(-p.yaw_rate_max * dt, min(p.yaw_rate_max * dt, 2.0 * dy * dt))
        return self.pos


class SimulatedUav:
    """Tracker emulator + model, stepped on one clock (dt_max substeps)."""

    def __init__(self, topp: ToppParams, uav: UavParams, pos, yaw, dt_max=0.01):
        self.tracker = ToppEmulator(topp)
        self.tracker.set_reference(pos, yaw)
        self.model = UavModel(uav, pos, yaw)
        self.dt_max = dt_max
        self.t = None

    def step(self, now):
        if self.t is None:
            self.t = now
        while self.t < now - 1e-12:
            dt = min(self.dt_max, now - self.t)
            self.t += dt
            rp, ry, rv = self.tracker.step(self.t)
            self.model.step(dt, rp, rv, ry)
        return self.model.pos
