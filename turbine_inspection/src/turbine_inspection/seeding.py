"""Seeded prediction at a simulated station (issue 15, docs/CONTRACTS.md 6 "Seeded prediction"),
ROS-free: the rotor state from the LiDAR (turbine_matching/RotorState) and the station's aim point
give the blade-centre crossing times at the aim point; mapped into the board's clock they become
the `SEED <t_us> <period_us>` lines the simulated station sends, as camera_trigger's bridge does.
And the figures of the report: predicted vs observed passes, the blade's offset from the image
centre at the exposure instant (pulse + shutter lag).

Conventions. RotorState: angular velocity about +x of the rotor (right-hand rule, the usual
clockwise-from-the-front turn is negative), blade azimuth modulo 120 deg from the rotor plane's
"up", growing about +x, i.e. toward turbine -y. The aim point's clock angle (camera_trigger
tagging, turbine_sim): 0 = up, growing toward turbine +y. So azimuth = -clock angle.
"""
import math
from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from .camera import camera_axes, project

BLADE_PITCH_RAD = 2.0 * math.pi / 3.0  # three blades


@dataclass
class RotorEstimate:
    """turbine_matching/RotorState, in the mission's time (s since the mission's time origin)."""
    stamp_s: float
    valid: bool
    angular_velocity_rad_s: float
    blade_azimuth_rad: float
    angular_velocity_std_rad_s: float = 0.0
    blade_azimuth_std_rad: float = 0.0
    blade_observations: int = 0

    def azimuth_at(self, t_s):
        return self.blade_azimuth_rad + self.angular_velocity_rad_s * (t_s - self.stamp_s)


def aim_azimuth_rad(aim_angle_deg):
    """The aim point's clock angle (deg, 0 up, toward turbine +y) as a RotorState azimuth."""
    return (-math.radians(aim_angle_deg)) % (2.0 * math.pi)


def pass_period_s(est: RotorEstimate):
    w = abs(est.angular_velocity_rad_s)
    return BLADE_PITCH_RAD / w if w > 0 else float("inf")


def next_crossing_s(est: RotorEstimate, aim_az_rad, t_s):
    """The first instant >= t_s at which a blade's azimuth (modulo 120 deg) equals the aim's."""
    w = est.angular_velocity_rad_s
    if w == 0.0:
        return float("inf")
    # the blades' azimuth at t_s, relative to the aim, in the direction of rotation
    rel = ((aim_az_rad - est.azimuth_at(t_s)) * (1.0 if w > 0 else -1.0)) % BLADE_PITCH_RAD
    if rel > BLADE_PITCH_RAD - 1e-9:  # at the crossing (rounding): this one, not the next
        rel = 0.0
    return t_s + rel / abs(w)


def crossings_s(est: RotorEstimate, aim_az_rad, t0_s, t1_s):
    """Every predicted crossing in [t0_s, t1_s]."""
    out = []
    T = pass_period_s(est)
    if not math.isfinite(T):
        return out
    t = next_crossing_s(est, aim_az_rad, t0_s)
    while t <= t1_s:
        out.append(t)
        t += T
    return out


class BoardClock:
    """The simulated board's micros(): the firmware harnesses (fw_host, fw_sim) run the board
    from power-on at simulated time 0, so board time is (mission time - power-on) in us, wrapping
    at 2^32 like the AVR's. The real bridge fits the same affine model (offset + drift) to PING /
    PONG round trips (camera_trigger/clock_mapping.h); here it is known exactly, and checked after
    the run against the PONG lines (check_pongs)."""

    def __init__(self, poweron_mission_s):
        self.poweron_s = float(poweron_mission_s)

    def to_board_us(self, t_mission_s):
        return int(round((t_mission_s - self.poweron_s) * 1e6)) % (1 << 32)

    def check_pongs(self, pings_sim_s, pong_us):
        """max |PONG t_us - mapped PING send time| (us) over the pairs, None without pairs; the
        PONG is read after the PING line's bytes (~0.4 ms at 115200 baud)."""
        n = min(len(pings_sim_s), len(pong_us))
        if n == 0:
            return None
        return max(abs(int(pong_us[k]) - int(round(pings_sim_s[k] * 1e6))) for k in range(n))


def seed_lines(est: RotorEstimate, aim_az_rad, clock: BoardClock, t_first_s, t_end_s,
               resend_period_s):
    """`(t_mission_s, "SEED <t_us> <period_us>")` from t_first_s every resend_period_s until
    t_end_s, each naming the next predicted crossing at or after its send time. All come from the
    one estimate given (propagated), see the README: the simulated station runs its whole dwell
    through the firmware at the arrival. Empty if the rotor is stopped."""
    T = pass_period_s(est)
    if not (math.isfinite(T) and T * 1e6 < 2 ** 32 - 1):
        return []
    period_us = int(round(T * 1e6))
    out = []
    t = t_first_s
    while t < t_end_s:
        c = next_crossing_s(est, aim_az_rad, t)
        out.append((t, "SEED %d %d" % (clock.to_board_us(c), period_us)))
        t += resend_period_s
    return out


def seed_refusal(est: Optional[RotorEstimate], t_s, max_age_s):
    """Why the estimate may not seed the board at mission time t_s ("" when it may)."""
    if est is None:
        return "no rotor state received"
    if not est.valid:
        return "rotor state not valid"
    age = t_s - est.stamp_s
    if not (age <= max_age_s):
        return "rotor state %.2f s old (> %.2f s)" % (age, max_age_s)
    if not math.isfinite(pass_period_s(est)):
        return "rotor stopped"
    return ""


def observed_passes_s(t_s, distance_m, window_cm, max_gap_s=0.02):
    """Centres ((first + last) / 2) of the runs of range-finder returns inside the trigger window
    (what the firmware's detector sees; gaps up to max_gap_s, e.g. a dropped frame, join runs).
    A run cut by the stream's first or last frame (a blade already in the beam at the arrival)
    has no centre and is left out."""
    t = np.asarray(t_s, float)
    d = np.asarray(distance_m, float) * 100.0
    inside = (d >= window_cm[0]) & (d <= window_cm[1])
    idx = np.nonzero(inside)[0]
    runs = []
    if len(idx) == 0:
        return runs
    start = prev = idx[0]
    for i in idx[1:]:
        if t[i] - t[prev] > max_gap_s:
            runs.append((start, prev))
            start = i
        prev = i
    runs.append((start, prev))
    return [0.5 * (t[a] + t[b]) for a, b in runs if a > 0 and b < len(t) - 1]


def pair_passes(predicted, observed, period_s):
    """Each observed pass with the nearest predicted one (within half a period): errors in ms
    (observed - predicted)."""
    pairs = []
    p = np.asarray(predicted, float)
    for o in observed:
        if len(p) == 0:
            break
        k = int(np.argmin(np.abs(p - o)))
        if abs(p[k] - o) <= 0.5 * period_s:
            pairs.append({"observed_s": round(float(o), 4), "predicted_s": round(float(p[k]), 4),
                          "error_ms": round(1e3 * float(o - p[k]), 1)})
    return pairs


def blade_offset_in_image(cam, rotor, T_world_turbine, cam_pos, R_world_base, gimbal_pitch_rad,
                          rotor_angle_deg, blade_index, rpm):
    """Where blade `blade_index`'s centre line is in the image at that rotor angle: its distance
    from the image centre (px, signed: + = the blade has passed the centre in its direction of
    rotation) and that distance as a fraction of the frame's half extent along the line's normal
    (|fraction| <= 0.5: the blade is within the middle half of the frame; > 1: out of the frame).
    None when the line is not in front of the camera."""
    axes = camera_axes(R_world_base, gimbal_pitch_rad)
    T = np.asarray(T_world_turbine, float)
    a = rotor.blade_angles(rotor_angle_deg)[blade_index]
    d = rotor.blade_direction(a)
    r0, r1 = rotor.hub_diameter / 2.0, rotor.rotor_radius
    pts_t = np.array([rotor.hub() + r0 * d, rotor.hub() + r1 * d])
    uv, z = project(pts_t @ T[:3, :3].T + T[:3, 3], cam_pos, axes, cam)
    if not np.all(z > 0.1):
        return None
    seg = uv[1] - uv[0]
    L = float(np.hypot(*seg))
    if L < 1e-9:
        return None
    n = np.array([-seg[1], seg[0]]) / L  # unit normal of the projected line
    c = np.array([cam.cx, cam.cy])
    dist = float((uv[0] - c) @ n)  # centre -> line along n
    # the line's direction of motion in the image: where the centre line moves for a small turn
    a2 = a + (0.5 if rpm >= 0 else -0.5)
    d2 = rotor.blade_direction(a2)
    uv2, z2 = project(np.array([rotor.hub() + 0.5 * (r0 + r1) * d2]) @ T[:3, :3].T + T[:3, 3],
                      cam_pos, axes, cam)
    mid = 0.5 * (uv[0] + uv[1])
    moving = float((uv2[0] - mid) @ n)
    sign = 1.0 if moving >= 0 else -1.0
    half = float(min(cam.width_px / 2.0 / max(abs(n[0]), 1e-12), cam.height_px / 2.0 /
                     max(abs(n[1]), 1e-12)))
    off = float(sign * dist)
    return {"offset_px": round(off, 1), "half_extent_px": round(half, 1),
            "fraction": round(off / half, 4)}


def middle_half(offsets: List[Optional[dict]]):
    """(count within the middle half, count) of blade offsets (None = not in front: outside)."""
    n = len(offsets)
    k = sum(1 for o in offsets if o is not None and abs(o["fraction"]) <= 0.5)
    return k, n
