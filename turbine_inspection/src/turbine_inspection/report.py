"""report.json / report.md of the mission: match error against the simulator's truth, trajectory
length / duration / clearance, shots per station, coverage."""
import json
import math

from .geometry import pose_error


def match_section(match_pose, true_pose, apparent_pose, accept_time_s, extra=None):
    """Errors of the accepted [x, y, z, yaw] against the apparent pose (where the turbine is in
    the odometry world frame: the reference for a mapper) and against the true pose."""
    out = {"accepted": match_pose is not None, "time_to_accept_s": accept_time_s,
           "pose": None, "true_pose": [round(v, 4) for v in true_pose],
           "apparent_pose": None if apparent_pose is None else [round(v, 4) for v in apparent_pose]}
    if match_pose is None:
        out.update({"horizontal_error_m": None, "vertical_error_m": None, "yaw_error_deg": None})
        return out
    out["pose"] = [round(v, 4) for v in match_pose]
    ref = apparent_pose if apparent_pose is not None else true_pose
    dh, dz, dy = pose_error(match_pose, ref)
    th, tz, ty = pose_error(match_pose, true_pose)
    out.update({"reference": "apparent" if apparent_pose is not None else "true",
                "horizontal_error_m": round(dh, 4), "vertical_error_m": round(dz, 4),
                "yaw_error_deg": round(dy, 4),
                "vs_true_pose": {"horizontal_error_m": round(th, 4), "vertical_error_m":
                                 round(tz, 4), "yaw_error_deg": round(ty, 4)}})
    if extra:
        out.update(extra)
    return out


def build(*, scenario, trigger_source, match, trajectory, stations, coverage, timing, notes=()):
    shots = [s["shots"] for s in stations]
    # a dwell interrupted by a re-plan keeps its images on disk, listed in stations[].earlier_dwells
    # (its pulses may not count as shots: the disarm came early): counted here
    earlier = sum(len(d.get("images") or []) for s in stations for d in s.get("earlier_dwells", []))
    return {"scenario": scenario, "trigger_source": trigger_source, "match": match,
            "trajectory": trajectory, "stations": stations,
            "shots_total": int(sum(shots)),
            "images_in_interrupted_dwells": int(earlier),
            "stations_without_shot": [s["id"] for s in stations if s["shots"] < 1],
            "coverage_fraction": coverage["coverage_fraction"], "coverage": coverage,
            "timing": timing, "notes": list(notes)}


def check(report, max_horizontal_m=0.5, max_yaw_deg=2.0, dwell_tolerance=0.1,
          stations_expected=None):
    """Problems of a finished mission (empty list = success): match accuracy, clearance flown,
    every expected station reached with a shot and its dwell held within dwell_tolerance (a
    fraction of the planned dwell), no ERR line from the trigger board during a dwell (e.g. the
    host-silence watchdog disarming it), the executive back at the start (DONE)."""
    p = []
    m = report.get("match", {})
    if not m.get("accepted"):
        p.append("no accepted match")
    else:
        if not m["horizontal_error_m"] <= max_horizontal_m:
            p.append("match horizontal error %.3f m > %.3f m" % (m["horizontal_error_m"],
                                                                max_horizontal_m))
        if not m["yaw_error_deg"] <= max_yaw_deg:
            p.append("match yaw error %.3f deg > %.3f deg" % (m["yaw_error_deg"], max_yaw_deg))
    t = report.get("trajectory", {})
    if t.get("clearance_violation", True):
        p.append("clearance violation: min %.3f m < %.3f m" % (
            t.get("min_clearance_m", float("nan")), t.get("safe_distance_m", float("nan"))))
    if not report.get("stations"):
        p.append("no station flown")
    for s in report.get("stations", []):
        if s["shots"] < 1:
            p.append("station %d (%s/%s) without a shot" % (s["id"], s["side"], s["level"]))
        for err in s.get("firmware_errors") or []:
            p.append("station %d: the trigger board said '%s'" % (s["id"], err))
        if "dwell_planned_s" in s and not abs(s["dwell_held_s"] - s["dwell_planned_s"]) <= \
                dwell_tolerance * s["dwell_planned_s"]:
            p.append("station %d held %.2f s of a %.2f s dwell (more than %.0f %% off)" % (
                s["id"], s["dwell_held_s"], s["dwell_planned_s"], 100 * dwell_tolerance))
    if stations_expected is not None and len(report.get("stations", [])) < stations_expected:
        p.append("%d of %d stations reached" % (len(report.get("stations", [])),
                                                stations_expected))
    state = t.get("executive_final_state")
    if state is not None and state != "DONE":
        p.append("executive ended in %s: %s" % (state, t.get("executive_final_reason", "")))
    return p


def _f(v, fmt="%.2f"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt % v


def markdown(r):
    m, t, c = r["match"], r["trajectory"], r["coverage"]
    L = ["# Inspection report: %s" % r["scenario"], ""]
    L += ["## Match", ""]
    if m["accepted"]:
        L += ["Accepted after %s s: turbine at (%.2f, %.2f, %.2f) m, yaw %.2f deg." % (
            _f(m["time_to_accept_s"], "%.1f"), m["pose"][0], m["pose"][1], m["pose"][2],
            math.degrees(m["pose"][3])), "",
            "| reference | horizontal error [m] | vertical error [m] | yaw error [deg] |",
            "|---|---|---|---|",
            "| %s pose (report) | %.3f | %.3f | %.3f |" % (m["reference"], m["horizontal_error_m"],
                                                       m["vertical_error_m"], m["yaw_error_deg"]),
            "| true pose | %.3f | %.3f | %.3f |" % (m["vs_true_pose"]["horizontal_error_m"],
                                                    m["vs_true_pose"]["vertical_error_m"],
                                                    m["vs_true_pose"]["yaw_error_deg"]), ""]
    else:
        L += ["**No match was accepted.**", ""]
    L += ["## Trajectory", "",
          "%d samples, %d of %d stations flown, %.1f m in %.1f s%s." % (
              t["samples"], t["stations_flown"], t.get("stations_planned", t["stations_flown"]), t["length_m"],
              t["duration_s"], "; executive: %s (%s)" % (t["executive_final_state"],
                                                        t.get("executive_final_reason", ""))
              if "executive_final_state" in t else ""), "",
          "Minimum clearance flown against the physical turbine: **%.2f m** (required %.2f m: %s;"
          " planned with %s m); by part: %s; lowest height %.2f m." % (
              t["min_clearance_m"], t["safe_distance_m"],
              "violated" if t["clearance_violation"] else "kept",
              _f(t.get("planned_clearance_m")),
              ", ".join("%s %.2f" % kv for kv in t["min_clearance_by_part_m"].items()),
              t["min_height_m"]), ""]
    if "tracker" in r:
        L += ["Tracker: %s, %s adapter." % (r["tracker"].get("model"),
                                            r["tracker"].get("adapter")), ""]
    L += ["## Stations (trigger: %s)" % r["trigger_source"], "",
          "| # | id | side | level | radial [m] | range [m] | window [cm] | blade passes | "
          "arrival error [m] | dwell planned / held [s] | shots |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in r["stations"]:
        L.append("| %d | %d | %s | %s | %s | %s | %s | %s | %s | %s / %s | %d |" % (
            s["index"], s["id"], s["side"], s["level"], _f(s.get("radial_m")),
            _f(s.get("distance_m")), "-".join(str(v) for v in s.get("window_cm", [])) or "-",
            s.get("blade_passes_in_stream", "-"), _f(s.get("arrival_error_m")),
            _f(s.get("dwell_planned_s")), _f(s.get("dwell_held_s")), s["shots"]))
    L += ["", "Shots: %d in total%s." % (r["shots_total"], (
        " (+ %d images from dwells interrupted by a re-plan, kept in images/ and listed under "
        "their station's earlier_dwells)" % r["images_in_interrupted_dwells"])
        if r.get("images_in_interrupted_dwells") else ""), ""]
    from . import report_prediction  # issue 15: its own section
    L += report_prediction.markdown(r.get("prediction"), r["stations"])
    L += ["## Coverage", "",
          "Cells blade x face x level x radial section: %d of %d covered: **coverage_fraction "
          "%.3f**; surface sections seen from their face at any level: %.3f." % (
              c["cells_covered"], c["cells"], c["coverage_fraction"],
              c["face_coverage_fraction"]), "",
          "![coverage](coverage.png)", ""]
    if r.get("nacelle_yaw"):  # the yawing-nacelle variant (report_yaw)
        from . import report_yaw
        L += report_yaw.markdown(r["nacelle_yaw"], r["nacelle_yaw"].get("t0_stamp", 0.0))
    if r.get("bag"):
        b = r["bag"]
        L += ["## Matching bag", "",
              ("`%s` (%.1f MB, %.0f s): %s. Not recorded: %s." % (
                  b["file"], b["size_mb"], b["duration_s"], ", ".join(
                      "%s (%s, %d)" % (t, v["type"], v["messages"])
                      for t, v in b["topics"].items()), b["not_recorded"]))
              if b["recorded"] else "**not recorded**: %s" % b["error"], ""]
    L += ["## Timing", ""] + ["- %s: %s" % kv for kv in r["timing"].items()] + [""]
    if r["notes"]:
        L += ["## Notes", ""] + ["- " + n for n in r["notes"]] + [""]
    return "\n".join(L)


def write(out_dir, r, markdown_text=None):
    """Writes out_dir/report.json and report.md (markdown_text, else markdown(r)) through the
    stack's one never-overwrite writer (camera_trigger.store.write_new, docs/CONTRACTS.md 8.4):
    each file is complete in memory first, written to a temporary name in the same folder,
    fsynced and linked to its name; an existing report is never replaced (FileExistsError) and a
    failure (a full disk, a value JSON cannot hold) leaves no half-written report behind."""
    import os

    from camera_trigger import store

    text_json = json.dumps(r, indent=2)
    text_md = markdown(r) if markdown_text is None else markdown_text
    store.write_new(os.path.join(out_dir, "report.json"), text_json.encode("utf-8"))
    store.write_new(os.path.join(out_dir, "report.md"), text_md.encode("utf-8"))
