#!/usr/bin/env python3
"""Reading turbine_sim bags: clouds as numpy arrays, the true base_link trajectory and the truth
file, and points accumulated in the turbine frame with the TRUE pose (per point time).

Plain Python + numpy/scipy + rosbag (Debian's python3-rosbag); used by render_bag.py and tests.
Run as a script it prints a summary: `bag_tools.py FILE.bag`.
"""
import sys

import numpy as np
import yaml

_DTYPES = {1: "i1", 2: "u1", 3: "i2", 4: "u2", 5: "i4", 6: "u4", 7: "f4", 8: "f8"}


def truth_path(bag_path):
    return (bag_path[:-4] if bag_path.endswith(".bag") else bag_path) + ".truth.yaml"


def load_truth(bag_path):
    with open(truth_path(bag_path)) as f:
        return yaml.safe_load(f)


def cloud_to_array(msg):
    """PointCloud2 -> structured numpy array (one entry per point, organized clouds flattened)."""
    dtype = np.dtype({"names": [f.name for f in msg.fields],
                      "formats": ["<" + _DTYPES[f.datatype] for f in msg.fields],
                      "offsets": [f.offset for f in msg.fields],
                      "itemsize": msg.point_step})
    return np.frombuffer(msg.data, dtype=dtype, count=msg.width * msg.height)


def point_times(msg, arr, scan_period_s=0.1):
    """Absolute time [s] of every point, as each driver defines it (docs/CONTRACTS.md 3 and 8.3):
    Ouster `t` uint32 ns from the stamp (2019+) or float32 fraction of the scan (2018), Velodyne
    `time` float32 s from the stamp (negative with the default last-packet stamp), Livox
    `timestamp` float64 absolute ns."""
    t0 = msg.header.stamp.to_sec()
    names = arr.dtype.names
    if "t" in names and arr.dtype["t"] == np.dtype("<f4"):
        return t0 + arr["t"].astype(np.float64) * scan_period_s
    if "t" in names:
        return t0 + arr["t"].astype(np.float64) * 1e-9
    if "timestamp" in names:
        return arr["timestamp"] * 1e-9
    return t0 + arr["time"].astype(np.float64)


def yaw_matrix(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Trajectory:
    """Piecewise interpolation (linear position, slerp rotation) of PoseStamped samples."""

    def __init__(self, times, positions, quats_xyzw):
        from scipy.spatial.transform import Rotation, Slerp
        self.t = np.asarray(times)
        self.p = np.asarray(positions)
        self.slerp = Slerp(self.t, Rotation.from_quat(np.asarray(quats_xyzw)))

    def at(self, t):
        t = np.clip(np.asarray(t, dtype=np.float64), self.t[0], self.t[-1])
        pos = np.stack([np.interp(t, self.t, self.p[:, i]) for i in range(3)], axis=-1)
        return pos, self.slerp(t)


def read_bag(bag_path, every_nth_scan=1, max_scans=None, odometry=False):
    """Returns (truth, trajectory, T_base_sensor (R, t), list of (msg, array)). The trajectory is
    the true one (true-pose topic), or with odometry=True the /tf world -> base_link stream."""
    import rosbag
    truth = load_truth(bag_path)
    times, pos, quat, clouds = [], [], [], []
    pose_topic = "/tf" if odometry else truth["true_pose_topic"]
    T_base_sensor = None
    statics = {}  # child -> (parent, R, t)
    with rosbag.Bag(bag_path) as bag:
        k = 0
        for topic, msg, _ in bag.read_messages():
            if topic == pose_topic and odometry:
                tr = msg.transforms[0]
                times.append(tr.header.stamp.to_sec())
                pos.append([tr.transform.translation.x, tr.transform.translation.y,
                            tr.transform.translation.z])
                o = tr.transform.rotation
                quat.append([o.x, o.y, o.z, o.w])
            elif topic == pose_topic:
                times.append(msg.header.stamp.to_sec())
                pos.append([msg.pose.position.x, msg.pose.position.y, msg.pose.position.z])
                o = msg.pose.orientation
                quat.append([o.x, o.y, o.z, o.w])
            elif topic == "/tf_static":
                from scipy.spatial.transform import Rotation
                for ts in msg.transforms:
                    tr = ts.transform
                    statics[ts.child_frame_id] = (
                        ts.header.frame_id,
                        Rotation.from_quat([tr.rotation.x, tr.rotation.y, tr.rotation.z,
                                            tr.rotation.w]).as_matrix(),
                        np.array([tr.translation.x, tr.translation.y, tr.translation.z]))
            elif topic == truth["points_topic"]:
                if k % every_nth_scan == 0 and (max_scans is None or len(clouds) < max_scans):
                    clouds.append((msg, cloud_to_array(msg)))
                k += 1
    # base_link <- the cloud's frame, through every static frame between them (ouster_ros:
    # base_link -> os_sensor -> os_lidar)
    frame = truth["sensor_frame"]
    R, t = np.eye(3), np.zeros(3)
    while frame in statics and frame != truth.get("base_frame", "base_link"):
        parent, R_p, t_p = statics[frame]
        R, t = R_p @ R, R_p @ t + t_p
        frame = parent
    if frame == truth.get("base_frame", "base_link"):
        T_base_sensor = (R, t)
    return truth, Trajectory(times, pos, quat), T_base_sensor, clouds


def accumulate_turbine_frame(truth, traj, T_base_sensor, clouds):
    """Points of all clouds in the turbine frame, each moved with the true pose at its own time.
    Returns (N x 3 points, N times)."""
    R_bs, t_bs = T_base_sensor
    x, y, z, yaw = truth["turbine_pose_world"]
    R_wt, t_wt = yaw_matrix(yaw), np.array([x, y, z])
    out, out_t = [], []
    for msg, arr in clouds:
        valid = (arr["x"] != 0) | (arr["y"] != 0) | (arr["z"] != 0)
        a = arr[valid]
        if a.size == 0:
            continue
        ps = np.stack([a["x"], a["y"], a["z"]], axis=1).astype(np.float64)
        tp = point_times(msg, arr)[valid]
        pos, rot = traj.at(tp)
        pb = ps @ R_bs.T + t_bs
        pw = rot.apply(pb) + pos
        out.append((pw - t_wt) @ R_wt)  # R_wt^T (p - t)
        out_t.append(tp)
    if not out:
        return np.zeros((0, 3)), np.zeros(0)
    return np.concatenate(out), np.concatenate(out_t)


def main():
    if len(sys.argv) != 2:
        print("usage: bag_tools.py FILE.bag", file=sys.stderr)
        return 2
    try:
        truth, traj, T_bs, clouds = read_bag(sys.argv[1], every_nth_scan=10)
    except Exception as e:  # noqa: BLE001 - rosbag raises its own exception types
        print(f"bag_tools.py: cannot read {sys.argv[1]!r}: {e}", file=sys.stderr)
        return 1
    if not clouds or T_bs is None:
        print(f"bag_tools.py: {sys.argv[1]} holds no clouds or no /tf_static", file=sys.stderr)
        return 1
    pts, _ = accumulate_turbine_frame(truth, traj, T_bs, clouds)
    print(f"{sys.argv[1]}: scenario {truth['scenario']} sensor {truth['sensor']}, "
          f"{len(clouds)} scans read (every 10th), {len(pts)} points; turbine-frame extent "
          f"min {pts.min(axis=0).round(1)} max {pts.max(axis=0).round(1)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
