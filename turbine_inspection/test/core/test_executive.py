"""The executive's core without ROS: the state machine flying the TOPP tracker emulator + the
multirotor model in gusts (turbine_inspection.uav_sim), the flight-plan geometry, the progress
file, and the emulator's TOPP behaviour. Seeds are fixed (UavParams.seed) and printed on failure."""
import json
import math
import os
from dataclasses import replace

import numpy as np
import pytest

from trajectory_gen.cli import default_inspection
from trajectory_gen.params import TurbineParams
from trajectory_gen.trajectory import generate
from executive_loop import execute, executive_config, shots_since_arm
from turbine_inspection.executive import Executive, Inputs, State
from turbine_inspection.flight_plan import FlightPlan, PlanError
from turbine_inspection.progress import ProgressStore
from turbine_inspection.uav_sim import (SimulatedUav, ToppEmulator, ToppParams, UavParams,
                                        retime)

POSE = [10.0, -5.0, 0.0, 0.5]
TP = TurbineParams()
# config/trajectory.yaml's inspection parameters (the demo's 3 m margin), a 1 s dwell: short runs
IP = replace(default_inspection(), min_rpm=30.0)
BASE = generate(TP, IP)


def config(**kw):
    """The re-plan-and-join executive (motion_retreat and the settled re-plan off: the yawing
    nacelle's reaction is test_yaw_reaction's) with short times for short runs; the rest
    (the yaw_* figures) executive.yaml's."""
    d = dict(max_turbine_age_s=2.0, max_odometry_age_s=0.5, arrival_tolerance_m=1.0,
             arrival_speed_mps=0.3, settle_s=0.5, min_shots=1, dwell_timeout_factor=1.5,
             transfer_timeout_factor=2.0, hold_timeout_s=5.0, standoff_m=22.0,
             replan_translation_m=0.5, replan_yaw_deg=2.0, tracker_needs_idle=True,
             max_stations=0, superseded_pose_s=10.0, motion_retreat=False, settled_yaw_deg=0.0,
             settled_translation_m=0.0)
    d.update(kw)
    return executive_config(**d)


class Flight:
    """The executive in a loop with the emulator: 20 Hz ticks, a shot every 0.3 s while armed."""

    def __init__(self, cfg=None, store=None, seed=1, pose=POSE, start=None, gust=5.0):
        self.cfg = cfg or config()
        self.pose = list(pose)
        self.ex = Executive(self.cfg, lambda p4: FlightPlan(TP, IP, p4, BASE), store)
        plan = FlightPlan(TP, IP, pose, BASE)
        self.start = plan.traj.pos[0] + [0, 0, 3.0] if start is None else np.asarray(start)
        self.uav = SimulatedUav(ToppParams(), UavParams(seed=seed, gust_amplitude_mps=gust),
                                self.start, 0.0)
        self.now, self.armed_t, self.flown, self.legs = 0.0, None, [], []
        self.match_ok, self.commands, self.seed = True, [], seed

    def step(self, dt=0.05):
        self.now += dt
        pos = self.uav.step(self.now)
        self.flown.append(pos.copy())
        inp = Inputs(self.match_ok, 0.2 if self.match_ok else 9.0, self.pose,
                     "TRACKING" if self.match_ok else "STALE", pos.copy(),
                     float(np.linalg.norm(self.uav.model.vel)), 0.02,
                     self.uav.tracker.status(), True, shots_since_arm(self), self.commands)
        self.commands = []
        return execute(self, self.ex.tick(self.now, inp), self.check_leg)

    def check_leg(self, leg):
        assert leg.kind in ("return", "abort", "retreat") or self.match_ok, \
            "inspection leg without a fresh match (seed %d)" % self.seed

    def until(self, pred, max_s=900.0):
        t_end = self.now + max_s
        while not pred():
            assert self.now < t_end, "timed out in %s (%s), seed %d" % (
                self.ex.state.name, self.ex.reason, self.seed)
            self.step()


def test_full_inspection_in_gusts_dwell_and_clearance():
    f = Flight(config(settle_s=1.0), seed=3)
    f.until(lambda: f.ex.state in (State.DONE, State.ABORTED, State.FAILED), 1500)
    assert f.ex.state == State.DONE, f.ex.reason
    n = len(f.ex.plan.stations)
    assert [r.station_id for r in f.ex.records] == [s.station_id for s in f.ex.plan.stations]
    for r in f.ex.records:
        assert r.arrival_error_m <= 1.0
        assert abs(r.dwell_held_s - r.dwell_planned_s) <= 0.1 * r.dwell_planned_s + 0.05, r
        assert r.shots >= 1 and not r.timed_out
    c = f.ex.plan.clearance_along(np.array(f.flown))
    print("seed 3: %d stations, min clearance flown %.3f m" % (n, c))
    assert c >= IP.safe_distance
    assert np.linalg.norm(f.flown[-1] - f.start) <= 1.0


def test_replan_continues_at_the_next_undone_station():
    f = Flight()
    f.until(lambda: len(f.ex.done) == 2 and f.ex.state == State.TRANSFER)
    first = f.ex.plan.stations[2].position.copy()
    f.pose = [POSE[0] + 0.8, POSE[1], POSE[2], POSE[3] + math.radians(3.0)]
    n_legs = len(f.legs)
    f.step()
    assert len(f.legs) == n_legs + 1 and f.legs[-1][1].kind == "join"
    assert f.ex.current == 2
    assert np.linalg.norm(f.legs[-1][1].end - f.ex.plan.stations[2].position) < 1e-9
    assert np.linalg.norm(f.legs[-1][1].end - first) > 0.5
    f.until(lambda: len(f.ex.done) == 3)
    assert f.ex.done == [0, 1, 2]


def test_stale_match_holds_then_retreats_then_continues():
    f = Flight(config(hold_timeout_s=3.0))
    f.until(lambda: f.ex.state == State.TRANSFER and f.ex.current == 1)
    f.match_ok = False
    n_legs = len(f.legs)
    f.step()
    assert f.ex.state == State.HOLD and len(f.legs) == n_legs
    f.until(lambda: f.ex.state == State.RETREAT)
    assert f.legs[-1][1].kind == "retreat"
    f.until(lambda: f.ex.state == State.HOLD_SAFE)
    assert f.ex.plan.clearance(f.flown[-1]) >= 22.0 - 1.0  # standoff, within the tracking error
    f.match_ok = True
    f.step()
    assert f.ex.state == State.TRANSFER and f.ex.current == 1 and f.legs[-1][1].kind == "join"
    f.until(lambda: len(f.ex.done) == 2)


def test_pause_resume_and_abort():
    f = Flight()
    f.until(lambda: f.ex.state == State.DWELL and f.ex.current == 0)
    f.commands = ["pause"]
    acts = f.step()
    assert f.ex.state == State.PAUSED and [a.kind for a in acts][:2] == ["disarm", "hold"]
    for _ in range(60):
        f.step()
    assert f.ex.state == State.PAUSED and f.armed_t is None
    f.commands = ["resume"]
    f.step()
    assert f.ex.state == State.TRANSFER and f.ex.current == 0  # the interrupted station again
    f.until(lambda: len(f.ex.done) == 1)
    f.commands = ["abort"]
    f.step()
    assert f.ex.state == State.ABORT and f.legs[-1][1].kind == "abort"
    f.until(lambda: f.ex.state == State.ABORTED)
    assert np.linalg.norm(f.flown[-1] - f.start) <= 1.0
    assert f.ex.plan.clearance_along(np.array(f.flown)) >= IP.safe_distance


def test_no_leg_before_an_accepted_fresh_match():
    f = Flight()
    f.match_ok = False
    for _ in range(100):
        f.step()
    assert f.legs == [] and f.ex.state == State.WAIT_MATCH and "not accepted" in f.ex.reason
    f.match_ok = True
    f.step()
    assert len(f.legs) == 1 and f.ex.state == State.TRANSFER


def test_progress_file_restart_skips_done_stations(tmp_path):
    path = str(tmp_path / "p" / "progress.json")
    store = ProgressStore(path, "key-1")
    f = Flight(store=store)
    f.until(lambda: len(f.ex.done) == 2)
    saved = json.load(open(path))
    assert saved["stations_done"] == [0, 1] and saved["plan_key"] == "key-1"
    assert not [n for n in os.listdir(os.path.dirname(path)) if n.startswith(".progress.")]
    # a restarted executive (same plan) continues at the third station from where the UAV is
    g = Flight(store=ProgressStore(path, "key-1"), start=f.flown[-1])
    g.step()
    assert g.ex.done == [0, 1] and g.ex.current == 2 and g.legs[0][1].kind == "join"
    assert np.allclose(g.ex.start_point, f.ex.start_point)
    # another plan's file is ignored, with the reason
    other = ProgressStore(path, "key-2")
    assert other.load() is None and "another plan" in other.ignored_reason


def test_join_refuses_a_path_through_the_rotor():
    plan = FlightPlan(TP, IP, POSE, BASE)
    T = plan.T
    inside = T[:3, :3] @ np.array([TP.rotor_overhang + 3.0, 10.0, TP.hub_height]) + T[:3, 3]
    # 3 m in front of the disc (a nacelle yawed towards the UAV): no straight link keeps the
    # safe distance; the join first moves out along the clearance gradient, its clearance only
    # increasing until safe_distance + margin, never below it afterwards
    leg = plan.join_leg(inside, 0)
    assert np.linalg.norm(leg.positions[0] - inside) < 1e-9
    from trajectory_gen.safety import densify
    pts, _ = densify(leg.positions, np.zeros(len(leg.positions)), IP.sample_step)
    c = np.array([plan.clearance(p) for p in pts])
    need = IP.safe_distance + IP.margin - 1e-6
    first_ok = int(np.argmax(c >= need))
    assert c[0] < 5.0 and first_ok > 0, c[:3]
    assert np.all(np.diff(c[:first_ok + 1]) >= -1e-6), "the escape comes closer again"
    assert c[first_ok:].min() >= need, c[first_ok:].min()
    # 50 m below the ground nothing is within the limits (min_altitude): refused
    with pytest.raises(PlanError):
        plan.join_leg(T[:3, :3] @ np.array([TP.rotor_overhang + 3.0, 10.0, -50.0]) + T[:3, 3], 0)
    # a back station from the front: the straight line crosses the disc, the join must not
    back = [s.index for s in plan.stations if s.side == "back"][0]
    front_pt = plan.stations[0].position
    leg = plan.join_leg(front_pt, back)
    assert plan.clearance_along(leg.positions) >= IP.safe_distance


def test_return_path_goes_around_the_rotor():
    plan = FlightPlan(TP, IP, POSE, BASE)
    back = [s for s in plan.stations if s.side == "back"][-1]
    start = plan.traj.pos[0] + [0, 0, 3.0]
    assert not plan.segment_safe(back.position, start)
    leg = plan.path_to(back.position, start, "return")
    assert np.linalg.norm(leg.end - start) < 1e-9
    assert plan.clearance_along(leg.positions) >= IP.safe_distance
    assert np.all(np.diff(leg.times) >= 0)


def test_retreat_reaches_the_standoff():
    plan = FlightPlan(TP, IP, POSE, BASE)
    leg = plan.retreat_leg(plan.stations[5].position, 25.0)
    assert plan.clearance(leg.end) >= 25.0
    c = [plan.clearance(p) for p in leg.positions]
    assert all(b >= a - 1e-6 for a, b in zip(c, c[1:]))  # monotonically away


def test_topp_emulator_protocol():
    e = ToppEmulator(ToppParams(request_permission=True))
    assert e.status() == "OFF"
    assert "dropped" in e.input_trajectory([[1, 0, 0]], [0.0])
    e.set_reference([0, 0, 10], 0.0)
    assert e.status() == "ACCEPT"
    pts = np.array([[5.0, 0, 10], [5.0, 0, 10], [5.0, 0, 10], [10.0, 0, 10]])
    e.input_trajectory(pts, [0.0] * 4)
    assert e.status() == "WAIT"  # permission requested
    n0 = e.remaining
    e.step(0.0)
    e.step(1.0)
    assert e.remaining == n0  # nothing popped while waiting
    e.enable(True)
    e.step(1.5)
    assert e.status() == "ACTIVE" and n0 - e.remaining == 50  # 100 Hz: 50 points in 0.5 s
    # a new trajectory replaces the one playing (and asks for permission again)
    e.input_trajectory([[0.0, 3.0, 10.0]], [0.0])
    assert e.status() == "WAIT"
    e.enable(True)
    e.step(100.0)
    assert e.status() == "ACCEPT" and np.allclose(e.ref_pos, [0, 3, 10])
    e.input_trajectory([[0.0, 9.0, 10.0]], [0.0])
    e.reset()
    assert e.status() == "ACCEPT"


def test_topp_retiming_ignores_time_and_dwell():
    """Repeated points (a dwell written as a hold) add no time: rest to rest at v/a limits."""
    line = np.array([[0.0, 0, 0], [10.0, 0, 0]])
    held = np.vstack([line[:1]] * 300 + [line[1:]])
    p1, _, v1 = retime(line, [0.0, 0.0], (2.0, 2.0, 2.0), 1.0, 100.0)
    p2, _, _ = retime(held, [0.0] * len(held), (2.0, 2.0, 2.0), 1.0, 100.0)
    assert len(p1) == len(p2)
    # 10 m at 2 m/s, 1 m/s^2: 2 s accelerating, 3 s cruising, 2 s braking = 7 s
    assert abs(len(p1) / 100.0 - 7.0) < 0.05
    assert np.linalg.norm(v1, axis=1).max() <= 2.0 + 1e-9
    assert np.allclose(p1[-1], [10, 0, 0])


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_uav_model_tracking_error_in_5_mps_gusts(seed):
    """A 5 kg multirotor holding a point in 5 m/s gusts: 0.3-0.5 m worst error (seeded)."""
    u = SimulatedUav(ToppParams(), UavParams(seed=seed), [0.0, 0.0, 50.0], 0.0)
    err, wind = [], []
    for k in range(1, 12001):  # 120 s
        u.step(k * 0.01)
        err.append(np.linalg.norm(u.model.pos - [0, 0, 50]))
        wind.append(np.linalg.norm(u.model.air))
    print("seed %d: max error %.3f m, max wind %.2f m/s" % (seed, max(err), max(wind)))
    assert max(wind) >= 5.0
    assert 0.25 <= max(err) <= 0.5


def test_config_rejects_nonsense():
    with pytest.raises(ValueError, match="dwell_timeout_factor"):
        Executive(config(dwell_timeout_factor=0.5), None)
    with pytest.raises(ValueError, match="max_turbine_age_s"):
        Executive(config(max_turbine_age_s=0.0), None)


def test_no_safe_join_holds_retreats_then_fails_without_spinning():
    """A join that cannot be planned: HOLD (not retried every tick), the retreat after
    hold_timeout_s, two more tries, then FAILED (the pilot takes over) - never a leg through
    the turbine."""
    f = Flight(config(hold_timeout_s=2.0))
    f.until(lambda: f.ex.state == State.TRANSFER and f.ex.current == 1)
    calls = []

    def refuse(*a, **k):
        calls.append(f.now)
        raise PlanError("no safe link (test)")
    f.ex.make_plan = lambda p4: (lambda pl: (setattr(pl, "join_leg", refuse), pl)[1])(
        FlightPlan(TP, IP, p4, BASE))
    f.match_ok = False
    f.step()
    assert f.ex.state == State.HOLD
    f.ex.plan.join_leg = refuse
    f.match_ok = True
    f.step()
    assert f.ex.state == State.HOLD and "try 1" in f.ex.reason and len(calls) == 1
    for _ in range(10):  # 0.5 s: no retry while holding
        f.step()
    assert len(calls) == 1
    f.until(lambda: f.ex.state in (State.FAILED,), 300)
    assert len(calls) == 3 and "pilot" in f.ex.reason
    assert [leg.kind for _, leg in f.legs].count("retreat") >= 1


def test_retime_survives_a_knot_a_rounding_error_off_the_speed_grid():
    """Found by the executive_timejump rostest: a leg whose cumulative length lands a rounding
    error off a GRID_M point gave a 0 m segment after the grid merge, a 0/0 tangent and
    'arange: cannot compute length' in the tracker emulator (the leg was dropped, the UAV held).
    The path below is one such case (found by a seeded random search)."""
    p = np.array([[-1.14635297, -3.88944127, 4.91915292],
                  [-1.38401947, -3.53073656, 5.53343752],
                  [2.40101891, -1.22353294, 9.05563046]])
    rng = np.random.default_rng(1)
    paths = [p]
    for _ in range(300):  # more knots snapped near the grid (seed 1)
        q = np.cumsum(rng.normal(0, 3, (4, 3)), axis=0)
        d = q[2] - q[1]
        s1 = np.linalg.norm(q[1] - q[0])
        L = np.round((s1 + np.linalg.norm(d)) / 0.05) * 0.05 - s1 + rng.choice([0, 1e-15, -1e-15])
        q[2:] += d / np.linalg.norm(d) * L - d
        paths.append(q)
    for k, q in enumerate(paths):
        pos, yaw, vel = retime(q, np.zeros(len(q)), [2.0, 2.0, 1.0], 1.0, 100.0)
        assert np.isfinite(pos).all() and np.isfinite(vel).all(), f"path {k} (seed 1)"
        assert np.linalg.norm(pos[-1] - q[-1]) < 1e-6 and np.linalg.norm(pos[0] - q[0]) < 1e-6
