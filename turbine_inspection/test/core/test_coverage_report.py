"""Coverage accounting, report content and checks, pose errors."""
import json
import math
import os

import numpy as np
import pytest

from turbine_inspection import report
from turbine_inspection.coverage import CoverageGrid
from turbine_inspection.geometry import mean_pose4, pose_error, wrap_pi


def test_coverage_counts_cells():
    g = CoverageGrid.uniform(3, 1.5, 30.0, 10)
    assert g.count.shape == (3, 2, 3, 10)
    assert g.fraction() == 0.0
    assert g.add("front", "on", {0: [0, 1, 2], 2: [9]}) == 4
    assert g.add("front", "on", {0: [0]}) == 1  # same cell again: counted, not a new cell
    assert g.fraction() == pytest.approx(4 / 180)
    assert g.face_fraction() == pytest.approx(4 / 60)
    g.add("front", "above", {0: [0]})  # same section from another level: a new cell, same surface
    assert g.fraction() == pytest.approx(5 / 180)
    assert g.face_fraction() == pytest.approx(4 / 60)
    s = g.summary()
    assert s["cells"] == 180 and s["cells_covered"] == 5
    assert s["by_face_any_level"]["back"] == 0.0


def test_coverage_ignores_unknown_faces_levels_and_indices():
    g = CoverageGrid.uniform(3, 1.5, 30.0, 10)
    assert g.add("tip", "on", {0: [0]}) == 0
    assert g.add("front", "transit", {0: [0]}) == 0
    assert g.add("front", "on", {5: [0], 0: [99, -1]}) == 0
    assert g.fraction() == 0.0


def test_full_coverage_is_one():
    g = CoverageGrid.uniform(3, 1.5, 30.0, 4)
    for f in ("front", "back"):
        for lv in ("above", "on", "below"):
            g.add(f, lv, {k: [0, 1, 2, 3] for k in range(3)})
    assert g.fraction() == 1.0 and g.face_fraction() == 1.0


@pytest.mark.parametrize("args", [(0, 1.5, 30.0, 10), (3, 30.0, 1.5, 10), (3, 1.5, 30.0, 0),
                                  (3, float("nan"), 30.0, 10)])
def test_bad_grid_rejected(args):
    with pytest.raises(ValueError):
        CoverageGrid.uniform(*args)


def test_coverage_plot_writes_png(tmp_path):
    g = CoverageGrid.uniform(3, 1.5, 30.0, 10)
    g.add("front", "on", {0: [3, 4, 5]})
    p = tmp_path / "cov.png"
    g.plot(str(p), "test")
    assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_pose_error_and_wrap():
    dh, dz, dy = pose_error([3.0, 4.0, 1.0, math.pi - 0.01], [0.0, 0.0, 0.5, -math.pi + 0.01])
    assert dh == pytest.approx(5.0) and dz == pytest.approx(0.5)
    assert dy == pytest.approx(math.degrees(0.02))  # across the +-pi seam
    assert wrap_pi(3 * math.pi) == pytest.approx(math.pi)
    m = mean_pose4([[0, 0, 0, math.pi - 0.1], [2, 2, 2, -math.pi + 0.1]])
    assert m[:3] == [1.0, 1.0, 1.0] and abs(abs(m[3]) - math.pi) < 1e-9
    with pytest.raises(ValueError):
        mean_pose4([])


def _station(i, shots):
    return {"index": i, "id": i, "side": "front", "level": "on", "radial_m": 10.0,
            "distance_m": 17.0, "window_cm": [1400, 2000], "blade_passes_in_stream": 4,
            "shots": shots}


def _report(match_err_m=0.1, yaw_deg=0.5, min_clear=15.6, shots=(3, 4)):
    true = [10.0, 5.0, 0.0, 0.3]
    match = [true[0] + match_err_m, true[1], true[2], true[3] + math.radians(yaw_deg)]
    m = report.match_section(match, true, None, 12.0)
    g = CoverageGrid.uniform(3, 1.5, 30.0, 10)
    g.add("front", "on", {0: [1]})
    traj = {"samples": 100, "stations_flown": len(shots), "length_m": 50.0, "duration_s": 20.0,
            "planned_duration_s": 20.0, "min_clearance_m": min_clear, "min_clearance_by_part_m":
            {"rotor": min_clear}, "min_height_m": 30.0, "safe_distance_m": 15.0,
            "clearance_violation": min_clear < 15.0}
    return report.build(scenario="unit", trigger_source="test", match=m, trajectory=traj,
                        stations=[_station(i, s) for i, s in enumerate(shots)],
                        coverage=g.summary(), timing={"wall_total_s": 1.0})


def test_report_fields_and_pass():
    r = _report()
    assert r["match"]["horizontal_error_m"] == pytest.approx(0.1)
    assert r["match"]["yaw_error_deg"] == pytest.approx(0.5)
    assert r["match"]["reference"] == "true"  # no apparent pose given
    assert [s["shots"] for s in r["stations"]] == [3, 4] and r["shots_total"] == 7
    assert r["coverage_fraction"] == pytest.approx(1 / 180, abs=1e-4)
    assert report.check(r) == []
    json.dumps(r)  # serializable


def test_report_against_apparent_pose():
    m = report.match_section([1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.9, 0.0, 0.0, 0.0], 3)
    assert m["reference"] == "apparent"
    assert m["horizontal_error_m"] == pytest.approx(0.1)
    assert m["vs_true_pose"]["horizontal_error_m"] == pytest.approx(1.0)


@pytest.mark.parametrize("kw,needle", [({"match_err_m": 0.6}, "horizontal error"),
                                       ({"yaw_deg": 2.5}, "yaw error"),
                                       ({"min_clear": 14.9}, "clearance violation"),
                                       ({"shots": (3, 0)}, "without a shot")])
def test_report_check_catches_problems(kw, needle):
    probs = report.check(_report(**kw))
    assert len(probs) == 1 and needle in probs[0], probs


def test_a_firmware_error_during_a_dwell_is_a_problem():
    # the regression that passed as MISSION OK: the watchdog disarmed the board mid-dwell
    r = _report()
    r["stations"][1]["firmware_errors"] = ["ERR host silent, disarmed"]
    probs = report.check(r)
    assert len(probs) == 1 and "ERR host silent, disarmed" in probs[0], probs
    r["stations"][1]["firmware_errors"] = []
    assert report.check(r) == []


def test_no_match_is_a_problem():
    m = report.match_section(None, [0, 0, 0, 0], None, None)
    assert m["accepted"] is False and m["horizontal_error_m"] is None
    assert "no accepted match" in report.check({"match": m, "trajectory": {}, "stations": []})


def test_markdown_and_files(tmp_path):
    r = _report()
    report.write(str(tmp_path), r)
    md = (tmp_path / "report.md").read_text()
    for s in ("## Match", "0.100", "Minimum clearance", "| 1 | 1 | front | on |", "coverage.png",
              "Shots: 7"):
        assert s in md, s
    assert json.loads((tmp_path / "report.json").read_text())["shots_total"] == 7


def test_report_files_are_written_atomically_and_never_replaced(tmp_path, monkeypatch):
    """report.json / report.md go through camera_trigger.store.write_new (temporary name, fsync,
    no-replace link; docs/CONTRACTS.md 8.4): complete or absent, never half-written, never over
    an earlier report."""
    from camera_trigger import store

    # a value JSON cannot hold deep inside: nothing may be left behind (json.dump straight into
    # the file used to leave a truncated report.json)
    bad = _report()
    bad["stations"][-1]["extra"] = object()
    with pytest.raises(TypeError):
        report.write(str(tmp_path), bad)
    assert sorted(p.name for p in tmp_path.iterdir()) == [], list(tmp_path.iterdir())
    # every file through the one writer, each fsynced before it gets its name
    written, synced = [], []
    real_write_new, real_fsync = store.write_new, os.fsync
    monkeypatch.setattr(store, "write_new", lambda p, d=b"", fill=None: (
        written.append(os.path.basename(p)), real_write_new(p, d, fill))[1])
    monkeypatch.setattr(os, "fsync", lambda fd: (synced.append(fd), real_fsync(fd))[1])
    r = _report()
    report.write(str(tmp_path), r)
    assert written == ["report.json", "report.md"], written
    assert len(synced) >= 2, synced
    first = (tmp_path / "report.json").read_text()
    assert json.loads(first)["shots_total"] == 7
    # a second report into the same folder is refused, the first one kept
    r["shots_total"] = 99
    with pytest.raises(FileExistsError):
        report.write(str(tmp_path), r)
    assert (tmp_path / "report.json").read_text() == first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json", "report.md"]


def test_images_of_a_dwell_interrupted_by_a_replan_are_counted(tmp_path):
    """A re-plan can interrupt a dwell: its images stay on disk (never deleted) and its shots are
    counted in images_in_interrupted_dwells, said in report.md (found by the short demo test:
    11-12 images on disk, 7-8 listed under the stations)."""
    r = _report()
    assert r["images_in_interrupted_dwells"] == 0
    st = [_station(0, 3), _station(1, 4)]
    st[1]["earlier_dwells"] = [{"board_session": 2, "shots": 0, "images": [{}] * 4,
                               "images_not_stored": []}]
    r = report.build(scenario="unit", trigger_source="test", match=r["match"],
                     trajectory=r["trajectory"], stations=st, coverage=r["coverage"],
                     timing={"wall_total_s": 1.0})
    assert r["shots_total"] == 7 and r["images_in_interrupted_dwells"] == 4
    assert "+ 4 images from dwells interrupted by a re-plan" in report.markdown(r)
