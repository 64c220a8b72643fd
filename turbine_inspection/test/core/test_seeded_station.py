"""Issue 15 at the simulated station, with known truth: the real trigger firmware (host build) on
the simulator's range-finder stream, the gimbal camera exposing 80 ms after each pulse.

Seeded from a rotor state (the truth with the estimator's measured systematic error: the blade
azimuth read ~1.2 deg behind the pitch axis, README of turbine_matching, and a 0.03 rpm speed
error, 0.3 s old at the arrival) the board's pulses lead the blade by the lag: >= 95 % of the
images have the blade within the middle half of the frame and every station's first shot comes
within one blade period of the arrival. The same stations with the rotor state switched off (the
reactive mode, the old behaviour) miss that bar: the blade has moved on by ~3 m at 15 rpm and
27 m radius when the shutter opens; and the reactive figure the seeded run reports for its own
stations (a second firmware run on the same stream) is that figure."""
import math
import os

import numpy as np
import pytest

from camera_trigger import tagging
from turbine_inspection import seeding
from turbine_inspection.camera import RotorModel
from turbine_inspection.mission import StationRunner, Tools, World, default_config

RPM = 15.0
ANGLE0 = 37.0
LAG_MS = 80


def _tools():
    import roslib.packages
    rf = roslib.packages.find_node("turbine_sim", "make_rangefinder_stream")
    host = roslib.packages.find_node("turbine_inspection", "fw_host")
    assert rf and host, \
        "build turbine_sim (make_rangefinder_stream) and turbine_inspection (fw_host)"
    return Tools(rf[0], "", "", host[0], "host")


def _stations():
    """UAV 17 m in front of the disc (facing -x, level), aim points at 26-28 m radius round the
    disc (3, 9, 12 o'clock and between), each a 6 s dwell."""
    out = []
    for k, (y, z) in enumerate(((27.0, 45.0), (-26.0, 45.0), (0.0, 45.0 + 27.0),
                                (19.0, 45.0 + 19.0), (-19.0, 45.0 + 19.0))):
        out.append({"id": k, "side": "front", "level": "on", "radial_m": 27.0, "dwell_s": 6.0,
                    "position": [4.0 + 17.0, y, z], "q_xyzw": [0.0, 0.0, 1.0, 0.0],
                    "gimbal_pitch_rad": 0.0, "t_start_s": 0.0})
    return out


def _estimate(world, t_arrival, azimuth_error_deg=1.2):
    """The rotor state 0.3 s before the arrival: truth + the estimator's systematic errors."""
    t = t_arrival - 0.3
    true_az = -math.radians(world.rotor_angle_deg(t))
    return seeding.RotorEstimate(stamp_s=t, valid=True,
                                 angular_velocity_rad_s=-(RPM + 0.03) * 2 * math.pi / 60,
                                 blade_azimuth_rad=(true_az + math.radians(azimuth_error_deg))
                                 % seeding.BLADE_PITCH_RAD, blade_observations=400)


def _run(tmp_path, use_rotor_state, azimuth_error_deg=1.2, stations=None):
    # config/mission.yaml's station work (its 640 x 480 px, 40 deg camera), this test's seed, lag
    # and mode
    cfg = default_config(seed=5, shutter_lag_ms=LAG_MS, use_rotor_state=use_rotor_state)
    world = World(np.eye(4), np.eye(4), RotorModel(), 2.0, RPM, ANGLE0, rotor_time_offset_s=3.7)
    runner = StationRunner(cfg, world, _tools(), str(tmp_path), tagging, stamp_base_s=1000.0)
    results = []
    t = 0.0
    for k, st in enumerate(stations or _stations()):
        st = dict(st, t_start_s=t)
        results.append(runner.run(k, st, t, rotor_estimate=_estimate(world, t,
                                                                      azimuth_error_deg)))
        t += st["dwell_s"] + 11.3  # the flight to the next station
    return results


def _figures(results, key="shots"):
    k = sum(r["prediction"][key]["in_middle_half"] for r in results)
    n = sum(r["prediction"][key]["shots"] for r in results)
    return k, n


def test_seeded_station_keeps_the_blade_in_the_middle_half(tmp_path):
    res = _run(tmp_path / "seeded", True)
    k, n = _figures(res)
    period = 60.0 / (3 * RPM)
    for r in res:
        p = r["prediction"]
        assert p["seeded"], p
        assert not p["board_errors"] and not p["seeds_dropped_by_board"], p
        assert p["shots"]["predictive_shots"] >= 1, p
        assert p["shots"]["first_shot_within_period"], (
            "station %d: first shot %.3f s after the arrival, blade period %.3f s"
            % (r["id"], p["shots"]["first_shot_delay_s"], period))
        # the seed's predicted passes agree with the range finder's (the estimate is 1.2 deg
        # and 0.03 rpm off: ~13 ms + a few ms over the dwell at 15 rpm)
        assert p["pass_error_ms"]["paired"] >= 3 and p["pass_error_ms"]["max_abs"] < 40.0, p
        assert p["clock_check_max_pong_error_us"] is not None \
            and p["clock_check_max_pong_error_us"] < 1000, p
        # every image is stored and carries the figure
        assert all(im["blade_offset_in_image"] is not None for im in r["images"]), r["images"]
    assert n >= 5 * 3 and k >= 0.95 * n, "seeded: %d of %d images with the blade in the " \
        "middle half (%.1f %%, bar 95 %%)" % (k, n, 100.0 * k / max(n, 1))
    kb, nb = _figures(res, "reactive_baseline")
    assert nb >= 5 * 3 and kb < 0.95 * nb, "the reactive baseline of the same stations: %d of " \
        "%d (%.1f %%) in the middle half: no lag to beat?" % (kb, nb, 100.0 * kb / max(nb, 1))


def test_rotor_state_off_is_reactive_and_misses_the_bar(tmp_path):
    seeded = _run(tmp_path / "seeded", True)
    res = _run(tmp_path / "off", False)
    k, n = _figures(res)
    for r in res:
        p = r["prediction"]
        assert not p["seeded"] and "switched off" in p["seed_not_used_because"], p
        assert p["shots"]["predictive_shots"] == 0, p
    assert n >= 5 * 3 and k < 0.95 * n, "rotor state off: %d of %d (%.1f %%) in the middle " \
        "half: the bar does not need the prediction" % (k, n, 100.0 * k / max(n, 1))
    # the seeded run's reactive figure is this run's: same streams, same firmware, MODE R
    kb, nb = _figures(seeded, "reactive_baseline")
    assert (kb, nb) == (k, n), ((kb, nb), (k, n))


def test_a_seed_the_range_finder_contradicts_is_dropped_and_the_host_stops_seeding(tmp_path):
    """A rotor state 30 deg off (a third of the 10 %-of-a-period tolerance is 4 deg): the board
    drops the seed at the first passage ("SEED dropped"), the host sends SEED OFF and MODE R and no
    more seeds; every later blade is shot reactively, none predictively after the drop."""
    res = _run(tmp_path, True, azimuth_error_deg=30.0, stations=_stations()[:2])
    for r in res:
        p = r["prediction"]
        assert p["seeded"] and p["seeds_dropped_by_board"], p
        t_stop = p.get("seeding_stopped_after_drop_at_s", 0.0)
        late_p = [im for im in r["images"] if im["mode"] == "P"
                  and im["t_mission_s"] - r["t_arrival_s"] > t_stop + 0.05]
        assert not late_p, ("predictive shots after the drop at %.3f s" % t_stop, late_p)
        assert sum(1 for im in r["images"] if im["mode"] == "R") >= 3, r["images"]
        assert not r["firmware_errors"], r["firmware_errors"]
        assert "seed=0" in r["firmware_status"], r["firmware_status"]
