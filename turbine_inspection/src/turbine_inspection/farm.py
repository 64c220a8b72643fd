"""Farm layout files (issue 18.2): one CSV row per turbine with its id, WGS 84 position, ground
height and the dimensions of docs/CONTRACTS.md section 2. Lines starting with '#' are comments.

`load(path)` validates every row (the contract's consistency checks, numbers finite, ids unique)
and refuses the file naming the row and the column; `turbine(path, id)` returns one row;
`prior_world(row, georef)` is the turbine's position in `world` through the world's
georeference (camera_trigger.geotag.Georeference, PROJ), the matcher's prior: the one conversion
of a farm position to world, used by `scripts/farm_turbine` (which hands it to the matcher's
`prior/*` parameters at launch) and by the mission's report.
`simulated_world_georeference(sim_row, turbine_xyz_world)` is the demo's georeference: the
simulator's world placed so that its true tower foot lands on the farm position of `sim_row`;
`scenario_truth()` reads that true pose from turbine_sim's make_bag.
"""
import csv
import math
import os
import subprocess
import tempfile
from typing import Dict, List, Optional

import numpy as np

import turbine_description as td

# Every real-valued dimension of docs/CONTRACTS.md section 2 (turbine_description's field table);
# `blades` is read as an integer.
DIMENSIONS = tuple(f.name for f in td.FIELDS if f.type is float)
POSITION = ("latitude_deg", "longitude_deg", "ground_ellipsoidal_height_m")
COLUMNS = ("farm", "turbine_id") + POSITION + DIMENSIONS + ("blades", "position_note")


class FarmError(ValueError):
    pass


def _check(row: Dict, where: str) -> None:
    d = row
    problems = td.problems(td.TurbineDimensions(**{k: d[k] for k in DIMENSIONS},
                                                blades=d["blades"]))
    if problems:
        raise FarmError("%s: %s" % (where, "; ".join(problems)))
    if not abs(d["latitude_deg"]) <= 89.0 or not abs(d["longitude_deg"]) <= 180.0:
        raise FarmError("%s: latitude/longitude out of range" % where)
    if not -500.0 <= d["ground_ellipsoidal_height_m"] <= 9000.0:
        raise FarmError("%s: ground_ellipsoidal_height_m out of range" % where)


def load(path: str) -> List[Dict]:
    try:
        with open(path, newline="") as f:
            lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    except OSError as e:
        raise FarmError("cannot read farm file %s: %s" % (path, e.strerror))
    reader = csv.DictReader(lines)
    cols = tuple(reader.fieldnames or ())
    missing = [c for c in COLUMNS if c not in cols]
    unknown = [c for c in cols if c not in COLUMNS]
    if missing or unknown:
        raise FarmError("%s: missing columns %s, unknown columns %s" % (path, missing, unknown))
    rows, seen = [], set()
    for i, r in enumerate(reader, start=1):
        where = "%s row %d (%s)" % (path, i, r.get("turbine_id"))
        out = {"farm": r["farm"].strip(), "turbine_id": r["turbine_id"].strip(),
               "position_note": r["position_note"].strip()}
        if not out["farm"] or not out["turbine_id"]:
            raise FarmError("%s: farm and turbine_id must be non-empty" % where)
        for k in POSITION + DIMENSIONS:
            try:
                v = float(r[k])
            except (TypeError, ValueError):
                raise FarmError("%s: %s is not a number: %r" % (where, k, r[k]))
            if not math.isfinite(v):
                raise FarmError("%s: %s must be finite, got %r" % (where, k, r[k]))
            out[k] = v
        try:
            out["blades"] = int(r["blades"])
        except (TypeError, ValueError):
            raise FarmError("%s: blades is not an integer: %r" % (where, r["blades"]))
        _check(out, where)
        if out["turbine_id"] in seen:
            raise FarmError("%s: turbine_id %s appears twice" % (where, out["turbine_id"]))
        seen.add(out["turbine_id"])
        rows.append(out)
    if not rows:
        raise FarmError("%s: no turbine" % path)
    return rows


def turbine(path: str, turbine_id: str) -> Dict:
    rows = load(path)
    for r in rows:
        if r["turbine_id"] == turbine_id:
            return r
    raise FarmError("turbine_id %r not in %s (has %s)" % (
        turbine_id, path, ", ".join(r["turbine_id"] for r in rows)))


def dimensions(row: Dict, keys=DIMENSIONS) -> Dict[str, float]:
    return {k: row[k] for k in keys}


def prior_world(row: Dict, georef):
    """[x, y, z] of the tower foot in world (georef: camera_trigger.geotag.Georeference)."""
    return [float(v) for v in georef.to_world(row["latitude_deg"], row["longitude_deg"],
                                              row["ground_ellipsoidal_height_m"])]


def simulated_world_georeference(sim_row: Dict, turbine_xyz_world):
    """The georeference (camera_trigger.geotag.Georeference) of the simulator's world (ENU,
    REP-103): the origin placed so that the simulator's true tower foot (turbine_xyz_world, m)
    lands on sim_row's farm position. First guess: the origin at -turbine_xyz_world in the
    topocentric frame at the farm position; then the origin is moved by the residual (the
    tangent planes at the two points differ, ~d^2/R: 4 cm at 480 m) until the farm position
    is at turbine_xyz_world within 0.1 mm (all conversions PROJ's)."""
    from camera_trigger import geotag
    p = _xyz(turbine_xyz_world)
    at = (sim_row["latitude_deg"], sim_row["longitude_deg"], sim_row["ground_ellipsoidal_height_m"])
    g = geotag.Georeference(*geotag.Georeference(*at).to_geodetic(-p))
    for _ in range(5):
        residual = g.to_world(*at) - p
        if float(np.linalg.norm(residual)) < 1e-4:
            return g
        g = geotag.Georeference(*g.to_geodetic(residual))
    raise FarmError("the simulated world's georeference did not converge (residual %.4f m)"
                    % float(np.linalg.norm(residual)))


def _xyz(v):
    a = np.asarray(v, float)[:3]
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise FarmError("turbine position in world must be 3 finite numbers, got %r" % (v,))
    return a


TRUTH_BAG_DURATION_S = 0.2  # s of simulation make_bag writes to produce the scenario's truth file


def scenario_truth(scenario: str, make_bag: Optional[str] = None,
                   work_dir: Optional[str] = None) -> Dict:
    """The scenario's ground truth (turbine_sim make_bag's truth YAML, docs/CONTRACTS.md 4: the
    true turbine pose in world, the dimensions, the rotor). make_bag: the executable (default:
    found with roslib); work_dir: where the truth YAML is left (default: a temporary folder,
    removed). Raises FarmError with make_bag's message."""
    import yaml
    if not make_bag:
        import roslib.packages
        found = roslib.packages.find_node("turbine_sim", "make_bag")
        if not found:
            raise FarmError("turbine_sim's make_bag not found (build turbine_sim)")
        make_bag = found[0]

    def run(folder):
        bag = os.path.join(folder, "truth.bag")
        res = subprocess.run([make_bag, "--scenario", scenario, "--out", bag, "--duration-s",
                              str(TRUTH_BAG_DURATION_S), "--compression", "none"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        if res.returncode != 0:
            raise FarmError("cannot read the truth of scenario %r: %s"
                            % (scenario, res.stderr.strip() or res.stdout.strip()))
        with open(bag[:-4] + ".truth.yaml") as f:
            truth = yaml.safe_load(f)
        os.remove(bag)
        return truth

    if work_dir:
        os.makedirs(work_dir, exist_ok=True)
        return run(work_dir)
    with tempfile.TemporaryDirectory(prefix="scenario_truth_") as tmp:
        return run(tmp)
