#!/usr/bin/env python3
"""rostest: every kind of malformed PointCloud2 layout is refused by the running map builder with
its reason (/diagnostics refused_bad_layout, last_refusal), the manager survives, no garbage
reaches the map, and valid scans still make a map afterwards; point times outside the scan are
counted on /diagnostics (WARN) and their points dropped, never clamped into the scan."""
import struct
import sys
import time
import unittest

import rosgraph
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import PointCloud2, PointField
from tf2_msgs.msg import TFMessage

F32, F64, U16, U32 = PointField.FLOAT32, PointField.FLOAT64, PointField.UINT16, PointField.UINT32


def velodyne_cloud(n=200, x=20.0):
    """velodyne_pointcloud's packed XYZIRT (22 bytes), a wall x m ahead, times before the stamp."""
    msg = PointCloud2()
    msg.header.frame_id = "os_sensor"
    msg.header.stamp = rospy.Time.now()
    msg.height, msg.width = 1, n
    msg.fields = [PointField("x", 0, F32, 1), PointField("y", 4, F32, 1), PointField("z", 8, F32, 1),
                  PointField("intensity", 12, F32, 1), PointField("ring", 16, U16, 1),
                  PointField("time", 18, F32, 1)]
    msg.point_step, msg.row_step = 22, 22 * n
    msg.is_dense = True
    msg.data = b"".join(struct.pack("<ffffHf", x, (i % 20) * 0.5 - 5, (i // 20) * 0.5 - 2, 1.0, 0,
                                    -0.1 + 0.1 * i / n) for i in range(n))
    return msg


def spoil(what):
    m = velodyne_cloud()
    if what == "field past point_step":
        m.fields[5].offset = 20
    elif what == "huge field offset":
        m.fields[0].offset = 0xFFFFFFF0
    elif what == "field count past point_step":
        m.fields[4].count = 4
    elif what == "unknown datatype":
        m.fields[3].datatype = 9
    elif what == "zero count":
        m.fields[3].count = 0
    elif what == "row_step too short":
        m.row_step -= 1
    elif what == "data shorter than row_step x height":
        m.data = m.data[:-1]
    elif what == "width x point_step overflow":
        m.width, m.row_step = 0x80000000, 0xFFFFFFFF
    elif what == "height x row_step beyond the data":
        m.height = 0xFFFF
    elif what == "big-endian":
        m.is_bigendian = True
    elif what == "x float64":
        m.fields[0].datatype = F64
    elif what == "no y":
        m.fields[1].name = "q"
    elif what == "zero point_step":
        m.point_step = 0
    return m


# kind -> what the reason must say
REASONS = {"field past point_step": "does not fit in point_step",
           "huge field offset": "does not fit in point_step",
           "field count past point_step": "does not fit in point_step",
           "unknown datatype": "unknown datatype",
           "zero count": "count 0",
           "row_step too short": "row_step",
           "data shorter than row_step x height": "bytes",
           "width x point_step overflow": "overflows",
           "height x row_step beyond the data": "bytes",
           "big-endian": "big-endian",
           "x float64": "expected 1 x float32",
           "no y": "no field 'y'",
           "zero point_step": "point_step is 0"}
KINDS = list(REASONS)


class BadLayout(unittest.TestCase):
    def test_bad_layouts(self):
        maps, diags = [], []
        rospy.Subscriber("/turbine_matching/map_builder/map_out", PointCloud2, maps.append)
        rospy.Subscriber("/diagnostics", DiagnosticArray,
                         lambda a: diags.extend(s for s in a.status if s.name.endswith(": map")))
        pub = rospy.Publisher("/bad_layout/points", PointCloud2, queue_size=50)
        static = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        deadline = time.time() + 20
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(pub.get_num_connections(), 0, "the map builder never subscribed")
        t = TransformStamped()
        t.header.stamp = rospy.Time.now()
        t.header.frame_id, t.child_frame_id = "world", "os_sensor"
        t.transform.rotation.w = 1.0
        static.publish(TFMessage([t]))
        time.sleep(1.0)
        for kind in KINDS:
            msg = spoil(kind)
            msg.header.stamp = rospy.Time.now()
            t_pub = time.time()
            pub.publish(msg)
            time.sleep(0.3)  # one at a time: last_refusal names this one
            deadline = time.time() + 5
            while time.time() < deadline:
                vals = {kv.key: kv.value for kv in diags[-1].values} if diags else {}
                if vals.get("refused_bad_layout") == str(KINDS.index(kind) + 1):
                    break
                time.sleep(0.1)
            self.assertEqual(vals.get("refused_bad_layout"), str(KINDS.index(kind) + 1),
                             f"'{kind}' not refused as a bad layout: {vals}")
            self.assertIn("malformed PointCloud2", vals.get("last_refusal", ""), kind)
            self.assertIn(REASONS[kind], vals.get("last_refusal", ""), kind)
            rospy.loginfo("%s: %s", kind, vals.get("last_refusal"))
            # an upper bound: /diagnostics comes once per diagnostics_period_s (1 s)
            print(f"FAULT bad layout '{kind}': refused on /diagnostics within "
                  f"{time.time() - t_pub:.2f} s (wall): {vals.get('last_refusal')}")
        master = rosgraph.Master("/check_bad_layout")
        nodes = {n for _, ns in master.getSystemState()[0] for n in ns}
        self.assertIn("/turbine_matching/turbine_matching_manager", nodes, "nodelet manager died")
        self.assertEqual(sum(m.width * m.height for m in maps), 0, "a malformed cloud reached the map")
        print(f"FAULT bad layout: {len(KINDS)} kinds refused, manager alive, 0 points in "
              f"{len(maps)} maps")
        # valid clouds (the same layout, unspoilt) still make a map
        n0 = len(maps)
        start = rospy.Time.now()
        for k in range(25):
            m = velodyne_cloud()
            m.header.stamp = start + rospy.Duration(0.1 * k)
            pub.publish(m)
            time.sleep(0.05)
        deadline = time.time() + 10
        while len(maps) <= n0 and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(len(maps), n0, "no map after valid scans")
        self.assertGreater(maps[-1].width * maps[-1].height, 50)
        vals = {kv.key: kv.value for kv in diags[-1].values}
        self.assertEqual(vals.get("point_times_out_of_scan"), "0", vals)
        self.assertEqual(vals.get("point_time_field"), "time (s from the stamp)", vals)
        # point times far outside the scan (3 s after the stamp): counted on /diagnostics, the
        # points dropped (not clamped into the scan), WARN
        wall_at = 35.0  # a wall nowhere else in the map
        while rospy.Time.now() < start + rospy.Duration(2.6):  # stamps after the valid ones, not ahead of the clock
            time.sleep(0.05)
        for k in range(3):
            m = velodyne_cloud(x=wall_at)
            m.data = b"".join(struct.pack("<ffffHf", wall_at, (i % 20) * 0.5 - 5, (i // 20) * 0.5 - 2,
                                          1.0, 0, 3.0) for i in range(200))
            m.header.stamp = rospy.Time.now()
            pub.publish(m)
            time.sleep(0.1)
        deadline = time.time() + 10
        while time.time() < deadline:
            vals = {kv.key: kv.value for kv in diags[-1].values}
            if vals.get("point_times_out_of_scan") == "600":
                break
            time.sleep(0.2)
        self.assertEqual(vals.get("point_times_out_of_scan"), "600", vals)
        self.assertTrue(any(d.level == d.WARN and "outside the scan" in d.message for d in diags[-5:]),
                        [(d.level, d.message) for d in diags[-5:]])
        n1 = len(maps)
        while rospy.Time.now() < start + rospy.Duration(4.0):
            time.sleep(0.05)
        m = velodyne_cloud()  # a valid scan later: the map is published after the bad ones
        m.header.stamp = rospy.Time.now()
        pub.publish(m)
        deadline = time.time() + 10
        while len(maps) <= n1 and time.time() < deadline:
            time.sleep(0.1)
        self.assertGreater(len(maps), n1, "no map after the scan following the out-of-scan times")
        far = [p for p in self.points(maps[-1]) if p[0] > wall_at - 1]
        self.assertEqual(far, [], "points with out-of-scan times reached the map")

    @staticmethod
    def points(msg):
        off = {f.name: f.offset for f in msg.fields}
        return [tuple(struct.unpack_from("<f", msg.data, i * msg.point_step + off[k])[0] for k in "xyz")
                for i in range(msg.width * msg.height)]


if __name__ == "__main__":
    rospy.init_node("check_bad_layout")
    rostest.rosrun("turbine_matching", "check_bad_layout", BadLayout, sys.argv)
