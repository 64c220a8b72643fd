"""Re-planning from the UAV's position (issue 12.3) and the turbine-TF guard (12.2), no ROS.

The assertions are independent of the planner's own check: clearances are recomputed here from the
emitted world samples against the new and the old pose.
"""
import math
from dataclasses import replace

import numpy as np
import pytest

import trajectory_gen as tg
from trajectory_gen.cli import default_inspection
from trajectory_gen import safety
from trajectory_gen.geometry import TurbineGeometry
from trajectory_gen.guard import MatchInfo, StationProgress, TurbineGuard
from trajectory_gen.replan import ReplanError, replan
from trajectory_gen.trajectory import pose4_to_matrix

TURBINE = tg.TurbineParams()
# config/trajectory.yaml's inspection parameters with the 1 m margin these cases were worked out
# on (the stations and the positions named in test_replan_after_45_deg; with the YAML's 3 m the
# -45 deg re-plan from station index 10 finds no safe transfer, the +45 deg one from 0 does)
INSP = replace(default_inspection(), margin=1.0)
T_OLD = pose4_to_matrix(10.0, -5.0, 0.0, 0.3)
TOL = 1e-6


@pytest.fixture(scope="module")
def plan():
    return tg.generate(TURBINE, INSP)


def margins(T_world_turbine, pts_world):
    """Per densified check point: min clearance - limit (rotor, hub, tower, nacelle, ground)."""
    Ti = np.linalg.inv(T_world_turbine)
    q = pts_world @ Ti[:3, :3].T + Ti[:3, 3]
    q, _ = safety.densify(q, np.zeros(len(q)), INSP.sample_step)
    g = TurbineGeometry(TURBINE)
    c = [v - INSP.safe_distance for v in g.clearances(q).values()]
    c.append(q[:, 2] - INSP.min_altitude)
    return np.min(c, axis=0), q


def assert_monotone_then_clear(v, allow_entry, what):
    ok = v >= -TOL
    if ok.all():
        return
    assert ok.any(), f"{what}: never within the limits (min {v.min():.2f} m)"
    a = int(np.argmax(ok))
    b = len(v) - 1 - int(np.argmax(ok[::-1]))
    assert np.all(np.diff(v[:a + 1]) >= -TOL), f"{what}: clearance decreases during the escape"
    assert ok[a:b + 1].all(), f"{what}: below the limit after the escape (min {v[a:].min():.3f})"
    if b < len(v) - 1:
        assert allow_entry, f"{what}: ends below the limit"
        assert np.all(np.diff(v[b:]) <= TOL), f"{what}: entry not monotone"


def crosses(q):
    g = TurbineGeometry(TURBINE)
    d = q - g.hub_centre
    h = d @ g.axis
    radial = np.linalg.norm(d - np.outer(h, g.axis), axis=1)
    near = radial < TURBINE.rotor_radius + INSP.safe_distance
    both = near[:-1] & near[1:]
    return bool(np.any(both & (np.sign(h[:-1]) * np.sign(h[1:]) < 0)))


def check_replan(r, plan, k, T_new, p_uav):
    tr = r.trajectory
    # starts at the UAV, frame world
    assert tr.frame == "world"
    assert np.linalg.norm(tr.pos[0] - p_uav) < 1e-6
    # no station repeated or flown twice; every later station once, in the plan's order
    ids = [int(s) for s in tr.station_id if s >= 0]
    runs = [i for j, i in enumerate(ids) if j == 0 or ids[j - 1] != i]
    assert runs == [s.station_id for s in plan.stations[k + 1:]], runs
    assert r.join_station_id == k + 1 and r.skipped_station_ids == list(range(k + 1))
    # each station is held at its place at the new pose, for its dwell
    for s in plan.stations[k + 1:]:
        rows = np.nonzero(tr.station_id == s.station_id)[0]
        p_expect = T_new[:3, :3] @ s.position + T_new[:3, 3]
        assert np.abs(tr.pos[rows] - p_expect).max() < 1e-6
        assert tr.t[rows[-1]] - tr.t[rows[0]] >= s.dwell_s - 2 * INSP.output_dt
    # clearance against the new pose everywhere (after a monotone escape)
    v, _ = margins(T_new, tr.pos)
    assert_monotone_then_clear(v, False, "new pose")
    # the transfer against the old pose: within the limits except monotone ends, never through
    n = int(np.argmax(tr.station_id >= 0))
    w, q = margins(T_OLD, tr.pos[:n + 1])
    assert_monotone_then_clear(w, True, "old pose, transfer")
    assert not crosses(q), "the transfer crosses the old rotor disc"


@pytest.mark.parametrize("dyaw_deg", [5.0, -5.0, 20.0, -20.0])
def test_replan_after_yaw_from_every_station(plan, dyaw_deg):
    T_new = pose4_to_matrix(10.0, -5.0, 0.0, 0.3 + math.radians(dyaw_deg))
    for k in range(len(plan.stations) - 1):
        p_uav = T_OLD[:3, :3] @ plan.stations[k].position + T_OLD[:3, 3]
        r = replan(TURBINE, INSP, T_new, T_OLD, p_uav, range(k + 1))
        check_replan(r, plan, k, T_new, p_uav)


@pytest.mark.parametrize("dyaw_deg", [45.0, -45.0])
def test_replan_after_45_deg(plan, dyaw_deg):
    """45 deg: every position re-plans except, at +45, station 0 -> 1: station 1 at the new pose
    lies 0.24 m behind the OLD rotor plane, 26 m from its hub (on the old blade disc), so every
    route from the UAV in front of the old disc crosses it; ReplanError says so. (Before the
    escape was verified per step, 4 of 13 (+45) and 2 of 13 (-45) positions failed.)"""
    T_new = pose4_to_matrix(10.0, -5.0, 0.0, 0.3 + math.radians(dyaw_deg))
    failed = {}
    for k in range(len(plan.stations) - 1):
        p_uav = T_OLD[:3, :3] @ plan.stations[k].position + T_OLD[:3, 3]
        try:
            r = replan(TURBINE, INSP, T_new, T_OLD, p_uav, range(k + 1))
        except ReplanError as e:
            assert f"to station {k + 1}" in str(e) and "no safe transfer" in str(e)
            failed[k] = str(e)
            continue
        check_replan(r, plan, k, T_new, p_uav)
    expect = [0] if dyaw_deg > 0 else []
    assert sorted(failed) == expect, f"failed at {sorted(failed)} (expected {expect}): {failed}"
    for why in failed.values():  # the direct line and every orbit: through the old disc
        assert why.count("old pose: crosses the rotor disc") >= 5, why


def test_replan_between_stations_and_from_afar(plan):
    """The UAV half-way between stations 4 and 5, and far out behind the turbine."""
    T_new = pose4_to_matrix(10.5, -5.0, 0.0, 0.3 + math.radians(10))
    a, b = plan.stations[4].position, plan.stations[5].position
    p = T_OLD[:3, :3] @ ((a + b) / 2) + T_OLD[:3, 3]
    check_replan(replan(TURBINE, INSP, T_new, T_OLD, p, range(5)), plan, 4, T_new, p)
    far = T_OLD[:3, :3] @ np.array([-60.0, 5.0, 30.0]) + T_OLD[:3, 3]
    r = replan(TURBINE, INSP, T_new, T_OLD, far, [])
    check_replan(r, plan, -1, T_new, far)
    assert r.route.startswith("orbit"), r.route  # station 0 is in front: around, not through


def test_replan_done_not_a_prefix_and_all_done(plan):
    n = len(plan.stations)
    p = T_OLD[:3, :3] @ plan.stations[2].position + T_OLD[:3, 3]
    r = replan(TURBINE, INSP, T_OLD, T_OLD, p, {0, 1, 2, 4})
    ids = {int(s) for s in r.trajectory.station_id if s >= 0}
    assert ids == set(range(3, n)) - {4} and r.skipped_station_ids == [0, 1, 2, 4]
    assert replan(TURBINE, INSP, T_OLD, T_OLD, p, range(n)) is None


def test_replan_same_pose_at_the_join_station_has_no_transfer(plan):
    p = T_OLD[:3, :3] @ plan.stations[3].position + T_OLD[:3, 3]
    r = replan(TURBINE, INSP, T_OLD, None, p, range(3))
    assert r.route == "none" and r.transfer_length_m == 0.0
    assert r.trajectory.station_id[0] == 3


def test_replan_escapes_from_inside_the_keep_out(plan):
    """The UAV 6 m in front of the new disc (the pose jumped): it first moves out, clearance
    increasing, then joins."""
    T_new = pose4_to_matrix(10.0, -5.0, 0.0, 0.3)
    g = TurbineGeometry(TURBINE)
    p_t = g.hub_centre + 6.0 * g.axis + np.array([0.0, 10.0, 0.0])
    p = T_new[:3, :3] @ p_t + T_new[:3, 3]
    r = replan(TURBINE, INSP, T_new, T_OLD, p, range(2))
    assert r.escape_length_m > 0 and r.route.startswith("escape")
    v, _ = margins(T_new, r.trajectory.pos)
    assert v[0] < 0  # it did start inside
    check_replan(r, plan, 1, T_new, p)


def test_replan_refuses_a_route_through_the_disc_when_no_other(plan):
    """With the standoff orbit removed (a turbine too big to go around at this height is not
    modelled), a UAV behind the disc joining a front station must not get a direct route: the
    check of the direct candidate alone must refuse it."""
    import importlib
    rp = importlib.import_module("trajectory_gen.replan")  # the module (the package exports
    # a function of the same name)
    T_new = T_OLD
    p = T_new[:3, :3] @ np.array([-13.0, 5.0, 45.0]) + T_new[:3, 3]
    orig = rp._candidates
    try:
        rp._candidates = lambda planner, p0, J, others: orig(planner, p0, J, others)[:1]
        with pytest.raises(ReplanError, match="direct"):
            replan(TURBINE, INSP, T_new, None, p, range(1))
    finally:
        rp._candidates = orig


# ---- guard ------------------------------------------------------------------------------------
PUB = "/turbine_matching/turbine_matching_manager"


def accepted(stamp, state=2):
    return MatchInfo(True, state, {2: "TRACKING", 3: "STALE"}[state], stamp)


def test_guard_accepts_fresh_accepted_from_the_publisher():
    g = TurbineGuard(1.5, PUB)
    assert not g.evaluate(100.0).ok and "no TurbineMatch" in g.evaluate(100.0).reason
    g.on_match(accepted(99.5))
    assert "no world -> turbine" in g.evaluate(100.0).reason
    assert g.on_transform(PUB, 99.5, np.eye(4), False, 100.0) == "taken"
    d = g.evaluate(100.0)
    assert d.ok and d.stamp_s == 99.5 and abs(d.evidence_age_s - 0.5) < 1e-9
    g.on_match(accepted(99.5, state=3))  # STALE is still accepted
    assert g.evaluate(100.9).ok


@pytest.mark.parametrize("state,name", [(0, "SEARCHING"), (1, "CANDIDATE"), (4, "LOST")])
def test_guard_refuses_not_accepted(state, name):
    g = TurbineGuard(1.5, PUB)
    g.on_transform(PUB, 99.9, np.eye(4), False, 100.0)
    g.on_match(MatchInfo(False, state, name, 99.9, "no scan"))
    d = g.evaluate(100.0)
    assert not d.ok and name in d.reason and "not accepted" in d.reason


def test_guard_refuses_old_evidence_and_old_tf():
    g = TurbineGuard(1.5, PUB)
    g.on_match(accepted(100.0))
    g.on_transform(PUB, 100.0, np.eye(4), False, 100.0)
    assert g.evaluate(101.5).ok
    d = g.evaluate(101.51)
    assert not d.ok and "old > max_turbine_age_s" in d.reason
    g.on_match(accepted(101.4))  # fresh evidence, TF not renewed
    assert not g.evaluate(101.6).ok and "turbine TF" in g.evaluate(101.6).reason
    assert not g.evaluate(96.0).ok  # evidence stamp far in the future: clock mismatch
    g2 = TurbineGuard(1.5, PUB)
    g2.on_match(MatchInfo(True, 2, "TRACKING", 0.0))
    g2.on_transform(PUB, 100.0, np.eye(4), False, 100.0)
    assert "no evidence_stamp" in g2.evaluate(100.0).reason


def test_guard_refuses_a_second_publisher():
    g = TurbineGuard(1.5, PUB)
    g.on_match(accepted(100.0))
    g.on_transform(PUB, 100.0, np.eye(4), False, 100.0)
    T_rogue = pose4_to_matrix(50, 0, 0, 1.0)
    assert g.on_transform("/rogue", 100.05, T_rogue, False, 100.05) == "refused_new"
    assert g.on_transform("/rogue", 100.1, T_rogue, False, 100.1) == "refused"
    d = g.evaluate(100.2)
    assert not d.ok and "/rogue" in d.reason and PUB in d.reason
    assert np.array_equal(g.T, np.eye(4))  # its transform was never taken
    # fresh evidence again after the rogue fell silent for max_turbine_age_s
    g.on_match(accepted(101.7))
    g.on_transform(PUB, 101.7, np.eye(4), False, 101.7)
    assert g.evaluate(101.7).ok
    # a static one blocks for good
    g.on_transform("/static_rogue", 0.0, T_rogue, True, 101.8)
    g.on_match(accepted(200.0))
    g.on_transform(PUB, 200.0, np.eye(4), False, 200.0)
    assert not g.evaluate(200.0).ok and "/static_rogue" in g.evaluate(200.0).reason


def test_station_progress():
    class S:
        def __init__(self, sid, pos, dwell):
            self.station_id, self.position, self.dwell_s = sid, np.array(pos, float), dwell
    sp = StationProgress(0.5)
    sp.set_stations([S(0, [0, 0, 10], 6.0), S(1, [10, 0, 10], 6.0)])
    assert sp.update(0.0, [0.1, 0, 10]) is None
    assert sp.update(5.9, [0.2, 0, 10]) is None
    assert sp.update(6.0, [0.0, 0.3, 10]) == 0 and sp.done == {0}
    assert sp.update(7.0, [10, 0, 10]) is None
    assert sp.update(9.0, [12, 0, 10]) is None  # left before the dwell: restart
    assert sp.update(10.0, [10, 0, 10]) is None and sp.update(15.9, [10, 0, 10]) is None
    assert sp.update(16.0, [10, 0, 10]) == 1 and sp.done == {0, 1}


def test_guard_after_a_backward_time_jump():
    g = TurbineGuard(1.5, PUB)
    g.on_match(accepted(1000.0))
    g.on_transform(PUB, 1000.0, np.eye(4), False, 1000.0)
    g.on_transform("/rogue", 1000.0, np.eye(4), False, 1000.0)
    assert g.active_foreign(1000.5) == ["/rogue"]
    assert g.active_foreign(100.0) == []  # received "in the future": the old timeline
    g.on_transform("/static_rogue", 0.0, np.eye(4), True, 1000.0)
    g.restart_time()
    assert "no TurbineMatch" in g.evaluate(100.0).reason or "/static_rogue" in g.evaluate(
        100.0).reason
    assert g.active_foreign(100.0) == ["/static_rogue"]  # a static one stays refused
    g2 = TurbineGuard(1.5, PUB)
    g2.on_match(accepted(1000.0))
    g2.on_transform(PUB, 1000.0, np.eye(4), False, 1000.0)
    g2.restart_time()
    g2.on_match(accepted(100.0))
    assert g2.on_transform(PUB, 100.0, 2 * np.eye(4), False, 100.0) == "taken"
    d = g2.evaluate(100.1)
    assert d.ok and d.T_world_turbine[0, 0] == 2.0
