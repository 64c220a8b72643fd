"""Time parametrization, sampling and the frame change of the inspection trajectory."""
import math
from dataclasses import dataclass, field, replace
from typing import List

import numpy as np

from . import safety
from .planner import Planner, Station, yaw_pitch_towards
from .timing import Trapezoid


@dataclass
class Trajectory:
    """Samples every ``output_dt`` seconds (plus the final instant), in ``frame``.

    Arrays have one row per sample. ``yaw`` is unwrapped (rad); ``quat`` is (x, y, z, w) of the
    body yaw; ``gimbal_pitch`` is rad, 0 horizontal, negative = looking down.
    """

    frame: str
    t: np.ndarray
    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    yaw: np.ndarray
    yaw_rate: np.ndarray
    gimbal_pitch: np.ndarray
    station_id: np.ndarray
    side: np.ndarray
    level: np.ndarray
    radial_m: np.ndarray
    dwell_s: np.ndarray
    stations: List[Station] = field(default_factory=list)
    lines: dict = field(default_factory=dict)
    safety: object = None

    @property
    def quat(self):
        return yaw_to_quat(self.yaw)

    @property
    def duration(self):
        return float(self.t[-1])

    def path_length(self):
        return float(np.linalg.norm(np.diff(self.pos, axis=0), axis=1).sum())


def yaw_to_quat(yaw):
    yaw = np.asarray(yaw, dtype=float)
    return np.stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)],
                    axis=-1)


def quat_multiply(q1, q2):
    """Hamilton product of (x, y, z, w) quaternions."""
    x1, y1, z1, w1 = q1
    x2, y2, z2, w2 = q2
    return np.array([w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2])


def quat_about_axis(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.append(axis * math.sin(angle / 2), math.cos(angle / 2))


def matrix_to_yaw(T):
    return math.atan2(T[1, 0], T[0, 0])


def pose4_to_matrix(x, y, z, yaw):
    """T_world_turbine of the 4-DoF turbine pose [x, y, z, yaw] (docs/CONTRACTS.md section 1)."""
    c, s = math.cos(yaw), math.sin(yaw)
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = [x, y, z]
    return T


def quat_to_matrix(qx, qy, qz, qw):
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if not n > 0 or not math.isfinite(n):
        raise ValueError("invalid quaternion")
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _time_parametrize(pieces, inspection):
    a_max, v_max = inspection.a_max, inspection.v_max
    for p in pieces:
        if p.kind == "hold":
            p.duration = p.dwell_s
            continue
        d = np.diff(p.points, axis=0)
        p.arclen = np.concatenate([[0.0], np.cumsum(np.linalg.norm(d, axis=1))])
        s = p.arclen
        # Curvature from the dense geometry: |d2P/ds2| of the arc-length parametrized curve.
        p.tangent = np.gradient(p.points, s, axis=0)
        p.curvature_vec = np.gradient(p.tangent, s, axis=0)
        curv = np.linalg.norm(p.curvature_vec, axis=1)
        k_max = float(curv[2:-2].max()) if len(curv) > 4 else 0.0
        if k_max > 1e-4:
            # Split the budget: tangential and centripetal each a_max/sqrt(2), so |a| <= a_max.
            a_t = a_max / math.sqrt(2)
            v = min(v_max, math.sqrt(a_t / k_max))
        else:
            a_t, v = a_max, v_max
        p.profile = Trapezoid(float(s[-1]), v, a_t)
        p.duration = p.profile.duration
        p.yaw, p.pitch = yaw_pitch_towards(p.points, p.targets)


def _sample(pieces, inspection, stations, lines):
    starts = np.concatenate([[0.0], np.cumsum([p.duration for p in pieces])])
    total = starts[-1]
    n = int(math.floor(total / inspection.output_dt + 1e-9)) + 1
    t = np.arange(n) * inspection.output_dt
    if total - t[-1] > 1e-9:
        t = np.append(t, total)
    N = len(t)
    pos, vel, acc = np.zeros((N, 3)), np.zeros((N, 3)), np.zeros((N, 3))
    yaw, yaw_rate, pitch = np.zeros(N), np.zeros(N), np.zeros(N)
    sid = np.full(N, -1, dtype=int)
    side = np.empty(N, dtype=object)
    level = np.empty(N, dtype=object)
    radial, dwell = np.zeros(N), np.zeros(N)
    k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(pieces) - 1)
    yaw_prev = None
    for j, p in enumerate(pieces):
        m = np.nonzero(k == j)[0]
        if p.kind == "hold":
            y, pt = yaw_pitch_towards(p.points, p.targets)
            pos[m] = p.points[0]
            yaw_j = np.full(len(m), y[0])
            pitch[m] = pt[0]
            sid[m] = p.station_id
            radial[m] = p.radial[0]
            dwell[m] = p.dwell_s
            side[m], level[m] = p.side, p.level
        else:
            s, sd, sdd = p.profile.evaluate(t[m] - starts[j])
            for c in range(3):
                pos[m, c] = np.interp(s, p.arclen, p.points[:, c])
                tc = np.interp(s, p.arclen, p.tangent[:, c])
                kc = np.interp(s, p.arclen, p.curvature_vec[:, c])
                vel[m, c] = sd * tc
                acc[m, c] = sdd * tc + sd ** 2 * kc
            yaw_j = np.interp(s, p.arclen, p.yaw)
            dyaw = np.gradient(p.yaw, p.arclen)
            yaw_rate[m] = np.interp(s, p.arclen, dyaw) * sd
            pitch[m] = np.interp(s, p.arclen, p.pitch)
            radial[m] = np.interp(s, p.arclen, p.radial)
            side[m], level[m] = p.side, p.level
        if len(m):
            # keep the yaw continuous across pieces (unwrap against the previous sample)
            if yaw_prev is not None:
                yaw_j = yaw_j + 2 * math.pi * round((yaw_prev - yaw_j[0]) / (2 * math.pi))
            yaw[m] = yaw_j
            yaw_prev = yaw_j[-1]
    return Trajectory("turbine", t, pos, vel, acc, yaw, yaw_rate, pitch, sid, side, level, radial,
                      dwell, stations, lines)


def generate(turbine, inspection):
    """The checked inspection trajectory in the turbine frame.

    Raises params.InfeasibleParameters for bad or infeasible parameters and
    safety.SafetyViolation if the result does not keep the clearances (never returned then).
    """
    planner = Planner(turbine, inspection)
    pieces, stations, lines = planner.plan()
    _time_parametrize(pieces, inspection)
    traj = _sample(pieces, inspection, stations, lines)
    traj.safety = safety.check(turbine, inspection, traj.pos, traj.t)
    return traj


def transformed(traj, T_world_turbine, frame="world"):
    """The same trajectory expressed in ``frame``: p_world = T_world_turbine * p_turbine.

    Only rotations about z keep yaw-only orientations; the contract's turbine pose is 4-DoF.
    """
    T = np.asarray(T_world_turbine, dtype=float)
    Rm, tr = T[:3, :3], T[:3, 3]
    dyaw = math.atan2(Rm[1, 0], Rm[0, 0])
    stations = [replace(s, position=Rm @ s.position + tr, yaw=s.yaw + dyaw) for s in traj.stations]
    out = replace(traj, frame=frame, pos=traj.pos @ Rm.T + tr, vel=traj.vel @ Rm.T,
                  acc=traj.acc @ Rm.T, yaw=traj.yaw + dyaw, stations=stations)
    return out


def station_rows(station_id):
    """(first_row, last_row) of every station's hold, in flight order: the runs of consecutive rows
    with the same station_id >= 0 (station_id -1 marks moving rows, docs/CONTRACTS.md; the CSV's
    and Trajectory's column alike)."""
    sid = np.asarray(station_id, int)
    out, k, n = [], 0, len(sid)
    while k < n:
        if sid[k] < 0:
            k += 1
            continue
        j = k
        while j + 1 < n and sid[j + 1] == sid[k]:
            j += 1
        out.append((k, j))
        k = j + 1
    return out
