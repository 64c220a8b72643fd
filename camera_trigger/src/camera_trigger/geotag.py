"""Geotagged JPEGs as photogrammetry tools read them (issue 18.1), ROS-free.

- Geodesy with PROJ (pyproj, Debian python3-pyproj): the `world` frame is a local ENU tangent
  plane (REP-103/105) at a georeferenced origin (latitude, longitude, WGS 84 ellipsoidal height),
  optionally turned by `yaw_deg` (world +x is `yaw_deg` counter-clockwise from East; 0 = world is
  ENU). PROJ's `cart` + `topocentric` pipeline converts both ways; nothing is done by hand.
- EXIF and XMP with libexiv2 through GExiv2 (Debian gir1.2-gexiv2-0.10 on python3-gi): one
  library writes both, registers our XMP namespaces, and writes simple XMP properties as
  attributes on rdf:Description (as DJI's files have them; OpenDroneMap reads them there).
  Written: GPSLatitude/Longitude as degree/minute/second rationals + Refs, GPSAltitude (+Ref, the
  WGS 84 ellipsoidal height: no geoid model is applied), GPSMapDatum, GPS date/time stamp,
  DateTimeOriginal + SubSecTimeOriginal + OffsetTimeOriginal (UTC) from the shot stamp, Make,
  Model, FocalLength, FocalPlaneX/YResolution (+unit cm), FocalLengthIn35mmFilm, pixel
  dimensions; XMP drone-dji (GimbalPitch/Roll/YawDegree, FlightYaw/Pitch/RollDegree,
  AbsoluteAltitude, RelativeAltitude) and our namespace (blade, face, level, radial position,
  station, sharpness, shot ids).
- DJI angle conventions: yaw = compass heading in degrees, clockwise from true north, in
  (-180, 180]; pitch positive nose/camera up (gimbal -90 = straight down); roll positive right
  side down.
"""
import bisect
import math
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

DJI_NS = "http://www.dji.com/drone-dji/1.0/"
DJI_PREFIX = "drone-dji"
OUR_NS = "http://ns.turbine-inspection.invalid/1.0/"  # .invalid: a reserved, never-resolving name
OUR_PREFIX = "turbine"


# ---------------------------------------------------------------------------------- geodesy
@dataclass
class Georeference:
    latitude_deg: float
    longitude_deg: float
    ellipsoidal_height_m: float
    yaw_deg: float = 0.0  # world +x, counter-clockwise from East (0: world x = East, y = North)

    def validate(self) -> str:
        if not (math.isfinite(self.latitude_deg) and abs(self.latitude_deg) <= 89.0):
            return "georeference latitude_deg must be in [-89, 89], got %r" % self.latitude_deg
        if not (math.isfinite(self.longitude_deg) and abs(self.longitude_deg) <= 180.0):
            return "georeference longitude_deg must be in [-180, 180], got %r" % self.longitude_deg
        if not (math.isfinite(self.ellipsoidal_height_m) and
                -500.0 <= self.ellipsoidal_height_m <= 9000.0):
            return "georeference ellipsoidal_height_m must be in [-500, 9000] m, got %r" % \
                self.ellipsoidal_height_m
        if not (math.isfinite(self.yaw_deg) and abs(self.yaw_deg) <= 360.0):
            return "georeference yaw_deg must be in [-360, 360], got %r" % self.yaw_deg
        return ""

    def __post_init__(self):
        err = self.validate()
        if err:
            raise ValueError(err)
        import pyproj
        self._tr = pyproj.Transformer.from_pipeline(
            "+proj=pipeline +step +proj=cart +ellps=WGS84 +step +proj=topocentric +ellps=WGS84 "
            "+lat_0=%.12f +lon_0=%.12f +h_0=%.6f" % (self.latitude_deg, self.longitude_deg,
                                                       self.ellipsoidal_height_m))
        a = math.radians(self.yaw_deg)
        self._R = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0],
                            [0.0, 0.0, 1.0]])  # world -> ENU

    def to_geodetic(self, p_world: Sequence[float]) -> Tuple[float, float, float]:
        """(latitude deg, longitude deg, ellipsoidal height m) of a world point."""
        e, n, u = self._R @ np.asarray(p_world, float)
        lon, lat, h = self._tr.transform(e, n, u, direction="INVERSE")
        return float(lat), float(lon), float(h)

    def to_world(self, lat_deg: float, lon_deg: float, h_m: float) -> np.ndarray:
        e, n, u = self._tr.transform(lon_deg, lat_deg, h_m)
        return self._R.T @ np.array([e, n, u])

    def heading_deg(self, yaw_world_rad: float) -> float:
        """Compass heading (clockwise from north) of a direction at yaw_world_rad in world."""
        return wrap180(90.0 - math.degrees(yaw_world_rad) - self.yaw_deg)


def wrap180(a: float) -> float:
    a = math.fmod(a + 180.0, 360.0)
    return (a + 360.0 if a <= 0 else a) - 180.0


def ypr_from_matrix(R: np.ndarray) -> Tuple[float, float, float]:
    """ZYX Euler angles (yaw, pitch, roll) in radians of a body rotation (REP-103 FLU body:
    pitch positive = nose down, roll positive = left side up)."""
    R = np.asarray(R, float)
    yaw = math.atan2(R[1, 0], R[0, 0])
    pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
    roll = math.atan2(R[2, 1], R[2, 2])
    return yaw, pitch, roll


# ---------------------------------------------------------------------------------- GPS fixes
class FixBuffer:
    """The autopilot's GPS fixes (stamp s, lat, lon, ellipsoidal height); nearest() gives the fix
    closest in time to a shot within max_dt_s, or None."""

    def __init__(self, max_dt_s: float, maxlen: int = 500):
        if not max_dt_s > 0:
            raise ValueError("fix max_dt_s must be > 0")
        self.max_dt = max_dt_s
        self.fixes: deque = deque(maxlen=maxlen)

    def add(self, stamp_s: float, lat: float, lon: float, h: float) -> None:
        if all(math.isfinite(v) for v in (stamp_s, lat, lon, h)):
            self.fixes.append((stamp_s, lat, lon, h))

    def nearest(self, stamp_s: float) -> Optional[Tuple[float, float, float, float]]:
        if not self.fixes:
            return None
        items = sorted(self.fixes)
        i = bisect.bisect([f[0] for f in items], stamp_s)
        cands = [items[j] for j in (i - 1, i) if 0 <= j < len(items)]
        best = min(cands, key=lambda f: abs(f[0] - stamp_s))
        return best if abs(best[0] - stamp_s) <= self.max_dt else None


# ---------------------------------------------------------------------------------- camera
@dataclass
class CameraInfo:
    make: str
    model: str
    focal_length_mm: float
    sensor_width_mm: float
    sensor_height_mm: float

    def validate(self) -> str:
        if not self.make or not self.model:
            return "camera make and model must be non-empty"
        for n in ("focal_length_mm", "sensor_width_mm", "sensor_height_mm"):
            v = getattr(self, n)
            if not (math.isfinite(v) and 0 < v < 1000):
                return "camera %s must be in (0, 1000) mm, got %r" % (n, v)
        return ""

    @classmethod
    def from_hfov(cls, make, model, hfov_deg, width_px, height_px, sensor_width_mm):
        """The focal length that gives hfov_deg on a sensor sensor_width_mm wide (square px)."""
        f = sensor_width_mm / 2.0 / math.tan(math.radians(hfov_deg) / 2.0)
        return cls(make, model, f, sensor_width_mm, sensor_width_mm * height_px / width_px)

    def focal_35mm(self) -> int:
        """35 mm equivalent focal length by the diagonal (CIPA DC-008 / EXIF 2.3)."""
        return int(round(self.focal_length_mm * math.hypot(36.0, 24.0) /
                         math.hypot(self.sensor_width_mm, self.sensor_height_mm)))


# ---------------------------------------------------------------------------------- tags
def rational(v: float, den: int) -> str:
    return "%d/%d" % (int(round(v * den)), den)


def dms_rationals(deg: float) -> str:
    """|deg| as EXIF degree/minute/second rationals (seconds to 1e-6 arc second)."""
    a = abs(deg)
    d = int(a)
    m = int((a - d) * 60.0)
    s = (a - d - m / 60.0) * 3600.0
    us = int(round(s * 1e6))
    if us >= 60 * 10 ** 6:  # rounding carried into the next minute
        m, us = m + 1, us - 60 * 10 ** 6
        if m == 60:
            d, m = d + 1, 0
    return "%d/1 %d/1 %d/1000000" % (d, m, us)


def exif_time(stamp_s: float) -> Tuple[str, str, str, str]:
    """(DateTimeOriginal, SubSecTimeOriginal (microseconds), GPSDateStamp, GPSTimeStamp), UTC."""
    sec = math.floor(stamp_s)
    us = int(round((stamp_s - sec) * 1e6))
    if us == 10 ** 6:
        sec, us = sec + 1, 0
    t = time.gmtime(sec)
    return (time.strftime("%Y:%m:%d %H:%M:%S", t), "%06d" % us, time.strftime("%Y:%m:%d", t),
            "%d/1 %d/1 %d/1000000" % (t.tm_hour, t.tm_min, t.tm_sec * 10 ** 6 + us))


def build_tags(*, geo: Dict[str, Any], camera: CameraInfo, width_px: int, height_px: int,
               stamp_s: float, labels: Dict[str, Any]) -> Dict[str, str]:
    """exiv2 key -> value text. geo: latitude_deg, longitude_deg, ellipsoidal_height_m,
    relative_altitude_m, flight_yaw/pitch/roll_deg, gimbal_yaw/pitch/roll_deg (geo_block()).
    labels: our namespace (None values are left out)."""
    lat, lon, h = geo["latitude_deg"], geo["longitude_deg"], geo["ellipsoidal_height_m"]
    dto, sub, gdate, gtime = exif_time(stamp_s)
    t = {
        "Exif.Image.Make": camera.make,
        "Exif.Image.Model": camera.model,
        "Exif.Photo.DateTimeOriginal": dto,
        "Exif.Photo.SubSecTimeOriginal": sub,
        "Exif.Photo.OffsetTimeOriginal": "+00:00",
        "Exif.Photo.FocalLength": rational(camera.focal_length_mm, 1000),
        "Exif.Photo.FocalLengthIn35mmFilm": str(camera.focal_35mm()),
        "Exif.Photo.FocalPlaneXResolution": rational(width_px / (camera.sensor_width_mm / 10.0),
                                                     1000),
        "Exif.Photo.FocalPlaneYResolution": rational(height_px / (camera.sensor_height_mm / 10.0),
                                                     1000),
        "Exif.Photo.FocalPlaneResolutionUnit": "3",  # cm
        "Exif.Photo.PixelXDimension": str(width_px),
        "Exif.Photo.PixelYDimension": str(height_px),
        "Exif.GPSInfo.GPSVersionID": "2 3 0 0",
        "Exif.GPSInfo.GPSMapDatum": "WGS-84",
        "Exif.GPSInfo.GPSLatitudeRef": "N" if lat >= 0 else "S",
        "Exif.GPSInfo.GPSLatitude": dms_rationals(lat),
        "Exif.GPSInfo.GPSLongitudeRef": "E" if lon >= 0 else "W",
        "Exif.GPSInfo.GPSLongitude": dms_rationals(lon),
        "Exif.GPSInfo.GPSAltitudeRef": "0" if h >= 0 else "1",
        "Exif.GPSInfo.GPSAltitude": rational(abs(h), 1000),
        "Exif.GPSInfo.GPSDateStamp": gdate,
        "Exif.GPSInfo.GPSTimeStamp": gtime,
    }
    x = "Xmp.%s." % DJI_PREFIX
    t.update({x + "AbsoluteAltitude": "%+.3f" % h,
              x + "RelativeAltitude": "%+.3f" % geo["relative_altitude_m"],
              x + "GimbalRollDegree": "%+.2f" % geo["gimbal_roll_deg"],
              x + "GimbalYawDegree": "%+.2f" % geo["gimbal_yaw_deg"],
              x + "GimbalPitchDegree": "%+.2f" % geo["gimbal_pitch_deg"],
              x + "FlightRollDegree": "%+.2f" % geo["flight_roll_deg"],
              x + "FlightYawDegree": "%+.2f" % geo["flight_yaw_deg"],
              x + "FlightPitchDegree": "%+.2f" % geo["flight_pitch_deg"]})
    o = "Xmp.%s." % OUR_PREFIX
    for k, v in labels.items():
        if v is None:
            continue
        t[o + k] = ("%.3f" % v) if isinstance(v, float) else str(v)
    return t


def geo_block(*, georef: Georeference, p_camera_world, R_world_base: np.ndarray,
              gimbal_yaw_rad: float, gimbal_pitch_rad: float, relative_altitude_m: float,
              relative_altitude_basis: str, fix: Optional[Tuple[float, float, float, float]] = None
              ) -> Dict[str, Any]:
    """The geodetic pose written into the tags and the sidecar (the sidecar is the truth).
    Position: the georeference of p_camera_world, or the GPS fix when given."""
    if fix is not None:
        lat, lon, h = fix[1], fix[2], fix[3]
        source = "gps_fix"
    else:
        lat, lon, h = georef.to_geodetic(p_camera_world)
        source = "georeference"
    yaw, pitch, roll = ypr_from_matrix(R_world_base)
    heading = georef.heading_deg(yaw)
    return {"source": source,
            "latitude_deg": round(lat, 9), "longitude_deg": round(lon, 9),
            "ellipsoidal_height_m": round(h, 4),
            "altitude_reference": "WGS 84 ellipsoid (GPSAltitude, AbsoluteAltitude)",
            "relative_altitude_m": round(relative_altitude_m, 4),
            "relative_altitude_basis": relative_altitude_basis,
            "position_world": [round(float(v), 4) for v in p_camera_world],
            "flight_yaw_deg": round(heading, 3),
            "flight_pitch_deg": round(-math.degrees(pitch), 3),
            "flight_roll_deg": round(math.degrees(roll), 3),
            "gimbal_yaw_deg": round(wrap180(heading - math.degrees(gimbal_yaw_rad)), 3),
            "gimbal_pitch_deg": round(math.degrees(gimbal_pitch_rad), 3),
            "gimbal_roll_deg": 0.0,
            "georeference": {"latitude_deg": georef.latitude_deg,
                             "longitude_deg": georef.longitude_deg,
                             "ellipsoidal_height_m": georef.ellipsoidal_height_m,
                             "yaw_deg": georef.yaw_deg}}


# ---------------------------------------------------------------------------------- exiv2
def _gexiv2():
    import gi
    gi.require_version("GExiv2", "0.10")
    from gi.repository import GExiv2
    GExiv2.Metadata.try_register_xmp_namespace(DJI_NS, DJI_PREFIX)
    GExiv2.Metadata.try_register_xmp_namespace(OUR_NS, OUR_PREFIX)
    return GExiv2


def apply_tags(path: str, tags: Dict[str, str]) -> None:
    """Writes the tags into the image file at path, in place (used on the temporary file)."""
    GExiv2 = _gexiv2()
    md = GExiv2.Metadata()
    md.open_path(path)
    for k, v in tags.items():
        if not md.try_set_tag_string(k, v):
            raise ValueError("exiv2 refused %s = %r" % (k, v))
    md.save_file(path)


def read_tags(path: str) -> Dict[str, str]:
    """Every EXIF and XMP tag of the file as exiv2 key -> text (GExiv2)."""
    GExiv2 = _gexiv2()
    md = GExiv2.Metadata()
    md.open_path(path)
    return {k: md.try_get_tag_string(k) for k in list(md.get_exif_tags()) + list(md.get_xmp_tags())}


def rational_value(text: str) -> float:
    n, d = text.split("/")
    return float(n) / float(d)


def dms_value(text: str, ref: str) -> float:
    d, m, s = (rational_value(p) for p in text.split())
    v = d + m / 60.0 + s / 3600.0
    return -v if ref in ("S", "W") else v


def encode_jpeg(image: np.ndarray, quality: int) -> bytes:
    import cv2
    if not 1 <= int(quality) <= 100:
        raise ValueError("jpeg quality must be in [1, 100], got %r" % quality)
    ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, int(quality)])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return buf.tobytes()
