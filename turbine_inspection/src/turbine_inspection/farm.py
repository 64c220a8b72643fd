"""Farm layout files (issue 18.2): one CSV row per turbine with its id, WGS 84 position, ground
height and the dimensions of docs/CONTRACTS.md section 2. Lines starting with '#' are comments.

`load(path)` validates every row (the contract's consistency checks, numbers finite, ids unique)
and refuses the file naming the row and the column; `turbine(path, id)` returns one row;
`prior_world(row, georef)` is the turbine's position in `world` through the world's
georeference (camera_trigger.geotag.Georeference), the matcher's prior.
"""
import csv
import math
from typing import Dict, List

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
