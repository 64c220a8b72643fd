"""report.html (issue 18.3): a self-contained page in the inspection folder (relative links only,
no network, no external script or style): the turbine and mission summary, the coverage map
(blade x face x level x radial section, every cell opens its images), a gallery per blade from
root to tip, the shots flagged blurred / missed / not stored, a re-shoot list, the flown path
over the turbine (flown_path.png) and the figures of report.json. Built from report.json and the
sidecars in images/ only, so it can be rebuilt later: `python3 -m turbine_inspection.report_html
INSPECTION_DIR`."""
import csv
import glob
import html
import json
import math
import os
import sys
from typing import Any, Dict, List

import yaml

FACES = ("front", "back")
LEVELS = ("above", "on", "below")


def _e(v) -> str:
    return html.escape("-" if v is None else str(v))


def _num(v, fmt="%.2f"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt % v


def load_shots(folder: str) -> List[Dict[str, Any]]:
    """Every sidecar of images/, with its file names."""
    out = []
    for p in sorted(glob.glob(os.path.join(folder, "images", "shot_*.yaml"))):
        with open(p) as f:
            d = yaml.safe_load(f) or {}
        d["_sidecar"] = "images/" + os.path.basename(p)
        d["_image"] = "images/" + d["image"] if d.get("image") else None
        out.append(d)
    return out


def _blade_of(d):
    st = d.get("sim_truth") or {}
    if st.get("blade_in_beam") is not None:
        return int(st["blade_in_beam"])
    return d.get("blade_index")


def _cells_of(d, edges):
    """(blade, face, level, section) cells a shot shows."""
    face, level = d.get("side"), d.get("level")
    if face not in FACES or level not in LEVELS or not d.get("_image"):
        return []
    vis = (d.get("sim_truth") or {}).get("sections_visible")
    if vis:
        return [(int(b), face, level, int(s)) for b, secs in vis.items() for s in secs]
    b, r = d.get("blade_index"), d.get("radial_m")
    if b is None or r is None:
        return []
    for s in range(len(edges) - 1):
        if edges[s] <= r < edges[s + 1]:
            return [(int(b), face, level, s)]
    return []


def reshoot_list(missing, stations, edges):
    """Gaps grouped by face x level x section: the station that would fill it (the flown one of
    that face and level whose aim is nearest the section centre), or a new aim point."""
    groups: Dict[tuple, List[int]] = {}
    for b, f, l, s in missing:
        groups.setdefault((f, l, s), []).append(b)
    out = []
    for (f, l, s), blades in sorted(groups.items(), key=lambda kv: (FACES.index(kv[0][0]),
                                                                    LEVELS.index(kv[0][1]),
                                                                    kv[0][2])):
        centre = (edges[s] + edges[s + 1]) / 2.0
        cands = [st for st in stations if st.get("side") == f and st.get("level") == l]
        best = min(cands, key=lambda st: abs(st.get("radial_m", st.get("radial_m_planned", 0))
                                             - centre), default=None)
        if best is not None and abs(best.get("radial_m", best.get("radial_m_planned", 0)) -
                                    centre) <= (edges[s + 1] - edges[s]):
            how = "re-fly station %d (%s/%s, aim r %.1f m) with a longer dwell" % (
                best["id"], f, l, best.get("radial_m", best.get("radial_m_planned", 0)))
        else:
            how = "new station: %s face, %s the hub, aim at r %.1f m on the disc" % (
                f, l, centre)
        out.append({"face": f, "level": l, "section": s,
                    "radial_m": [round(edges[s], 2), round(edges[s + 1], 2)],
                    "aim_radial_m": round(centre, 2), "blades_missing": sorted(blades),
                    "action": how})
    return out


def plot_path(folder: str, report: Dict[str, Any]) -> str:
    """flown_path.png: the flown samples over the turbine, top and side view (turbine frame)."""
    t = os.path.join(folder, "trajectory", "trajectory_turbine.csv")
    if not os.path.isfile(t):
        return ""
    with open(t, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return ""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x = [float(r["t_x"]) for r in rows]
    y = [float(r["t_y"]) for r in rows]
    z = [float(r["t_z"]) for r in rows]
    flown = report.get("trajectory", {}).get("samples", len(rows))
    tb = (report.get("campaign") or {}).get("turbine") or {}
    hub_h, rr = tb.get("hub_height", 45.0), tb.get("rotor_radius", 30.0)
    ov, tilt = tb.get("rotor_overhang", 4.0), math.radians(tb.get("rotor_tilt_deg", 5.0))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.6))
    a1.plot(y[:flown], x[:flown], "-", color="#1f77b4", lw=1, label="flown")
    if flown < len(rows):
        a1.plot(y[flown:], x[flown:], ":", color="#999999", lw=1, label="planned, not flown")
    a1.plot([-rr, rr], [ov, ov], "-", color="#444444", lw=3, label="rotor disc")
    a1.plot([0], [0], "s", color="#444444", ms=8, label="tower")
    a1.set_xlabel("turbine y [m]")
    a1.set_ylabel("turbine x [m] (+x: front face)")
    a1.set_title("top view")
    a1.axis("equal")
    a1.legend(fontsize=7, loc="best")
    a2.plot(x[:flown], z[:flown], "-", color="#1f77b4", lw=1)
    if flown < len(rows):
        a2.plot(x[flown:], z[flown:], ":", color="#999999", lw=1)
    a2.plot([0, 0], [0, hub_h - 1.75], "-", color="#444444", lw=4)
    a2.plot([ov - rr * math.sin(tilt), ov + rr * math.sin(tilt)],
            [hub_h + rr * math.cos(tilt), hub_h - rr * math.cos(tilt)], "-", color="#444444", lw=3)
    for st in report.get("stations", []):
        colour = "#2ca02c" if st.get("images") else "#d62728"
        i = None
        for k, r in enumerate(rows):
            if int(float(r["station_id"])) == st["id"]:
                i = k
                break
        if i is not None:
            a1.plot(y[i], x[i], "o", color=colour, ms=4)
            a2.plot(x[i], z[i], "o", color=colour, ms=4)
    a2.set_xlabel("turbine x [m]")
    a2.set_ylabel("height above the tower foot [m]")
    a2.set_title("side view (stations: green shot, red missed)")
    a2.axis("equal")
    fig.tight_layout()
    out = os.path.join(folder, "flown_path.png")
    fig.savefig(out, dpi=90)
    plt.close(fig)
    return "flown_path.png"


CSS = """
body{font-family:sans-serif;margin:1.2em;color:#222;max-width:1300px}
h1{font-size:1.5em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.4em 0}td,th{border:1px solid #ccc;padding:2px 6px;
font-size:.85em;text-align:right}th{background:#f0f0f0}td.l,th.l{text-align:left}
.ok{color:#1a7f37;font-weight:bold}.bad{color:#c62828;font-weight:bold}
.covgrid{display:flex;flex-wrap:wrap;gap:0 18px}.covgrid h3{font-size:.95em;margin:.5em 0 .2em}
.cov td{width:2.2em;text-align:center}.cov th{font-size:.7em}.c0{background:#eee}.c1{background:#fdd49e}
.c2{background:#fc8d59}.c3{background:#d7301f;color:#fff}
.gal{display:flex;flex-wrap:wrap;gap:6px}.gal figure{margin:0;width:168px;font-size:.72em}
.gal img{width:168px;height:126px;object-fit:cover;border:1px solid #aaa}
.blurred img{border:3px solid #c62828}.cell{margin:.3em 0}.cell a{margin-right:.5em}
#broken{display:none;background:#c62828;color:#fff;padding:.4em}
"""

SCRIPT = """
window.addEventListener('load', function () {
  var imgs = document.images, bad = [];
  for (var i = 0; i < imgs.length; i++)
    if (!imgs[i].complete || imgs[i].naturalWidth === 0) bad.push(imgs[i].getAttribute('src'));
  document.body.setAttribute('data-images', imgs.length);
  document.body.setAttribute('data-images-broken', bad.length);
  if (bad.length) { var b = document.getElementById('broken');
    b.style.display = 'block'; b.textContent = bad.length + ' image(s) missing: ' + bad.join(', '); }
});
"""


def build(folder: str, report: Dict[str, Any]) -> str:
    shots = load_shots(folder)
    cov = report.get("coverage") or {}
    edges = cov.get("section_edges_m") or []
    camp = report.get("campaign") or {}
    tb = camp.get("turbine") or {}
    blades = int(tb.get("blades", 3))
    nsec = max(0, len(edges) - 1)
    cells: Dict[tuple, List[Dict]] = {}
    for d in shots:
        for c in _cells_of(d, edges):
            cells.setdefault(c, []).append(d)
    missing = [(b, f, l, s) for b in range(blades) for f in FACES for l in LEVELS
               for s in range(nsec) if (b, f, l, s) not in cells]
    stations = report.get("stations", [])
    reshoot = reshoot_list(missing, stations, edges) if nsec else []
    report["reshoot"] = reshoot
    path_png = plot_path(folder, report)
    ok = report.get("success")
    H = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
         "<title>Inspection %s %s</title><style>%s</style></head><body>" % (
             _e(camp.get("farm")), _e(camp.get("turbine_id")), CSS),
         "<div id='broken'></div>",
         "<h1>Blade inspection: %s / turbine %s</h1>" % (_e(camp.get("farm")),
                                                         _e(camp.get("turbine_id"))),
         "<p>Result: <span class='%s'>%s</span>%s</p>" % (
             "ok" if ok else "bad", "OK" if ok else "FAILED",
             "".join("<br>&bull; %s" % _e(p) for p in report.get("problems", []))),
         "<p><a href='report.json'>report.json</a> &middot; <a href='report.md'>report.md</a>"
         " &middot; <a href='images/'>images/</a> &middot; <a href='trajectory/'>trajectory/</a>"
         "</p>"]
    # ---- summary
    m, t = report.get("match") or {}, report.get("trajectory") or {}
    H.append("<h2 id='summary'>Turbine and mission</h2><table>")
    rows = [("farm / turbine", "%s / %s" % (camp.get("farm"), camp.get("turbine_id"))),
            ("position (WGS 84)", "%s, %s, ground %s m ellipsoidal (%s)" % (
                tb.get("latitude_deg"), tb.get("longitude_deg"),
                tb.get("ground_ellipsoidal_height_m"), tb.get("position_note"))),
            ("hub height / rotor radius", "%s m / %s m" % (tb.get("hub_height"),
                                                           tb.get("rotor_radius"))),
            ("scenario", report.get("scenario")), ("run id", camp.get("run_id")),
            ("match", "accepted after %s s, error %s m / %s deg (vs %s pose)" % (
                _num(m.get("time_to_accept_s"), "%.1f"), _num(m.get("horizontal_error_m"), "%.3f"),
                _num(m.get("yaw_error_deg"), "%.3f"), m.get("reference"))
             if m.get("accepted") else "NOT accepted"),
            ("match distance from the farm position", "%s m (the matcher refuses beyond %s m)"
             % (camp.get("match_distance_from_prior_m"), camp.get("prior_radius_m"))),
            ("trajectory", "%s of %s stations, %s m, %s s; min clearance %s m (required %s m)" % (
                t.get("stations_flown"), t.get("stations_planned"), t.get("length_m"),
                t.get("duration_s"), t.get("min_clearance_m"), t.get("safe_distance_m"))),
            ("shots", "%s fired, %d images stored, %d not stored" % (
                report.get("shots_total"), sum(1 for d in shots if d.get("_image")),
                len(report.get("images_not_stored", [])))),
            ("coverage", "%s of %s cells (fraction %s)" % (cov.get("cells_covered"),
                                                           cov.get("cells"),
                                                           cov.get("coverage_fraction"))),
            ("trigger", report.get("trigger_source"))]
    for k, v in rows:
        H.append("<tr><th class='l'>%s</th><td class='l'>%s</td></tr>" % (_e(k), _e(v)))
    H.append("</table>")
    # ---- coverage map
    H.append("<h2 id='coverage'>Coverage map</h2><p>Blade x face x level x radial section; "
             "the number is the count of images showing the cell; click a cell for its "
             "images.</p>")
    H.append("<div class='covgrid'>")
    for f in FACES:
        for l in LEVELS:
            H.append("<div><h3>%s face, %s the hub</h3><table class='cov'><tr><th class='l'>blade"
                     "</th>%s</tr>" % (_e(f), _e(l), "".join(
                         "<th>%.0f-%.0f m</th>" % (edges[s], edges[s + 1]) for s in range(nsec))))
            for b in range(blades):
                H.append("<tr><th class='l'>blade %d</th>" % b)
                for s in range(nsec):
                    n = len(cells.get((b, f, l, s), []))
                    cls = "c0" if n == 0 else ("c1" if n == 1 else ("c2" if n <= 3 else "c3"))
                    H.append("<td class='%s'>%s</td>" % (cls, "<a href='#cell-%d-%s-%s-%d'>%d</a>"
                                                         % (b, f, l, s, n) if n else "0"))
                H.append("</tr>")
            H.append("</table></div>")
    H.append("</div>")
    if os.path.isfile(os.path.join(folder, "coverage.png")):
        H.append("<p><img src='coverage.png' alt='coverage figure' style='max-width:800px'></p>")
    H.append("<p><a href='#cells'>images per cell</a> (at the end)</p>")
    C = ["<h2 id='cells'>Images per cell</h2>"]
    for (b, f, l, s), ds in sorted(cells.items(), key=lambda kv: (kv[0][0], FACES.index(
            kv[0][1]), LEVELS.index(kv[0][2]), kv[0][3])):
        C.append("<div class='cell' id='cell-%d-%s-%s-%d'><b>blade %d, %s, %s, %.0f-%.0f m:</b> "
                 % (b, f, l, s, b, f, l, edges[s], edges[s + 1]) +
                 " ".join("<a href='%s'>%s</a>" % (_e(d["_image"]), _e(os.path.basename(
                     d["_image"]))) for d in ds) + "</div>")
    # ---- gallery
    H.append("<h2 id='gallery'>Gallery per blade, root to tip</h2>")
    for b in range(blades):
        ds = sorted([d for d in shots if d.get("_image") and _blade_of(d) == b],
                    key=lambda d: (d.get("radial_m") if d.get("radial_m") is not None else 1e9))
        H.append("<h3>blade %d (%d images)</h3><div class='gal'>" % (b, len(ds)))
        for d in ds:
            H.append("<figure class='%s'><a href='%s'><img src='%s' alt='%s' loading='eager'>"
                     "</a><figcaption>r %s m, %s/%s, station %s, sharpness %s%s "
                     "<a href='%s'>yaml</a></figcaption></figure>" % (
                         "blurred" if d.get("blurred") else "", _e(d["_image"]), _e(d["_image"]),
                         _e(os.path.basename(d["_image"])), _num(d.get("radial_m"), "%.1f"),
                         _e(d.get("side")), _e(d.get("level")), _e(d.get("station_id")),
                         _num(d.get("sharpness"), "%.0f"),
                         " BLURRED" if d.get("blurred") else "", _e(d["_sidecar"])))
        H.append("</div>")
    # ---- flagged
    H.append("<h2 id='flagged'>Flagged shots</h2>")
    blurred = [d for d in shots if d.get("blurred")]
    off = [d for d in shots if d.get("ray_on_disc") is False]
    nostore = report.get("images_not_stored", [])
    missed = [s for s in stations if s.get("shots", 0) < 1]
    H.append("<p>%d blurred, %d with the gimbal ray off the disc, %d stations without a shot, "
             "%d images not stored.</p>" % (len(blurred), len(off), len(missed), len(nostore)))
    if blurred or off:
        H.append("<table><tr><th class='l'>image</th><th>station</th><th>sharpness</th>"
                 "<th class='l'>flag</th></tr>")
        for d in blurred + off:
            H.append("<tr><td class='l'><a href='%s'>%s</a></td><td>%s</td><td>%s</td>"
                     "<td class='l'>%s</td></tr>" % (
                         _e(d["_image"]), _e(os.path.basename(d["_image"] or "")),
                         _e(d.get("station_id")), _num(d.get("sharpness"), "%.1f"),
                         "blurred" if d.get("blurred") else _e(d.get("ray_miss_reason"))))
        H.append("</table>")
    if missed:
        H.append("<p class='bad'>Stations without a shot: %s</p>" % ", ".join(
            "%d (%s/%s%s)" % (s["id"], s["side"], s["level"],
                              ": " + s["error"] if s.get("error") else "") for s in missed))
    if nostore:
        H.append("<table><tr><th class='l'>not stored</th><th>station</th><th>seq</th>"
                 "<th class='l'>error</th></tr>")
        for e in nostore:
            H.append("<tr><td class='l'>%s</td><td>%s</td><td>%s</td><td class='l'>%s</td></tr>"
                     % (_e(e.get("base")), _e(e.get("station_id")), _e(e.get("seq")),
                        _e(e.get("error"))))
        H.append("</table>")
    # ---- issue 15: seeded prediction vs the shutter lag (its own section)
    from . import report_prediction
    H += report_prediction.html_section(report.get("prediction"), stations)
    # ---- re-shoot
    H.append("<h2 id='reshoot'>Re-shoot list</h2><p>%d gaps (face x level x section with a "
             "blade unseen).</p><table><tr><th class='l'>face</th><th class='l'>level</th>"
             "<th>section [m]</th><th>blades missing</th><th class='l'>action</th></tr>"
             % len(reshoot))
    for g in reshoot:
        H.append("<tr><td class='l'>%s</td><td class='l'>%s</td><td>%.1f-%.1f</td><td>%s</td>"
                 "<td class='l'>%s</td></tr>" % (_e(g["face"]), _e(g["level"]), g["radial_m"][0],
                                                 g["radial_m"][1], _e(g["blades_missing"]),
                                                 _e(g["action"])))
    H.append("</table>")
    if report.get("nacelle_yaw"):  # the yawing-nacelle variant (report_yaw)
        from . import report_yaw
        H.append(report_yaw.html(report["nacelle_yaw"], report["nacelle_yaw"].get("t0_stamp",
                                                                                  0.0)))
    # ---- path
    H.append("<h2 id='path'>Flown path over the turbine</h2>")
    H.append("<p><img src='%s' alt='flown path' style='max-width:1000px'></p>" % path_png
             if path_png else "<p>No trajectory file.</p>")
    if report.get("bag"):  # the bag of the matching topics (issue 18.4)
        b = report["bag"]
        H.append("<h2 id='bag'>Matching bag</h2>")
        H.append("<p><a href='%s'>%s</a> (%s MB, %s s): %s. Not recorded: %s.</p>" % (
            _e(b["file"]), _e(b["file"]), _num(b.get("size_mb"), "%.1f"),
            _num(b.get("duration_s"), "%.0f"), _e(", ".join(
                "%s (%s, %d)" % (t, v["type"], v["messages"])
                for t, v in (b.get("topics") or {}).items())), _e(b["not_recorded"]))
                 if b["recorded"] else "<p class='bad'>Not recorded: %s</p>" % _e(b["error"]))
    # ---- figures
    H.append("<h2 id='figures'>Figures of report.json</h2><table>")
    for sec in ("match", "trajectory", "coverage", "timing"):
        for k, v in (report.get(sec) or {}).items():
            if isinstance(v, (dict, list)):
                v = json.dumps(v)
            H.append("<tr><th class='l'>%s.%s</th><td class='l'>%s</td></tr>" % (_e(sec), _e(k),
                                                                                _e(v)))
    H.append("</table><h3>Stations</h3><table><tr><th>#</th><th>id</th><th class='l'>side</th>"
             "<th class='l'>level</th><th>radial [m]</th><th>range [m]</th><th>shots</th>"
             "<th>images</th></tr>")
    for s in stations:
        H.append("<tr><td>%s</td><td>%s</td><td class='l'>%s</td><td class='l'>%s</td><td>%s</td>"
                 "<td>%s</td><td>%s</td><td>%d</td></tr>" % (
                     _e(s.get("index")), _e(s.get("id")), _e(s.get("side")), _e(s.get("level")),
                     _num(s.get("radial_m")), _num(s.get("distance_m")), _e(s.get("shots")),
                     len(s.get("images", []))))
    H.append("</table>")
    H += C
    H.append("<script>%s</script></body></html>" % SCRIPT)
    return "\n".join(H)


def write(folder: str, report: Dict[str, Any]) -> str:
    """Writes folder/report.html (a new file: never over an earlier one)."""
    from camera_trigger import store
    page = build(folder, report)
    path = os.path.join(folder, "report.html")
    store.write_new(path, page.encode("utf-8"))
    return path


if __name__ == "__main__":
    d = sys.argv[1]
    with open(os.path.join(d, "report.json")) as fh:
        print(write(d, json.load(fh)))
