#!/usr/bin/env python3
"""rostest: garbage clouds and invalid parameters: nothing crashes, no TF, the pipeline still works."""
import math
import struct
import sys
import time
import unittest

import rosgraph
import rospy
import rostest
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from tf2_msgs.msg import TFMessage

FIELDS = [PointField("x", 0, PointField.FLOAT32, 1), PointField("y", 4, PointField.FLOAT32, 1),
          PointField("z", 8, PointField.FLOAT32, 1), PointField("intensity", 16, PointField.FLOAT32, 1),
          PointField("t", 20, PointField.UINT32, 1), PointField("ring", 24, PointField.UINT16, 1)]


def cloud(points, frame="os_sensor", stamp=None, height=1, fields=FIELDS, step=32, truncate=False):
    msg = PointCloud2()
    msg.header.frame_id = frame
    msg.header.stamp = stamp or rospy.Time.now()
    msg.height = height
    msg.width = len(points) // height if points else 0
    msg.fields = fields
    msg.point_step = step
    msg.row_step = step * msg.width
    msg.is_dense = False
    data = bytearray()
    for i, (x, y, z) in enumerate(points):
        data += struct.pack("<fffffIHxxxxxx", x, y, z, 0.0, 0.0, (i % 1024) * 97656, i // 1024)
    msg.data = bytes(data[: len(data) // 2]) if truncate else bytes(data)
    return msg


def points_of(msg):
    """x, y, z of every point of a PointCloud2 with float32 x, y, z fields."""
    off = {f.name: f.offset for f in msg.fields}
    out = []
    for i in range(msg.width * msg.height):
        base = i * msg.point_step
        out.append(tuple(struct.unpack_from("<f", msg.data, base + off[k])[0] for k in "xyz"))
    return out


class BadInput(unittest.TestCase):
    def test_bad_input(self):
        tfs, maps = [], []
        rospy.Subscriber("/tf", TFMessage, lambda m: tfs.extend(t for t in m.transforms if t.child_frame_id == "turbine"))
        rospy.Subscriber("/turbine_matching/map_builder/map_out", PointCloud2, maps.append)
        pub = rospy.Publisher("/bad_input/points", PointCloud2, queue_size=50)
        static = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        deadline = time.time() + 20
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(pub.get_num_connections(), 0, "the map builder never subscribed")
        # The sensor's TF first, so that the garbage passes the TF lookup and reaches the map stage
        # (sent before any world -> os_sensor TF, it would be dropped there and prove nothing).
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id = "world"
        t.child_frame_id = "os_sensor"
        t.transform.rotation.w = 1.0
        static.publish(TFMessage([t]))
        time.sleep(1.0)  # the map builder's TF listener has the static TF
        nan = float("nan")
        garbage = [
            ("empty", cloud([])),
            ("all NaN organized", cloud([(nan, nan, nan)] * 2048, height=2)),
            ("all zero (no returns)", cloud([(0.0, 0.0, 0.0)] * 2048, height=2)),
            ("no x/y/z fields", cloud([(1.0, 2.0, 3.0)] * 10, fields=FIELDS[3:])),
            ("truncated data", cloud([(10.0, 0.0, 0.0)] * 100, truncate=True)),
            ("unknown frame / no TF", cloud([(10.0, 0.0, 1.0)] * 100, frame="nowhere")),
        ]
        for name, msg in garbage:
            rospy.loginfo("sending %s", name)
            for _ in range(3):
                msg.header.stamp = rospy.Time.now()
                pub.publish(msg)
                time.sleep(0.05)
        time.sleep(1.0)
        # the manager is alive and the bad stages refused to start (they advertise nothing)
        master = rosgraph.Master("/check_bad_input")
        nodes = {n for _, ns in master.getSystemState()[0] for n in ns} | {
            n for _, ns in master.getSystemState()[1] for n in ns}
        self.assertIn("/turbine_matching/turbine_matching_manager", nodes, "nodelet manager died")
        topics = {t for t, _ in master.getPublishedTopics("/")}
        self.assertNotIn("/turbine_matching/bad_map_builder/map_out", topics, "invalid map builder started")
        self.assertNotIn("/turbine_matching/bad_matcher/match_out", topics, "invalid matcher started")
        # No map from garbage; if the map stage publishes anyway, nothing of the garbage is in it.
        for m in maps:
            pts = points_of(m)
            self.assertTrue(all(math.isfinite(v) for p in pts for v in p), "NaN in the map")
            self.assertFalse([p for p in pts if abs(p[0]) + abs(p[1]) + abs(p[2]) < 0.5],
                             "all-zero (no return) points in the map")
        self.assertEqual(sum(m.width * m.height for m in maps), 0, "garbage produced map points")
        n_garbage_maps = len(maps)
        # valid scans still work after the garbage (same TF): a wall 20 m away
        wall = [(20.0, (i % 64) * 0.5 - 16, (i // 64) * 0.5 - 8) for i in range(64 * 32)]
        start = rospy.Time.now()
        for k in range(25):
            pub.publish(cloud(wall, stamp=start + rospy.Duration(0.1 * k)))
            time.sleep(0.05)
        deadline = time.time() + 10
        while len(maps) <= n_garbage_maps and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(len(maps), n_garbage_maps, "no map after valid scans following the garbage")
        self.assertGreater(maps[-1].width * maps[-1].height, 100)
        self.assertEqual(tfs, [], "a wall was published as the turbine")


if __name__ == "__main__":
    rospy.init_node("check_bad_input")
    rostest.rosrun("turbine_matching", "check_bad_input", BadInput, sys.argv)
