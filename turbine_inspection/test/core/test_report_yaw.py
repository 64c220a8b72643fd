"""report_yaw: the clearance against the MOVING rotor and the yaw section, on synthetic data with
a known answer (no ROS)."""
import math

import numpy as np

import trajectory_gen as tg
from trajectory_gen.geometry import TurbineGeometry
from turbine_inspection import report_yaw

TP = tg.TurbineParams()


def _clear_at(p_world, pose4):
    c, s = math.cos(pose4[3]), math.sin(pose4[3])
    q = np.asarray(p_world, float) - np.asarray(pose4[:3], float)
    pt = np.array([[c * q[0] + s * q[1], -s * q[0] + c * q[1], q[2]]])
    return min(float(v.min()) for v in TurbineGeometry(TP).clearances(pt).values())


def test_moving_clearance_uses_the_pose_at_each_sample_time():
    # the turbine at (10, -5, 0), yawing +20 deg from t = 10 s to 30 s; a UAV hovering 18 m in
    # front of the disc at lateral -20 m (turbine frame at rest): the CCW yaw swings that side
    # of the disc towards it
    x0, y0, yaw0 = 10.0, -5.0, 0.3
    t = np.linspace(0.0, 40.0, 401)
    yaw = yaw0 + np.radians(np.clip(t - 10.0, 0.0, 20.0))
    series = np.stack([t, np.full_like(t, x0), np.full_like(t, y0), np.zeros_like(t), yaw], 1)
    c0, s0 = math.cos(yaw0), math.sin(yaw0)
    p_t = np.array([TP.rotor_overhang + 18.0, -20.0, TP.hub_height])
    p_w = np.array([x0 + c0 * p_t[0] - s0 * p_t[1], y0 + s0 * p_t[0] + c0 * p_t[1], p_t[2]])
    odom_t = np.linspace(0.0, 40.0, 81)
    odom_p = np.repeat(p_w[None, :], len(odom_t), axis=0) + 1e-4 * odom_t[:, None]
    m = report_yaw.moving_clearance(odom_t, odom_p, series, TP)
    expect = min(_clear_at(p, [x0, y0, 0.0, float(np.interp(tt, t, yaw))])
                 for tt, p in zip(odom_t, odom_p))
    at_rest = _clear_at(p_w, [x0, y0, 0.0, yaw0])
    got = min(m[k] for k in ("rotor", "hub", "tower", "nacelle"))
    assert abs(got - expect) < 0.05, (got, expect)
    assert got < at_rest - 3.0, (got, at_rest)  # the disc came closer: not the pose at rest
    assert m["worst"]["nacelle_yaw_deg"] > 19.0 and m["worst"]["t"] >= 29.0, m["worst"]
    # the apparent turbine: the same series moved by a world offset (1 m along x)
    off = np.eye(4)
    off[0, 3] = 1.0
    m2 = report_yaw.moving_clearance(odom_t, odom_p + [1.0, 0.0, 0.0], series, TP, off)
    assert abs(min(m2[k] for k in ("rotor", "hub", "tower", "nacelle")) - got) < 1e-6


def test_section_names_the_stations_not_replanned():
    series = [[0.0, 0, 0, 0, 0.0], [10.0, 0, 0, 0, math.radians(20.0)]]
    c = {"rotor": 16.0, "hub": 17.0, "tower": 20.0, "nacelle": 18.0, "ground_height": 30.0,
         "worst": {"part": "rotor"}, "samples": 5000}
    replans = [{"t": 5.0, "why": "moved", "state": "TRANSFER", "from_station_id": 2,
                "interrupted_dwell": False, "yaw_change_deg": 2.0, "stations_done": [0, 1],
                "skipped_already_done": [0, 1], "join": None,
                "join_failures": [{"t": 5.0, "station_id": 2, "why": "no safe link (test)"}]},
               {"t": 9.0, "why": "moved", "state": "HOLD", "from_station_id": None,
                "interrupted_dwell": False, "yaw_change_deg": 3.0, "stations_done": [0, 1],
                "skipped_already_done": [0, 1],
                "join": {"station_id": 3, "leg_length_m": 12.0, "leg_min_clearance_m": 16.0}}]
    nominal = {0: {(0, "front", "on", 1)}, 1: {(1, "front", "on", 2)},
               2: {(2, "front", "on", 3)}, 3: {(0, "back", "on", 4)}}
    y = report_yaw.section(yaw_request={"success": True}, series=series, replans=replans,
                           clearance_true=c, clearance_apparent=dict(c, rotor=15.5),
                           safe_distance=15.0, stations_target=[0, 1, 2, 3],
                           stations_done=[0, 1, 3], nominal=nominal, n_cells=10,
                           coverage_reached=0.3)
    assert y["stations_not_replanned"] == [{"station_id": 2, "why": "no safe link (test)"}]
    assert y["min_clearance_moving_rotor_m"] == 15.5 and y["clearance_kept"]
    assert y["coverage_nominal_still_fraction"] == 0.4
    assert y["coverage_nominal_expected_fraction"] == 0.3 == y["coverage_nominal_reached_fraction"]
    assert abs(y["yaw_observed_deg"] - 20.0) < 1e-9 and y["replan_count"] == 2
    assert report_yaw.check(y) == []
    md = "\n".join(report_yaw.markdown(y))
    assert "2 (no safe link (test))" in md and "station 3, 12.0 m leg" in md
    # a violation and a missing re-plan are problems
    bad = dict(y, clearance_kept=False, min_clearance_moving_rotor_m=14.2, replan_count=0)
    assert len(report_yaw.check(bad)) == 2
