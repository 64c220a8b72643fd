"""The executive's geometry, ROS-free: the inspection plan from trajectory_gen's core cut into
station legs, the join from wherever the UAV is to the first undone station, the return / abort
path to the start point, the retreat to the standoff distance, and the safety check of every
path before it is flown.

Every path is checked with trajectory_gen's safety check (straight segments between the samples,
densified to its `sample_step`, clearance >= safe_distance from rotor slab, hub, tower and
nacelle, height >= min_altitude) against every turbine pose given (the current one and, after a
re-plan, the one the UAV was flying around): a path that fails is never returned.

Seam for the "guards" helper's re-planning API (issue 12, trajectory_gen: turbine pose + UAV
position + stations done -> a checked trajectory joining the first undone station): `join_leg`
is the one place that builds such a path here; swap its body for that API once it is on main.
"""
import math
from dataclasses import dataclass, replace
from typing import List, Optional

import numpy as np

from trajectory_gen import safety
from trajectory_gen.geometry import TurbineGeometry
from trajectory_gen.trajectory import generate, pose4_to_matrix, station_rows, transformed


class PlanError(RuntimeError):
    """No safe path exists for what was asked (the reason names the constraint)."""


@dataclass
class StationPlan:
    """One station in flight order, in world."""
    index: int  # position in the flight order
    station_id: int  # trajectory_gen's station id (stable across re-plans of the same plan)
    side: str
    level: str
    radial_m: float
    position: np.ndarray  # (3,) world, m
    yaw: float  # rad, world
    gimbal_pitch: float  # rad, negative = down
    dwell_s: float
    row_first: int  # first / last sample of its hold in the world trajectory
    row_last: int


@dataclass
class Leg:
    """A path to fly: positions (N, 3) world and yaws (N,), rest to rest. `times` are the
    planned times (s from the leg start) where the path comes from the timed plan, else the
    rest-to-rest trapezoid along the polyline at v_max / a_max."""
    kind: str  # transfer | join | retreat | return | abort
    positions: np.ndarray
    yaws: np.ndarray
    times: np.ndarray
    target_index: int = -1  # station index the leg ends at (-1: none)
    min_clearance_m: float = float("nan")

    @property
    def end(self):
        return self.positions[-1]

    def length_m(self):
        return float(np.linalg.norm(np.diff(self.positions, axis=0), axis=1).sum())


def trapezoid_times(positions, v_max, a_max):
    """Rest-to-rest times along a polyline (m/s, m/s^2): what a retimer like TOPP-RA does for a
    straight path; only used where the plan does not already carry the timing."""
    p = np.asarray(positions, float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
    L = float(s[-1])
    if L <= 0.0:
        return np.zeros(len(p))
    v = min(v_max, math.sqrt(a_max * L))
    ta = v / a_max
    da = 0.5 * a_max * ta * ta
    tc = max(0.0, (L - 2 * da) / v)
    t = np.empty(len(s))
    for i, si in enumerate(s):
        if si < da:
            t[i] = math.sqrt(2 * si / a_max)
        elif si <= L - da:
            t[i] = ta + (si - da) / v
        else:
            t[i] = 2 * ta + tc - math.sqrt(max(0.0, 2 * (L - si) / a_max))
    return t


def resample_by_time(leg, dt):
    """The leg at a fixed time step (the TOPP tracker's 1/sampling_frequency): consecutive
    points are spaced by the planned speed x dt, the last point is the end of the leg."""
    t = leg.times
    if len(t) < 2 or t[-1] <= 0.0:
        return leg.positions[-1:].copy(), leg.yaws[-1:].copy()
    tt = np.arange(0.0, t[-1], dt)
    tt = np.append(tt, t[-1])
    pos = np.stack([np.interp(tt, t, leg.positions[:, c]) for c in range(3)], axis=1)
    yaw = np.interp(tt, t, np.unwrap(leg.yaws))
    return pos, yaw


def yaw_towards(p_from, p_to):
    d = np.asarray(p_to, float) - np.asarray(p_from, float)
    return math.atan2(d[1], d[0])


class FlightPlan:
    """The inspection plan for one turbine pose, in world."""

    def __init__(self, turbine, inspection, pose4, base_traj=None):
        self.turbine, self.inspection = turbine, inspection
        self.pose4 = [float(v) for v in pose4]
        self.T = pose4_to_matrix(*self.pose4)
        self.T_inv = np.linalg.inv(self.T)
        self.base = base_traj if base_traj is not None else generate(turbine, inspection)
        self.traj = transformed(self.base, self.T, "world")
        self.geometry = TurbineGeometry(turbine)
        # every path the executive flies keeps safe_distance + margin (trajectory_gen's planning
        # buffer) in the plan, so that the tracking error (<= 0.5 m in gusts) still leaves
        # safe_distance flown; the 1 um is the rounding of the plan's points at exactly D
        self.check_params = replace(inspection, safe_distance=inspection.safe_distance
                                    + inspection.margin - 1e-6)
        self.stations = self._stations()

    # ---- stations -----------------------------------------------------------------------
    def _stations(self):
        tr = self.traj
        return [StationPlan(i, int(tr.station_id[k]), str(tr.side[k]), str(tr.level[k]),
                            float(tr.radial_m[k]), tr.pos[k].copy(), float(tr.yaw[k]),
                            float(tr.gimbal_pitch[k]), float(tr.dwell_s[k]), k, j)
                for i, (k, j) in enumerate(station_rows(tr.station_id))]

    def route_rows(self, index):
        """Sample rows of the planned route into station `index` (from the end of the previous
        station's hold, or the trajectory start)."""
        st = self.stations[index]
        first = self.stations[index - 1].row_last if index > 0 else 0
        return first, st.row_first

    # ---- safety ---------------------------------------------------------------------------
    def to_turbine(self, pts, T_inv=None):
        Ti = self.T_inv if T_inv is None else T_inv
        return np.asarray(pts, float) @ Ti[:3, :3].T + Ti[:3, 3]

    def clearance(self, pts):
        """Minimum clearance (m) over rotor/hub/tower/nacelle of world points."""
        c = self.geometry.clearances(self.to_turbine(np.atleast_2d(pts)))
        return float(min(float(v.min()) for v in c.values()))

    def sweep_radius_m(self):
        """Distance (m) from the tower axis of the turbine's farthest point (a blade tip): what
        a yaw step moves most (spacing of the swept planes, yaw_track.YawTrack.sweep)."""
        t = self.turbine
        return math.hypot(t.rotor_overhang + t.rotor_width, t.rotor_radius)

    def clearances_swept(self, pts, yaw_offsets):
        """Per world point, the minimum clearance (m) over rotor/hub/tower/nacelle against this
        plan's turbine turned about its tower axis by each of `yaw_offsets` (rad; the planes a
        yawing nacelle can reach): (N,) array."""
        q = self.to_turbine(np.atleast_2d(pts))
        d = -np.asarray(yaw_offsets, float)  # the turbine turned by +a = the point by -a
        c, s = np.cos(d)[:, None], np.sin(d)[:, None]
        rot = np.stack([c * q[None, :, 0] - s * q[None, :, 1],
                        s * q[None, :, 0] + c * q[None, :, 1],
                        np.broadcast_to(q[None, :, 2], c.shape[:1] + q.shape[:1])], axis=2)
        cl = self.geometry.clearances(rot.reshape(-1, 3))
        m = np.min(np.stack([v for v in cl.values()]), axis=0)
        return m.reshape(len(d), len(q)).min(axis=0)

    def clearance_swept(self, pts, yaw_offsets):
        """Minimum of `clearances_swept` over the points (m)."""
        return float(self.clearances_swept(pts, yaw_offsets).min())

    def check(self, positions, also=(), relax_first=False):
        """Raise PlanError unless the straight segments through `positions` keep safe_distance +
        margin (and min_altitude) against this plan's turbine pose, and safe_distance against
        every pose4 in `also`; returns the min clearance. relax_first: the first segment starts at the UAV's measured
        position (which the tracking error may have put inside the margin) and needs only
        safe_distance."""
        p = np.asarray(positions, float)
        if len(p) == 1:
            p = np.vstack([p, p])
        worst = float("inf")
        parts = [(self.check_params, p)]
        if relax_first:
            parts = [(self.inspection, p[:2])] + ([(self.check_params, p[1:])] if len(p) > 2
                                                  else [])
        # the pose flown around before a re-plan is a superseded estimate: against it the path
        # must keep safe_distance (the margin is for tracking around the current one)
        checks = [(self.T_inv, parts)] + [(np.linalg.inv(pose4_to_matrix(*a)),
                                           [(self.inspection, p)]) for a in also]
        for T_inv, parts_k in checks:
            for params, q in parts_k:
                try:
                    rep = safety.check(self.turbine, params, self.to_turbine(q, T_inv),
                                       np.arange(len(q), dtype=float))
                except safety.SafetyViolation as e:
                    raise PlanError(str(e))
                worst = min(worst, min(v for k, v in rep.min_clearance_m.items()
                                       if k != "ground"))
        return worst

    def segment_safe(self, a, b, also=(), relax=False):
        """The segment a-b keeps safe_distance + margin against this pose (safe_distance
        against `also`). relax (a segment starting at the UAV's measured position): it may start
        inside the margin, but then its clearance may only increase until it is outside (a
        monotone escape: trajectory_gen.replan's rule). (It used to be allowed anything down to
        safe_distance: the return from a back station was planned at 15.6 m and flown 14.8 m
        from the moving rotor in 5 m/s gusts.)"""
        pts = np.vstack([a, b])
        try:
            self.check(pts, also)
            return True
        except PlanError:
            if not relax:
                return False
        from trajectory_gen.replan import check_transfer
        if not check_transfer(self.turbine, self.check_params, pts, self.T)[0]:
            return False
        try:
            for pose in also:
                rep = safety.check(self.turbine, self.inspection,
                                   self.to_turbine(pts, np.linalg.inv(pose4_to_matrix(*pose))),
                                   np.arange(len(pts), dtype=float))
                del rep
        except safety.SafetyViolation:
            return False
        return True

    # ---- legs -------------------------------------------------------------------------------
    def station_leg(self, index):
        """The planned, timed route into station `index` (exactly the trajectory_gen samples)."""
        r0, r1 = self.route_rows(index)
        tr = self.traj
        pos, yaw, t = tr.pos[r0:r1 + 1].copy(), tr.yaw[r0:r1 + 1].copy(), tr.t[r0:r1 + 1].copy()
        leg = Leg("transfer", pos, yaw, t - t[0], index)
        leg.min_clearance_m = self.check(pos)
        return leg

    def _timed(self, kind, pts, target_index=-1, final_yaw=None):
        pts = np.asarray(pts, float)
        keep = np.concatenate([[True], np.linalg.norm(np.diff(pts, axis=0), axis=1) > 1e-6])
        pts = pts[keep]
        if len(pts) == 1:
            pts = np.vstack([pts, pts])
        yaws = np.empty(len(pts))
        for i in range(len(pts) - 1):
            yaws[i] = yaw_towards(pts[i], pts[i + 1]) if kind != "join" else np.nan
        yaws[-1] = final_yaw if final_yaw is not None else (yaws[-2] if len(pts) > 1 else 0.0)
        if kind == "join" and final_yaw is not None:
            yaws[:] = final_yaw
        times = trapezoid_times(pts, self.inspection.v_max, self.inspection.a_max)
        return Leg(kind, pts, np.unwrap(yaws), times, target_index)

    def join_ok(self, pts, also=()):
        """(ok, why, min clearance m) of a join polyline (world; starts at the UAV).

        Against this pose: safe_distance + margin (and min_altitude) everywhere, except that the
        first segment needs only safe_distance (the tracking error may have put the UAV inside
        the margin) or, when the UAV already stands closer than that (a nacelle yawing towards
        it), the clearance may be below the limit only while it increases (a monotone escape).
        Against each pose in `also` (flown around before a re-plan: a superseded estimate) the
        rules of trajectory_gen.replan: safe_distance, except a monotone escape at the start and
        a monotone entry at the end (after a yaw the join point may lie inside the old
        keep-out), and never across that pose's rotor disc."""
        from trajectory_gen.replan import check_transfer
        p = np.asarray(pts, float)
        try:
            mc = self.check(p, (), relax_first=True)
        except PlanError as e:
            ok, why, m = check_transfer(self.turbine, self.check_params, p, self.T)
            if not ok:
                return False, "this pose: %s (%s)" % (why, e), float("nan")
            mc = m["new"] + self.inspection.margin
        for a in also:
            ok, why, m = check_transfer(self.turbine, self.inspection, p, self.T,
                                        [pose4_to_matrix(*a)])
            if not ok:
                return False, "the pose before: %s" % why, float("nan")
            mc = min(mc, m.get("old", mc))
        return True, "", float(mc)

    def join_leg(self, uav_pos, index, also=()):
        """From the UAV's position to station `index`: a straight link to the closest sample of
        the planned route into that station (or, failing that, of any earlier part of the route)
        whose link is safe, then the route itself. Checked as a whole against this pose and the
        poses in `also` (the pose flown around before a re-plan) by `join_ok`.

        The candidates are screened with the margins of the route samples computed once per call
        (the route's samples are ~2 cm apart, denser than sample_step) and the chosen one is
        checked again in full by `join_ok`: a 71 m route (over the top of the rotor) took 17 s
        of candidate checks, during which the executive did not tick."""
        from trajectory_gen.replan import _crosses_disc, _margin_to_limits, _monotone_ends
        from trajectory_gen.safety import densify
        uav = np.asarray(uav_pos, float)
        r0, r1 = self.route_rows(index)
        tr = self.traj
        g, strict, plain = self.geometry, self.check_params, self.inspection
        route = tr.pos[:r1 + 1]
        v_new = _margin_to_limits(g, strict, self.to_turbine(route))[0]
        olds = []
        for a in also:
            Ti = np.linalg.inv(pose4_to_matrix(*a))
            q = self.to_turbine(route, Ti)
            olds.append((Ti, q, _margin_to_limits(g, plain, q)[0]))

        def screen(esc, r):
            link = np.vstack([esc, route[r]])
            link, _ = densify(link, np.zeros(len(link)), plain.sample_step)
            vl = _margin_to_limits(g, strict, self.to_turbine(link))[0]
            v = np.concatenate([vl, v_new[r + 1:]])
            if not _monotone_ends(v, allow_entry=False)[0]:
                # relax_first: the first segment needs only safe_distance
                vr = _margin_to_limits(g, plain, self.to_turbine(link[-len(link):]))[0]
                first = len(esc) == 1 and vr.min() >= -1e-6 and vl[-1] >= -1e-6
                if not (first and v_new[r + 1:].min(initial=0.0) >= -1e-6):
                    return False
            for Ti, q, vo in olds:
                ql = self.to_turbine(link, Ti)
                w = np.concatenate([_margin_to_limits(g, plain, ql)[0], vo[r + 1:]])
                if not _monotone_ends(w, allow_entry=True)[0]:
                    return False
                if _crosses_disc(g, self.turbine, plain, np.vstack([ql, q[r + 1:]])):
                    return False
            return True

        last = ""
        starts = [uav[None, :]]
        # a UAV inside this pose's safe_distance + margin (a nacelle yawing towards it) may
        # first have to move out: the clearance-gradient walk (monotone) as the second option
        if self.clearance(uav) < self.inspection.safe_distance + self.inspection.margin:
            try:
                starts.append(self.retreat_leg(uav, self.inspection.safe_distance
                                               + self.inspection.margin + 0.5).positions)
            except PlanError as e:
                last = str(e)
        for esc in starts:
            p0 = esc[-1]
            for lo, hi in ((r0, r1), (0, r1)):
                rows = np.arange(lo, hi + 1)
                order = rows[np.argsort(np.linalg.norm(tr.pos[rows] - p0, axis=1))]
                for r in order[::max(1, len(order) // 200)]:
                    if not screen(esc, r):
                        continue
                    pts = np.vstack([esc, tr.pos[r:r1 + 1]])
                    ok, why, mc = self.join_ok(pts, also)  # the chosen one, in full
                    if not ok:
                        last = last or why
                        continue
                    link = self._timed("join", np.vstack([esc, tr.pos[r]]),
                                       final_yaw=float(tr.yaw[r]))
                    # route part keeps the plan's timing after the link
                    t_route = tr.t[r:r1 + 1] - tr.t[r] + link.times[-1]
                    leg = Leg("join", np.vstack([link.positions[:-1], tr.pos[r:r1 + 1]]),
                              np.concatenate([link.yaws[:-1], tr.yaw[r:r1 + 1]]),
                              np.concatenate([link.times[:-1], t_route]), index)
                    leg.min_clearance_m = mc
                    return leg
        if not last:  # the closest candidate's reason, from the full check
            order = np.argsort(np.linalg.norm(tr.pos[r0:r1 + 1] - uav, axis=1))
            last = self.join_ok(np.vstack([uav, tr.pos[r0 + int(order[0]):r1 + 1]]), also)[1]
        raise PlanError("no safe link from (%.1f, %.1f, %.1f) to the route of station %d "
                        "(closest: %s)" % (uav[0], uav[1], uav[2],
                                           self.stations[index].station_id, last or "-"))

    def path_to(self, uav_pos, goal, kind, also=(), via_step_m=5.0):
        """A checked path to `goal` (the start point): straight if safe, else back along the
        planned route (flown as planned where no straight shortcut is safe) with greedy straight
        shortcuts to the farthest safe point of the route, or to the goal."""
        uav, goal = np.asarray(uav_pos, float), np.asarray(goal, float)
        tr = self.traj
        n_step = max(1, int(round(via_step_m / max(1e-3, self.inspection.v_max *
                                                    self.inspection.output_dt))))
        near = int(np.argmin(np.linalg.norm(tr.pos - uav, axis=1)))
        route = tr.pos[near::-1]  # the planned route backwards, to its start
        pts, cur, i, first = [uav], uav, -1, True
        while True:
            if self.segment_safe(cur, goal, also, relax=first):
                pts.append(goal)
                break
            found = None
            for j in range(len(route) - 1, i, -n_step):
                if self.segment_safe(cur, route[j], also, relax=first):
                    found = j
                    break
            if found is not None and found > i + 1:
                pts.append(route[found])
                cur, i = route[found], found
            elif first:
                raise PlanError("no safe path back to the start point from (%.1f, %.1f, %.1f)"
                                % tuple(uav))
            else:  # along the route itself (checked when it was planned)
                j = min(len(route) - 1, i + n_step)
                pts.extend(route[i + 1:j + 1])
                cur, i = route[j], j
                if i >= len(route) - 1 and not self.segment_safe(cur, goal, also):
                    raise PlanError("the start point cannot be reached from the route's start")
            first = False
        leg = self._timed(kind, pts)
        leg.min_clearance_m = self.clearance_along(leg.positions, also)
        return leg

    def clearance_along(self, positions, also=()):
        """Min clearance (m) along the straight segments through positions, against this pose and
        the poses in `also` (no requirement: a figure for the log and the report)."""
        p = np.asarray(positions, float)
        if len(p) > 1:
            from trajectory_gen.safety import densify
            p, _ = densify(p, np.arange(len(p), dtype=float), self.inspection.sample_step)
        out = self.clearance(p)
        for a in also:
            T_inv = np.linalg.inv(pose4_to_matrix(*a))
            c = self.geometry.clearances(self.to_turbine(p, T_inv))
            out = min(out, float(min(float(v.min()) for v in c.values())))
        return out

    def retreat_leg(self, uav_pos, standoff_m, step_m=0.5, max_m=60.0, yaw_offsets=None):
        """Away from the nearest part of the turbine along the clearance gradient (numerical,
        in world) until the clearance reaches standoff_m; checked like every other path (the
        UAV may start inside the safe distance: then only the part beyond it is required to
        increase, which the gradient walk guarantees). yaw_offsets (rad): the clearance is the
        minimum against the turbine turned by each of them (every plane a yawing nacelle can
        reach, yaw_track.YawTrack.sweep), else against this pose alone."""
        if yaw_offsets is None:
            def clear_pts(q):
                c = self.geometry.clearances(self.to_turbine(q))
                return np.min(np.stack([v for v in c.values()]), axis=0)
        else:
            def clear_pts(q):
                return self.clearances_swept(q, yaw_offsets)
        p = np.asarray(uav_pos, float).copy()
        pts = [p.copy()]
        travelled = 0.0
        E = np.vstack([np.zeros(3), 0.05 * np.eye(3), -0.05 * np.eye(3)])
        while True:
            v = clear_pts(p + E)
            if v[0] >= standoff_m or travelled >= max_m:
                break
            g = (v[1:4] - v[4:7]) / 0.1
            n = np.linalg.norm(g)
            if n < 1e-6:
                raise PlanError("retreat: no clearance gradient at (%.1f, %.1f, %.1f)" % tuple(p))
            g /= n
            if p[2] + g[2] * step_m < self.inspection.min_altitude:
                g[2] = 0.0
                g /= max(1e-9, np.linalg.norm(g))
            p = p + g * step_m
            travelled += step_m
            pts.append(p.copy())
        if float(clear_pts(p[None, :])[0]) < standoff_m:
            raise PlanError("retreat: standoff %.1f m not reached within %.0f m%s" % (
                standoff_m, max_m, "" if yaw_offsets is None else
                " against the planes the yawing disc can reach (%.1f to %.1f deg)" % (
                    math.degrees(min(yaw_offsets)), math.degrees(max(yaw_offsets)))))
        yaw_hold = yaw_towards(pts[-1], self.T[:3, 3])
        leg = self._timed("retreat", pts, final_yaw=yaw_hold)
        leg.yaws[:] = yaw_hold
        leg.min_clearance_m = float(clear_pts(leg.positions).min())
        return leg
