#!/usr/bin/env python3
"""rostest: image_tagger pairs shots with synthetic images, writes images + YAML sidecars, and flags
the blurred ones. The UAV hovers at station 7 of stations.csv (turbine (24, 0, 55), facing the
disc), so side/level/radial/station are known by hand: front, above, 10 m, 7."""
import glob
import math
import os
import threading
import time
import unittest

import cv2
import numpy as np
import rospy
import rostest
import tf2_ros
import yaml
from cv_bridge import CvBridge
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import Image

from camera_trigger.msg import Shot

SEED = 42
BLURRED = {5, 15, 25}  # image indices published blurred


def yaw_tf(parent, child, x, y, z, yaw, stamp):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return t


def synthetic(k):
    rng = np.random.default_rng(SEED + k)
    img = cv2.resize(rng.integers(0, 256, (30, 40, 3), dtype=np.uint8), (320, 240),
                     interpolation=cv2.INTER_NEAREST)
    return cv2.GaussianBlur(img, (0, 0), 5.0) if k in BLURRED else img


class TaggerTest(unittest.TestCase):
    def test_pairs_tags_and_flags_blur(self):
        rospy.init_node("test_tagger_node")
        out_dir = rospy.get_param("~output_dir")
        for f in glob.glob(os.path.join(out_dir, "shot_*")):  # the test's own earlier files
            os.remove(f)
        img_pub = rospy.Publisher("/camera/image_raw", Image, queue_size=50)
        shot_pub = rospy.Publisher("/trigger_bridge/shots_out", Shot, queue_size=10)
        stop = threading.Event()

        def tf_loop():
            br = tf2_ros.TransformBroadcaster()
            while not stop.is_set() and not rospy.is_shutdown():
                now = rospy.Time.now()
                # Turbine at world (100, 50, 0) yawed 90 deg; UAV at turbine (24, 0, 55).
                br.sendTransform([yaw_tf("world", "turbine", 100, 50, 0, math.pi / 2, now),
                                  yaw_tf("world", "base_link", 100, 74, 55, -math.pi / 2, now)])
                time.sleep(0.02)

        th = threading.Thread(target=tf_loop)
        th.start()
        try:
            deadline = time.time() + 10
            while img_pub.get_num_connections() == 0 or shot_pub.get_num_connections() == 0:
                self.assertLess(time.time(), deadline, "image_tagger did not subscribe")
                time.sleep(0.1)
            time.sleep(0.5)  # TF buffer fills
            bridge = CvBridge()
            stamps = []
            for k in range(30):  # 20 Hz camera
                msg = bridge.cv2_to_imgmsg(synthetic(k), encoding="bgr8")
                msg.header.stamp = rospy.Time.now()
                msg.header.frame_id = "camera"
                stamps.append(msg.header.stamp)
                img_pub.publish(msg)
                time.sleep(0.05)
            shots = [(0, stamps[3] + rospy.Duration(0.005)),   # sharp image 3
                     (1, stamps[15] - rospy.Duration(0.004)),  # blurred image 15
                     (2, stamps[10] + (stamps[11] - stamps[10]) * 0.5)]  # between two: unpaired
            for seq, st in shots:
                s = Shot()
                s.header.stamp, s.header.frame_id = st, "camera"
                s.seq, s.board_time_us, s.boot_count, s.distance_m, s.mode = seq, 1000 * seq, 1, 20.0, "R"
                shot_pub.publish(s)
            deadline = time.time() + 10
            files = []
            while len(files) < 3 and time.time() < deadline:
                time.sleep(0.1)
                files = sorted(glob.glob(os.path.join(out_dir, "shot_*.yaml")))
            self.assertEqual(len(files), 3, "sidecars: %s" % files)
        finally:
            stop.set()
            th.join()

        side = {}
        for f in files:
            with open(f) as fh:
                d = yaml.safe_load(fh)
            side[d["shot"]["seq"]] = d
        for seq, d in side.items():
            self.assertEqual(d["side"], "front", seq)
            self.assertEqual(d["level"], "above", seq)
            self.assertAlmostEqual(d["radial_m"], 10.0, delta=0.01)
            self.assertAlmostEqual(d["expected_distance_m"], 20.0, delta=0.01)
            self.assertEqual(d["station_id"], 7)
            self.assertEqual(d["uav_pose_world"]["position"], [100.0, 74.0, 55.0])
            np.testing.assert_allclose(d["uav_pose_turbine"]["position"], [24, 0, 55], atol=1e-3)
        a, b, c = side[0], side[1], side[2]
        self.assertAlmostEqual(a["image_stamp"], stamps[3].to_sec(), delta=1e-6)
        self.assertAlmostEqual(a["pairing_dt_s"], -0.005, delta=1e-4)
        self.assertFalse(a["blurred"], "sharp image flagged (sharpness %s)" % a["sharpness"])
        self.assertAlmostEqual(b["image_stamp"], stamps[15].to_sec(), delta=1e-6)
        self.assertTrue(b["blurred"], "seed %d: blurred image not flagged (sharpness %s)"
                        % (SEED, b["sharpness"]))
        self.assertGreater(a["sharpness"], 10 * b["sharpness"])
        self.assertIsNone(c["image"])
        self.assertIsNone(c["sharpness"])
        # The saved image is the one published (JPEG q95 of saturated random colour blocks,
        # chroma-subsampled: PSNR 23.9 dB against it, 8.0 dB against the neighbour frame).
        saved = cv2.imread(os.path.join(out_dir, a["image"]))
        self.assertTrue(a["image"].endswith(".jpg"))
        self.assertGreater(cv2.PSNR(saved, synthetic(3)), 20.0)
        self.assertLess(cv2.PSNR(saved, synthetic(4)), 12.0)
        # EXIF/XMP read back by exiftool and GExiv2 agree with the sidecars, GPS within 0.1 m
        from camera_trigger import tag_check
        chk = tag_check.check_folder(out_dir, tol_m=0.1)
        self.assertEqual(chk["images"], 2, chk)
        self.assertEqual(chk["problems"], [])
        self.assertEqual(a["geo"]["source"], "georeference")
        # Blade index: first shot at the station 0; 0.6 s later at 20 rpm (1 s per blade) is not a
        # whole number of passes, so it is unknown rather than guessed.
        self.assertEqual(a["blade_index"], 0)
        self.assertIsNone(b["blade_index"])


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "test_tagger_node", TaggerTest)
