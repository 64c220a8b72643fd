"""Geometry derived from the turbine dimensions (turbine frame, docs/CONTRACTS.md section 1).

The twin of include/turbine_description/geometry.h; both are tested on test/cases.yaml.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from turbine_description.dimensions import NACELLE_GAP_M, TurbineDimensions


def hub_centre(d: TurbineDimensions) -> np.ndarray:
    """(rotor_overhang, 0, hub_height), m."""
    return np.array([d.rotor_overhang, 0.0, d.hub_height])


def rotor_axis(d: TurbineDimensions) -> np.ndarray:
    """Unit rotor axis (cos tilt, 0, sin tilt): the disc normal, out of the front face."""
    t = math.radians(d.rotor_tilt_deg)
    return np.array([math.cos(t), 0.0, math.sin(t)])


def disc_up(d: TurbineDimensions) -> np.ndarray:
    """Unit "up" in the disc plane (-sin tilt, 0, cos tilt): blade angle 0."""
    t = math.radians(d.rotor_tilt_deg)
    return np.array([-math.sin(t), 0.0, math.cos(t)])


def disc_side(d: TurbineDimensions) -> np.ndarray:
    """Unit "side" in the disc plane (+y): blade angle +pi/2."""
    return np.array([0.0, 1.0, 0.0])


def tower_top_z(d: TurbineDimensions) -> float:
    """Height of the tower top = bottom of the nacelle, m."""
    return d.hub_height - 0.5 * d.nacelle_height


def nacelle_box(d: TurbineDimensions):
    """(min corner, max corner) of the nacelle box, m."""
    x1 = d.rotor_overhang - NACELLE_GAP_M
    return (np.array([x1 - d.nacelle_length, -0.5 * d.nacelle_width, tower_top_z(d)]),
            np.array([x1, 0.5 * d.nacelle_width, d.hub_height + 0.5 * d.nacelle_height]))


def blade_root(d: TurbineDimensions) -> float:
    """Radius where the blades start (the hub surface), m."""
    return 0.5 * d.hub_diameter


def blade_chord(d: TurbineDimensions, r):
    """Chord at distance r from the hub centre: linear from root to tip, clamped, m."""
    r0 = blade_root(d)
    f = np.clip((np.asarray(r, float) - r0) / (d.rotor_radius - r0), 0.0, 1.0)
    return d.blade_chord_root + (d.blade_chord_tip - d.blade_chord_root) * f


@dataclass
class DiscHit:
    """Where a ray meets the disc mid-plane (fields as the C++ DiscHit)."""

    hits: bool = False
    reason: str = ""
    distance_m: float = 0.0
    radial_m: float = 0.0
    blade_angle_rad: float = 0.0  # 0 = up, +pi/2 toward turbine +y
    slab_length_m: float = 0.0
    incidence_cos: float = 0.0
    front_side: bool = True
    point_turbine: np.ndarray = field(default_factory=lambda: np.zeros(3))


def intersect_disc_turbine(d: TurbineDimensions, origin_turbine, direction_turbine) -> DiscHit:
    """A ray given in the turbine frame against the disc; same reasons as the C++ core."""
    o = np.asarray(origin_turbine, float)
    v = np.asarray(direction_turbine, float)
    hit = DiscHit()
    n = float(np.linalg.norm(v))
    if not (n > 1e-12 and math.isfinite(n) and np.all(np.isfinite(o))):
        hit.reason = "invalid ray"
        return hit
    v = v / n
    c, a = hub_centre(d), rotor_axis(d)
    axial = float((o - c) @ a)  # > 0: in front of the disc
    hit.front_side = axial >= 0.0
    cos_inc = float(v @ a)
    if abs(cos_inc) < 1e-9:
        hit.reason = "ray parallel to the disc"
        return hit
    s = -axial / cos_inc
    if s <= 0.0:
        hit.reason = "disc behind the sensor"
        return hit
    p = o + s * v
    rel = p - c
    in_plane = rel - float(rel @ a) * a
    hit.distance_m = s
    hit.radial_m = float(np.linalg.norm(in_plane))
    hit.slab_length_m = d.rotor_width / abs(cos_inc)
    hit.point_turbine = p
    hit.blade_angle_rad = math.atan2(float(in_plane @ disc_side(d)), float(in_plane @ disc_up(d)))
    hit.incidence_cos = abs(cos_inc)
    if hit.radial_m > d.rotor_radius:
        hit.reason = "ray passes outside the rotor"
    elif hit.radial_m < blade_root(d):
        hit.reason = "ray hits the hub"
    else:
        hit.hits = True
    return hit


def intersect_disc(d: TurbineDimensions, T_world_turbine, origin_world, direction_world) -> DiscHit:
    """The same for a ray in `world`, the turbine at T_world_turbine (4x4)."""
    o_w = np.asarray(origin_world, float)
    v_w = np.asarray(direction_world, float)
    if not (np.all(np.isfinite(o_w)) and np.all(np.isfinite(v_w))):
        return DiscHit(reason="invalid ray")
    T = np.asarray(T_world_turbine, float)
    R, t = T[:3, :3], T[:3, 3]
    return intersect_disc_turbine(d, R.T @ (o_w - t), R.T @ v_w)
