"""The simulated gimbal camera: a pinhole projection of the turbine (three flat tapered blades at
the rotor angle of the shutter instant, hub sphere, nacelle box, tapered tower, ground and sky)
rasterized with OpenCV. A still at the pulse instant: no motion blur, no lens distortion.

Conventions: turbine frame and dimensions as docs/CONTRACTS.md sections 1-2; blade angle as
turbine_sim (blade 0 at 0 deg points up in the disc, angles grow toward turbine +y, i.e. clockwise
seen from the front, blade k at angle + k * 120 deg). Camera frame as OpenCV: x right, y down,
z forward (the gimbal ray). Gimbal pitch as trajectory_gen: 0 horizontal, negative = down.
"""
import math
from dataclasses import dataclass

import cv2
import numpy as np
import turbine_description as td


@dataclass
class CameraModel:
    """The gimbal camera's image. No defaults here: they live once, in config/mission.yaml
    `camera:` (mission.mission_config reads them; the tests: mission.default_config().camera)."""

    width_px: int  # px
    height_px: int  # px
    hfov_deg: float  # deg, horizontal field of view; square pixels

    def validate(self):
        if not (isinstance(self.width_px, int) and isinstance(self.height_px, int)
                and 16 <= self.width_px <= 8192 and 16 <= self.height_px <= 8192):
            raise ValueError("camera width_px/height_px must be integers in [16, 8192], got %r x %r"
                             % (self.width_px, self.height_px))
        if not (math.isfinite(self.hfov_deg) and 1.0 <= self.hfov_deg <= 170.0):
            raise ValueError("camera hfov_deg must be in [1, 170], got %r" % self.hfov_deg)

    @property
    def f_px(self):
        return (self.width_px / 2.0) / math.tan(math.radians(self.hfov_deg) / 2.0)

    @property
    def cx(self):
        return self.width_px / 2.0

    @property
    def cy(self):
        return self.height_px / 2.0


class RotorModel(td.TurbineDimensions):
    """The turbine (turbine_description's TurbineDimensions, the stack's one definition) with the
    blade geometry the renderer draws; no dimension of its own."""

    @classmethod
    def from_dict(cls, d):
        """The dimensions found in d (a simulator truth or scenario mapping: other keys ignored),
        the rest at the contract defaults."""
        return cls(**{f.name: f.type(d[f.name]) for f in td.FIELDS if f.name in d})

    def hub(self):
        return td.hub_centre(self)

    def axis(self):
        return td.rotor_axis(self)

    def disc_up(self):
        return td.disc_up(self)

    def blade_direction(self, angle_deg):
        """Unit vector (turbine frame) from the hub along a blade at that angle."""
        a = math.radians(angle_deg)
        return math.cos(a) * self.disc_up() + math.sin(a) * np.array([0.0, 1.0, 0.0])

    def blade_angles(self, rotor_angle_deg):
        return [(rotor_angle_deg + k * 360.0 / self.blades) % 360.0 for k in range(self.blades)]

    def chord(self, r):
        return td.blade_chord(self, r)

    def blade_polygon(self, angle_deg):
        """The flat tapered blade (in the disc plane) as 4 turbine-frame corners."""
        d = self.blade_direction(angle_deg)
        e = np.cross(self.axis(), d)  # chord direction, in the disc plane
        r0, r1 = self.hub_diameter / 2.0, self.rotor_radius
        c = self.hub()
        h0, h1 = self.chord(r0) / 2.0, self.chord(r1) / 2.0
        return np.array([c + r0 * d - h0 * e, c + r1 * d - h1 * e, c + r1 * d + h1 * e,
                         c + r0 * d + h0 * e])


def camera_axes(R_world_base, gimbal_pitch_rad):
    """Rows: camera x (right), y (down), z (forward) in world, for a gimbal pitched about the body
    y axis (positive up) with the image kept level (roll-free)."""
    cp, sp = math.cos(gimbal_pitch_rad), math.sin(gimbal_pitch_rad)
    fwd = np.asarray(R_world_base, float) @ np.array([cp, 0.0, sp])
    fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 0.0, 1.0])
    if np.linalg.norm(right) < 1e-6:  # looking straight up / down: fall back to the body -y
        right = -(np.asarray(R_world_base, float) @ np.array([0.0, 1.0, 0.0]))
    right /= np.linalg.norm(right)
    down = np.cross(fwd, right)
    return np.vstack([right, down, fwd])


def project(points_world, cam_pos, cam_axes, cam: CameraModel):
    """(N, 3) world points -> (N, 2) pixel coordinates and (N,) depths (z along the view)."""
    pc = (np.atleast_2d(np.asarray(points_world, float)) - np.asarray(cam_pos, float)) @ cam_axes.T
    z = pc[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = np.stack([cam.cx + cam.f_px * pc[:, 0] / z, cam.cy + cam.f_px * pc[:, 1] / z], axis=1)
    return uv, z


def _clip_near(pc, near):
    """Sutherland-Hodgman clip of a camera-frame polygon against z >= near."""
    out = []
    n = len(pc)
    for i in range(n):
        a, b = pc[i], pc[(i + 1) % n]
        ina, inb = a[2] >= near, b[2] >= near
        if ina:
            out.append(a)
        if ina != inb:
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out)


class Renderer:
    """Renders views of one turbine placed at T_world_turbine."""

    SKY_TOP, SKY_BOTTOM = np.array([200, 150, 90]), np.array([245, 225, 200])  # BGR
    GROUND = np.array([70, 120, 80])
    TOWER, NACELLE, HUB = (205, 205, 205), (190, 190, 195), (175, 175, 180)
    BLADE, EDGE, MARK = (238, 238, 238), (90, 90, 90), (40, 40, 200)

    def __init__(self, cam: CameraModel, rotor: RotorModel, T_world_turbine, near_m=0.5):
        cam.validate()
        self.cam, self.rotor, self.T = cam, rotor, np.asarray(T_world_turbine, float)
        self.near = near_m

    def to_world(self, pts_turbine):
        p = np.atleast_2d(pts_turbine)
        return p @ self.T[:3, :3].T + self.T[:3, 3]

    def _background(self, axes):
        cam = self.cam
        u = (np.arange(cam.width_px) + 0.5 - cam.cx) / cam.f_px
        v = (np.arange(cam.height_px) + 0.5 - cam.cy) / cam.f_px
        # world z of each pixel ray (linear in u, v): ground where it points down
        dz = axes[0, 2] * u[None, :] + axes[1, 2] * v[:, None] + axes[2, 2]
        w = np.clip((dz + 0.3) / 0.9, 0.0, 1.0)[..., None]
        img = (self.SKY_BOTTOM * (1 - w) + self.SKY_TOP * w).astype(np.uint8)
        img[dz < 0] = self.GROUND
        return img

    def _polys(self, rotor_angle_deg):
        """(depth key, world polygon, colour, is_blade, blade index) of every solid."""
        r = self.rotor
        items = []
        # tower: a quad facing the camera is added in render() (needs the view direction)
        lo, hi = td.nacelle_box(r)
        box = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])])
        faces = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
        for f in faces:
            items.append(("nacelle", self.to_world(box[list(f)]), self.NACELLE, None))
        for k, a in enumerate(r.blade_angles(rotor_angle_deg)):
            items.append(("blade", self.to_world(r.blade_polygon(a)), self.BLADE, k))
        return items

    def render(self, cam_pos, R_world_base, gimbal_pitch_rad, rotor_angle_deg):
        """BGR uint8 image of the view at that instant."""
        cam, r = self.cam, self.rotor
        axes = camera_axes(R_world_base, gimbal_pitch_rad)
        img = self._background(axes)
        cam_pos = np.asarray(cam_pos, float)
        items = self._polys(rotor_angle_deg)
        # tower: frustum drawn as the quad of its silhouette seen from the camera
        foot_w = self.to_world([0.0, 0.0, 0.0])[0]
        top_w = self.to_world([0.0, 0.0, td.tower_top_z(r)])[0]
        view = foot_w - cam_pos
        side = np.cross(view, [0.0, 0.0, 1.0])
        if np.linalg.norm(side) > 1e-6:
            side /= np.linalg.norm(side)
            rf, rt = r.tower_diameter_foot / 2, r.tower_diameter_top / 2
            items.append(("tower", np.array([foot_w - rf * side, top_w - rt * side,
                                             top_w + rt * side, foot_w + rf * side]), self.TOWER,
                          None))
        def depth(poly):
            return float(np.mean((poly - cam_pos) @ axes[2]))
        items.sort(key=lambda it: -depth(it[1]))
        hub_w = self.to_world(r.hub())[0]
        hub_depth = float((hub_w - cam_pos) @ axes[2])
        hub_drawn = False
        for kind, poly, colour, k in items:
            if not hub_drawn and depth(poly) < hub_depth:
                self._draw_hub(img, hub_w, cam_pos, axes)
                hub_drawn = True
            pc = (poly - cam_pos) @ axes.T
            pc = _clip_near(pc, self.near)
            if len(pc) < 3:
                continue
            uv = np.stack([cam.cx + cam.f_px * pc[:, 0] / pc[:, 2],
                           cam.cy + cam.f_px * pc[:, 1] / pc[:, 2]], axis=1)
            pts = np.round(np.clip(uv, -1e5, 1e5) * 16).astype(np.int32).reshape(-1, 1, 2)
            cv2.fillPoly(img, [pts], colour, lineType=cv2.LINE_AA, shift=4)
            if kind == "blade":
                cv2.polylines(img, [pts], True, self.EDGE, 1, cv2.LINE_AA, shift=4)
                self._draw_marks(img, k, rotor_angle_deg, cam_pos, axes)
        if not hub_drawn:
            self._draw_hub(img, hub_w, cam_pos, axes)
        return img

    def _draw_hub(self, img, hub_w, cam_pos, axes):
        uv, z = project(hub_w, cam_pos, axes, self.cam)
        if z[0] > self.near:
            rad = self.cam.f_px * (self.rotor.hub_diameter / 2) / z[0]
            c = tuple(int(round(v * 16)) for v in np.clip(uv[0], -1e5, 1e5))
            cv2.circle(img, c, int(round(rad * 16)), self.HUB, -1, cv2.LINE_AA, shift=4)

    def _draw_marks(self, img, k, rotor_angle_deg, cam_pos, axes):
        """Painted radial marks every 2 m (a texture that makes blur measurable)."""
        r = self.rotor
        a = r.blade_angles(rotor_angle_deg)[k]
        d, e = r.blade_direction(a), np.cross(r.axis(), r.blade_direction(a))
        for rad in np.arange(2.0, r.rotor_radius, 2.0):
            h = 0.35 * r.chord(rad)
            seg = self.to_world([r.hub() + rad * d - h * e, r.hub() + rad * d + h * e])
            uv, z = project(seg, cam_pos, axes, self.cam)
            if np.all(z > self.near):
                p = np.round(np.clip(uv, -1e5, 1e5) * 16).astype(np.int32)
                cv2.line(img, tuple(p[0]), tuple(p[1]), self.MARK, 1, cv2.LINE_AA, shift=4)


def visible_sections(cam: CameraModel, rotor: RotorModel, T_world_turbine, cam_pos,
                     R_world_base, gimbal_pitch_rad, rotor_angle_deg, section_edges_m):
    """{blade index: [section indices]} whose centre-line midpoint projects inside the image,
    in front of the camera (occlusion by other parts is not modelled)."""
    axes = camera_axes(R_world_base, gimbal_pitch_rad)
    T = np.asarray(T_world_turbine, float)
    edges = np.asarray(section_edges_m, float)
    mids = (edges[:-1] + edges[1:]) / 2.0
    out = {}
    for k, a in enumerate(rotor.blade_angles(rotor_angle_deg)):
        pts_t = rotor.hub()[None, :] + mids[:, None] * rotor.blade_direction(a)[None, :]
        pts_w = pts_t @ T[:3, :3].T + T[:3, 3]
        uv, z = project(pts_w, cam_pos, axes, cam)
        ok = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < cam.width_px) & (uv[:, 1] >= 0) \
            & (uv[:, 1] < cam.height_px)
        idx = [int(i) for i in np.nonzero(ok)[0]]
        if idx:
            out[k] = idx
    return out


def blade_nearest(rotor: RotorModel, rotor_angle_deg, aim_angle_deg):
    """Index of the blade closest (in angle) to the aim point's clock angle, and that offset."""
    best, off = 0, 1e9
    for k, a in enumerate(rotor.blade_angles(rotor_angle_deg)):
        d = abs((a - aim_angle_deg + 180.0) % 360.0 - 180.0)
        if d < off:
            best, off = k, d
    return best, off
