"""Tests of the ROS-free core: geometry, pattern, timing, safety check, CSV, frames, validation."""
import math
from dataclasses import replace

import numpy as np
import pytest

import trajectory_gen as tg
from trajectory_gen.cli import default_inspection
from trajectory_gen import csv_io, safety
from trajectory_gen.geometry import TurbineGeometry
from trajectory_gen.planner import Planner
from trajectory_gen.timing import Trapezoid

TURBINE = tg.TurbineParams()
INSP = default_inspection()  # config/trajectory.yaml's, as the nodes and the CLI fly
EPS = 1e-6


@pytest.fixture(scope="module")
def traj():
    return tg.generate(TURBINE, INSP)


def random_case(seed):
    """A feasible random turbine / inspection pair (seed printed by the callers on failure)."""
    rng = np.random.default_rng(seed)
    R = rng.uniform(15, 45)
    t = replace(TURBINE, rotor_radius=R, hub_height=R + rng.uniform(15, 40),
                rotor_width=rng.uniform(1, 4), rotor_overhang=rng.uniform(3, 7),
                rotor_tilt_deg=rng.uniform(0, 8), nacelle_length=rng.uniform(6, 14))
    i = replace(INSP, safe_distance=rng.uniform(8, 20), margin=rng.uniform(0.2, 2),
                camera_hfov_deg=rng.uniform(25, 70), overlap=rng.uniform(0, 0.6),
                gimbal_angle_deg=rng.uniform(25, 55), v_max=rng.uniform(0.5, 4),
                a_max=rng.uniform(0.3, 2), min_rpm=rng.uniform(3, 15), min_altitude=3.0)
    return t, i


# ---- geometry ------------------------------------------------------------------------------------
def test_distance_functions_match_brute_force():
    g = TurbineGeometry(TURBINE)
    rng = np.random.default_rng(7)
    q = rng.uniform([-30, -40, 0], [40, 40, 90], size=(200, 3))
    # Dense surface samples of each solid; brute-force distance of outside points.
    u = rng.uniform(size=(60000, 2))
    ang, rad = 2 * math.pi * u[:, 0], TURBINE.rotor_radius * np.sqrt(u[:, 1])
    faces = []
    for h in (-g.half_width, g.half_width):
        faces.append(g.hub_centre + h * g.axis + np.outer(rad * np.cos(ang), g.lateral)
                     + np.outer(rad * np.sin(ang), g.disc_up))
    rim_h = rng.uniform(-g.half_width, g.half_width, 20000)
    rim_a = rng.uniform(0, 2 * math.pi, 20000)
    faces.append(g.hub_centre + np.outer(rim_h, g.axis) + TURBINE.rotor_radius * (
        np.outer(np.cos(rim_a), g.lateral) + np.outer(np.sin(rim_a), g.disc_up)))
    disc = np.vstack(faces)
    d_ref = np.min(np.linalg.norm(q[:, None, :] - disc[None, ::7, :], axis=2), axis=1)
    d = g.rotor_distance(q)
    out = d > 0.5
    assert np.all(np.abs(d[out] - d_ref[out]) < 0.6), "rotor distance disagrees (seed 7)"
    assert np.all(d <= d_ref + 1e-9)
    # Box and tower: exact values at known points.
    lo, hi = g.nacelle_min, g.nacelle_max
    assert g.nacelle_distance(np.array([[lo[0] - 3, 0, hi[2] + 4]]))[0] == pytest.approx(5.0)
    assert g.nacelle_distance(np.array([[(lo[0] + hi[0]) / 2, 0, TURBINE.hub_height]]))[0] < 0
    assert g.tower_distance(np.array([[10.0, 0, 0.0]]))[0] == pytest.approx(8.0)
    assert g.tower_distance(np.array([[0.0, 0, 10.0]]))[0] < 0
    zt = g.tower_top_z
    assert g.tower_distance(np.array([[0, 0, zt + 2]]))[0] == pytest.approx(2.0)
    assert g.rotor_distance(g.hub_centre[None, :])[0] == pytest.approx(-g.half_width)


# ---- clearance ---------------------------------------------------------------------------------
def independent_min_clearance(turbine, insp, traj):
    g = TurbineGeometry(turbine)
    pts, _ = safety.densify(traj.pos, traj.t, 0.05)
    c = {k: v.min() for k, v in g.clearances(pts).items()}
    c["ground"] = pts[:, 2].min()
    return c, np.linalg.norm(np.diff(pts, axis=0), axis=1).max()


def test_clearance_at_every_sample_default(traj):
    c, step = independent_min_clearance(TURBINE, INSP, traj)
    assert step <= 0.05 + 1e-9
    for k in ("rotor", "hub", "tower", "nacelle"):
        assert c[k] >= INSP.safe_distance, (k, c[k])
    assert c["ground"] >= INSP.min_altitude
    assert traj.safety.max_spacing_m <= 0.1 + 1e-9
    # The planned path keeps the margin too (the check itself only needs safe_distance).
    # (the chords between 0.1 s samples cut the tip arc by < 1 mm)
    assert c["rotor"] >= INSP.safe_distance + INSP.margin - 1e-3


@pytest.mark.parametrize("seed", range(6))
def test_clearance_at_every_sample_random(seed):
    t, i = random_case(seed)
    try:
        tr = tg.generate(t, i)
    except tg.InfeasibleParameters as e:
        pytest.skip(f"seed {seed}: infeasible case ({e})")
    c, _ = independent_min_clearance(t, i, tr)
    for k in ("rotor", "hub", "tower", "nacelle"):
        assert c[k] >= i.safe_distance, f"seed {seed}: {k} clearance {c[k]}"
    assert c["ground"] >= i.min_altitude, f"seed {seed}"


# ---- coverage and stations ------------------------------------------------------------------------
def test_coverage_both_faces_three_levels(traj):
    g = TurbineGeometry(TURBINE)
    seen = {(s.side, s.level) for s in traj.stations}
    assert seen == {(a, b) for a in ("front", "back") for b in ("on", "above", "below")}
    for (side, level), ln in traj.lines.items():
        st = [s for s in traj.stations if (s.side, s.level) == (side, level)]
        assert len(st) == len(ln.stations) >= 1
        # union of the footprints, computed here from the stations
        half = np.array([s.range_m for s in st]) * math.tan(math.radians(INSP.camera_hfov_deg) / 2)
        lo = np.array([s.radial_m for s in st]) - half
        hi = np.array([s.radial_m for s in st]) + half
        order = np.argsort(lo)
        assert np.all(lo[order][1:] <= hi[order][:-1]), f"gap on {side}/{level}"
        assert hi.max() >= TURBINE.rotor_radius - EPS, f"tip not covered on {side}/{level}"
        assert max(lo.min(), TURBINE.hub_diameter / 2) == pytest.approx(ln.coverage[0])
        # each camera ray (yaw, pitch) hits the disc mid-plane on the inspected horizontal radius
        for s in st:
            d = np.array([math.cos(s.yaw) * math.cos(s.gimbal_pitch),
                          math.sin(s.yaw) * math.cos(s.gimbal_pitch), math.sin(s.gimbal_pitch)])
            lam = ((g.hub_centre - s.position) @ g.axis) / (d @ g.axis)
            hit = s.position + lam * d
            np.testing.assert_allclose(hit, g.hub_centre + s.radial_m * g.lateral, atol=1e-6)
            assert lam == pytest.approx(s.range_m)
    # front faces reach the blade root at every level; the back faces as far as the nacelle allows
    for level in ("on", "above", "below"):
        assert traj.lines[("front", level)].coverage[0] == pytest.approx(TURBINE.hub_diameter / 2)
        assert traj.lines[("back", level)].coverage[0] < TURBINE.rotor_radius / 2
    pitch = {lvl: math.degrees(traj.lines[("front", lvl)].gimbal_pitch) for lvl in
             ("on", "above", "below")}
    assert pitch["on"] == pytest.approx(0.0, abs=1e-9)
    assert pitch["above"] == pytest.approx(-INSP.gimbal_angle_deg)
    assert pitch["below"] == pytest.approx(INSP.gimbal_angle_deg)


def test_level_offset_mode_still_looks_at_the_disc_line():
    i = replace(INSP, level_offset=12.0)
    tr = tg.generate(TURBINE, i)
    g = TurbineGeometry(TURBINE)
    for (side, level), ln in tr.lines.items():
        expect = {"on": 0.0, "above": 12.0, "below": -12.0}[level]
        assert ln.offset[2] == pytest.approx(expect)
        assert abs(ln.offset @ g.axis) == pytest.approx(
            TURBINE.rotor_width / 2 + i.safe_distance + i.margin)
    for s in tr.stations:
        d = np.array([math.cos(s.yaw) * math.cos(s.gimbal_pitch),
                      math.sin(s.yaw) * math.cos(s.gimbal_pitch), math.sin(s.gimbal_pitch)])
        lam = ((g.hub_centre - s.position) @ g.axis) / (d @ g.axis)
        np.testing.assert_allclose(s.position + lam * d, g.hub_centre + s.radial_m * g.lateral,
                                   atol=1e-6)


@pytest.mark.parametrize("overlap", [0.0, 0.3, 0.6])
def test_station_spacing_from_footprint(overlap):
    i = replace(INSP, overlap=overlap)
    tr = tg.generate(TURBINE, i)
    for key, ln in tr.lines.items():
        fw = 2 * ln.range_m * math.tan(math.radians(i.camera_hfov_deg) / 2)
        assert ln.footprint_m == pytest.approx(fw)
        s = np.array(ln.stations)
        if len(s) > 1:
            gaps = np.diff(s)
            assert gaps.max() <= fw * (1 - overlap) + EPS, key
            # minimal: one station fewer could not keep the overlap
            assert (s[-1] - s[0]) / (len(s) - 2) > fw * (1 - overlap) if len(s) > 2 else True
    n = {o: len(tg.generate(TURBINE, replace(INSP, overlap=o)).stations) for o in (0.0, 0.6)}
    assert n[0.6] > n[0.0]


def test_dwell_covers_one_blade_passage(traj):
    passage = 60.0 / (3 * INSP.min_rpm)
    for s in traj.stations:
        assert s.dwell_s >= INSP.dwell_factor * passage - EPS
        m = traj.station_id == s.station_id
        assert np.ptp(traj.t[m]) >= s.dwell_s - INSP.output_dt - EPS
        assert np.abs(traj.vel[m]).max() == 0.0
        np.testing.assert_allclose(traj.pos[m], np.repeat(s.position[None], m.sum(), 0))
    assert np.all(traj.dwell_s[traj.station_id < 0] == 0.0)


# ---- tip turn -------------------------------------------------------------------------------------
def test_tip_turn(traj):
    g = TurbineGeometry(TURBINE)
    R = TURBINE.rotor_radius
    D = TURBINE.rotor_width / 2 + INSP.safe_distance + INSP.margin
    tips = traj.side == "tip"
    assert tips.any()
    levels = [lv for lv in ("on", "above", "below") if (tips & (traj.level == lv)).any()]
    assert levels == ["on", "above", "below"]
    for lv in levels:
        m = np.nonzero(tips & (traj.level == lv))[0]
        p = traj.pos[m]
        ax = (p - g.hub_centre) @ g.axis
        assert ax[0] * ax[-1] < 0, f"{lv}: the turn does not change face"
        assert np.abs(ax).max() <= D + EPS
        # beyond the tip, lateral offset up to D, radius around the tip D, clearance >= D - w/2
        assert p[:, 1].max() == pytest.approx(R + D, abs=0.05)
        assert g.rotor_distance(p).min() >= D - g.half_width - EPS
        # the UAV keeps facing the tip: yaw sweeps 180 deg
        assert abs(traj.yaw[m[-1]] - traj.yaw[m[0]]) == pytest.approx(math.pi, abs=0.05)
        assert np.all(traj.radial_m[m] >= traj.radial_m[m].min())


def test_tip_turn_radius_keeps_slab_clearance_not_just_tip():
    # A thick disc: a circle of radius safe_distance around the tip point would cut the slab's
    # corners; the planned turn keeps the clearance from the whole slab.
    t = replace(TURBINE, rotor_width=6.0, rotor_overhang=6.0)
    i = replace(INSP, safe_distance=10.0, margin=0.5)
    tr = tg.generate(t, i)
    g = TurbineGeometry(t)
    m = tr.side == "tip"
    assert g.rotor_distance(tr.pos[m]).min() >= i.safe_distance + i.margin - EPS


# ---- limits ---------------------------------------------------------------------------------------
def test_velocity_and_acceleration_limits(traj):
    assert np.linalg.norm(traj.vel, axis=1).max() <= INSP.v_max * (1 + 1e-6)
    assert np.linalg.norm(traj.acc, axis=1).max() <= INSP.a_max * (1 + 1e-6)
    # Independent: finite differences of the positions at a fine time step.
    i = replace(INSP, output_dt=0.02)
    tr = tg.generate(TURBINE, i)
    dt = np.diff(tr.t)
    v = np.diff(tr.pos, axis=0) / dt[:, None]
    assert np.linalg.norm(v, axis=1).max() <= i.v_max * (1 + 1e-3)
    full = np.abs(dt - i.output_dt) < 1e-9
    a = (v[1:] - v[:-1]) / i.output_dt
    ok = full[1:] & full[:-1]
    assert np.linalg.norm(a[ok], axis=1).max() <= i.a_max * 1.02
    assert tr.duration == pytest.approx(traj.duration, abs=0.05)


@pytest.mark.parametrize("v_max,a_max", [(0.5, 0.2), (5.0, 3.0)])
def test_limits_other_values(v_max, a_max):
    i = replace(INSP, v_max=v_max, a_max=a_max)
    tr = tg.generate(TURBINE, i)
    assert np.linalg.norm(tr.vel, axis=1).max() <= v_max * (1 + 1e-6)
    assert np.linalg.norm(tr.acc, axis=1).max() <= a_max * (1 + 1e-6)


def test_trapezoid():
    p = Trapezoid(10.0, 2.0, 1.0)
    assert p.duration == pytest.approx(2 * 2.0 + (10.0 - 4.0) / 2.0)
    s, sd, sdd = p.evaluate(np.array([0.0, 1.0, p.duration / 2, p.duration]))
    np.testing.assert_allclose(s, [0.0, 0.5, 5.0, 10.0])
    assert sd[0] == 0.0 and sd[-1] == 0.0 and sd[2] == 2.0
    tri = Trapezoid(1.0, 2.0, 1.0)  # too short to reach v
    assert tri.v_peak == pytest.approx(1.0) and tri.duration == pytest.approx(2.0)
    with pytest.raises(ValueError):
        Trapezoid(1.0, 0.0, 1.0)


# ---- CSV and frames -------------------------------------------------------------------------------
def test_csv_round_trip(traj, tmp_path):
    path = tmp_path / "t.csv"
    csv_io.write_csv(path, traj)
    header = path.read_text().splitlines()[0].split(",")
    assert header == ["t_x", "t_y", "t_z", "q_x", "q_y", "q_z", "q_w", "time_from_start",
                      "gimbal_pitch", "station_id", "side", "level", "radial_m", "dwell_s"]
    c = csv_io.read_csv(path)
    np.testing.assert_allclose(np.stack([c["t_x"], c["t_y"], c["t_z"]], 1), traj.pos, atol=1e-4)
    np.testing.assert_allclose(np.stack([c["q_x"], c["q_y"], c["q_z"], c["q_w"]], 1), traj.quat,
                               atol=1e-7)
    np.testing.assert_allclose(c["time_from_start"], traj.t, atol=1e-4)
    np.testing.assert_allclose(c["gimbal_pitch"], traj.gimbal_pitch, atol=1e-6)
    np.testing.assert_array_equal(c["station_id"], traj.station_id)
    assert list(c["side"]) == list(traj.side) and list(c["level"]) == list(traj.level)
    np.testing.assert_allclose(c["radial_m"], traj.radial_m, atol=1e-4)
    np.testing.assert_allclose(c["dwell_s"], traj.dwell_s, atol=1e-3)
    bad = tmp_path / "bad.csv"
    bad.write_text("t_x,t_y\n1,2\n")
    with pytest.raises(ValueError, match="missing CSV columns"):
        csv_io.read_csv(bad)


def test_world_equals_turbine_moved_by_tf(traj):
    pose = (120.0, -35.0, 2.0, 2.2)
    T = tg.pose4_to_matrix(*pose)
    w = tg.transformed(traj, T)
    c, s = math.cos(pose[3]), math.sin(pose[3])
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    np.testing.assert_allclose(w.pos, traj.pos @ Rz.T + pose[:3], atol=1e-9)
    np.testing.assert_allclose(w.vel, traj.vel @ Rz.T, atol=1e-9)
    # orientation: q_world = q_yaw(turbine) * q_body
    np.testing.assert_allclose(np.cos(w.yaw - traj.yaw - pose[3]), 1.0, atol=1e-12)
    qz = np.array([0, 0, math.sin(pose[3] / 2), math.cos(pose[3] / 2)])
    from trajectory_gen.trajectory import quat_multiply
    for k in range(0, len(w.t), 97):
        q = quat_multiply(qz, traj.quat[k])
        assert abs(abs(q @ w.quat[k]) - 1.0) < 1e-9
    # the same clearances once mapped back
    back = (w.pos - pose[:3]) @ Rz
    assert safety.check(TURBINE, INSP, back, w.t).min_clearance_m == pytest.approx(
        traj.safety.min_clearance_m)
    # the quaternion helper agrees with the 4-DoF matrix
    np.testing.assert_allclose(tg.quat_to_matrix(*qz), Rz, atol=1e-12)


# ---- the safety check catches unsafe trajectories --------------------------------------------------
@pytest.mark.parametrize("constraint,point,away", [
    ("rotor", (14.0, 16.0, 45.0), (20.0, 0.0, 0.0)),    # 9 m from the disc face only
    ("tower", (-8.0, -3.0, 6.0), (-20.0, -15.0, 0.0)),  # ~6.6 m from the tower only
    ("nacelle", (-16.0, 0.0, 52.0), (-15.0, 0.0, 15.0)),  # behind and above the nacelle only
    ("ground", (40.0, 40.0, 2.0), (10.0, 10.0, 10.0)),   # below min_altitude only
])
def test_safety_check_catches_pushed_point(constraint, point, away):
    g = TurbineGeometry(TURBINE)
    p = np.array(point)
    c = g.clearances(p[None])
    c["ground"] = p[2:] - INSP.min_altitude + INSP.safe_distance
    assert [k for k, v in c.items() if v[0] < INSP.safe_distance] == [constraint]
    a = p + np.array(away)
    with pytest.raises(tg.SafetyViolation) as e:
        safety.check(TURBINE, INSP, np.array([a, p, a]), np.array([0.0, 5.0, 10.0]))
    v = e.value
    assert v.constraint == constraint, str(v)
    assert v.value < v.required and 0.0 < v.time_s <= 5.0 + EPS
    assert f"{constraint}" in str(v) and "sample" in str(v) and "t = " in str(v)
    # the reported point really is that close (recomputed here)
    d = g.ground_height(v.point[None])[0] if constraint == "ground" else \
        g.clearances(v.point[None])[constraint][0]
    assert d == pytest.approx(v.value)


@pytest.mark.parametrize("shift,constraint", [((-5.0, 0.0, 0.0), "rotor"),
                                              ((0.0, 0.0, -24.0), "ground")])
def test_safety_check_catches_trajectory_pushed_in(traj, shift, constraint):
    pos = traj.pos + np.array(shift)
    if constraint == "ground":  # push only the lower level down (others would hit the rotor)
        pos = traj.pos.copy()
        m = traj.level == "below"
        pos[m] += np.array(shift)
    with pytest.raises(tg.SafetyViolation) as e:
        safety.check(TURBINE, INSP, pos, traj.t)
    assert e.value.constraint in (constraint, "rotor", "tower", "nacelle"), str(e.value)
    if constraint == "ground":
        # whatever is hit first, the lowest samples are below min_altitude and would be named
        assert pos[:, 2].min() < INSP.min_altitude


def test_safety_check_catches_crossing_between_far_samples():
    # Two samples far in front of and behind the disc: only the fine re-sampling sees the cut.
    pts = np.array([[40.0, 10.0, 45.0], [-40.0, 10.0, 45.0]])
    with pytest.raises(tg.SafetyViolation, match="rotor clearance") as e:
        safety.check(TURBINE, INSP, pts, np.array([0.0, 10.0]))
    assert 0.0 < e.value.time_s < 10.0


def test_safety_check_rejects_nan(traj):
    pos = traj.pos.copy()
    pos[5, 1] = np.nan
    with pytest.raises(tg.SafetyViolation, match="finite"):
        safety.check(TURBINE, INSP, pos, traj.t)
    with pytest.raises(ValueError):
        safety.check(TURBINE, INSP, np.zeros((0, 3)), np.zeros(0))


def test_generate_never_returns_unsafe(monkeypatch):
    # Sabotage the planner's inspection distance: generate() must raise, not return.
    import trajectory_gen.planner as planner_mod
    orig = planner_mod.Planner.__init__

    def closer(self, t, i):
        orig(self, t, i)
        self.D = t.rotor_width / 2 + i.safe_distance * 0.5
        self.required_plan = 0.0

    monkeypatch.setattr(planner_mod.Planner, "__init__", closer)
    with pytest.raises(tg.SafetyViolation, match="clearance"):
        tg.generate(TURBINE, INSP)


# ---- infeasible parameters ------------------------------------------------------------------------
@pytest.mark.parametrize("turbine_kw,insp_kw,message", [
    ({}, {"safe_distance": 0.5}, "smaller than the disc half width"),
    ({}, {"min_altitude": 40.0}, "below min_altitude"),
    ({"hub_height": 35.0, "rotor_radius": 30.0}, {"safe_distance": 30.0, "min_altitude": 3.0},
     "lower inspection line"),
    ({"hub_height": -45.0}, {}, "hub_height (-45 m) must be in (0, 300] m"),
    ({"rotor_radius": 0.0}, {}, "rotor_radius (0 m) must be in (0, 200] m"),
    ({"rotor_radius": 44.0}, {}, "the blade tips would hit the ground"),
    ({"rotor_overhang": 1.0}, {}, "the disc would cut the tower"),
    ({"rotor_tilt_deg": -5.0}, {}, "rotor_tilt_deg (-5 deg) must be in [0, 15] deg"),
    ({"tower_diameter_top": 5.0}, {}, "tower_diameter_top"),
    ({"rotor_width": float("nan")}, {}, "rotor_width (nan m) must be in (0, 20] m"),
    ({}, {"camera_hfov_deg": 0.0}, "camera_hfov_deg must be in (0, 180)"),
    ({}, {"camera_vfov_deg": 180.0}, "camera_vfov_deg must be in (0, 180)"),
    ({}, {"overlap": 1.0}, "overlap must be in [0, 1)"),
    ({}, {"overlap": -0.1}, "overlap must be in [0, 1)"),
    ({}, {"gimbal_angle_deg": 90.0}, "gimbal_angle_deg"),
    ({}, {"v_max": 0.0}, "v_max must be > 0"),
    ({}, {"a_max": -1.0}, "a_max must be > 0"),
    ({}, {"sample_step": 0.5}, "sample_step must be <= 0.1"),
    ({}, {"dwell_s": 1.0}, "shorter than dwell_factor x one blade passage"),
    ({}, {"min_rpm": 0.0}, "min_rpm must be > 0"),
    ({}, {"safe_distance": float("inf")}, "safe_distance must be a finite number"),
])
def test_rejects_infeasible_parameters(turbine_kw, insp_kw, message):
    with pytest.raises(tg.InfeasibleParameters) as e:
        tg.generate(replace(TURBINE, **turbine_kw), replace(INSP, **insp_kw))
    assert message in str(e.value), str(e.value)


def test_lists_every_problem_at_once():
    with pytest.raises(tg.InfeasibleParameters) as e:
        tg.generate(TURBINE, replace(INSP, safe_distance=0.5, overlap=1.2, camera_hfov_deg=-1))
    assert len(e.value.problems) == 3, e.value.problems


def test_rejects_bad_dicts():
    with pytest.raises(tg.InfeasibleParameters, match="unknown turbine parameter"):
        tg.turbine_from_dict({"hub_heigth": 45.0})
    full = {k: getattr(INSP, k) for k in INSP.__dataclass_fields__}
    with pytest.raises(tg.InfeasibleParameters, match="must be a number"):
        tg.inspection_from_dict(dict(full, v_max="fast"))
    assert tg.inspection_from_dict(dict(full, v_max="1.5")).v_max == 1.5
    # no default in the code: a key the YAML lacks is refused, named
    with pytest.raises(tg.InfeasibleParameters, match="missing inspection parameter.*: margin$"):
        tg.inspection_from_dict({k: v for k, v in full.items() if k != "margin"})


def test_back_line_stops_short_of_the_nacelle(traj):
    ln = traj.lines[("back", "on")]
    g = TurbineGeometry(TURBINE)
    assert ln.s_min > 0.0
    p = Planner(TURBINE, INSP)
    inner, _ = p.line_points(ln, ln.s_min - 0.1)
    assert g.nacelle_distance(inner)[0] < INSP.safe_distance + INSP.margin
    first, _ = p.line_points(ln, ln.s_min)
    assert g.nacelle_distance(first)[0] >= INSP.safe_distance + INSP.margin - EPS


def test_station_rows_are_the_runs_of_one_station_id():
    """station_rows: each hold is the run of consecutive rows with one station_id >= 0; -1 rows
    (moving) belong to none; two stations back to back stay two; a hold at either end counts."""
    from trajectory_gen.trajectory import station_rows
    assert station_rows([]) == []
    assert station_rows([-1, -1]) == []
    assert station_rows([0, 0, -1, -1, 1, 1, 1, 2, -1, 3]) == [(0, 1), (4, 6), (7, 7), (9, 9)]
    assert station_rows(np.array([-1, 5, 5, 5])) == [(1, 3)]
