"""The report's issue-15 section (report.json `prediction`, a report.md and a report.html section):
seeded prediction from the rotor state against the camera's shutter lag. Per station the
figures come from mission.StationRunner.prediction_figures (`stations[].prediction`)."""
import html
import math

MIDDLE_HALF_BAR_PCT = 95.0  # issue 15, Done when

METHOD = ("blade offset: the nearest blade's centre line projected into the camera at the "
          "exposure instant (pulse + shutter lag) on the simulator's rotor; its distance from the "
          "image centre as a fraction of the frame's half extent along the line's normal; within "
          "the middle half = |fraction| <= 0.5. Reactive figure: the same firmware (same backend) "
          "run a second time on each seeded station's own range-finder stream in MODE R without a "
          "seed (the old behaviour), its pulses exposed with the same lag and measured the same "
          "way; those shots are not stored as images. At a station the rotor state could not seed "
          "(invalid, old, switched off) the shots are reactive and are their own baseline.")


def _pct(k, n):
    return round(100.0 * k / n, 1) if n else None


def summary(stations, shutter_lag_ms, use_rotor_state):
    """The run's figures over the stations' `prediction` entries and stored images."""
    with_p = [s for s in stations if s.get("prediction")]
    imgs = [im for s in with_p for im in s.get("images", [])]
    k = sum(1 for im in imgs if im.get("blade_offset_in_image") is not None
            and abs(im["blade_offset_in_image"]["fraction"]) <= 0.5)
    base = [s["prediction"].get("reactive_baseline") or {} for s in with_p]
    kb, nb = sum(b.get("in_middle_half", 0) for b in base), sum(b.get("shots", 0) for b in base)
    firsts = [s["prediction"]["shots"] for s in with_p]
    delays = [f["first_shot_delay_s"] for f in firsts if f["first_shot_delay_s"] is not None]
    errs = [s["prediction"]["pass_error_ms"]["max_abs"] for s in with_p
            if (s["prediction"].get("pass_error_ms") or {}).get("max_abs") is not None]
    first_ok = bool(firsts) and all(f["first_shot_within_period"] for f in firsts)
    pct = _pct(k, len(imgs))
    return {"shutter_lag_ms": shutter_lag_ms, "rotor_state_used": bool(use_rotor_state),
            "stations": len(with_p),
            "stations_seeded": sum(1 for s in with_p if s["prediction"]["seeded"]),
            "images": len(imgs), "images_blade_in_middle_half": k, "middle_half_pct": pct,
            "predictive_shots": sum(f["predictive_shots"] for f in firsts),
            "shots": sum(f["shots"] for f in firsts),
            "reactive_baseline": {"shots": nb, "in_middle_half": kb, "middle_half_pct":
                                  _pct(kb, nb)},
            "first_shot_delay_max_s": round(max(delays), 4) if delays else None,
            "first_shot_within_period_all": first_ok,
            "pass_error_max_abs_ms": max(errs) if errs else None,
            "bars": {"middle_half_pct_min": MIDDLE_HALF_BAR_PCT,
                     "middle_half_met": bool(pct is not None and pct >= MIDDLE_HALF_BAR_PCT),
                     "first_shot_within_one_blade_period": first_ok},
            "method": METHOD}


def _f(v, fmt="%.1f"):
    return "-" if v is None or (isinstance(v, float) and not math.isfinite(v)) else fmt % v


def _rows(stations):
    for s in stations:
        p = s.get("prediction")
        if not p:
            continue
        sh, rb = p["shots"], p.get("reactive_baseline") or {}
        pe = p.get("pass_error_ms") or {}
        vt = p.get("predicted_minus_true_ms") or {}
        yield [str(s["id"]), "yes" if p["seeded"] else "no: " + p.get("seed_not_used_because", ""),
               _f((p.get("rotor_state") or {}).get("age_s_at_arrival"), "%.2f"),
               "%s / %s" % (_f(pe.get("mean_abs")), _f(pe.get("max_abs"))),
               _f(vt.get("mean")),
               "%s / %s" % (_f(sh["first_shot_delay_s"], "%.3f"), _f(p.get("blade_period_s"),
                                                                     "%.3f")),
               "%d / %d" % (sh["predictive_shots"], sh["shots"]),
               "%d / %d" % (sh["in_middle_half"], sh["shots"]),
               _f(sh.get("offset_fraction_abs_max"), "%.2f"),
               "%s / %s" % (rb.get("in_middle_half", "-"), rb.get("shots", "-"))]


HEAD = ["station", "seeded", "rotor state age at arrival [s]",
        "observed - predicted pass, mean / max abs [ms]", "predicted - true pass [ms]",
        "first shot after arrival / blade period [s]", "predictive / all shots",
        "blade in middle half (images)", "max abs blade offset [half frame]",
        "reactive baseline in middle half"]


def markdown(sec, stations):
    if not sec:
        return []
    rb = sec["reactive_baseline"]
    L = ["## Seeded prediction vs the shutter lag (issue 15)", "",
         "Shutter lag %d ms; rotor state %s; %d of %d stations seeded; %d of %d shots fired "
         "predictively." % (sec["shutter_lag_ms"], "used" if sec["rotor_state_used"] else
                            "switched off", sec["stations_seeded"], sec["stations"],
                            sec["predictive_shots"], sec["shots"]), "",
         "- images with the blade within the middle half of the frame: **%s %%** (%d of %d; "
         "bar %.0f %%: %s)" % (_f(sec["middle_half_pct"]), sec["images_blade_in_middle_half"],
                               sec["images"], sec["bars"]["middle_half_pct_min"],
                               "met" if sec["bars"]["middle_half_met"] else "NOT met"),
         "- the reactive mode on the same streams: **%s %%** (%d of %d)" % (
             _f(rb["middle_half_pct"]), rb["in_middle_half"], rb["shots"]),
         "- first shot within one blade period of the arrival at every station: %s (latest %s s)"
         % ("yes" if sec["first_shot_within_period_all"] else "NO",
            _f(sec["first_shot_delay_max_s"], "%.3f")),
         "", "| " + " | ".join(HEAD) + " |", "|" + "---|" * len(HEAD)]
    L += ["| " + " | ".join(r) + " |" for r in _rows(stations)]
    L += ["", "How: " + sec["method"], ""]
    return L


def html_section(sec, stations):
    if not sec:
        return []
    e = html.escape
    rb = sec["reactive_baseline"]
    H = ["<h2 id='prediction'>Seeded prediction vs the shutter lag</h2>",
         "<p>Shutter lag %d ms; rotor state %s; %d of %d stations seeded. Images with the blade "
         "within the middle half of the frame: <b>%s %%</b> (%d of %d, bar %.0f %%: %s); the "
         "reactive mode on the same streams: <b>%s %%</b> (%d of %d). First shot within one "
         "blade period of the arrival at every station: %s.</p>" % (
             sec["shutter_lag_ms"], "used" if sec["rotor_state_used"] else "switched off",
             sec["stations_seeded"], sec["stations"], _f(sec["middle_half_pct"]),
             sec["images_blade_in_middle_half"], sec["images"],
             sec["bars"]["middle_half_pct_min"],
             "met" if sec["bars"]["middle_half_met"] else "NOT met",
             _f(rb["middle_half_pct"]), rb["in_middle_half"], rb["shots"],
             "yes" if sec["first_shot_within_period_all"] else "NO"),
         "<table><tr>%s</tr>" % "".join("<th class='l'>%s</th>" % e(h) for h in HEAD)]
    for r in _rows(stations):
        H.append("<tr>%s</tr>" % "".join("<td class='l'>%s</td>" % e(c) for c in r))
    H += ["</table>", "<p>%s</p>" % e(sec["method"])]
    return H
