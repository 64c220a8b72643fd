"""The yawing-nacelle part of the mission report (issue 12.5), ROS-free.

* ``moving_clearance``: the clearance FLOWN against the physical, moving rotor: every odometry
  sample (the polyline densified to ``step_m``, times interpolated) is put into the turbine frame
  of the simulator's TRUE turbine pose at its own time (``/turbine_sim/true_turbine_pose_out``,
  the nacelle turned by its yaw at that time, interpolated between the 50 Hz samples), never the
  plan's pose. The same for the apparent turbine (the true pose moved by the mean offset of the
  odometry world frame, where the UAV's odometry flies), and the minimum of both is reported.
* ``nominal_cells``: the coverage a station gives when each blade in turn stands at its aim
  point (the camera model's visible sections at the planned pose): a timing-independent
  reference for "the coverage of the still demo" and for "minus the stations not re-planned".
* ``section``: the report.json block ``nacelle_yaw``; ``markdown`` / ``html``: its text.
"""
import html as _html
import math

import numpy as np


def _yaw_unwrapped(series):
    s = np.asarray(series, float)
    return np.unwrap(s[:, 4])


def pose_at(series, t):
    """[x, y, z, yaw] of the true turbine at times t (s) from rows [stamp, x, y, z, yaw],
    linearly interpolated (held at the ends)."""
    s = np.asarray(series, float)
    t = np.atleast_1d(np.asarray(t, float))
    yaw = _yaw_unwrapped(s)
    return np.stack([np.interp(t, s[:, 0], s[:, 1]), np.interp(t, s[:, 0], s[:, 2]),
                     np.interp(t, s[:, 0], s[:, 3]), np.interp(t, s[:, 0], yaw)], axis=1)


def _pose4_matrix(p):
    c, s = math.cos(p[3]), math.sin(p[3])
    T = np.eye(4)
    T[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    T[:3, 3] = p[:3]
    return T


def moving_clearance(odom_t, odom_p, series, turbine_params, T_offset=None, step_m=0.1):
    """Minimum clearance (m) per turbine part of the flown polyline against the turbine pose at
    each sample's time, and where the worst one was. T_offset (4x4, world): the turbine pose
    used is T_offset @ T_true(t) (the apparent turbine); None: the true one."""
    from trajectory_gen.geometry import TurbineGeometry
    from trajectory_gen.safety import densify
    t = np.asarray(odom_t, float)
    p = np.asarray(odom_p, float)
    if len(p) == 0 or len(series) < 1:
        raise ValueError("no flown samples or no turbine pose series")
    if len(p) > 1:
        p, t = densify(p, t, step_m)
    poses = pose_at(series, t)
    Toff = np.eye(4) if T_offset is None else np.asarray(T_offset, float)
    # turbine frame point = R(yaw)^T (Toff^-1 p - xyz)
    Ti = np.linalg.inv(Toff)
    q = p @ Ti[:3, :3].T + Ti[:3, 3] - poses[:, :3]
    c, s = np.cos(poses[:, 3]), np.sin(poses[:, 3])
    pt = np.stack([c * q[:, 0] + s * q[:, 1], -s * q[:, 0] + c * q[:, 1], q[:, 2]], axis=1)
    clear = TurbineGeometry(turbine_params).clearances(pt)
    out = {k: float(np.min(v)) for k, v in clear.items()}
    worst_part = min(out, key=out.get)
    k = int(np.argmin(clear[worst_part]))
    yaw0 = float(np.asarray(series, float)[0, 4])
    out.update({"ground_height": float(pt[:, 2].min()),
                "worst": {"part": worst_part, "t": float(t[k]),
                          "world": [round(float(v), 3) for v in p[k]],
                          "nacelle_yaw_deg": round(math.degrees(poses[k, 3] - yaw0), 3)},
                "samples": int(len(pt))})
    return out


def offset_of(T_apparent_static, T_true_static):
    """World transform taking the true turbine to the apparent one: T_app T_true^-1."""
    return np.asarray(T_apparent_static, float) @ np.linalg.inv(np.asarray(T_true_static, float))


def nominal_cells(stations, world_T, rotor, camera, edges, station_pose, aim_of):
    """{station_id: set of (blade, face, level, section)} seen with each blade in turn at the
    aim point. stations: FlightPlan.stations; station_pose(st) -> (position (3,),
    R_world_base (3x3)); aim_of(st) -> (aim angle deg (the blade-angle convention), face) or
    None when the gimbal ray misses the disc (rangefinder.station_geometry)."""
    from .camera import visible_sections
    out = {}
    for st in stations:
        pos, R = station_pose(st)
        cells = set()
        aim = aim_of(st)
        if aim is not None:
            angle0, face = aim
            for b in range(rotor.blades):
                angle = angle0 - b * 360.0 / rotor.blades
                vis = visible_sections(camera, rotor, world_T, pos, R, st.gimbal_pitch, angle,
                                       edges)
                for blade, secs in vis.items():
                    for sec in secs:
                        cells.add((int(blade), face, st.level, int(sec)))
        out[st.station_id] = cells
    return out


def section(*, yaw_request, series, replans, clearance_true, clearance_apparent, safe_distance,
            stations_target, stations_done, nominal, n_cells, coverage_reached):
    """The report.json block (see the module docstring). stations_target: station ids the run
    was to shoot; stations_done: ids shot; nominal: {id: cells}; coverage_reached: the run's
    coverage_fraction (shots actually taken)."""
    s = np.asarray(series, float) if len(series) else np.zeros((0, 5))
    yaw_deg = np.degrees(np.unwrap(s[:, 4]) - s[0, 4]) if len(s) else np.zeros(0)
    moving = np.nonzero(np.abs(np.diff(yaw_deg)) > 1e-6)[0] if len(s) > 1 else []
    failed = {}
    for r in replans:
        for f in r.get("join_failures", []):
            if r.get("join") is None or r["join"].get("station_id") != f["station_id"]:
                failed.setdefault(f["station_id"], f["why"])
    not_done = [sid for sid in stations_target if sid not in stations_done]
    skipped = [{"station_id": sid, "why": failed.get(sid, "not reached (the executive ended "
                                                     "before it)")} for sid in not_done]
    parts = ("rotor", "hub", "tower", "nacelle")
    by_part = {k: round(min(clearance_true[k], clearance_apparent[k]), 3) for k in parts}
    min_c = min(by_part.values())
    worst = min((clearance_true, clearance_apparent), key=lambda c: min(c[k] for k in parts))
    cells_all = set().union(*[nominal.get(i, set()) for i in stations_target]) \
        if stations_target else set()
    cells_expected = set().union(*[nominal.get(i, set()) for i in stations_target
                                   if i not in not_done]) if stations_target else set()
    cells_done = set().union(*[nominal.get(i, set()) for i in stations_done]) \
        if stations_done else set()
    return {
        "request": yaw_request,
        "yaw_observed_deg": round(float(yaw_deg[-1]), 3) if len(yaw_deg) else 0.0,
        "yaw_motion_stamps": [round(float(s[moving[0], 0]), 3),
                              round(float(s[moving[-1] + 1, 0]), 3)] if len(moving) else None,
        "pose_samples": int(len(s)),
        "replans": replans,
        "replan_count": len(replans),
        "min_clearance_moving_rotor_m": round(min_c, 3),
        "min_clearance_moving_rotor_by_part_m": by_part,
        "min_clearance_moving_rotor_vs_true_m": round(min(clearance_true[k] for k in parts), 3),
        "min_clearance_moving_rotor_vs_apparent_m": round(min(clearance_apparent[k]
                                                              for k in parts), 3),
        "worst_sample": worst["worst"],
        "clearance_samples": clearance_true["samples"],
        "safe_distance_m": safe_distance,
        "clearance_kept": bool(min_c >= safe_distance),
        "stations_target": list(stations_target),
        "stations_done": list(stations_done),
        "stations_not_replanned": skipped,
        "coverage_nominal_cells": n_cells,
        "coverage_nominal_still_fraction": round(len(cells_all) / n_cells, 4),
        "coverage_nominal_expected_fraction": round(len(cells_expected) / n_cells, 4),
        "coverage_nominal_reached_fraction": round(len(cells_done) / n_cells, 4),
        "coverage_reached_fraction": coverage_reached,
        "method": "clearance: every odometry sample of the simulated UAV (densified to 0.1 m) "
                  "against the simulator's TRUE turbine pose at its own stamp (nacelle yaw "
                  "interpolated between the 50 Hz truth samples) and against the apparent one "
                  "(true pose moved by the odometry world frame's mean offset); nominal "
                  "coverage: the cells each station sees with every blade in turn at its aim "
                  "point at the planned pose (timing-independent): still = every target station, "
                  "expected = minus the stations not re-planned, reached = the stations shot"}


def check(y):
    """Problems of the yaw variant (empty = fine)."""
    p = []
    if not y["clearance_kept"]:
        p.append("clearance against the moving rotor %.3f m < %.3f m (worst %s)" % (
            y["min_clearance_moving_rotor_m"], y["safe_distance_m"], y["worst_sample"]))
    if y["request"] and y["request"].get("success") and y["replan_count"] < 1:
        p.append("the nacelle yawed %.1f deg but the executive never re-planned"
                 % y["yaw_observed_deg"])
    if y["coverage_nominal_reached_fraction"] + 1e-9 < y["coverage_nominal_expected_fraction"]:
        p.append("nominal coverage reached %.3f < still minus the stations not re-planned %.3f"
                 % (y["coverage_nominal_reached_fraction"],
                    y["coverage_nominal_expected_fraction"]))
    return p


def _fmt_pose(p):
    return "(%.2f, %.2f, %.2f, %.2f deg)" % (p[0], p[1], p[2], math.degrees(p[3]))


def replan_rows(y, t0=0.0):
    rows = []
    for r in y["replans"]:
        j = r.get("join") or {}
        rows.append({
            "t": "%.1f" % (r["t"] - t0), "why": r["why"],
            "from": "%s at station %s%s" % (r["state"], r["from_station_id"],
                                            " (dwell interrupted: shot again)"
                                            if r.get("interrupted_dwell") else ""),
            "yaw": "%+.2f" % r["yaw_change_deg"],
            "join": "station %s, %.1f m leg, min clearance %.2f m (new pose; the pose before "
                    "within its allowed escape / entry)" % (
                j.get("station_id"), j.get("leg_length_m", float("nan")),
                j.get("leg_min_clearance_m", float("nan"))) if j else
            ("retreat %.1f m to the standoff %.0f m (from %.1f m), waiting for the turbine to "
             "hold still" % (r["retreat"]["length_m"], r["retreat"]["standoff_m"],
                             r["retreat"]["from_clearance_m"]) if r.get("retreat") else
             "no leg (%s)" % "; ".join(f["why"] for f in r.get("join_failures", []))),
            "skipped": ", ".join(str(v) for v in r["skipped_already_done"]) or "-"})
    return rows


def markdown(y, t0=0.0):
    req = y["request"] or {}
    L = ["## Yawing nacelle", "",
         "Nacelle yaw requested at %s (%s): %s; observed %.2f deg in the truth (%d pose "
         "samples)." % (req.get("wall_s", "-"), req.get("when", "-"), req.get("message", "-"),
                        y["yaw_observed_deg"], y["pose_samples"]), "",
         "Minimum clearance flown against the PHYSICAL MOVING rotor (every sample, truth pose "
         "at its time): **%.2f m** (required %.2f m: %s; vs true %.2f m, vs apparent %.2f m); "
         "by part: %s; worst at %s." % (
             y["min_clearance_moving_rotor_m"], y["safe_distance_m"],
             "kept" if y["clearance_kept"] else "VIOLATED",
             y["min_clearance_moving_rotor_vs_true_m"],
             y["min_clearance_moving_rotor_vs_apparent_m"],
             ", ".join("%s %.2f" % kv for kv in y["min_clearance_moving_rotor_by_part_m"].items()),
             y["worst_sample"]), "",
         "%d re-plan(s):" % y["replan_count"], "",
         "| t [s] | why | from | yaw change [deg] | join | not flown again (done) |",
         "|---|---|---|---|---|---|"]
    for r in replan_rows(y, t0):
        L.append("| %s | %s | %s | %s | %s | %s |" % (r["t"], r["why"], r["from"], r["yaw"],
                                                     r["join"], r["skipped"]))
    L += ["", "Stations not re-planned: %s." % (", ".join(
        "%d (%s)" % (s["station_id"], s["why"]) for s in y["stations_not_replanned"])
        or "none"), "",
          "Coverage (nominal cells, every blade at the aim point): still demo %.3f, still minus "
          "the stations not re-planned %.3f, reached %.3f; coverage of the shots taken %.3f."
          % (y["coverage_nominal_still_fraction"], y["coverage_nominal_expected_fraction"],
             y["coverage_nominal_reached_fraction"], y["coverage_reached_fraction"]), ""]
    return L


def html(y, t0=0.0):
    e = lambda v: _html.escape(str(v))  # noqa: E731
    req = y["request"] or {}
    H = ["<h2 id='yaw'>Yawing nacelle</h2>",
         "<p>Yaw requested at %s s (%s): %s; observed %.2f deg.</p>" % (
             e(req.get("wall_s", "-")), e(req.get("when", "-")), e(req.get("message", "-")),
             y["yaw_observed_deg"]),
         "<p class='%s'>Minimum clearance against the physical moving rotor: <b>%.2f m</b> "
         "(required %.2f m); worst sample %s.</p>" % (
             "ok" if y["clearance_kept"] else "bad", y["min_clearance_moving_rotor_m"],
             y["safe_distance_m"], e(y["worst_sample"])),
         "<table><tr><th>t [s]</th><th class='l'>why</th><th class='l'>from</th>"
         "<th>yaw change [deg]</th><th class='l'>join</th><th class='l'>done, not flown again"
         "</th></tr>"]
    for r in replan_rows(y, t0):
        H.append("<tr><td>%s</td><td class='l'>%s</td><td class='l'>%s</td><td>%s</td>"
                 "<td class='l'>%s</td><td class='l'>%s</td></tr>" % tuple(
                     e(r[k]) for k in ("t", "why", "from", "yaw", "join", "skipped")))
    H.append("</table><p>Stations not re-planned: %s. Nominal coverage: still %.3f, still minus "
             "those %.3f, reached %.3f; shots taken %.3f.</p>" % (
                 e(", ".join("%d (%s)" % (s["station_id"], s["why"])
                             for s in y["stations_not_replanned"]) or "none"),
                 y["coverage_nominal_still_fraction"], y["coverage_nominal_expected_fraction"],
                 y["coverage_nominal_reached_fraction"], y["coverage_reached_fraction"]))
    return "\n".join(H)
