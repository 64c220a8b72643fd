"""The executive's reaction to a yawing nacelle (issue 12), ROS-free: synthetic yaw ramps with a
known truth. The executive flies the TOPP tracker emulator + the multirotor model in 5 m/s gusts
(turbine_inspection.uav_sim, seeded); the turbine's TRUE yaw ramps at a known rate; the executive
sees it as the demo's matcher delivers it (one accepted pose per second, stamped with its
evidence, the pose lagging the truth at that stamp by 0.75 s, delivered 0.2 s after the stamp);
every 50 ms the UAV's position is scored against the TRUE turbine at that instant.

Seen to fail without the reaction: with the executive of the commit before it (the retreat
triggered by a 2 deg step of the match and replaced at every further step, 4-8 retreats) the
ramp tests fail: 13.74 m from the moving rotor in back_tip_dwell, and the retreat count / the
reaction time (< 3.5 s, before a 2 deg match step) in every case (turbine_inspection/README.md).
`test_the_ramps_are_dangerous_without_a_reaction`: an executive that never learns of the yaw
goes far inside the safe distance on the same ramps (the bar is not vacuous)."""
import math

import numpy as np
import pytest

from executive_loop import execute, executive_config, shots_since_arm
from trajectory_gen import cli as tg_cli
from trajectory_gen.params import TurbineParams
from trajectory_gen.geometry import TurbineGeometry
from trajectory_gen.trajectory import generate
from turbine_inspection.executive import Executive, Inputs, State
from turbine_inspection.flight_plan import FlightPlan
from turbine_inspection.uav_sim import SimulatedUav, ToppParams, UavParams
from turbine_inspection.yaw_track import YawTrack

POSE = [10.0, -5.0, 0.0, 0.5]
TP = TurbineParams()
# the demo's inspection parameters and executive configuration, read from the files the nodes load
# (trajectory_gen's config/trajectory.yaml: the 3 m margin; config/executive.yaml), not copied here
IP = tg_cli.default_inspection()
BASE = generate(TP, IP)
SAFE = IP.safe_distance
GEOM = TurbineGeometry(TP)


def config(**kw):
    """executive.yaml's values (the TOPP tracker: it needs idle before a new leg), then `kw`."""
    return executive_config(**kw)


class YawRamp:
    """True yaw: POSE yaw + rate x (t - t0) until it has turned total_deg (a magnitude; the
    direction is the rate's), from t0 (set by the flight)."""

    def __init__(self, rate_deg_s, total_deg):
        self.rate, self.total, self.t0 = math.radians(rate_deg_s), math.radians(total_deg), None

    def yaw(self, t):
        if self.t0 is None or t <= self.t0:
            return POSE[3]
        d = min(abs(self.rate) * (t - self.t0), abs(self.total))
        return POSE[3] + math.copysign(d, self.rate)


class YawFlight:
    """The executive in a 20 Hz loop with the emulator; the match as the demo's matcher gives
    it (see the module docstring); the ramp starts when `start_when(executive)` first holds."""

    def __init__(self, cfg, ramp, start_when, seed=1, max_stations=0, period_s=1.0,
                 lag_s=0.75, delivery_s=0.2, noise_deg=0.03, blind=False):
        self.cfg = cfg
        self.ramp, self.start_when = ramp, start_when
        self.ex = Executive(cfg, lambda p4: FlightPlan(TP, IP, p4, BASE))
        self.ex.cfg.max_stations = max_stations
        plan = FlightPlan(TP, IP, POSE, BASE)
        self.start = plan.traj.pos[0] + [0, 0, 3.0]
        self.uav = SimulatedUav(ToppParams(), UavParams(seed=seed, gust_amplitude_mps=5.0),
                                self.start, 0.0)
        self.rng = np.random.default_rng(seed)
        self.period, self.lag, self.delivery, self.noise = period_s, lag_s, delivery_s, \
            math.radians(noise_deg)
        self.now, self.armed_t, self.seed, self.blind = 0.0, None, seed, blind
        self.t_ev, self.match_yaw = None, POSE[3]
        self.t_flown, self.flown, self.st_flown = [], [], []
        self.legs, self.states = [], []

    def _start(self, pos):
        try:
            return self.start_when(self.ex, self.now, pos)
        except TypeError:
            return self.start_when(self.ex, self.now)

    def true_clearances(self, t, pos):
        """Min clearance (m) of each position from rotor/hub/tower/nacelle of the TRUE turbine
        at its time (vectorised)."""
        t, p = np.asarray(t, float), np.asarray(pos, float)
        yaw = np.array([self.ramp.yaw(v) for v in t])
        q = p - np.asarray(POSE[:3])
        c, s = np.cos(yaw), np.sin(yaw)
        qt = np.stack([c * q[:, 0] + s * q[:, 1], -s * q[:, 0] + c * q[:, 1], q[:, 2]], axis=1)
        return np.min(np.stack(list(GEOM.clearances(qt).values())), axis=0)

    @property
    def worst(self):
        """(clearance m vs the TRUE turbine, (t, executive state, true yaw change deg))."""
        c = self.true_clearances(self.t_flown, self.flown)
        k = int(np.argmin(c))
        return float(c[k]), (round(self.t_flown[k], 2), self.st_flown[k], round(math.degrees(
            self.ramp.yaw(self.t_flown[k]) - POSE[3]), 2))

    def step(self, dt=0.05):
        self.now += dt
        pos = self.uav.step(self.now)
        if self.ramp.t0 is None and self._start(pos):
            self.ramp.t0 = self.now
        # the matcher: an evaluation per period, its pose the truth lag_s before its evidence
        te = math.floor((self.now - self.delivery) / self.period) * self.period
        if self.t_ev is None or te > self.t_ev:
            self.t_ev = te
            self.match_yaw = (POSE[3] if self.blind else self.ramp.yaw(te - self.lag)) + \
                self.rng.normal(0.0, self.noise)
        self.t_flown.append(self.now)
        self.flown.append(pos.copy())
        self.st_flown.append(self.ex.state.name)
        inp = Inputs(True, self.now - self.t_ev, POSE[:3] + [self.match_yaw], "TRACKING",
                     pos.copy(), float(np.linalg.norm(self.uav.model.vel)), 0.02,
                     self.uav.tracker.status(), True, shots_since_arm(self), [])
        execute(self, self.ex.tick(self.now, inp))

    def run(self, max_s=1500.0):
        while self.ex.state not in (State.DONE, State.FAILED, State.ABORTED):
            assert self.now < max_s, "timed out in %s (%s), seed %d" % (
                self.ex.state.name, self.ex.reason, self.seed)
            self.step()
        return self


def dwelling_at(station_id):
    def pred(ex, _now):
        return ex.state == State.DWELL and ex.plan.stations[ex.current].station_id == station_id
    return pred


def transferring_to(station_id, before_m):
    """While the UAV flies the leg into station_id, before_m before its end (the yaw starts
    with the UAV moving towards the swinging disc)."""
    def pred(ex, _now, pos=None):
        if ex.state != State.TRANSFER or ex.plan.stations[ex.current].station_id != station_id:
            return False
        return pos is not None and np.linalg.norm(pos - ex.leg.end) <= before_m
    return pred


# the stations where a +yaw swings the disc towards the UAV (back, +y) and a -yaw (front, +y)
CASES = [
    # (name, rate deg/s, total deg, start predicate, stations flown)
    ("back_tip_dwell_+1dps", 1.0, 20.0, dwelling_at(3), 6),
    ("back_above_dwell_+1dps", 1.0, 20.0, dwelling_at(6), 8),
    ("front_tip_dwell_-1dps", -1.0, 20.0, dwelling_at(2), 4),
    ("back_tip_transfer_+1dps", 1.0, 20.0, transferring_to(3, 8.0), 6),
]


@pytest.mark.parametrize("name,rate,total,when,n", CASES, ids=[c[0] for c in CASES])
def test_yaw_ramp_keeps_the_safe_distance_from_the_moving_rotor(name, rate, total, when, n):
    f = YawFlight(config(), YawRamp(rate, total), when, seed=1, max_stations=n).run()
    ex = f.ex
    assert f.ramp.t0 is not None, "%s: the ramp never started (seed %d)" % (name, f.seed)
    retreats = [r for r in ex.replans if r.get("retreat")]
    assert f.worst[0] >= SAFE, (
        "%s: flown %.2f m from the moving rotor (< %.1f m) at %s; retreats %s (seed %d)" % (
            name, f.worst[0], SAFE, f.worst[1], [(r["t"], r["why"], r["retreat"])
                                               for r in retreats], f.seed))
    # the reaction came from the RATE, before the match had moved by replan_yaw_deg
    assert retreats and "yawing" in retreats[0]["why"], [r["why"] for r in ex.replans]
    assert retreats[0]["t"] - f.ramp.t0 < 3.5, (retreats[0]["t"] - f.ramp.t0, retreats[0])
    assert abs(retreats[0]["yaw_change_deg"]) < ex.cfg.replan_yaw_deg, retreats[0]
    # the running retreat is not replaced every match step (a new trajectory restarts the
    # tracker from rest at the UAV's lagging position)
    assert len(retreats) <= 2, [(r["t"], r["why"]) for r in retreats]
    # once still, one re-plan around the final pose and a join that is found at once (the
    # poses before are refuted, not checked against)
    still = [r for r in ex.replans if "held still" in r["why"]]
    assert still and still[-1]["join"] is not None, still
    assert not any(r.get("join_failures") for r in ex.replans), [
        (r["why"], r["join_failures"]) for r in ex.replans if r.get("join_failures")]
    assert abs(math.degrees(still[-1]["pose_to"][3] - POSE[3]) - math.copysign(total, rate)) \
        < 1.0, still[-1]
    # every station flown after all (re-planned around the new pose): coverage kept
    assert ex.state == State.DONE, (ex.state.name, ex.reason)
    assert sorted(ex.done) == list(range(n)), ex.done


def test_the_ramps_are_dangerous_without_a_reaction():
    """The bar above is not vacuous: the same ramps flown by an executive that never learns of
    the yaw (the match frozen at the start pose) go far inside the safe distance."""
    for name, rate, total, when, n in CASES:
        if "tip" not in name:
            continue
        f = YawFlight(config(), YawRamp(rate, total), when, seed=1, max_stations=n,
                      blind=True).run()
        assert f.worst[0] < SAFE - 3.0, (name, f.worst)


def test_yaw_track_rate_and_detection_on_a_known_ramp():
    rng = np.random.default_rng(7)
    tr = YawTrack(2.5, math.radians(0.2))
    t0, rate = 20.0, math.radians(1.0)
    detected = None
    for k in range(60):
        t = float(k)
        truth = 0.3 + rate * max(0.0, t - 0.75 - t0)
        tr.add(t, truth + rng.normal(0.0, math.radians(0.03)))
        if tr.moving and detected is None:
            detected = t
        if t < t0 + 1:
            assert not tr.moving, ("still turbine taken as moving at %.0f s: rate %.3f deg/s "
                                   "(seed 7)" % (t, math.degrees(tr.rate)))
    assert detected is not None and detected - t0 <= 2.5, detected
    # the fitted rate converges to the truth within the window
    tr2 = YawTrack(2.5, math.radians(0.2))
    for k in range(10):
        tr2.add(float(k), rate * k)
    assert abs(math.degrees(tr2.rate) - 1.0) < 1e-9
    assert abs(tr2.yaw_at(12.0) - rate * 12.0) < 1e-9
    # a repeated evidence stamp is the same evaluation; an older one restarts the track
    assert not tr2.add(9.0, rate * 9.0)
    assert tr2.add(3.0, 0.0) and tr2.rate is None


def test_yaw_track_ignores_a_refinement_step():
    """A still match that refines by 0.3 deg in one evaluation (seen in the demo: 0.15-0.28 deg)
    is not a moving turbine."""
    tr = YawTrack(2.5, math.radians(0.2))
    for k in range(10):
        tr.add(float(k), math.radians(30.0 + (0.3 if k >= 5 else 0.0)))
        assert not tr.moving, (k, math.degrees(tr.rate))


def test_sweep_covers_every_plane_reached_within_the_reaction_time():
    """Every point's clearance against the turbine at ANY yaw the disc reaches within the
    reaction time at max rate (either direction) is >= the swept clearance - 0.05 m (the
    spacing's bound), and the swept one is never above the one at the current yaw."""
    tr = YawTrack(2.5, math.radians(0.2))
    for k in range(4):
        tr.add(float(k), POSE[3])
    plan = FlightPlan(TP, IP, POSE, BASE)
    offs = tr.sweep(3.0, POSE[3], math.radians(1.0), 4.0, radius_m=plan.sweep_radius_m())
    assert math.isclose(math.degrees(offs[0]), -4.0, abs_tol=1e-6) and \
        math.isclose(math.degrees(offs[-1]), 4.0, abs_tol=1e-6), np.degrees(offs[[0, -1]])
    rng = np.random.default_rng(3)
    pts = np.array([st.position for st in plan.stations]) + rng.normal(0, 1.0, (len(plan.stations), 3))
    swept = plan.clearances_swept(pts, offs)
    for a in rng.uniform(-4.0, 4.0, 200):
        c = FlightPlan(TP, IP, POSE[:3] + [POSE[3] + math.radians(a)], BASE)
        each = np.array([c.clearance(p) for p in pts])
        assert np.all(each >= swept - 0.05), (a, (each - swept).min())
    assert np.all(swept <= np.array([plan.clearance(p) for p in pts]) + 1e-9)
    # moving at +1 deg/s: the retreat's sweep extends over the horizon in that direction only
    tr.reset()
    for k in range(4):
        tr.add(float(k), POSE[3] + math.radians(1.0) * k)
    o = tr.sweep(3.0, POSE[3] + math.radians(3.0), math.radians(1.0), 4.0, 10.0,
                 radius_m=plan.sweep_radius_m())
    assert math.isclose(math.degrees(o[0]), -4.0, abs_tol=1e-6) and \
        math.isclose(math.degrees(o[-1]), 10.0, abs_tol=1e-6), np.degrees(o[[0, -1]])


def test_retreat_against_the_sweep_keeps_the_standoff_from_every_plane():
    plan = FlightPlan(TP, IP, POSE, BASE)
    st = plan.stations[3]  # back, +y, 23.8 m out: a +yaw swings the disc towards it
    offs = np.radians(np.linspace(-4.0, 14.0, 200))
    leg = plan.retreat_leg(st.position, 25.0, yaw_offsets=offs)
    c = plan.clearances_swept(leg.positions, offs)
    assert c[-1] >= 25.0 and np.all(np.diff(c) > -1e-6), (c[0], c[-1], np.diff(c).min())
    assert plan.clearance(leg.end) >= 25.0


class YawSpeedUp(YawRamp):
    """True yaw: rate1 for switch_s after t0, then rate2 (same sign), until it has turned
    total_deg: a yaw that keeps going and speeds up while the UAV retreats."""

    def __init__(self, rate1_deg_s, rate2_deg_s, switch_s, total_deg):
        super().__init__(rate1_deg_s, total_deg)
        self.rate2, self.switch = math.radians(abs(rate2_deg_s)), switch_s

    def yaw(self, t):
        if self.t0 is None or t <= self.t0:
            return POSE[3]
        dt = t - self.t0
        d = abs(self.rate) * min(dt, self.switch) + self.rate2 * max(0.0, dt - self.switch)
        return POSE[3] + math.copysign(min(d, abs(self.total)), self.rate)


class RetreatWatch:
    """Wraps the executive's tick: at every tick taken IN a motion retreat (state RETREAT,
    motion_wait) it computes, as CONTRACTS 8.7 states it, the running retreat's end clearance
    against every rotor plane the disc can reach until the UAV is there + yaw_reaction_s
    (the yaw track's planes at max_yaw_rate_deg_s: the reaction band both ways, the measured
    direction over the leg's remaining planned time + yaw_reaction_s) and records whether that
    tick sent a new leg: (t, end clearance m, replaced, the leg's remaining planned s)."""

    def __init__(self, ex):
        self.ex, self.ticks, self._tick = ex, [], ex.tick
        ex.tick = self.tick

    def tick(self, now, inp):
        ex = self.ex
        st, mw, leg, t_leg, plan = ex.state, ex.motion_wait, ex.leg, ex.t_leg, ex.plan
        out = self._tick(now, inp)
        if st == State.RETREAT and mw:
            c = ex.cfg
            left = max(0.0, float(leg.times[-1]) - (now - t_leg))
            offs = ex.yaw.sweep(now, plan.pose4[3], math.radians(c.max_yaw_rate_deg_s),
                                c.yaw_reaction_s, left + c.yaw_reaction_s,
                                radius_m=plan.sweep_radius_m())
            self.ticks.append((round(now, 2), plan.clearance_swept(leg.end, offs),
                               any(a.kind == "send_leg" for a in out), round(left, 2)))
        return out


# the yaw keeps going and speeds up from 1 to 3 deg/s 6 s after it started (faster than
# max_yaw_rate_deg_s: the first retreat's end, planned against 10 s at 1 deg/s, stops being safe
# while the UAV is still on its way); (name, rate1, rate2 deg/s, switch s, total deg, start, n)
SPEEDUP_CASES = [
    ("front_tip_dwell_-1_then_-3dps", -1.0, -3.0, 6.0, 30.0, dwelling_at(2), 4),
    ("back_tip_transfer_+1_then_+3dps", 1.0, 3.0, 6.0, 30.0, transferring_to(3, 8.0), 6),
    # sooner: the end fails while the retreat still has planned time left (0.6 / 0.65 s):
    # the planes are those reachable until the UAV is there (+ the reaction), not the reaction's
    ("front_tip_dwell_-1_then_-3dps_after_3s", -1.0, -3.0, 3.0, 30.0, dwelling_at(2), 4),
]


@pytest.mark.parametrize("seed", [1, 2])
@pytest.mark.parametrize("name,rate1,rate2,switch,total,when,n", SPEEDUP_CASES,
                         ids=[c[0] for c in SPEEDUP_CASES])
def test_a_running_retreat_is_replaced_once_when_its_end_becomes_unsafe(
        name, rate1, rate2, switch, total, when, n, seed):
    """CONTRACTS 8.7: while a retreat runs and the turbine keeps yawing, the retreat whose end
    is no longer safe (safe_distance + margin) against every plane reachable until the UAV is
    there + yaw_reaction_s is replaced, once; it is NOT replaced while its end stays safe.
    Seen to fail with the re-retreat disabled (Executive._retreat_again_if_end_unsafe returning
    False): the tick where the end is unsafe sends nothing (and the replacement comes later,
    from HOLD_SAFE, after the UAV has arrived at the unsafe end); with the bar at standoff_m
    instead (replaced at every tick); with the planes of yaw_reaction_s only, not until the UAV
    is there (the _after_3s case: replaced 0.2 s late)."""
    f = YawFlight(config(), YawSpeedUp(rate1, rate2, switch, total), when, seed=seed,
                  max_stations=n)
    watch = RetreatWatch(f.ex)
    f.run(max_s=500.0)  # these flights end at 190-255 s; a retreat replaced every tick never does
    ex, bar = f.ex, SAFE + IP.margin
    assert f.ramp.t0 is not None, "%s: the ramp never started (seed %d)" % (name, seed)
    retreats = [r for r in ex.replans if r.get("retreat")]
    what = [(r["t"], r["state"], r["why"][:70]) for r in retreats]
    # the first retreat from the yaw RATE, from the inspection; then exactly one replacement,
    # sent while the first retreat was running (not from HOLD_SAFE after arriving)
    assert len(retreats) == 2 and "yawing" in retreats[0]["why"] and \
        retreats[0]["state"] in ("DWELL", "TRANSFER") and retreats[1]["state"] == "RETREAT", (
            "%s: motion retreats %s, expected the first + one replacement during it (seed %d)"
            % (name, what, seed))
    n_retreat_legs = sum(1 for _, leg in f.legs if leg.kind == "retreat")
    assert n_retreat_legs == 2, "%s: %d retreat legs sent (seed %d)" % (
        name, n_retreat_legs, seed)
    # at every tick of a running retreat: replaced exactly when its end is below the bar
    wrong = [(t, round(c, 2), sent, left) for t, c, sent, left in watch.ticks
             if sent != (c < bar)]
    assert not wrong, (
        "%s: ticks in RETREAT where the replacement did not follow 'end clearance < %.1f m "
        "against the reachable planes' (t, end clearance m, replaced, planned s left): %s; "
        "motion retreats %s (seed %d)" % (name, bar, wrong[:5], what, seed))
    replaced = [k for k, tk in enumerate(watch.ticks) if tk[2]]
    assert len(replaced) == 1, (name, replaced, seed)
    first = watch.ticks[:replaced[0]]
    # not vacuous: the first retreat ran >= 2 s with its end safe while the yaw was measured
    # (its end planned with standoff_m: 25 m), then its end fell below the bar
    assert len(first) >= 40 and first[0][1] >= bar and watch.ticks[replaced[0]][1] < bar, (
        "%s: the first retreat ran %d ticks, end clearance %.2f m at its start, %.2f m when "
        "replaced (bar %.1f m, seed %d)" % (name, len(first), first[0][1] if first else
                                           float("nan"), watch.ticks[replaced[0]][1], bar, seed))
    # the replacement's end stayed safe until the UAV was there: not replaced again, and
    # arrived at the standoff (HOLD_SAFE) with no retreat from there
    after = watch.ticks[replaced[0] + 1:]
    assert after and min(c for _, c, _, _ in after) >= bar, (name, after[:3], seed)
    # the UAV kept safe_distance from the TRUE (yawing) turbine throughout
    assert f.worst[0] >= SAFE, (
        "%s: flown %.2f m from the moving rotor (< %.1f m) at %s; motion retreats %s (seed %d)"
        % (name, f.worst[0], SAFE, f.worst[1], what, seed))
    # once still: re-planned around the final pose, every station flown
    still = [r for r in ex.replans if "held still" in r["why"]]
    assert still and still[-1]["join"] is not None, still
    assert ex.state == State.DONE and sorted(ex.done) == list(range(n)), (
        ex.state.name, ex.reason, ex.done)


def test_a_long_yaw_within_max_rate_ends_in_a_defined_state():
    """A yaw at -1 deg/s (within executive.yaml's max_yaw_rate_deg_s) that keeps going for
    60 deg from the front tip dwell: the mission ends in a defined state (DONE, or FAILED with
    its reason), never stays in RETREAT. Seen to fail without the fix ("timed out in RETREAT
    (held 20 s (): retreating 0.0 m to the standoff 25.0 m), seed 1"): after two failed joins the
    hold timed out with the UAV at the standoff already, and the 0 m retreat sent then (2
    identical points, 0 s) was retimed by the TOPP emulator into ~3.9 million samples: never
    idle, never arrived. Today's outcome: FAILED, "no safe leg to station 2 after 3 tries"."""
    f = YawFlight(config(), YawRamp(-1.0, 60.0), dwelling_at(2), seed=1, max_stations=4)
    f.run(max_s=600.0)  # ends at ~166 s; a hang fails here with the state and its reason
    ex = f.ex
    assert f.ramp.t0 is not None, "the ramp never started (seed 1)"
    short = [(round(t, 2), round(leg.length_m(), 3)) for t, leg in f.legs
             if leg.kind == "retreat" and leg.length_m() < ex.cfg.arrival_tolerance_m]
    assert not short, "retreat legs shorter than arrival_tolerance_m %.1f m sent (t, m): %s" % (
        ex.cfg.arrival_tolerance_m, short)
    assert ex.state == State.DONE or (
        ex.state == State.FAILED and "no safe leg to station" in ex.reason), (
        ex.state.name, ex.reason)
    assert f.worst[0] >= SAFE, "flown %.2f m from the moving rotor (< %.1f m) at %s (seed 1)" % (
        f.worst[0], SAFE, f.worst[1])


def test_a_max_yaw_rate_the_margin_cannot_cover_is_refused_before_flying():
    """trajectory.yaml's margin budget covers the disc's swing at max_yaw_rate_deg_s x 3.5 s x
    the tip's 30.6 m here (1.1 m of the 3.0 m go to tracking + the match): 1 deg/s swings
    1.87 m <= 1.9 m. At 3 deg/s (5.61 m) the executive refuses in WAIT_MATCH, before any leg,
    naming both keys and the numbers. Without the refusal that config flew the back tip +1 deg/s ramp with
    212 retreats (each replaced the next tick) down to 8.78 m from the rotor."""
    def first_ticks(cfg):
        ex = Executive(cfg, lambda p4: FlightPlan(TP, IP, p4, BASE))
        pos = FlightPlan(TP, IP, POSE, BASE).traj.pos[0] + [0, 0, 3.0]
        acts = []
        for k in range(1, 21):
            acts += ex.tick(0.05 * k, Inputs(True, 0.2, list(POSE), "TRACKING", pos.copy(), 0.0,
                                             0.02, "ACCEPT", True, 0, []))
        return ex, acts

    ex, acts = first_ticks(config(max_yaw_rate_deg_s=3.0))
    assert ex.state == State.FAILED, (ex.state.name, ex.reason)
    assert not [a for a in acts if a.kind == "send_leg"], [a.text for a in acts]
    for words in ("max_yaw_rate_deg_s 3.00 deg/s", "inspection/margin 3.00 m", "5.61 m",
                  "covers <= 1.02 deg/s", "margin >= 6.71 m"):
        assert words in ex.reason, (words, ex.reason)
    # executive.yaml's 1 deg/s is covered: the same ticks fly
    ex, acts = first_ticks(config())
    assert ex.state == State.TRANSFER and ex.margin_problem(ex.plan) == "", (
        ex.state.name, ex.reason, ex.margin_problem(ex.plan))
    assert [a for a in acts if a.kind == "send_leg"]
    # the bound is the budget's (1.9 m / (3.5 s x 30.6 m) = 1.017 deg/s): 1.01 flies, 1.03 not
    assert ex.margin_problem(FlightPlan(TP, IP, POSE, BASE)) == ""
    ex3 = Executive(config(max_yaw_rate_deg_s=1.03), None)
    assert ex3.margin_problem(FlightPlan(TP, IP, POSE, BASE)) != ""
    ex2 = Executive(config(max_yaw_rate_deg_s=1.01), None)
    assert ex2.margin_problem(FlightPlan(TP, IP, POSE, BASE)) == ""
