"""Fixture for the wrong-lock rostest: rewrites a simulator bag so that the matcher locks onto a
decoy first (issue 12: "a wrong lock forced by a fixture is dropped and re-acquired on the turbine").

The decoy is the turbine's own returns turned by `angle_deg` about the vertical axis through the
world origin (the UAV's take-off point: the decoy is as far from the UAV and faces it as the real
one does), with Gaussian noise of `noise_m` per axis added (it fits the model worse: a rougher
copy). Points of the real turbine are those more than 1.5 m above its foot within 36 m of its
tower axis (world frame, through the bag's odometry TF).
- before `switch_s` (s after the bag's start) every real turbine point is MOVED to the decoy: the
  LiDAR sees the decoy only, and the matcher accepts it (a wrong lock);
- from `switch_s` on the real turbine is seen as recorded, and the decoy copy is written into the
  no-return slots of the same column: both are seen; only the whole-map re-check can find that
  the real one fits clearly better.
Each rewritten cloud keeps its layout, stamp and per-point times. Written to a temporary name and
renamed; cached in TURBINE_TEST_BAGS by the parameters in its name.
"""
import hashlib
import math
import os

import numpy as np
import rosbag

from sim_bags import BAG_DIR


def _yaw_rot(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _quat_to_rot(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


class _Odometry:
    """world -> base_link from the bag's /tf (linear in translation, normalised lerp in rotation)."""

    def __init__(self, bag, world, base):
        ts, tr, qs = [], [], []
        for _, msg, _ in bag.read_messages(topics=["/tf"]):
            for t in msg.transforms:
                if t.header.frame_id == world and t.child_frame_id == base:
                    ts.append(t.header.stamp.to_sec())
                    v, q = t.transform.translation, t.transform.rotation
                    tr.append((v.x, v.y, v.z))
                    qs.append((q.x, q.y, q.z, q.w))
        self.t, self.tr, self.q = np.array(ts), np.array(tr), np.array(qs)

    def at(self, t):
        i = int(np.clip(np.searchsorted(self.t, t), 1, len(self.t) - 1))
        a = float(np.clip((t - self.t[i - 1]) / (self.t[i] - self.t[i - 1]), 0.0, 1.0))
        q0, q1 = self.q[i - 1], self.q[i]
        if np.dot(q0, q1) < 0:
            q1 = -q1
        q = (1 - a) * q0 + a * q1
        return _quat_to_rot(q / np.linalg.norm(q)), (1 - a) * self.tr[i - 1] + a * self.tr[i]


def decoy_pose(pose, angle_deg):
    """The decoy's pose [x, y, z, yaw] for a turbine pose (turned about the world origin)."""
    a = math.radians(angle_deg)
    x, y = _yaw_rot(a)[:2, :2] @ np.array(pose[:2])
    return [float(x), float(y), pose[2], math.remainder(pose[3] + a, 2 * math.pi)]


def make_wrong_lock_bag(bag_in, truth, switch_s=12.0, angle_deg=100.0, noise_m=0.4, seed=1):
    # the base bag's name carries the simulator's fingerprint; _w<hash> is this script's own, so an
    # edited decoy maker never reuses a bag an older one wrote
    name = os.path.splitext(os.path.basename(bag_in))[0]
    with open(os.path.abspath(__file__), "rb") as f:
        mine = hashlib.sha256(f.read()).hexdigest()[:6]
    out = os.path.join(BAG_DIR, f"{name}_wronglock_s{switch_s:g}_a{angle_deg:g}_n{noise_m:g}_r{seed}_w{mine}.bag")
    if os.path.exists(out):
        return out
    rng = np.random.default_rng(seed)
    start = truth["start_time"]
    tx, ty, tz = truth["turbine_pose_world_apparent"][:3]
    R_decoy = _yaw_rot(math.radians(angle_deg))
    placed = wanted = 0
    with rosbag.Bag(bag_in) as bag:
        odom = _Odometry(bag, truth["odom_frame"], truth["base_frame"])
        static = None
        for _, msg, _ in bag.read_messages(topics=["/tf_static"]):
            for t in msg.transforms:
                if t.child_frame_id == truth["sensor_frame"]:
                    v, q = t.transform.translation, t.transform.rotation
                    static = (_quat_to_rot((q.x, q.y, q.z, q.w)), np.array((v.x, v.y, v.z)))
        assert static is not None, "no static base -> sensor transform in the bag"
        tmp = out + ".tmp.bag"
        with rosbag.Bag(tmp, "w", compression="lz4") as w:
            for topic, msg, t in bag.read_messages():
                if topic == truth["points_topic"]:
                    assert msg.row_step == msg.width * msg.point_step, "padded rows not handled"
                    dt = np.dtype({"names": ["x", "y", "z"], "formats": ["<f4"] * 3,
                                   "offsets": [0, 4, 8], "itemsize": msg.point_step})
                    data = bytearray(msg.data)
                    pts = np.frombuffer(data, dtype=dt).reshape(msg.height, msg.width)
                    xyz = np.stack([pts["x"], pts["y"], pts["z"]], axis=-1).astype(np.float64)
                    Rb, tb = odom.at(msg.header.stamp.to_sec())
                    R = Rb @ static[0]
                    tvec = Rb @ static[1] + tb
                    world = xyz @ R.T + tvec
                    valid = np.isfinite(xyz).all(axis=-1) & (np.abs(xyz).sum(axis=-1) > 0)
                    turbine = valid & (np.hypot(world[..., 0] - tx, world[..., 1] - ty) < 36.0) & (
                        world[..., 2] > tz + 1.5)
                    decoy_w = world @ R_decoy.T + rng.normal(0.0, noise_m, world.shape)
                    decoy_s = ((decoy_w - tvec) @ R).astype(np.float32)
                    new = xyz.astype(np.float32)
                    if msg.header.stamp.to_sec() - start < switch_s:
                        new[turbine] = decoy_s[turbine]  # only the decoy is seen
                    else:  # both: the decoy in the no-return slots of the same column
                        free = ~valid
                        for col in np.nonzero(turbine.any(axis=0))[0]:
                            src = np.nonzero(turbine[:, col])[0]
                            dst = np.nonzero(free[:, col])[0]
                            n = min(len(src), len(dst))
                            wanted += len(src)
                            placed += n
                            new[dst[:n], col] = decoy_s[src[:n], col]
                    pts["x"], pts["y"], pts["z"] = new[..., 0], new[..., 1], new[..., 2]
                    msg.data = bytes(data)
                w.write(topic, msg, t)
    os.replace(tmp, out)
    print(f"wrong-lock fixture {out}: decoy {angle_deg:g} deg about the origin, noise {noise_m:g} m, "
          f"switch at {switch_s:g} s, after it {placed}/{wanted} decoy points placed (seed {seed})")
    return out


if __name__ == "__main__":
    import argparse

    import yaml
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("bag")
    p.add_argument("--switch-s", type=float, default=12.0)
    p.add_argument("--angle-deg", type=float, default=100.0)
    p.add_argument("--noise-m", type=float, default=0.4)
    a = p.parse_args()
    with open(a.bag[:-4] + ".truth.yaml") as f:
        tr = yaml.safe_load(f)
    print(make_wrong_lock_bag(a.bag, tr, a.switch_s, a.angle_deg, a.noise_m))
