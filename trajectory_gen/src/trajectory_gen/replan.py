"""Re-planning from where the UAV is (issue 12.3). ROS-free.

When the turbine pose changes during an inspection (the nacelle yaws with the wind, or a better
match moves the TF), the UAV must not restart the inspection from its first point (a LARICS tracker
restarts from the first point of every new trajectory) and must not fly through either rotor disc
on its way. ``replan()`` builds a trajectory that

1. starts at the UAV's current position,
2. transfers to the first station not yet done of the plan at the new pose (the same turbine-frame
   plan, so station ids keep their meaning: the same place on the blade line),
3. continues the inspection from there, leaving out the holds of every station already done,

and checks it before returning it:

* the whole trajectory against the **new** pose: clearance >= ``safe_distance`` from rotor slab,
  hub, tower and nacelle and height >= ``min_altitude`` at every check point (samples joined by
  straight segments, re-sampled at ``sample_step``), except an initial *escape*: if the UAV
  already stands inside the new keep-out, the first part may stay below the limit only while the
  clearance increases monotonically (the UAV moves out, never further in);
* the transfer leg also against the **old** pose (and, if ``pose_step_deg`` / ``pose_step_m`` are
  given, the poses in between at that resolution, as a nacelle sweeping through them): the same
  limits, except a monotone escape at the start and a monotone entry at the end
  (the join station may lie inside the old keep-out when the turbine has really turned); in
  addition the transfer may never cross the disc of any of these poses (change sides of the
  rotor plane within the disc radius grown by ``safe_distance``).

Transfer routes tried, shortest first: the straight line to the join station, and *orbits*: out
horizontally from the tower axis to a radius, along a circle about the tower axis (changing height
linearly), horizontally in to the station. At the standoff radius ``rho_safe`` (the disc's
farthest horizontal extent + ``safe_distance`` + ``margin`` + the horizontal shift between the
poses) the circle is clear of every disc at every azimuth and height, so the orbit goes around,
never through. Each leg is a rest-to-rest piece (trapezoidal profile, the same limits as the
inspection).
"""
import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional

import numpy as np

from . import safety
from .geometry import TurbineGeometry
from .planner import GEOM_STEP, Piece, Planner
from .trajectory import Trajectory, _sample, _time_parametrize, matrix_to_yaw, transformed


class ReplanError(RuntimeError):
    """No safe trajectory from the UAV's position to the remaining stations was found."""


@dataclass
class Replan:
    """A re-planned trajectory and what it is made of.

    ``trajectory`` is in ``frame`` (world), safety-checked (see the module docstring);
    ``trajectory.safety`` holds the minimum clearances against the new pose.
    """

    trajectory: Trajectory
    join_station_id: int  # first station flown
    skipped_station_ids: List[int]  # stations already done: their holds are left out
    route: str  # "direct", "orbit r=47.2 m ccw", or "none" (already at the join station)
    transfer_length_m: float
    transfer_duration_s: float
    escape_length_m: float  # initial part below the limits against the new pose (moving out)
    transfer_min_clearance_m: Dict[str, float] = field(default_factory=dict)  # pose -> min
    poses_checked: int = 0


def replan(turbine, inspection, T_world_turbine_new, T_world_turbine_old, p_world_uav,
           done_station_ids, frame="world", pose_step_deg=None, pose_step_m=None):
    """Trajectory from the UAV's position to the remaining stations at the new turbine pose.

    Args:
      turbine, inspection: ``TurbineParams``, ``InspectionParams`` (the plan's parameters).
      T_world_turbine_new: 4x4, the pose the inspection continues at (``p_world = T * p_turbine``).
      T_world_turbine_old: 4x4 or None (= new), the pose the UAV was flying against.
      p_world_uav: (3,) the UAV's current position in world (odometry).
      done_station_ids: iterable of station ids already shot (ids of ``generate()``'s plan).
      frame: frame name written into the returned trajectory.
      pose_step_deg, pose_step_m: if given, the transfer is also checked against the poses
        between old and new at this resolution (a nacelle sweeping through them); None: old and
        new only.

    Returns:
      ``Replan``, or None when every station is done (nothing left to fly).

    Raises:
      ``InfeasibleParameters`` for bad parameters, ``ReplanError`` when no transfer route passes
      the checks (the caller holds the UAV), ``SafetyViolation`` if the assembled trajectory fails
      the final check (never returned then).
    """
    T_new = np.asarray(T_world_turbine_new, dtype=float)
    T_old = T_new if T_world_turbine_old is None else np.asarray(T_world_turbine_old, dtype=float)
    p_world = np.asarray(p_world_uav, dtype=float).reshape(3)
    if not np.isfinite(p_world).all() or not np.isfinite(T_new).all() or \
            not np.isfinite(T_old).all():
        raise ValueError("replan: non-finite UAV position or turbine pose")
    done = {int(s) for s in done_station_ids}
    planner = Planner(turbine, inspection)
    pieces, stations, lines = planner.plan()
    remaining = [s for s in stations if s.station_id not in done]
    if not remaining:
        return None
    join = remaining[0]
    k0 = next(k for k, p in enumerate(pieces)
              if p.kind == "hold" and p.station_id == join.station_id)
    tail = [p for p in pieces[k0:] if not (p.kind == "hold" and p.station_id in done)]
    skipped = sorted(s.station_id for s in stations if s.station_id in done)

    T_new_inv = np.linalg.inv(T_new)
    p0 = T_new_inv[:3, :3] @ p_world + T_new_inv[:3, 3]  # UAV in the new turbine frame
    J = pieces[k0].points[0]
    target = pieces[k0].targets[0]
    others = _poses_between(T_old, T_new, pose_step_deg, pose_step_m)  # new-frame -> pose-frame
    checker = _TransferChecker(turbine, inspection, others)

    route, legs, escape_m = "none", [], 0.0
    if np.linalg.norm(J - p0) > 1e-3:
        where = (f"from the UAV at world ({p_world[0]:.2f}, {p_world[1]:.2f}, {p_world[2]:.2f}) "
                 f"to station {join.station_id}")
        escape = _escape(checker, p0)
        if escape is None:
            raise ReplanError(f"no safe transfer {where}: the UAV cannot move out of the keep-out")
        start = escape[-1]
        tried = []
        for name, cand in _candidates(planner, start, J, others):
            if len(escape) > 1:
                cand = [escape] + cand
            ok, why, esc = checker.check(cand)
            if ok:
                route, legs, escape_m = name, cand, esc
                if len(escape) > 1:
                    route = f"escape {_length(escape):.1f} m, {name}"
                break
            tried.append(f"{name}: {why}")
        else:
            raise ReplanError(f"no safe transfer {where}: " + "; ".join(tried))

    transfer = [Piece("move", leg, np.repeat(target[None, :], len(leg), axis=0),
                      np.full(len(leg), join.radial_m), "transfer", "transfer") for leg in legs]
    all_pieces = transfer + tail
    _time_parametrize(all_pieces, inspection)
    kept = [s for s in stations if s.station_id not in done and s.station_id >= join.station_id]
    traj_t = _sample(all_pieces, inspection, kept, lines)
    n_transfer = int(np.searchsorted(traj_t.t, sum(p.duration for p in transfer) - 1e-9))
    # Final check on the emitted samples (turbine frame of the new pose).
    traj_t.safety = _final_check(turbine, inspection, traj_t, n_transfer, checker)
    out = transformed(traj_t, T_new, frame)
    length = sum(_length(leg) for leg in legs)
    return Replan(out, join.station_id, skipped, route, length,
                  float(sum(p.duration for p in transfer)), escape_m,
                  dict(checker.last_min), len(others) + 1)


def check_transfer(turbine, inspection, pts_new, T_world_turbine_new, T_world_turbine_others=()):
    """The transfer rules of ``replan()`` for a given polyline (public, for callers that build
    their own join, e.g. the mission executive).

    pts_new: (N, 3) world points; checked (densified to ``sample_step``) against the pose
    ``T_world_turbine_new``: within the limits except a monotone escape at the start; against
    each 4x4 in ``T_world_turbine_others`` (superseded poses): the same except also a monotone
    entry at the end, and never across that pose's rotor disc.

    Returns (ok, why, {pose name: min clearance m}).
    """
    T_new = np.asarray(T_world_turbine_new, dtype=float)
    Ti = np.linalg.inv(T_new)
    q = np.asarray(pts_new, dtype=float) @ Ti[:3, :3].T + Ti[:3, 3]
    others = [("old" if k == 0 else f"old {k}", np.linalg.inv(np.asarray(T, float)) @ T_new)
              for k, T in enumerate(T_world_turbine_others)]
    checker = _TransferChecker(turbine, inspection, others)
    ok, why, _ = checker.check([q])
    return ok, why, dict(checker.last_min)


# ---- poses between old and new ----------------------------------------------------------------
def _poses_between(T_old, T_new, step_deg, step_m):
    """Transforms mapping new-turbine-frame points into the frames of the poses from old to new
    (old included, new excluded), as (name, 4x4)."""
    dyaw = math.remainder(matrix_to_yaw(T_old) - matrix_to_yaw(T_new), 2 * math.pi)
    dxyz = T_old[:3, 3] - T_new[:3, 3]
    if abs(dyaw) < 1e-12 and np.linalg.norm(dxyz) < 1e-12:
        return []
    n = 1
    if step_deg:
        n = max(n, int(math.ceil(abs(math.degrees(dyaw)) / step_deg - 1e-9)))
    if step_m:
        n = max(n, int(math.ceil(np.linalg.norm(dxyz) / step_m - 1e-9)))
    yaw_new = matrix_to_yaw(T_new)
    out = []
    for k in range(n, 0, -1):  # old first
        lam = k / n
        yaw = yaw_new + lam * dyaw
        c, s = math.cos(yaw), math.sin(yaw)
        T = np.eye(4)
        T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
        T[:3, 3] = T_new[:3, 3] + lam * dxyz
        name = "old" if k == n else f"between {100 * (1 - lam):.0f}%"
        out.append((name, np.linalg.inv(T) @ T_new))
    return out


# ---- escape out of a keep-out -------------------------------------------------------------------
def _escape(checker, p0, step=0.25, max_len=100.0):
    """Path of steepest ascent from p0 of the planning margin (clearance - safe_distance - margin)
    of the poses whose keep-out p0 is in, until it is >= 0 for all of them: [p0] if p0 is clear
    of every pose, None if the ascent stalls.

    Every step is verified on its points at ``sample_step`` (what the transfer check sees):
    the ascended margin increases, no pose below its limit comes closer, and no pose within its
    limits leaves them; a step that would is first projected off the gradients of the poses it
    hurts, then shortened (down to step / 16). Without this, a 0.25 m step along the numerical
    gradient of a min over parts (rotor slab, hub, ...) overshot the ridges between them (up to
    7 mm closer per step) and the step ignored the other poses (an escape from the new rotor
    into the old one's safe distance): 5 of the 6 failures at 45 deg (trajectory_gen README)."""
    inside = [k for k, v in enumerate(checker.planning_margins(p0[None, :])) if v[0] < 0.0]
    if not inside:
        return p0[None, :]
    tol = 1e-9

    def f(pts):
        m = checker.planning_margins(pts)
        return np.min([m[k] for k in inside], axis=0)

    def limits(pts):  # per pose: clearance - limit (the check's v), (n_poses, n_pts)
        return np.stack(checker.planning_margins(pts)) + checker.i.margin

    def grad(fun, p, h=0.05):
        probes = np.vstack([p + h * e for e in np.eye(3)] + [p - h * e for e in np.eye(3)])
        v = fun(probes)
        return (v[:3] - v[3:]) / (2 * h)

    def step_ok(p, q):
        n = max(2, int(math.ceil(np.linalg.norm(q - p) / checker.i.sample_step)) + 1)
        pts = p + np.linspace(0.0, 1.0, n)[:, None] * (q - p)
        fv, lv = f(pts), limits(pts)
        if np.any(np.diff(fv) < -tol):
            return False, []
        bad = []
        for j, row in enumerate(lv):
            if (row[0] < 0 and np.any(np.diff(row) < -tol)) or (row[0] >= 0 and row.min() < 0):
                bad.append(j)
        return not bad, bad

    path, p = [p0], p0.copy()
    travelled = 0.0
    while travelled < max_len:
        g = grad(f, p)
        n = np.linalg.norm(g)
        if not n > 1e-9:
            return None
        d = g / n
        q, found = None, False
        for h in (step, step / 2, step / 4, step / 8, step / 16):
            cand_d = d.copy()
            for _ in range(3):  # project off the gradients of the poses the step hurts
                q = p + h * cand_d
                ok, bad = step_ok(p, q)
                if ok:
                    found = True
                    break
                if not bad:
                    break
                for j in bad:
                    gj = grad(lambda pts, j=j: limits(pts)[j], p)
                    if gj @ gj > 1e-12 and cand_d @ gj < 0:
                        cand_d = cand_d - (cand_d @ gj) / (gj @ gj) * gj
                m = np.linalg.norm(cand_d)
                if m < 1e-9 or cand_d @ g <= 0:
                    break
                cand_d /= m
            if found:
                break
        if not found:
            return None
        travelled += float(np.linalg.norm(q - p))
        p = q
        path.append(p)
        if f(p[None, :])[0] >= 0.0:
            return _line_through(np.array(path))
    return None


def _line_through(pts):
    """The polyline through pts re-sampled at GEOM_STEP."""
    out = [pts[0][None, :]]
    for a, b in zip(pts[:-1], pts[1:]):
        out.append(_line(a, b)[1:])
    return np.vstack(out)


# ---- candidate routes -------------------------------------------------------------------------
def _line(a, b):
    n = max(2, int(math.ceil(np.linalg.norm(b - a) / GEOM_STEP)) + 1)
    lam = np.linspace(0.0, 1.0, n)[:, None]
    return a + lam * (b - a)


def _arc(rho, az0, az1, z0, z1):
    n = max(2, int(math.ceil(rho * abs(az1 - az0) / GEOM_STEP)) + 1)
    a = np.linspace(az0, az1, n)
    return np.stack([rho * np.cos(a), rho * np.sin(a), np.linspace(z0, z1, n)], axis=1)


def rho_safe(turbine, inspection, others=()):
    """Standoff radius about the tower axis: a circle at this horizontal distance is clear of the
    swept slab (grown by safe_distance + margin) at every azimuth and height, for every pose."""
    tilt = math.radians(abs(turbine.rotor_tilt_deg))
    reach = math.hypot(turbine.rotor_overhang + turbine.rotor_width / 2
                       + turbine.rotor_radius * math.sin(tilt), turbine.rotor_radius)
    shift = max([0.0] + [float(np.hypot(*M[:2, 3])) for _, M in others])
    return reach + inspection.safe_distance + inspection.margin + shift


def _candidates(planner, p0, J, others):
    """(name, [legs]) in order of increasing length; each leg an (M, 3) dense polyline."""
    out = [("direct", [_line(p0, J)])]
    r_p, r_j = float(np.hypot(p0[0], p0[1])), float(np.hypot(J[0], J[1]))
    az_p, az_j = math.atan2(p0[1], p0[0]), math.atan2(J[1], J[0])
    r_s = rho_safe(planner.t, planner.i, others)
    r_lo = max(r_p, r_j)
    radii = sorted({r_lo + f * (r_s - r_lo) for f in (0.0, 0.25, 0.5, 0.75)} | {r_s}) \
        if r_s > r_lo else [r_lo]
    z_min = planner.i.min_altitude + planner.i.margin
    for rho in radii:
        for sense in ("ccw", "cw"):
            d = math.remainder(az_j - az_p, 2 * math.pi)
            if sense == "ccw" and d < 0:
                d += 2 * math.pi
            elif sense == "cw" and d > 0:
                d -= 2 * math.pi
            a = np.array([rho * math.cos(az_p), rho * math.sin(az_p), max(p0[2], z_min)])
            b = np.array([rho * math.cos(az_j), rho * math.sin(az_j), J[2]])
            legs = [_line(p0, a), _arc(rho, az_p, az_p + d, a[2], b[2]), _line(b, J)]
            legs = [leg for leg in legs if _length(leg) > 1e-6]
            out.append((f"orbit r={rho:.1f} m {sense}", legs))
    return sorted(out, key=lambda c: sum(_length(leg) for leg in c[1]))


def _length(pts):
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


# ---- checks -----------------------------------------------------------------------------------
def _margin_to_limits(g, inspection, pts):
    """Per point: min over the constraints of (clearance - required), and its constraint."""
    c = g.clearances(pts)
    c = {k: v - inspection.safe_distance for k, v in c.items()}
    c["ground"] = g.ground_height(pts) - inspection.min_altitude
    names = list(c)
    m = np.stack([c[k] for k in names])
    idx = m.argmin(axis=0)
    return m[idx, np.arange(m.shape[1])], [names[i] for i in idx]


def _monotone_ends(v, allow_entry, tol=1e-6):
    """(ok, escape_end): v >= 0 everywhere except a non-decreasing prefix (the escape) and, if
    allowed, a non-increasing suffix (the entry)."""
    ok = v >= -tol
    if ok.all():
        return True, 0
    if not ok.any():
        return False, len(v)
    a = int(np.argmax(ok))  # first point within the limits
    b = len(v) - 1 - int(np.argmax(ok[::-1]))  # last point within the limits
    if a > 0 and np.any(np.diff(v[:a + 1]) < -tol):
        return False, a
    if b < len(v) - 1 and (not allow_entry or np.any(np.diff(v[b:]) > tol)):
        return False, a
    return bool(ok[a:b + 1].all()), a


def _crosses_disc(g, turbine, inspection, pts):
    """True when the polyline changes sides of the rotor plane within the grown disc radius."""
    d = pts - g.hub_centre
    h = d @ g.axis
    radial = np.linalg.norm(d - np.outer(h, g.axis), axis=1)
    near = radial < turbine.rotor_radius + inspection.safe_distance
    sides = np.sign(h[near])
    sides = sides[sides != 0]
    if len(sides) < 2:
        return False
    # consecutive near points on different sides: a crossing through the disc region
    idx = np.nonzero(near)[0]
    sgn = np.sign(h)
    return bool(np.any((sgn[idx[:-1]] * sgn[idx[1:]] < 0) & (np.diff(idx) == 1)))


def _why(v, names, esc, safe_distance, tol=1e-6):
    inner = v[esc:] if esc < len(v) else v
    k = int(np.argmin(inner)) + (esc if esc < len(v) else 0)
    if v[k] >= -tol:
        return "the clearance decreases while below the limit (no monotone escape / entry)"
    return f"{names[k]} clearance {v[k] + safe_distance:.2f} m < {safe_distance} m"


class _TransferChecker:
    def __init__(self, turbine, inspection, others):
        self.t, self.i = turbine, inspection
        self.g = TurbineGeometry(turbine)
        self.others = others
        self.last_min = {}

    def planning_margins(self, pts):
        """Per pose (new first, then the others): clearance - (limit + margin) of every point."""
        out = [_margin_to_limits(self.g, self.i, pts)[0] - self.i.margin]
        for _, M in self.others:
            out.append(_margin_to_limits(self.g, self.i, pts @ M[:3, :3].T + M[:3, 3])[0]
                       - self.i.margin)
        return out

    def check(self, legs):
        """(ok, why, escape_length_m) of a candidate transfer (new turbine frame)."""
        pts = np.vstack([leg if k == 0 else leg[1:] for k, leg in enumerate(legs)])
        pts, _ = safety.densify(pts, np.zeros(len(pts)), self.i.sample_step)
        v, names = _margin_to_limits(self.g, self.i, pts)
        ok, esc = _monotone_ends(v, allow_entry=False)
        if not ok:
            return False, "new pose: " + _why(v, names, esc, self.i.safe_distance), 0.0
        mins = {"new": float(v.min() + self.i.safe_distance)}
        for name, M in self.others:
            q = pts @ M[:3, :3].T + M[:3, 3]
            if _crosses_disc(self.g, self.t, self.i, q):
                return False, f"{name} pose: crosses the rotor disc", 0.0
            w, wn = _margin_to_limits(self.g, self.i, q)
            ok_o, esc_o = _monotone_ends(w, allow_entry=True)
            if not ok_o:
                return False, f"{name} pose: " + _why(w, wn, esc_o, self.i.safe_distance), 0.0
            mins[name] = float(w.min() + self.i.safe_distance)
        self.last_min = mins
        esc_m = float(np.linalg.norm(np.diff(pts[:esc + 1], axis=0), axis=1).sum()) if esc else 0.0
        return True, "", esc_m


def _final_check(turbine, inspection, traj_t, n_transfer, checker):
    """The emitted samples: transfer part as in _TransferChecker, the rest plainly."""
    if n_transfer > 0:
        ok, why, _ = checker.check([traj_t.pos[:n_transfer + 1]])
        if not ok:
            raise ReplanError(f"the sampled transfer fails the check: {why}")
    rest = traj_t.pos[n_transfer:]
    return safety.check(turbine, inspection, rest, traj_t.t[n_transfer:])
