"""Turbine geometry in the `turbine` frame and vectorized clearance functions.

All functions take points as an (N, 3) array in the turbine frame (docs/CONTRACTS.md section 1) and
return signed distances in metres (negative inside the solid).
"""

import numpy as np
import turbine_description as td


class TurbineGeometry:
    """Derived quantities of a TurbineParams: hub centre, rotor axis, disc basis, solids."""

    def __init__(self, turbine):
        self.p = turbine
        # Rotor axis out of the front face, tilted up; disc basis: lateral (y) and in-plane "up".
        self.hub_centre = td.hub_centre(turbine)
        self.axis = td.rotor_axis(turbine)
        self.lateral = td.disc_side(turbine)
        self.disc_up = td.disc_up(turbine)
        self.half_width = turbine.rotor_width / 2.0
        self.tower_top_z = td.tower_top_z(turbine)
        self.nacelle_min, self.nacelle_max = td.nacelle_box(turbine)

    # ---- signed distances -------------------------------------------------------------------
    def rotor_distance(self, pts):
        """Distance from the swept slab: disc of radius R, thickness rotor_width, on the hub."""
        d = np.atleast_2d(pts) - self.hub_centre
        h = d @ self.axis
        radial = np.linalg.norm(d - np.outer(h, self.axis), axis=1)
        out_ax = np.abs(h) - self.half_width
        out_r = radial - self.p.rotor_radius
        outside = np.hypot(np.maximum(out_ax, 0.0), np.maximum(out_r, 0.0))
        inside = np.minimum(np.maximum(out_ax, out_r), 0.0)
        return outside + inside

    def hub_distance(self, pts):
        d = np.atleast_2d(pts) - self.hub_centre
        return np.linalg.norm(d, axis=1) - self.p.hub_diameter / 2.0

    def nacelle_distance(self, pts):
        pts = np.atleast_2d(pts)
        centre = (self.nacelle_min + self.nacelle_max) / 2
        half = (self.nacelle_max - self.nacelle_min) / 2
        q = np.abs(pts - centre) - half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=1)
        inside = np.minimum(q.max(axis=1), 0.0)
        return outside + inside

    def tower_distance(self, pts):
        """Distance from the tapered tower (a frustum from z=0 to the nacelle bottom)."""
        pts = np.atleast_2d(pts)
        rho = np.hypot(pts[:, 0], pts[:, 1])
        z = pts[:, 2]
        rf = self.p.tower_diameter_foot / 2
        rt = self.p.tower_diameter_top / 2
        zt = self.tower_top_z
        # The (rho, z) cross-section is the trapezoid (0,0) (rf,0) (rt,zt) (0,zt); its edge on the
        # axis (rho = 0) is no surface, so only bottom, side and top count.
        poly = np.array([[0.0, 0.0], [rf, 0.0], [rt, zt], [0.0, zt]])
        q = np.stack([rho, z], axis=1)
        dmin = np.full(len(q), np.inf)
        for i in range(3):
            a, b = poly[i], poly[i + 1]
            ab = b - a
            t = np.clip(((q - a) @ ab) / (ab @ ab), 0.0, 1.0)
            dmin = np.minimum(dmin, np.linalg.norm(q - (a + np.outer(t, ab)), axis=1))
        r_at_z = rf + (rt - rf) * np.clip(z / zt, 0.0, 1.0)
        inside = (z >= 0.0) & (z <= zt) & (rho <= r_at_z)
        return np.where(inside, -dmin, dmin)

    def ground_height(self, pts):
        return np.atleast_2d(pts)[:, 2]

    def clearances(self, pts):
        """Dict constraint name -> signed distance of every point (metres)."""
        return {
            "rotor": self.rotor_distance(pts),
            "hub": self.hub_distance(pts),
            "tower": self.tower_distance(pts),
            "nacelle": self.nacelle_distance(pts),
        }
