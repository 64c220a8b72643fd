"""The mission executive, ROS-free: one state machine, read top to bottom.

    WAIT_MATCH --match accepted+fresh, odometry fresh, tracker ready--> TRANSFER (leg to station k)
    TRANSFER --tracker idle (ACCEPT) + odometry within pos/speed tolerance for settle_s--> DWELL
    DWELL    (gimbal pointed, trigger armed) --dwell_s held and >= min_shots, or dwell_timeout_s-->
             disarm, station k done (persisted) --> TRANSFER (k+1) ... --> RETURN (to the start)
    RETURN   --arrived--> DONE (landing hand-over to the pilot / autopilot)
    any inspection state --match not accepted / stale, odometry stale--> HOLD (tracker hold,
             disarmed) --condition back--> re-plan from where the UAV is (next undone station)
    HOLD     --hold_timeout_s--> RETREAT (clearance gradient to standoff_m) --> HOLD_SAFE
    operator pause --> PAUSED (hold, disarm) --resume--> re-plan to the current station
    operator abort (any state) --> ABORT (clearance-checked path to the start) --> ABORTED
    a moved match (beyond replan thresholds) --> the leg is replaced by a join from the UAV's
             position to the first undone station, checked against old and new pose.
    a YAWING turbine (the match's yaw rate > yaw_rate_threshold_deg_s, yaw_track) with
             motion_retreat --> disarm, RETREAT against every plane the disc can reach (not
             replaced while its end stays safe) --> HOLD_SAFE until it held still
             superseded_pose_s --> re-plan around the final pose, join (docs/CONTRACTS.md 8.7)

The node feeds `tick(now, inputs)` and executes the returned actions; it never decides. Times are
seconds of the node's clock. Progress (stations done, start point) is written through `store`
(atomic file) after every change so a restart continues where it was.
"""
import enum
import math
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from .flight_plan import FlightPlan, PlanError
from .yaw_track import YawTrack

# The margin budget of trajectory_gen's config/trajectory.yaml (its inspection/margin comment):
# margin >= the tracking error (0.6 m) + the match's error (0.5 m) + the disc's swing towards the
# UAV while the executive reacts, max_yaw_rate_deg_s x YAW_SWING_S x the tip's distance from the
# tower axis (the yaw seen in the 1 Hz match <= 2.4 s after it starts + ~1 s until the
# retreating UAV outruns the disc)
MARGIN_WITHOUT_YAW_M = 0.6 + 0.5
YAW_SWING_S = 3.5


class State(enum.IntEnum):
    WAIT_MATCH = 0
    TRANSFER = 1
    DWELL = 2
    HOLD = 3
    RETREAT = 4
    HOLD_SAFE = 5
    PAUSED = 6
    RETURN = 7
    ABORT = 8
    DONE = 9
    ABORTED = 10
    FAILED = 11


INSPECTING = (State.TRANSFER, State.DWELL)
TERMINAL = (State.DONE, State.ABORTED, State.FAILED)


@dataclass
class ExecutiveConfig:
    """The executive's parameters. No defaults here: they live once, in config/executive.yaml
    (executive_node reads every key from it, strictly; the tests: test/core/executive_loop)."""

    max_turbine_age_s: float  # s, evidence older than this: not fresh (contract 8.2)
    max_odometry_age_s: float  # s
    arrival_tolerance_m: float  # m, position error to count as arrived
    arrival_speed_mps: float  # m/s, and slower than this
    settle_s: float  # s, both held this long
    min_shots: int  # shots that complete a station's dwell
    dwell_timeout_factor: float  # dwell time-out = factor x planned dwell
    transfer_timeout_factor: float  # leg time-out = factor x planned duration + 30 s
    hold_timeout_s: float  # s in HOLD before the retreat
    standoff_m: float  # m, clearance the retreat reaches
    replan_translation_m: float  # m, a match this far from the planned pose: re-plan
    replan_yaw_deg: float  # deg, or turned this much
    tracker_needs_idle: bool  # arrival also needs the tracker idle (TOPP: ACCEPT)
    max_stations: int  # 0 = every station; N = only the first N of the flight order
    # s: once the matcher has held a re-planned pose this long (no further move beyond the
    # thresholds), the pose flown before is refuted and no longer checked against
    superseded_pose_s: float
    # a match that has stayed within settled_yaw_deg / settled_translation_m of itself for
    # superseded_pose_s but differs from the plan's pose by more than that: re-plan once to it
    # (the residual a moving turbine leaves below replan_yaw_deg: 2 deg at a 30 m lever is more
    # than the plan's margin); 0 = off
    settled_yaw_deg: float
    settled_translation_m: float
    # a match that moves beyond the replan thresholds while inspecting (a nacelle yawing with
    # the wind) is a MOVING turbine: retreat to standoff_m against its newest pose and wait there
    # until it has held still (replan thresholds) for superseded_pose_s, then continue. False:
    # re-plan and join at once, following the motion
    motion_retreat: bool
    # the yaw RATE (yaw_track.YawTrack: least-squares slope of the accepted match yaws by
    # evidence time over yaw_rate_window_s): a turbine yawing faster than
    # yaw_rate_threshold_deg_s is MOVING (with motion_retreat: retreat at once, before the
    # match has moved by replan_yaw_deg). Every check while it moves is made against every rotor
    # plane the disc can reach: max_yaw_rate_deg_s (the yaw drive's fastest) in either
    # direction within yaw_reaction_s, and in the measured direction within yaw_horizon_s for
    # the retreat's target (see docs/CONTRACTS.md 8.7)
    yaw_rate_threshold_deg_s: float
    yaw_rate_window_s: float
    max_yaw_rate_deg_s: float
    yaw_reaction_s: float
    yaw_horizon_s: float

    def problems(self):
        out = []
        for k in ("max_turbine_age_s", "max_odometry_age_s", "arrival_tolerance_m",
                  "arrival_speed_mps", "dwell_timeout_factor", "transfer_timeout_factor",
                  "hold_timeout_s", "standoff_m", "replan_translation_m", "replan_yaw_deg",
                  "superseded_pose_s", "yaw_rate_threshold_deg_s", "yaw_rate_window_s",
                  "max_yaw_rate_deg_s", "yaw_reaction_s"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                out.append("%s must be > 0, got %r" % (k, v))
        for k in ("settled_yaw_deg", "settled_translation_m"):
            v = getattr(self, k)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                out.append("%s must be >= 0, got %r" % (k, v))
        if not (isinstance(self.yaw_horizon_s, (int, float)) and self.yaw_horizon_s >= 0):
            out.append("yaw_horizon_s must be >= 0, got %r" % self.yaw_horizon_s)
        if self.max_yaw_rate_deg_s < self.yaw_rate_threshold_deg_s:
            out.append("max_yaw_rate_deg_s (%r) must be >= yaw_rate_threshold_deg_s (%r)" % (
                self.max_yaw_rate_deg_s, self.yaw_rate_threshold_deg_s))
        if not self.settle_s >= 0:
            out.append("settle_s must be >= 0, got %r" % self.settle_s)
        if not self.max_stations >= 0:
            out.append("max_stations must be >= 0, got %r" % self.max_stations)
        if not isinstance(self.motion_retreat, bool):
            out.append("motion_retreat must be a bool, got %r" % self.motion_retreat)
        if not self.min_shots >= 0:
            out.append("min_shots must be >= 0, got %r" % self.min_shots)
        if self.dwell_timeout_factor < 1.0:
            out.append("dwell_timeout_factor must be >= 1, got %r" % self.dwell_timeout_factor)
        return out


@dataclass
class Inputs:
    """What the node knows at a tick (None = never received)."""
    match_accepted: bool = False
    match_age_s: Optional[float] = None  # evidence age: now - evidence stamp
    match_pose4: Optional[list] = None  # [x, y, z, yaw] world
    match_state: str = ""
    odom_position: Optional[np.ndarray] = None
    odom_speed: float = float("nan")
    odom_age_s: Optional[float] = None
    tracker_status: Optional[str] = None  # TOPP: OFF/ACCEPT/WAIT/ACTIVE; None: no status topic
    tracker_ready: bool = True  # the adapter can take a leg (TOPP: status known and not OFF)
    shots: int = 0  # shots counted since the last arm
    commands: List[str] = field(default_factory=list)  # operator: pause / resume / abort


@dataclass
class Action:
    kind: str  # send_leg | hold | gimbal | arm | disarm | state | station_done | log | replan
    leg: object = None
    value: object = None
    text: str = ""


@dataclass
class StationRecord:
    index: int
    station_id: int
    arrival_error_m: float = float("nan")
    dwell_planned_s: float = 0.0
    dwell_held_s: float = 0.0
    shots: int = 0
    timed_out: bool = False
    t_armed: float = float("nan")
    arrived: object = None  # odometry position (3,) when the dwell started


class Executive:
    def __init__(self, cfg: ExecutiveConfig, make_plan, store=None):
        """make_plan(pose4) -> FlightPlan (the node binds the turbine/inspection parameters);
        store: object with load() -> dict|None and save(dict) (progress.ProgressStore)."""
        bad = cfg.problems()
        if bad:
            raise ValueError("invalid executive parameters: " + "; ".join(bad))
        self.cfg, self.make_plan, self.store = cfg, make_plan, store
        self.state = State.WAIT_MATCH
        self.reason = "waiting for an accepted, fresh turbine match"
        self.t_state = None
        self.plan: Optional[FlightPlan] = None
        self.prev_pose4 = None  # the pose flown around before the last re-plan
        self.t_replan = None  # when the current plan replaced prev_pose4's
        self.retried_confirmed = False  # a failed join retried once the new pose was confirmed
        self.anchor_pose4, self.t_anchor = None, None  # the match held within the settled band
        self.motion_wait = False  # retreated from a moving turbine: wait until it is still
        self.still_pose4, self.t_still = None, None  # the match held within the replan band
        self.done: List[int] = []  # station ids done
        self.start_point = None
        self.current = -1  # station index being flown to / dwelt at
        self.leg = None
        self.t_leg = None
        self.t_in_tol = None
        self.rec: Optional[StationRecord] = None
        self.records: List[StationRecord] = []
        self.resume_to = None
        self.legs_sent = 0
        self.join_failures = 0  # consecutive legs that could not be planned safely
        self.transitions = []
        self.loaded = False
        self.replans = []  # one dict per re-plan (replan_record): when, why, from where, join
        # the accepted match's yaw by evidence time: rate and extrapolation (yaw_track)
        self.yaw = YawTrack(cfg.yaw_rate_window_s, math.radians(cfg.yaw_rate_threshold_deg_s))
        self.t_retreat_failed = None  # the last motion retreat that found no leg (retry 1/s)

    def load_progress(self):
        """The stations done and the start point of an interrupted run (read when the first
        plan is made, so that whoever starts the mission can set the file aside first)."""
        self.loaded = True
        saved = self.store.load() if self.store is not None else None
        if saved:
            self.done = [int(v) for v in saved.get("stations_done", [])]
            sp = saved.get("start_point")
            self.start_point = None if sp is None else np.asarray(sp, float)
        return saved

    # ---- helpers --------------------------------------------------------------------------
    def _to(self, state, reason, now, out):
        if state != self.state or reason != self.reason:
            self.transitions.append((now, self.state.name, state.name, reason))
            out.append(Action("state", value=int(state), text="%s -> %s: %s" % (
                self.state.name, state.name, reason)))
        if state != self.state:  # the state's clock (hold time-out) runs from its entry
            self.t_state = now
        self.state, self.reason = state, reason

    def _persist(self):
        if self.store is not None:
            self.store.save({"stations_done": list(self.done),
                             "start_point": None if self.start_point is None
                             else [float(v) for v in self.start_point],
                             "turbine_pose4": None if self.plan is None else self.plan.pose4})

    def match_ok(self, inp):
        return (inp.match_accepted and inp.match_age_s is not None
                and inp.match_age_s < self.cfg.max_turbine_age_s and inp.match_pose4 is not None)

    def odom_ok(self, inp):
        return (inp.odom_position is not None and inp.odom_age_s is not None
                and inp.odom_age_s < self.cfg.max_odometry_age_s)

    def why_not(self, inp):
        if not inp.match_accepted:
            return "turbine match not accepted (%s)" % (inp.match_state or "no match yet")
        if inp.match_age_s is None or not inp.match_age_s < self.cfg.max_turbine_age_s:
            return "turbine match stale: evidence %s s old (max %.1f)" % (
                "?" if inp.match_age_s is None else "%.1f" % inp.match_age_s,
                self.cfg.max_turbine_age_s)
        if not self.odom_ok(inp):
            return "odometry stale or missing (%s s, max %.1f)" % (
                "?" if inp.odom_age_s is None else "%.2f" % inp.odom_age_s,
                self.cfg.max_odometry_age_s)
        if not inp.tracker_ready:
            return "tracker not ready (status %s)" % inp.tracker_status
        return ""

    def yawing(self):
        """The turbine is yawing faster than yaw_rate_threshold_deg_s (and the reaction is on)."""
        return self.cfg.motion_retreat and self.yaw.moving

    def margin_problem(self, plan):
        """'' when the plan's margin covers the disc's swing at max_yaw_rate_deg_s (the budget
        above); else why not. Beyond it the reaction cannot keep safe_distance (a true 3 deg/s
        ramp with max_yaw_rate_deg_s 3 flew 13.6 m) and every new retreat's end fails the next
        tick's check (replaced at every tick: 212 retreats, 8.8 m from the rotor)."""
        r = plan.sweep_radius_m()
        swing = math.radians(self.cfg.max_yaw_rate_deg_s) * YAW_SWING_S * r
        room = plan.inspection.margin - MARGIN_WITHOUT_YAW_M
        if swing <= room:
            return ""
        return ("max_yaw_rate_deg_s %.2f deg/s swings the tip (%.1f m from the tower axis) "
                "%.2f m in %.1f s, more than trajectory_gen's inspection/margin %.2f m leaves "
                "(%.2f m after %.1f m tracking + match error): it covers <= %.2f deg/s, or "
                "needs a margin >= %.2f m" % (
                    self.cfg.max_yaw_rate_deg_s, r, swing, YAW_SWING_S, plan.inspection.margin,
                    room, MARGIN_WITHOUT_YAW_M,
                    math.degrees(max(0.0, room) / (YAW_SWING_S * r)),
                    swing + MARGIN_WITHOUT_YAW_M))

    def sweep(self, now, plan, reaction_s, horizon_s=0.0):
        """Yaw offsets (rad) relative to plan.pose4 of every rotor plane the disc can reach
        (yaw_track.YawTrack.sweep at max_yaw_rate_deg_s)."""
        return self.yaw.sweep(now, plan.pose4[3], math.radians(self.cfg.max_yaw_rate_deg_s),
                              reaction_s, horizon_s, radius_m=plan.sweep_radius_m())

    def _yaw_text(self, now):
        r = self.yaw.rate
        return "yaw rate %s deg/s, yaw now %.1f deg (extrapolated)" % (
            "?" if r is None else "%+.2f" % math.degrees(r), math.degrees(self.yaw.yaw_at(now)))

    def next_undone(self):
        n = self.cfg.max_stations or len(self.plan.stations)
        for st in self.plan.stations[:n]:
            if st.station_id not in self.done:
                return st.index
        return None

    def moved(self, pose4):
        a, b = self.plan.pose4, pose4
        dt = math.dist(a[:3], b[:3])
        dyaw = abs(math.remainder(a[3] - b[3], 2 * math.pi))
        return dt > self.cfg.replan_translation_m or math.degrees(dyaw) > self.cfg.replan_yaw_deg

    @staticmethod
    def _differs(a, b, m, deg):
        return (math.dist(a[:3], b[:3]) > m or
                math.degrees(abs(math.remainder(a[3] - b[3], 2 * math.pi))) > deg)

    def settled_off_plan(self, now, pose4):
        """True once when the match has settled (settled band, superseded_pose_s) away from
        the plan's pose by more than the settled band (see ExecutiveConfig)."""
        c = self.cfg
        if c.settled_yaw_deg <= 0 and c.settled_translation_m <= 0:
            return False
        m, deg = c.settled_translation_m or float("inf"), c.settled_yaw_deg or float("inf")
        if self.anchor_pose4 is None or self._differs(self.anchor_pose4, pose4, m, deg):
            self.anchor_pose4, self.t_anchor = list(pose4), now
            return False
        return (now - self.t_anchor >= c.superseded_pose_s
                and self._differs(self.plan.pose4, self.anchor_pose4, m, deg))

    def _send(self, leg, now, out, inp):
        """The single place a leg leaves: inspection legs only with a good match."""
        if leg.kind in ("transfer", "join") and not self.match_ok(inp):
            raise AssertionError("refusing to send an inspection leg without a fresh match")
        self.leg, self.t_leg, self.t_in_tol = leg, now, None
        self.legs_sent += 1
        out.append(Action("send_leg", leg=leg, text="%s leg to %s: %d points, %.1f m, %.1f s, "
                          "min clearance %.2f m" % (
                              leg.kind, "station index %d" % leg.target_index
                              if leg.target_index >= 0 else "(%.1f, %.1f, %.1f)" % tuple(leg.end),
                              len(leg.positions), leg.length_m(), leg.times[-1],
                              leg.min_clearance_m)))

    def _fly_to_station(self, index, now, out, inp, join_from=None, after_move=False):
        self.current = index
        st = self.plan.stations[index]
        try:
            if join_from is not None:
                also = self._also(now)
                leg = self.plan.join_leg(join_from, index, also)
            else:
                leg = self.plan.station_leg(index)
        except PlanError as e:
            self.join_failures += 1
            if join_from is not None and self.replans and self.replans[-1].get("join") is None:
                self.replans[-1].setdefault("join_failures", []).append(
                    {"t": round(now, 3), "station_id": st.station_id, "why": str(e)})
                out.append(Action("replan", value=self.replans[-1]))
            if self.join_failures >= 3:
                out.append(Action("hold", value=inp.odom_position))
                self._to(State.FAILED, "no safe leg to station %d after %d tries (%s): holding, "
                         "the pilot takes over" % (st.station_id, self.join_failures, e), now,
                         out)
                return
            why = "no safe leg to station %d (try %d): %s" % (st.station_id, self.join_failures,
                                                               e)
            # a turbine that has just moved (a yawing nacelle) may keep coming closer: after a
            # re-plan the UAV does not hold next to it, it retreats to the standoff at once
            if after_move and inp.odom_position is not None:
                try:
                    leg = self.plan.retreat_leg(inp.odom_position, self.cfg.standoff_m)
                except PlanError as e2:
                    why += "; retreat impossible (%s)" % e2
                else:
                    if self.state == State.DWELL:
                        out.append(Action("disarm"))
                        self.rec = None
                    self._send(leg, now, out, inp)
                    self._to(State.RETREAT, why + "; the turbine moved (clearance now %.1f m): "
                             "retreating %.1f m to the standoff %.1f m at once" % (
                                 self.plan.clearance(inp.odom_position), leg.length_m(),
                                 self.cfg.standoff_m), now, out)
                    return
            # stay in HOLD (its clock keeps running: after hold_timeout_s the retreat to the
            # standoff, from where the join is tried again)
            self._disarm_hold(now, out, why, inp, State.HOLD)
            return
        self.join_failures = 0
        if join_from is not None and self.replans and self.replans[-1].get("join") is None:
            self.replans[-1]["join"] = {
                "t": round(now, 3), "station_id": st.station_id, "index": index,
                "leg_length_m": round(leg.length_m(), 2),
                "leg_min_clearance_m": round(float(leg.min_clearance_m), 3),
                "checked_against": "new pose (safe_distance + margin) and the pose flown "
                                   "before (safe_distance)"}
            out.append(Action("replan", value=self.replans[-1]))
        self._send(leg, now, out, inp)
        self._to(State.TRANSFER, "to station %d (index %d of %d, %s/%s, r %.1f m)" % (
            st.station_id, index, len(self.plan.stations), st.side, st.level, st.radial_m),
            now, out)

    def _also(self, now):
        """The poses a path is also checked against: the one flown before the last re-plan,
        until the matcher has confirmed the new one for superseded_pose_s."""
        if self.prev_pose4 is None or (self.t_replan is not None and
                                       now - self.t_replan >= self.cfg.superseded_pose_s):
            return []
        return [self.prev_pose4]

    def _disarm_hold(self, now, out, reason, inp, state=State.HOLD):
        if self.state == State.DWELL:
            out.append(Action("disarm"))
            self.rec = None
        out.append(Action("hold", value=None if inp.odom_position is None
                          else np.asarray(inp.odom_position, float)))
        self.leg = None
        self._to(state, reason, now, out)

    def _start_return(self, kind, now, out, inp):
        state = State.ABORT if kind == "abort" else State.RETURN
        if self.state == State.DWELL:
            out.append(Action("disarm"))
        if self.plan is None or self.start_point is None or inp.odom_position is None:
            out.append(Action("hold", value=inp.odom_position))
            self._to(State.ABORTED if kind == "abort" else State.FAILED,
                     "%s before any plan: holding where it is" % kind, now, out)
            return
        also = self._also(now)
        try:
            leg = self.plan.path_to(inp.odom_position, self.start_point, kind, also)
        except PlanError as e:
            out.append(Action("hold", value=inp.odom_position))
            self._to(State.FAILED, "%s: %s; holding" % (kind, e), now, out)
            return
        self._send(leg, now, out, inp)
        self._to(state, "%s to the start point (%.1f, %.1f, %.1f): %.1f m, min clearance "
                 "%.2f m" % (kind, *self.start_point, leg.length_m(), leg.min_clearance_m),
                 now, out)

    def _arrived(self, now, inp, goal):
        err = float(np.linalg.norm(np.asarray(inp.odom_position) - goal))
        ok = (err <= self.cfg.arrival_tolerance_m and inp.odom_speed <= self.cfg.arrival_speed_mps
              and (not self.cfg.tracker_needs_idle or inp.tracker_status in (None, "ACCEPT")))
        if not ok:
            self.t_in_tol = None
            return False, err
        if self.t_in_tol is None:
            self.t_in_tol = now
        return now - self.t_in_tol >= self.cfg.settle_s, err

    # ---- the machine ----------------------------------------------------------------------
    def tick(self, now, inp: Inputs):
        """One decision: the commands and the guards every state shares (abort, odometry lost,
        pause), the match checks of the inspecting states, then the current state's own step.
        Returns the actions for the node to execute, in order."""
        out: List[Action] = []
        if self.t_state is None:
            self.t_state = now
        cmds = [c.strip().lower() for c in inp.commands]
        self._track_yaw(now, inp)
        if "abort" in cmds and self.state not in TERMINAL + (State.ABORT,):
            self._start_return("abort", now, out, inp)
            return out
        s = self.state
        if s in TERMINAL:
            return out
        if self._hold_if_odometry_lost(now, out, inp):
            return out
        if "pause" in cmds and s in INSPECTING + (State.HOLD, State.HOLD_SAFE, State.WAIT_MATCH):
            self.resume_to = self.current
            self._disarm_hold(now, out, "paused by the operator", inp, State.PAUSED)
            return out
        if s == State.PAUSED:
            if "resume" in cmds:
                self._resume(now, out, inp, "resumed by the operator")
        elif s == State.WAIT_MATCH:
            self._tick_wait_match(now, out, inp)
        elif s in INSPECTING and self._react_to_the_match(now, out, inp):
            pass  # the match (lost, moving, moved, settled off the plan) decided this tick
        elif s == State.TRANSFER:
            self._tick_transfer(now, out, inp)
        elif s == State.DWELL:
            self._tick_dwell(now, out, inp)
        elif s == State.HOLD:
            self._tick_hold(now, out, inp)
        elif s == State.RETREAT:
            self._tick_retreat(now, out, inp)
        elif s == State.HOLD_SAFE:
            self._tick_hold_safe(now, out, inp)
        elif s in (State.RETURN, State.ABORT):
            self._tick_return(now, out, inp)
        return out

    def _track_yaw(self, now, inp):
        """Feed the accepted match's yaw (by evidence time) to the yaw track; a match that is
        not accepted resets it (a new acceptance may be anywhere: no rate across it)."""
        if self.match_ok(inp):
            self.yaw.add(now - inp.match_age_s, inp.match_pose4[3])
        elif not inp.match_accepted:
            self.yaw.reset()

    def _hold_if_odometry_lost(self, now, out, inp):
        """Odometry lost while flying: nothing can be flown (abort / return included), hold.
        True when it held (the tick ends)."""
        if self.state in (State.WAIT_MATCH, State.HOLD, State.HOLD_SAFE, State.PAUSED) \
                or self.odom_ok(inp):
            return False
        self.resume_to = self.current
        self._disarm_hold(now, out, "odometry stale or missing (%s s, max %.1f)" % (
            "?" if inp.odom_age_s is None else "%.2f" % inp.odom_age_s,
            self.cfg.max_odometry_age_s), inp)
        return True

    def _tick_wait_match(self, now, out, inp):
        """WAIT_MATCH: once the match, odometry and tracker are good and the turbine holds
        still, make the plan (continuing an interrupted run's progress) and fly to the first
        undone station."""
        why = self.why_not(inp)
        if why:
            # a new kind of reason is a transition; its changing figures (ages) are not
            if why.split(":")[0].split("(")[0] != self.reason.split(":")[0].split("(")[0]:
                self._to(State.WAIT_MATCH, why, now, out)
            return
        if self.yawing():
            why = "the turbine is yawing (%s): waiting until it holds still" % (
                self._yaw_text(now))
            if why.split("(")[0] != self.reason.split("(")[0]:
                self._to(State.WAIT_MATCH, why, now, out)
            return
        if not self.loaded and self.load_progress():
            out.append(Action("log", text="progress file: stations %s done already, "
                              "not flown again; start point %s" % (self.done,
                                                                   self.start_point)))
        self.plan = self.make_plan(inp.match_pose4)
        bad = self.margin_problem(self.plan)
        if bad:
            out.append(Action("hold", value=inp.odom_position))
            self._to(State.FAILED, bad + ": not flying, the pilot takes over", now, out)
            return
        if self.start_point is None:
            self.start_point = np.asarray(inp.odom_position, float).copy()
        self._persist()
        out.append(Action("log", text="plan: %d stations (%d done already), turbine at "
                          "[%.2f, %.2f, %.2f, %.1f deg], start point (%.1f, %.1f, %.1f)" % (
                              len(self.plan.stations), len(self.done), *self.plan.pose4[:3],
                              math.degrees(self.plan.pose4[3]), *self.start_point)))
        self._continue(now, out, inp, join=True)

    def _react_to_the_match(self, now, out, inp):
        """TRANSFER / DWELL: the match lost (hold), the turbine yawing (motion retreat), the
        match moved beyond the replan thresholds (retreat or re-plan) or settled off the plan's
        pose (re-plan). True when one of them decided this tick."""
        if not self.match_ok(inp):
            self.resume_to = self.current
            self._disarm_hold(now, out, self.why_not(inp), inp)
            return True
        if self.yawing() and self._motion_retreat(
                now, out, inp, "turbine yawing (%s)" % self._yaw_text(now)):
            return True
        if self.moved(inp.match_pose4):
            why = "turbine match moved to [%.2f, %.2f, %.2f, %.1f deg]" % (
                *inp.match_pose4[:3], math.degrees(inp.match_pose4[3]))
            if self.cfg.motion_retreat and self._motion_retreat(now, out, inp, why):
                return True
            self._replan(now, out, inp, why)
            return True
        if self.settled_off_plan(now, inp.match_pose4):
            self._replan(now, out, inp, "turbine match settled at [%.2f, %.2f, %.2f, %.1f deg]"
                         " for %.0f s, off the plan's pose" % (
                             *inp.match_pose4[:3], math.degrees(inp.match_pose4[3]),
                             now - self.t_anchor))
            return True
        return False

    def _tick_transfer(self, now, out, inp):
        """TRANSFER: arrived and settled at the station: gimbal, arm, DWELL; the leg's time
        out: hold."""
        st = self.plan.stations[self.current]
        arrived, err = self._arrived(now, inp, st.position)
        if arrived:
            self.rec = StationRecord(self.current, st.station_id, round(err, 3),
                                     st.dwell_s, t_armed=now,
                                     arrived=np.asarray(inp.odom_position, float).copy())
            out.append(Action("gimbal", value=st.gimbal_pitch))
            out.append(Action("arm"))
            self._to(State.DWELL, "at station %d (error %.2f m): gimbal %.1f deg, armed, "
                     "dwell %.1f s" % (st.station_id, err, math.degrees(st.gimbal_pitch),
                                       st.dwell_s), now, out)
        elif now - self.t_leg > self.cfg.transfer_timeout_factor * self.leg.times[-1] + 30:
            self.resume_to = self.current
            self._disarm_hold(now, out, "station %d not reached in time (error %.1f m)"
                              % (st.station_id, err), inp)

    def _tick_dwell(self, now, out, inp):
        """DWELL: held dwell_s with min_shots (or timed out): disarm, the station done
        (persisted), on to the next one."""
        st = self.plan.stations[self.current]
        held = now - self.rec.t_armed
        enough = held >= st.dwell_s and inp.shots >= self.cfg.min_shots
        timeout = held >= self.cfg.dwell_timeout_factor * st.dwell_s
        if not (enough or timeout):
            return
        out.append(Action("disarm"))
        self.rec.dwell_held_s, self.rec.shots = round(held, 3), inp.shots
        self.rec.timed_out = not enough
        self.records.append(self.rec)
        self.done.append(st.station_id)
        self._persist()
        out.append(Action("station_done", value=self.rec))
        out.append(Action("log", text="station %d done: %d shots in %.2f s (planned "
                          "%.2f s)%s" % (st.station_id, inp.shots, held, st.dwell_s,
                                         ", TIMED OUT" if timeout and not enough else "")))
        self.rec = None
        self._continue(now, out, inp, join=False)

    def _tick_hold(self, now, out, inp):
        """HOLD: a yawing turbine: motion retreat; conditions back (or, after failed joins, the
        re-planned pose confirmed): resume; held hold_timeout_s: retreat to the standoff."""
        why = self.why_not(inp)
        if not why and self.yawing() and self._motion_retreat(
                now, out, inp, "turbine yawing while holding (%s)" % self._yaw_text(now)):
            return
        confirmed = (self.join_failures > 0 and not self.retried_confirmed
                     and self.prev_pose4 is not None and self.t_replan is not None
                     and now - self.t_replan >= self.cfg.superseded_pose_s)
        if not why and (self.join_failures == 0 or confirmed):
            if confirmed:
                self.retried_confirmed = True
            self._resume(now, out, inp, "conditions back" if not confirmed else
                         "the re-planned pose confirmed for %.0f s (the pose before is "
                         "refuted)" % (now - self.t_replan))
        elif now - self.t_state >= self.cfg.hold_timeout_s and self.plan is not None \
                and inp.odom_position is not None:
            self._retreat_after_hold(now, out, inp, why)

    def _retreat_after_hold(self, now, out, inp, why):
        """Held hold_timeout_s: retreat to standoff_m (HOLD_SAFE when no retreat exists)."""
        try:
            leg = self.plan.retreat_leg(inp.odom_position, self.cfg.standoff_m)
        except PlanError as e:
            self._to(State.HOLD_SAFE, "retreat impossible (%s): holding" % e, now, out)
            return
        if leg.length_m() < self.cfg.arrival_tolerance_m:
            # already at the standoff: a (near) zero-length leg is not sent (the TOPP tracker
            # emulator retimes it into millions of samples: never idle, never arrived)
            self._to(State.HOLD_SAFE, "held %.0f s (%s): at the standoff %.1f m already "
                     "(retreat %.2f m < arrival_tolerance_m): holding" % (
                         now - self.t_state, why, self.cfg.standoff_m, leg.length_m()),
                     now, out)
            return
        self._send(leg, now, out, inp)
        self._to(State.RETREAT, "held %.0f s (%s): retreating %.1f m to the standoff "
                 "%.1f m" % (now - self.t_state, why, leg.length_m(), self.cfg.standoff_m),
                 now, out)

    def _tick_retreat(self, now, out, inp):
        """RETREAT: from a moving turbine, a new retreat when the running one's end is no longer
        safe; arrived at the standoff: HOLD_SAFE."""
        if self.motion_wait and self.match_ok(inp) and self._retreat_again_if_end_unsafe(
                now, out, inp):
            return
        arrived, _ = self._arrived(now, inp, self.leg.end)
        if arrived:
            self.leg = None
            self._to(State.HOLD_SAFE, "at the standoff distance: holding until the match "
                     "is back (%s)" % (self.why_not(inp) or "ok"), now, out)

    def _retreat_again_if_end_unsafe(self, now, out, inp):
        """The running retreat is NOT replaced while its end stays safe (a new trajectory
        restarts the tracker from rest, from the UAV's lagging position: replaced every 2 s, the
        retreat of the full demo made 4 m in 17 s): its end against every plane reachable until
        the UAV is there plus the reaction time. True when a new retreat was sent."""
        left = max(0.0, float(self.leg.times[-1]) - (now - self.t_leg))
        offs = self.sweep(now, self.plan, self.cfg.yaw_reaction_s,
                          left + self.cfg.yaw_reaction_s)
        c_end = self.plan.clearance_swept(self.leg.end, offs)
        return c_end < self._motion_bar() and self._motion_retreat(
            now, out, inp, "retreat end %.1f m from the planes the disc reaches in "
            "%.0f s (%s)" % (c_end, left + self.cfg.yaw_reaction_s, self._yaw_text(now)))

    def _tick_hold_safe(self, now, out, inp):
        """HOLD_SAFE: after a motion retreat, wait until the turbine has held still; otherwise
        resume as soon as the conditions are back."""
        if self.motion_wait:
            self._wait_until_still(now, out, inp)
        elif not self.why_not(inp):
            self._resume(now, out, inp, "conditions back after the retreat")

    def _wait_until_still(self, now, out, inp):
        """At the standoff from a moving turbine: retreat further when the planes the disc can
        reach come closer than the bar; once the match has held still (replan band, no yaw
        rate) for superseded_pose_s, re-plan around it and resume."""
        if not self.match_ok(inp):
            return
        if inp.odom_position is not None:
            offs = self.sweep(now, self.plan, self.cfg.yaw_reaction_s)
            c_here = self.plan.clearance_swept(inp.odom_position, offs)
            if c_here < self._motion_bar() and self._motion_retreat(
                    now, out, inp, "at the standoff, %.1f m from the planes the disc "
                    "reaches in %.0f s (%s)" % (c_here, self.cfg.yaw_reaction_s,
                                                self._yaw_text(now))):
                return
        if self.still_pose4 is None or self.yaw.moving or self._differs(
                self.still_pose4, inp.match_pose4, self.cfg.replan_translation_m,
                self.cfg.replan_yaw_deg):
            self.still_pose4, self.t_still = list(inp.match_pose4), now
            return
        if now - self.t_still < self.cfg.superseded_pose_s:
            return
        self._replan_after_still(now, out, inp)

    def _replan_after_still(self, now, out, inp):
        """Held still: the poses before (the one the retreat was planned around included) are
        refuted; re-plan around the newest one and continue from there."""
        self.motion_wait = False
        was_pose = self.plan.pose4
        self.prev_pose4, self.plan = None, self.make_plan(inp.match_pose4)
        self.t_replan, self.retried_confirmed = now, False
        self._persist()
        k = self.next_undone()
        why = "the turbine held still for %.0f s at the standoff" % (now - self.t_still)
        self.replans.append(replan_record(
            now, why + ": re-planned around its newest pose (the poses before refuted)",
            self.state, None, was_pose, self.plan.pose4, inp.odom_position,
            list(self.done), None if k is None else self.plan.stations[k].station_id))
        out.append(Action("replan", value=self.replans[-1]))
        self._resume(now, out, inp, why)

    def _tick_return(self, now, out, inp):
        """RETURN / ABORT: at the start point: DONE / ABORTED (landing hand-over)."""
        arrived, err = self._arrived(now, inp, self.leg.end)
        if arrived:
            self.leg = None
            self._to(State.DONE if self.state == State.RETURN else State.ABORTED,
                     "at the start point (error %.2f m): landing hand-over" % err, now, out)

    def _motion_retreat(self, now, out, inp, why):
        """The turbine moves (yaws faster than yaw_rate_threshold_deg_s, or its match moved
        beyond replan_*) while the UAV inspects: re-plan to its newest pose (recorded as a
        re-plan) and retreat to standoff_m against every plane the disc can reach (`sweep`: the
        reaction band both ways, the measured direction over yaw_horizon_s); False if no retreat
        leg exists (the caller re-plans and joins as without motion_retreat; retried after 1 s)."""
        if inp.odom_position is None:
            return False
        if self.t_retreat_failed is not None and now - self.t_retreat_failed < 1.0:
            return False
        cand = self.make_plan(inp.match_pose4)
        # against every plane the disc can reach: the reaction band both ways, the measured
        # direction over yaw_horizon_s (without a measured rate: the reaction band)
        offs = self.sweep(now, cand, self.cfg.yaw_reaction_s, self.cfg.yaw_horizon_s)
        try:
            leg = cand.retreat_leg(inp.odom_position, self.cfg.standoff_m, yaw_offsets=offs)
        except PlanError as e:
            self.t_retreat_failed = now
            out.append(Action("log", text="%s: no retreat (%s): joining instead" % (why, e)))
            return False
        self.t_retreat_failed = None
        was, cur = self.state, self.current
        cur_id = self.plan.stations[cur].station_id if cur >= 0 else None
        if self.state == State.DWELL:
            out.append(Action("disarm"))
            self.rec = None
        self.prev_pose4, self.plan = self.plan.pose4, cand
        self.t_replan, self.retried_confirmed = now, False
        self._persist()
        k = self.next_undone()
        self.replans.append(replan_record(
            now, why + ": the turbine is moving, retreat to the standoff", was, cur_id,
            self.prev_pose4, self.plan.pose4, inp.odom_position, list(self.done),
            None if k is None else self.plan.stations[k].station_id))
        r = self.yaw.rate
        self.replans[-1]["retreat"] = {"length_m": round(leg.length_m(), 2),
                                       "standoff_m": self.cfg.standoff_m,
                                       "from_clearance_m": round(self.plan.clearance(
                                           inp.odom_position), 2),
                                       "yaw_rate_deg_s": None if r is None
                                       else round(math.degrees(r), 3),
                                       "swept_yaw_deg": [round(math.degrees(offs[0]), 2),
                                                         round(math.degrees(offs[-1]), 2)],
                                       "leg_min_clearance_swept_m": round(leg.min_clearance_m,
                                                                          2)}
        out.append(Action("replan", value=self.replans[-1]))
        self.motion_wait, self.still_pose4 = True, None
        self.resume_to = self.current
        self._send(leg, now, out, inp)
        self._to(State.RETREAT, "%s: the turbine is moving: retreating %.1f m to the standoff "
                 "%.1f m (clearance now %.1f m), waiting there until it has held still for %.0f s"
                 % (why, leg.length_m(), self.cfg.standoff_m,
                    self.plan.clearance(inp.odom_position), self.cfg.superseded_pose_s),
                 now, out)
        return True

    def _motion_bar(self):
        """The clearance (m) a position must keep against the planes the disc can reach: the
        plan's safe_distance + margin."""
        i = self.plan.inspection
        return i.safe_distance + i.margin

    def _continue(self, now, out, inp, join, after_move=False):
        k = self.next_undone()
        if k is None:
            self._start_return("return", now, out, inp)
            return
        # the planned route when it continues from the station just done; else a join from
        # wherever the UAV is (first leg, re-plan, restart, resume)
        prev_done = k > 0 and self.plan.stations[k - 1].station_id in self.done
        if join or not prev_done:
            self._fly_to_station(k, now, out, inp, join_from=inp.odom_position,
                                 after_move=after_move)
        else:
            self._fly_to_station(k, now, out, inp)

    def _resume(self, now, out, inp, why):
        why_not = self.why_not(inp)
        if why_not:
            self._to(State.HOLD, why + ", but " + why_not, now, out)
            return
        if self.plan is None:
            self._to(State.WAIT_MATCH, why, now, out)
            return
        if self.yawing() and self._motion_retreat(
                now, out, inp, "%s, but the turbine is yawing (%s)" % (why, self._yaw_text(now))):
            return
        moved = self.moved(inp.match_pose4)
        if moved:
            self.prev_pose4 = self.plan.pose4
            self.plan = self.make_plan(inp.match_pose4)
            self.t_replan, self.retried_confirmed = now, False
            k = self.next_undone()
            self.replans.append(replan_record(
                now, "turbine match moved while holding (%s)" % why, self.state,
                None, self.prev_pose4, self.plan.pose4, inp.odom_position, list(self.done),
                None if k is None else self.plan.stations[k].station_id))
            out.append(Action("replan", value=self.replans[-1]))
        out.append(Action("log", text=why + ": continuing from the UAV's position"))
        self._continue(now, out, inp, join=True, after_move=moved)

    def _replan(self, now, out, inp, why):
        was, cur = self.state, self.current
        cur_id = self.plan.stations[cur].station_id if cur >= 0 else None
        if self.state == State.DWELL:
            out.append(Action("disarm"))
            self.rec = None
        self.prev_pose4 = self.plan.pose4
        self.plan = self.make_plan(inp.match_pose4)
        self.t_replan, self.retried_confirmed = now, False
        self._persist()
        k = self.next_undone()
        self.replans.append(replan_record(
            now, why, was, cur_id, self.prev_pose4, self.plan.pose4, inp.odom_position,
            list(self.done), None if k is None else self.plan.stations[k].station_id))
        out.append(Action("replan", value=self.replans[-1]))
        out.append(Action("log", text="re-plan (%s): %d of %d stations done, continuing at "
                          "station %s" % (why, len(self.done), len(self.plan.stations),
                                          "-" if k is None else self.plan.stations[k].station_id)))
        self._continue(now, out, inp, join=True, after_move=True)


def replan_record(now, why, state, station_id, pose_from, pose_to, uav, done, join_id):
    """What the report says about one re-plan: when (node clock, s), why, what the executive was
    doing (state, station: a DWELL is interrupted and its station dwelt at again), the turbine
    pose before / after ([x, y, z, yaw rad] world) and the yaw change, where the UAV was, the
    stations already done (not flown again) and the station the join leg goes to (``join`` is
    filled in when the leg is planned; ``join_failures`` lists the tries that found no safe leg)."""
    dyaw = math.degrees(math.remainder(pose_to[3] - pose_from[3], 2 * math.pi))
    return {"t": round(now, 3), "why": why, "state": state.name,
            "from_station_id": station_id,
            "interrupted_dwell": state == State.DWELL,
            "pose_from": [round(float(v), 4) for v in pose_from],
            "pose_to": [round(float(v), 4) for v in pose_to],
            "yaw_change_deg": round(dyaw, 3),
            "translation_m": round(math.dist(pose_from[:3], pose_to[:3]), 3),
            "uav": None if uav is None else [round(float(v), 3) for v in uav],
            "stations_done": list(done),
            "skipped_already_done": list(done),
            "join_station_id": join_id, "join": None}
