#!/usr/bin/env python3
"""rostest, fault "disk full for the tagger": a 512 KiB tmpfs is mounted on the running tagger's
output folder, then 12 shots of ~90 KB JPEGs arrive. Asserted: the tagger keeps running; every
shot's image is either stored complete (decodes, tags agree with its sidecar) or listed on
~store_status_out with ENOSPC (none dropped); no temporary file is left; after the disk is
enlarged (remount) the next shots are stored again. Needs mount (root with CAP_SYS_ADMIN):
skipped, saying so, otherwise."""
import glob
import math
import os
import shutil
import subprocess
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
from std_msgs.msg import String

from camera_trigger.msg import Shot

SEED = 11


def yaw_tf(parent, child, x, y, z, yaw, stamp):
    t = TransformStamped()
    t.header.stamp, t.header.frame_id, t.child_frame_id = stamp, parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = x, y, z
    t.transform.rotation.z, t.transform.rotation.w = math.sin(yaw / 2), math.cos(yaw / 2)
    return t


class DiskFull(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_disk_full")
        self.out = rospy.get_param("~output_dir")
        self.kib = rospy.get_param("~tmpfs_size_kib")
        self.mounted = False

    def tearDown(self):
        if self.mounted:
            subprocess.run(["umount", "-l", self.out])
        shutil.rmtree(self.out, ignore_errors=True)  # this launch's own folder (anon name)

    def test_every_shot_stored_or_listed(self):
        deadline = time.time() + 20
        while not os.path.isdir(self.out):  # the tagger creates it at start
            self.assertLess(time.time(), deadline, "tagger did not create %s" % self.out)
            time.sleep(0.1)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%dk" % self.kib, "tmpfs",
                            self.out], capture_output=True, text=True)
        if r.returncode != 0:
            self.skipTest("cannot mount a tmpfs (needs root + CAP_SYS_ADMIN): %s" % r.stderr)
        self.mounted = True
        status, listed_at, sent_at = [], {}, {}

        def on_status(m):
            d = yaml.safe_load(m.data)
            for e in d["not_stored"]:
                listed_at.setdefault(e["seq"], time.time())
            status.append(d)

        rospy.Subscriber("/image_tagger/store_status_out", String, on_status)
        img_pub = rospy.Publisher("/camera/image_raw", Image, queue_size=50)
        shot_pub = rospy.Publisher("/trigger_bridge/shots_out", Shot, queue_size=50)
        stop = threading.Event()

        def tf_loop():
            br = tf2_ros.TransformBroadcaster()
            while not stop.is_set() and not rospy.is_shutdown():
                now = rospy.Time.now()
                br.sendTransform([yaw_tf("world", "turbine", 100, 50, 0, math.pi / 2, now),
                                  yaw_tf("world", "base_link", 100, 74, 55, -math.pi / 2, now)])
                time.sleep(0.02)

        th = threading.Thread(target=tf_loop)
        th.start()
        bridge = CvBridge()
        rng = np.random.default_rng(SEED)
        sent = []

        def fly(n, seq0):
            for k in range(n):
                img = rng.integers(0, 256, (240, 320, 3), dtype=np.uint8)  # ~90 KB as JPEG
                msg = bridge.cv2_to_imgmsg(img, encoding="bgr8")
                msg.header.stamp = rospy.Time.now()
                img_pub.publish(msg)
                s = Shot()
                s.header.stamp = msg.header.stamp
                s.seq, s.boot_count, s.distance_m, s.mode = seq0 + k, 1, 20.0, "R"
                shot_pub.publish(s)
                sent_at[seq0 + k] = time.time()
                sent.append(seq0 + k)
                time.sleep(0.15)

        def wait_done(n_shots):
            deadline = time.time() + 30
            while time.time() < deadline:
                if status and status[-1]["counts"]["shots"] >= n_shots:
                    return status[-1]
                time.sleep(0.1)
            self.fail("tagger did not finish %d shots: %s" % (n_shots, status[-1:]))

        try:
            deadline = time.time() + 10
            while img_pub.get_num_connections() == 0 or shot_pub.get_num_connections() == 0:
                self.assertLess(time.time(), deadline, "image_tagger did not subscribe")
                time.sleep(0.1)
            time.sleep(0.5)
            fly(12, 0)
            fly(1, 100)  # an image after the last shot closes its pairing window
            st = wait_done(13)
            jpgs = sorted(glob.glob(os.path.join(self.out, "shot_*.jpg")))
            failed = [e for e in st["not_stored"] if e["what"] == "image"]
            self.assertGreater(len(jpgs), 0, "nothing stored at all")
            self.assertGreater(len(failed), 0, "the disk never filled (tmpfs too big?)")
            for e in failed:
                self.assertIn("ENOSPC", e["error"])
            stored_seqs = {int(os.path.basename(j).rsplit("_s", 1)[1][:6]) for j in jpgs}
            failed_seqs = {e["seq"] for e in failed}
            self.assertFalse(stored_seqs & failed_seqs)
            self.assertEqual(stored_seqs | failed_seqs, set(sent), "a shot was dropped silently")
            self.assertEqual(st["counts"]["images_not_stored"], len(failed))
            for j in jpgs:  # every stored image is complete
                self.assertIsNotNone(cv2.imread(j), j)
            self.assertEqual([n for n in os.listdir(self.out) if n.endswith(".tmp")], [])
            # the disk is enlarged: the next shots are stored again
            subprocess.run(["mount", "-o", "remount,size=8m", self.out], check=True)
            fly(2, 200)
            fly(1, 300)
            st2 = wait_done(16)
            after = sorted(glob.glob(os.path.join(self.out, "shot_*_s0002*.jpg")))
            self.assertEqual(len(after), 2, after)
            self.assertEqual(len([e for e in st2["not_stored"] if e["what"] == "image"]),
                             len(failed))
            from camera_trigger import tag_check
            chk = tag_check.check_folder(self.out, tol_m=0.1)
            self.assertEqual(chk["problems"], [])
            lat = [listed_at[e["seq"]] - sent_at[e["seq"]] for e in failed]
            print("disk full: %d of 13 images stored, %d listed not stored (ENOSPC), "
                  "2 of 2 stored after the remount; shot -> listed on ~store_status_out: "
                  "max %.2f s (pairing wait included)" % (len(jpgs), len(failed), max(lat)))
        finally:
            stop.set()
            th.join()


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "test_disk_full", DiskFull)
