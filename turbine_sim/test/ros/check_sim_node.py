#!/usr/bin/env python3
"""rostest client of sim_node: waits (bounded) for a cloud, the odometry TF and the static TF,
and in pose-topic mode checks that the true pose follows the published ~uav_pose_in."""
import sys
import unittest

import rospy
import rostest
import tf2_ros
from geometry_msgs.msg import PoseStamped
from sensor_msgs.msg import PointCloud2

TIMEOUT = rospy.Duration(30.0)


class TestSimNode(unittest.TestCase):
    def test_outputs(self):
        use_pose = rospy.get_param("~use_pose_topic", False)
        buf = tf2_ros.Buffer()
        tf2_ros.TransformListener(buf)
        topic = "/velodyne_points" if use_pose else "/os_cloud_node/points"
        if use_pose:
            pub = rospy.Publisher("/uav/pose", PoseStamped, queue_size=1, latch=True)
            target = PoseStamped()
            target.header.frame_id = "world"
            target.pose.position.x, target.pose.position.y, target.pose.position.z = 5.0, -3.0, 40.0
            target.pose.orientation.w = 1.0
            pub.publish(target)

            def follows(msg):
                p = msg.pose.position
                return abs(p.x - 5.0) < 1e-6 and abs(p.y + 3.0) < 1e-6 and abs(p.z - 40.0) < 1e-6
            deadline = rospy.Time.now() + TIMEOUT
            ok = False
            while not ok and rospy.Time.now() < deadline and not rospy.is_shutdown():
                pub.publish(target)
                try:
                    msg = rospy.wait_for_message("/sim/base_link_pose_true", PoseStamped, 2.0)
                    ok = follows(msg)
                except rospy.ROSException:
                    pass
            self.assertTrue(ok, "true pose never followed /uav/pose")
        cloud = rospy.wait_for_message(topic, PointCloud2, TIMEOUT.to_sec())
        if use_pose:
            self.assertEqual(cloud.header.frame_id, "velodyne")
            self.assertEqual((cloud.height, cloud.point_step), (1, 22))
            self.assertGreater(cloud.width, 100)  # at 40 m the VLP-16 sees only the turbine
        else:
            self.assertEqual(cloud.header.frame_id, "os_sensor")
            self.assertEqual((cloud.height, cloud.width, cloud.point_step), (64, 1024, 48))
        tr = buf.lookup_transform("world", "base_link", rospy.Time(0), TIMEOUT)
        self.assertEqual(tr.child_frame_id, "base_link")
        st = buf.lookup_transform("base_link", cloud.header.frame_id, rospy.Time(0), TIMEOUT)
        self.assertAlmostEqual(st.transform.translation.z, 0.15, places=6)


if __name__ == "__main__":
    rospy.init_node("check_sim_node")
    rostest.rosrun("turbine_sim", "check_sim_node", TestSimNode, sys.argv)
