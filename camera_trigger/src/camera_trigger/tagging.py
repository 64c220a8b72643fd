"""ROS-free core of the image tagger: shot/image pairing, sharpness, geometry labels, sidecars.

Geometry follows docs/CONTRACTS.md sections 1-2 and mirrors the C++ core (blade_window.cpp): the
gimbal ray is intersected with the mid-plane of the tilted swept disc; the test cases are the same
hand-computed ones.
"""
import bisect
import csv
import math
from collections import deque
from typing import Any, Deque, Dict, List, Optional, Tuple

import cv2
import numpy as np
import turbine_description as td


# ---------------------------------------------------------------------------------------- sharpness
def laplacian_variance(image: np.ndarray) -> float:
    """Variance of the Laplacian of the grey image (Pech-Pacheco et al., ICPR 2000): high for
    sharp edges, low for blur. Colour images are converted to grey first."""
    if image is None or image.size == 0:
        raise ValueError("empty image")
    if image.ndim == 3:
        if image.shape[2] == 4:
            image = cv2.cvtColor(image, cv2.COLOR_BGRA2GRAY)
        elif image.shape[2] == 3:
            image = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        else:
            image = image[:, :, 0]
    if image.dtype != np.uint8:
        # Scale other depths (16-bit, float) to 0..255 so one threshold fits every camera.
        img = np.nan_to_num(image.astype(np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        lo, hi = float(img.min()), float(img.max())
        image = np.zeros(img.shape, np.uint8) if hi <= lo else \
            np.clip((img - lo) * (255.0 / (hi - lo)), 0, 255).astype(np.uint8)
    return float(cv2.Laplacian(image, cv2.CV_64F).var())


# ---------------------------------------------------------------------------------------- pairing
class ShotImagePairer:
    """Pairs each shot with the image whose stamp is closest to shot stamp + image_delay_s, within
    tolerance_s. A shot is decided once an image newer than its window has arrived (images come in
    stamp order) or after max_wait_s of the caller's clock; then it is returned paired or not."""

    def __init__(self, tolerance_s: float, image_delay_s: float = 0.0, max_wait_s: float = 1.0,
                 max_images: int = 200):
        if not tolerance_s > 0 or not max_wait_s > 0 or max_images < 1:
            raise ValueError("tolerance_s and max_wait_s must be > 0, max_images >= 1")
        self.tol = tolerance_s
        self.delay = image_delay_s
        self.max_wait = max_wait_s
        self.images: Deque[Tuple[float, Any]] = deque(maxlen=max_images)
        self.shots: Deque[Tuple[float, Any]] = deque()

    def add_image(self, stamp_s: float, image: Any) -> None:
        if self.images and stamp_s < self.images[-1][0]:
            # Out of order: insert in place (rare; camera drivers publish in order).
            items = list(self.images)
            idx = bisect.bisect([t for t, _ in items], stamp_s)
            items.insert(idx, (stamp_s, image))
            self.images = deque(items, maxlen=self.images.maxlen)
        else:
            self.images.append((stamp_s, image))

    def add_shot(self, stamp_s: float, shot: Any) -> None:
        self.shots.append((stamp_s, shot))

    def pop_ready(self, now_s: float) -> List[Tuple[Any, Optional[Any], Optional[float]]]:
        """Returns [(shot, image or None, image_stamp - target or None)] for decided shots."""
        out = []
        newest = self.images[-1][0] if self.images else -math.inf
        while self.shots:
            t_shot, shot = self.shots[0]
            target = t_shot + self.delay
            if not (newest > target + self.tol or now_s > target + self.max_wait):
                break
            self.shots.popleft()
            out.append((shot,) + self._closest(target, self.images))
        return out

    def _closest(self, target: float, images) -> Tuple[Optional[Any], Optional[float]]:
        best, best_dt = None, None
        for t_img, img in images:
            dt = t_img - target
            if abs(dt) <= self.tol and (best_dt is None or abs(dt) < abs(best_dt)):
                best, best_dt = img, dt
        return best, best_dt

    def restart_at(self, now_s: float) -> List[Tuple[Any, Optional[Any], Optional[float]]]:
        """ROS time moved backwards to now_s (a bag loop, a simulator restart). The shots and
        images stamped after now_s belong to the old timeline: those shots are decided now, each
        paired with the closest old image as usual (nothing is dropped), and the old images are
        forgotten so that shots of the new timeline pair only with new images. Returns the
        decided shots like pop_ready."""
        old_images = [(t, img) for t, img in self.images if t > now_s]
        old_shots = [(t, shot) for t, shot in self.shots if t > now_s]
        self.images = deque(((t, img) for t, img in self.images if t <= now_s),
                            maxlen=self.images.maxlen)
        self.shots = deque((t, shot) for t, shot in self.shots if t <= now_s)
        return [(shot,) + self._closest(t + self.delay, old_images) for t, shot in old_shots]


# ---------------------------------------------------------------------------------------- geometry
# The turbine and the ray-disc intersection are the stack's one definition (turbine_description,
# the twin of the bridge's C++ core); the names stay for the tagger node.
Turbine = td.TurbineDimensions
DiscHit = td.DiscHit
intersect_disc = td.intersect_disc


def gimbal_ray(T_world_base: np.ndarray, offset_m, yaw_rad: float, pitch_rad: float):
    """Origin and direction (world) of the gimbal ray; pitch positive up, negative down (as
    trajectory_gen's gimbal_pitch), yaw about base_link z."""
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    cp, sp = math.cos(pitch_rad), math.sin(pitch_rad)
    d_base = np.array([cp * cy, cp * sy, sp])
    origin = T_world_base[:3, :3] @ np.asarray(offset_m, float) + T_world_base[:3, 3]
    return origin, T_world_base[:3, :3] @ d_base


def level_of(z_turbine: float, turbine: Turbine, tolerance_m: float) -> str:
    """above / on / below the hub, by the UAV height in the turbine frame."""
    dz = z_turbine - turbine.hub_height
    if dz > tolerance_m:
        return "above"
    if dz < -tolerance_m:
        return "below"
    return "on"


# ---------------------------------------------------------------------------------------- blades
class BladeIndexer:
    """Relative blade index at one station: the first shot is blade 0; each later shot adds
    round(dt / T_pass) passes (blades pass the beam every T_pass = 60 / (blades * rpm)). With
    rpm = 0 the pass period is estimated as the shortest interval seen so far at that station.
    None when the interval is not close to a whole number of passes (or no period yet)."""

    def __init__(self, blades: int = 3, rpm: float = 0.0, tolerance: float = 0.2):
        if blades < 1 or rpm < 0 or not 0 < tolerance < 0.5:
            raise ValueError("blades >= 1, rpm >= 0, tolerance in (0, 0.5)")
        self.blades, self.rpm, self.tol = blades, rpm, tolerance
        self.state: Dict[Any, Dict[str, Any]] = {}

    def index(self, key: Any, t_s: float) -> Optional[int]:
        st = self.state.get(key)
        if st is None:
            self.state[key] = {"t": t_s, "idx": 0, "min_dt": math.inf}
            return 0
        dt = t_s - st["t"]
        if dt <= 0:
            return None
        st["min_dt"] = min(st["min_dt"], dt)
        period = 60.0 / (self.blades * self.rpm) if self.rpm > 0 else st["min_dt"]
        passes = dt / period
        k = round(passes)
        st["t"] = t_s
        if st["idx"] is None or k < 1 or abs(passes - k) > self.tol:
            st["idx"] = None  # lost track at this station
            return None
        st["idx"] = (st["idx"] + k) % self.blades
        return st["idx"]


# ---------------------------------------------------------------------------------------- stations
class StationTable:
    """Inspection stations from a trajectory_gen CSV (columns t_x, t_y, t_z, station_id, side,
    level, radial_m; station_id -1 = moving). lookup() gives the station whose hold position is
    nearest to a UAV position (same frame as the CSV), within radius_m."""

    REQUIRED = ("t_x", "t_y", "t_z", "station_id", "side", "level", "radial_m")

    def __init__(self, path: str, radius_m: float = 1.5):
        if not radius_m > 0:
            raise ValueError("station radius must be > 0")
        self.radius = radius_m
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = [c for c in self.REQUIRED if c not in (reader.fieldnames or [])]
            if missing:
                raise ValueError("%s: missing CSV columns %s" % (path, missing))
            rows = [r for r in reader if int(r["station_id"]) >= 0]
        self.pos = np.array([[float(r["t_x"]), float(r["t_y"]), float(r["t_z"])] for r in rows]
                            ).reshape(-1, 3)
        self.rows = [{"station_id": int(r["station_id"]), "side": r["side"], "level": r["level"],
                      "radial_m": float(r["radial_m"])} for r in rows]

    def __len__(self):
        return len({r["station_id"] for r in self.rows})

    def lookup(self, position) -> Optional[Dict[str, Any]]:
        if not len(self.rows):
            return None
        d = np.linalg.norm(self.pos - np.asarray(position, float), axis=1)
        k = int(np.argmin(d))
        return dict(self.rows[k], distance_m=round(float(d[k]), 3)) if d[k] <= self.radius else None


# ---------------------------------------------------------------------------------------- sidecar
def pose_dict(T: np.ndarray) -> Dict[str, List[float]]:
    """{'position': [x, y, z], 'orientation_xyzw': [...]} of a 4x4 transform."""
    R = T[:3, :3]
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2.0
    if w > 1e-6:
        x = (R[2, 1] - R[1, 2]) / (4 * w)
        y = (R[0, 2] - R[2, 0]) / (4 * w)
        z = (R[1, 0] - R[0, 1]) / (4 * w)
    else:  # 180 deg rotations: largest diagonal term
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        q = [0.0, 0.0, 0.0]
        q[i] = math.sqrt(max(0.0, 1.0 + R[i, i] - R[j, j] - R[k, k])) / 2.0
        q[j] = (R[j, i] + R[i, j]) / (4 * q[i])
        q[k] = (R[k, i] + R[i, k]) / (4 * q[i])
        w = (R[k, j] - R[j, k]) / (4 * q[i])
        x, y, z = q
    return {"position": [round(float(v), 4) for v in T[:3, 3]],
            "orientation_xyzw": [round(float(v), 6) for v in (x, y, z, w)]}


def make_sidecar(*, shot: Dict[str, Any], image_file: Optional[str], image_stamp_s: Optional[float],
                 sharpness: Optional[float], blur_threshold: float,
                 T_world_base: Optional[np.ndarray], T_world_turbine: Optional[np.ndarray],
                 turbine: Turbine, hit: Optional[DiscHit], level_tolerance_m: float,
                 blade_index: Optional[int], station: Optional[Dict[str, Any]]) -> Dict[str, Any]:
    """The metadata written beside each image (YAML). Unknown values are null, never guessed."""
    side = level = None
    pose_turbine = None
    if T_world_base is not None and T_world_turbine is not None:
        T_turbine_base = np.linalg.inv(T_world_turbine) @ T_world_base
        pose_turbine = pose_dict(T_turbine_base)
        axial = float((T_turbine_base[:3, 3] - td.hub_centre(turbine)) @ td.rotor_axis(turbine))
        side = "front" if axial >= 0 else "back"
        level = level_of(float(T_turbine_base[2, 3]), turbine, level_tolerance_m)
    on_disc = hit is not None and hit.hits
    return {
        "time": shot["stamp"],
        "shot": shot,
        "image": image_file,
        "image_stamp": image_stamp_s,
        "pairing_dt_s": None if image_stamp_s is None else round(image_stamp_s - shot["stamp"], 6),
        "uav_pose_world": None if T_world_base is None else pose_dict(T_world_base),
        "uav_pose_turbine": pose_turbine,
        "side": side,
        "level": level,
        "ray_on_disc": bool(on_disc),
        "ray_miss_reason": None if hit is None or hit.hits else hit.reason,
        "radial_m": round(hit.radial_m, 3) if on_disc else None,
        "blade_angle_deg": round(math.degrees(hit.blade_angle_rad), 2) if on_disc else None,
        "expected_distance_m": round(hit.distance_m, 3) if on_disc else None,
        "blade_index": blade_index,
        "blade_index_basis": "relative: 0 = first blade shot at this station",
        "station_id": None if station is None else station["station_id"],
        "station": station,
        "sharpness": None if sharpness is None else round(sharpness, 3),
        "blur_threshold": blur_threshold,
        "blurred": None if sharpness is None else bool(sharpness < blur_threshold),
    }
