"""Reads the tags of stored shots back, with exiftool (an independent reader, Debian
libimage-exiftool-perl) and with the writing library (GExiv2), and checks them against the sidecar
YAML (the truth): position (reprojected to world through the sidecar's georeference, within
tol_m), time, camera, DJI angles, our labels. Used by the tests of the tagger and of the demo."""
import glob
import json
import math
import os
import subprocess
from typing import Dict, List

import yaml

from . import geotag


def exiftool_json(paths: List[str]) -> Dict[str, dict]:
    """basename -> exiftool's numeric tags (-n) with group names (-G1)."""
    if not paths:
        return {}
    res = subprocess.run(["exiftool", "-j", "-n", "-G1", "-a"] + paths, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, check=True)
    return {os.path.basename(d["SourceFile"]): d for d in json.loads(res.stdout)}


def _close(a, b, tol):
    return a is not None and b is not None and abs(float(a) - float(b)) <= tol


def _position_error_m(name, geo, e, g, tol_m, problems):
    """The worst reprojection [m] of the GPS position (exiftool's signed decimal degrees and the
    library's DMS rationals) from the sidecar pose; None (a problem said) when exiftool finds no
    position."""
    lat_e, lon_e, h_e = e.get("GPS:GPSLatitude"), e.get("GPS:GPSLongitude"), \
        e.get("GPS:GPSAltitude")
    if None in (lat_e, lon_e, h_e):
        problems.append("%s: exiftool finds no GPS position" % name)
        return None
    lat_e *= -1 if e.get("GPS:GPSLatitudeRef") == "S" else 1
    lon_e *= -1 if e.get("GPS:GPSLongitudeRef") == "W" else 1
    h_e *= -1 if e.get("GPS:GPSAltitudeRef") == 1 else 1
    lat_g = geotag.dms_value(g["Exif.GPSInfo.GPSLatitude"], g["Exif.GPSInfo.GPSLatitudeRef"])
    lon_g = geotag.dms_value(g["Exif.GPSInfo.GPSLongitude"],
                             g["Exif.GPSInfo.GPSLongitudeRef"])
    h_g = geotag.rational_value(g["Exif.GPSInfo.GPSAltitude"]) * \
        (-1 if g["Exif.GPSInfo.GPSAltitudeRef"] == "1" else 1)
    ref = geo["georeference"]
    georef = geotag.Georeference(ref["latitude_deg"], ref["longitude_deg"],
                                 ref["ellipsoidal_height_m"], ref["yaw_deg"])
    worst = 0.0
    for who, (la, lo, h) in (("exiftool", (lat_e, lon_e, h_e)),
                             ("gexiv2", (lat_g, lon_g, h_g))):
        p = georef.to_world(la, lo, h)
        err = math.dist(p, geo["position_world"]) if geo["source"] == "georeference" \
            else math.dist(p, georef.to_world(geo["latitude_deg"], geo["longitude_deg"],
                                              geo["ellipsoidal_height_m"]))
        worst = max(worst, err)
        if not err <= tol_m:
            problems.append("%s: %s GPS reprojects %.3f m from the sidecar pose" % (
                name, who, err))
    return worst


def _check_time_and_camera(name, shot, cam, e, problems):
    """DateTimeOriginal + SubSec from the shot stamp; make, model, focal length, sensor width."""
    dto, sub, _, _ = geotag.exif_time(shot["stamp"])
    if e.get("ExifIFD:DateTimeOriginal") != dto or \
            str(e.get("ExifIFD:SubSecTimeOriginal")).zfill(6) != sub:
        problems.append("%s: DateTimeOriginal %s.%s != shot stamp %s.%s" % (
            name, e.get("ExifIFD:DateTimeOriginal"), e.get("ExifIFD:SubSecTimeOriginal"),
            dto, sub))
    if e.get("IFD0:Make") != cam["make"] or e.get("IFD0:Model") != cam["model"]:
        problems.append("%s: Make/Model differ from the sidecar" % name)
    if not _close(e.get("ExifIFD:FocalLength"), cam["focal_length_mm"], 1e-3):
        problems.append("%s: FocalLength %s != %s" % (name, e.get("ExifIFD:FocalLength"),
                                                      cam["focal_length_mm"]))
    w = e.get("File:ImageWidth")
    if not _close(e.get("ExifIFD:FocalPlaneXResolution"),
                  w / (cam["sensor_width_mm"] / 10.0) if w else None, 1e-2) or \
            e.get("ExifIFD:FocalPlaneResolutionUnit") != 3:
        problems.append("%s: FocalPlaneXResolution does not give the sensor width" % name)
    if e.get("ExifIFD:FocalLengthIn35mmFormat") != cam["focal_length_35mm"]:
        problems.append("%s: FocalLengthIn35mmFormat %s != %s" % (
            name, e.get("ExifIFD:FocalLengthIn35mmFormat"), cam["focal_length_35mm"]))


def _check_xmp(name, d, geo, shot, e, g, problems):
    """XMP drone-dji angles and altitudes, and our turbine namespace, both readers."""
    for tag, key in (("GimbalPitchDegree", "gimbal_pitch_deg"),
                     ("GimbalRollDegree", "gimbal_roll_deg"),
                     ("GimbalYawDegree", "gimbal_yaw_deg"),
                     ("FlightYawDegree", "flight_yaw_deg"),
                     ("FlightPitchDegree", "flight_pitch_deg"),
                     ("FlightRollDegree", "flight_roll_deg"),
                     ("AbsoluteAltitude", "ellipsoidal_height_m"),
                     ("RelativeAltitude", "relative_altitude_m")):
        tol = 0.006 if tag.endswith("Degree") else 0.0006
        ve = e.get("XMP-drone-dji:" + tag)
        vg = g.get("Xmp.drone-dji." + tag)
        if not (_close(ve, geo[key], tol) and _close(vg, geo[key], tol)):
            problems.append("%s: %s exiftool %s / gexiv2 %s != sidecar %s" % (
                name, tag, ve, vg, geo[key]))
    for tag, val in (("Blade", d.get("blade_index")), ("Face", d.get("side")),
                     ("Level", d.get("level")), ("StationId", d.get("station_id")),
                     ("RadialPositionM", d.get("radial_m")), ("Sharpness", d.get("sharpness")),
                     ("ShotSeq", shot["seq"]), ("BootCount", shot["boot_count"]),
                     ("RunId", d.get("run_id"))):
        ve, vg = e.get("XMP-turbine:" + tag), g.get("Xmp.turbine." + tag)
        if val is None:
            if ve is not None or vg is not None:
                problems.append("%s: %s written but null in the sidecar" % (name, tag))
        elif isinstance(val, float):
            if not (_close(ve, val, 1e-3) and _close(vg, val, 1e-3)):
                problems.append("%s: %s %s/%s != %s" % (name, tag, ve, vg, val))
        elif str(ve) != str(val) or str(vg) != str(val):
            problems.append("%s: %s %s/%s != %s" % (name, tag, ve, vg, val))


def check_folder(folder: str, tol_m: float = 0.1) -> Dict[str, object]:
    """{'images': n checked, 'problems': [...], 'max_reprojection_m': ...}."""
    problems: List[str] = []
    sidecars = sorted(glob.glob(os.path.join(folder, "shot_*.yaml")))
    pairs = []
    for sc in sidecars:
        with open(sc) as f:
            d = yaml.safe_load(f)
        if d.get("image"):
            if os.path.splitext(d["image"])[0] != os.path.splitext(os.path.basename(sc))[0]:
                problems.append("%s: its image %s has another base name" % (sc, d["image"]))
            pairs.append((os.path.join(folder, d["image"]), d))
    et = exiftool_json([p for p, _ in pairs])
    worst = 0.0
    for path, d in pairs:
        name = os.path.basename(path)
        e = et.get(name)
        if e is None:
            problems.append("%s: exiftool did not read it" % name)
            continue
        g = geotag.read_tags(path)
        geo, cam, shot = d["geo"], d["camera"], d["shot"]
        if geo is None:
            problems.append("%s: no geo block in the sidecar" % name)
            continue
        err = _position_error_m(name, geo, e, g, tol_m, problems)
        if err is None:
            continue
        worst = max(worst, err)
        _check_time_and_camera(name, shot, cam, e, problems)
        _check_xmp(name, d, geo, shot, e, g, problems)
    return {"images": len(pairs), "sidecars": len(sidecars), "problems": problems,
            "max_reprojection_m": round(worst, 6)}
