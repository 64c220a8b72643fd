#!/usr/bin/env python3
"""rostest: image_tagger under simulated time jumping backwards (a bag loop) and forwards, and a
malformed image. Checks: a shot still waiting for its image when time jumps back is saved with
the image of the old timeline (not lost); shots after the jump pair with their own images (not
an old one); a malformed image is logged and the tagger goes on; after a forward jump it still
works. With rospy's plain Timer the tagger's timer thread dies at the backward jump (and at the
malformed image's TypeError) and nothing is saved any more."""
import glob
import math
import os
import time
import unittest

import numpy as np
import rospy
import rostest
import yaml
from cv_bridge import CvBridge
from sensor_msgs.msg import Image

from camera_trigger.msg import Shot

from param_loader.sim_clock import RosoutWatcher, SimClock, TfPublisher  # the fixture, shared

NODE = "/image_tagger"
WAIT_S = 30.0


def image(k, stamp):
    rng = np.random.default_rng(100 + k)
    msg = CvBridge().cv2_to_imgmsg(rng.integers(0, 256, (48, 64, 3), dtype=np.uint8), "bgr8")
    msg.header.stamp, msg.header.frame_id = stamp, "camera"
    return msg


class TaggerTimeJump(unittest.TestCase):
    def setUp(self):
        rospy.init_node("test_tagger_time_jump")
        self.out_dir = rospy.get_param("~output_dir")
        self.rosout = RosoutWatcher(NODE)
        self.img_pub = rospy.Publisher("/camera/image_raw", Image, queue_size=50)
        self.shot_pub = rospy.Publisher("/trigger_bridge/shots_out", Shot, queue_size=10)
        self.clock = SimClock(start_s=1000.0)
        # Turbine at world (100, 50, 0) yawed 90 deg; UAV at turbine (24, 0, 55).
        self.tf = TfPublisher(self.clock, {("world", "turbine"): (100, 50, 0, math.pi / 2),
                                           ("world", "base_link"): (100, 74, 55, -math.pi / 2)})
        deadline = time.time() + 20
        while self.img_pub.get_num_connections() == 0 or self.shot_pub.get_num_connections() == 0:
            self.assertLess(time.time(), deadline, "image_tagger did not subscribe")
            time.sleep(0.1)

    def tearDown(self):
        self.clock.stop()

    def images(self, first, n):
        """n images at 20 Hz of simulated time, stamped with the clock; returns their stamps."""
        stamps = []
        for k in range(first, first + n):
            st = self.clock.now()
            self.img_pub.publish(image(k, st))
            stamps.append(st)
            time.sleep(0.05)
        return stamps

    def shot(self, seq, stamp):
        s = Shot()
        s.header.stamp, s.header.frame_id = stamp, "camera"
        s.seq, s.board_time_us, s.boot_count, s.distance_m, s.mode = seq, 1000 * seq, 1, 20.0, "R"
        self.shot_pub.publish(s)

    def sidecars(self):
        out = {}
        for f in glob.glob(os.path.join(self.out_dir, "*.yaml")):
            with open(f) as fh:
                d = yaml.safe_load(fh)
            out[d["shot"]["seq"]] = d
        return out

    def wait_sidecar(self, seq, what):
        deadline = time.time() + WAIT_S
        while time.time() < deadline:
            side = self.sidecars()
            if seq in side:
                return side[seq]
            time.sleep(0.1)
        self.fail("no sidecar for shot %d (%s) within %.0f s; have %s"
                  % (seq, what, WAIT_S, sorted(self.sidecars())))

    def test_time_jumps_and_malformed_image(self):
        time.sleep(0.5)  # TF buffer fills
        a = self.images(0, 10)
        self.shot(1, a[3] + rospy.Duration(0.005))
        self.images(10, 2)  # newer images decide shot 1
        self.assertAlmostEqual(self.wait_sidecar(1, "before the jump")["image_stamp"],
                               a[3].to_sec(), delta=1e-6)
        last = self.images(12, 1)[0]
        self.shot(2, last + rospy.Duration(0.004))  # no newer image: waits (max_wait_s 30 s)
        time.sleep(1.0)
        self.assertNotIn(2, self.sidecars(), "shot 2 was decided before the jump")

        # Bag loop: back by ~900 s.
        t_jump = time.time()
        self.clock.jump_to(100.0)
        d2 = self.wait_sidecar(2, "pending at the backward jump")
        rospy.loginfo("FAULT time jump back: pending shot saved %.2f s after the jump",
                      time.time() - t_jump)
        self.assertAlmostEqual(d2["image_stamp"], last.to_sec(), delta=1e-6)
        self.assertTrue(self.rosout.wait_for("time moved back", WAIT_S), "no message on the jump")

        time.sleep(0.5)
        b = self.images(20, 6)
        self.shot(3, b[2] + rospy.Duration(0.003))
        self.images(26, 2)
        d3 = self.wait_sidecar(3, "after the backward jump")
        self.assertAlmostEqual(d3["image_stamp"], b[2].to_sec(), delta=1e-6)

        # A malformed image (data shorter than height x step) paired with shot 4.
        bad = image(30, self.clock.now())
        bad.data = bad.data[: len(bad.data) // 3]
        self.img_pub.publish(bad)
        time.sleep(0.05)
        self.shot(4, bad.header.stamp)
        self.images(31, 3)
        self.assertTrue(self.rosout.wait_for("shot 4 not saved", WAIT_S),
                        "no message for the malformed image")
        c = self.images(40, 4)
        self.shot(5, c[1])
        self.images(44, 2)
        self.assertAlmostEqual(self.wait_sidecar(5, "after the malformed image")["image_stamp"],
                               c[1].to_sec(), delta=1e-6)

        # Forward jump by ~5000 s.
        self.clock.jump_to(5000.0)
        time.sleep(0.5)
        d = self.images(50, 4)
        self.shot(6, d[1])
        self.images(54, 2)
        d6 = self.wait_sidecar(6, "after the forward jump")
        self.assertAlmostEqual(d6["image_stamp"], d[1].to_sec(), delta=1e-6)
        self.assertGreaterEqual(d6["shot"]["stamp"], 5000.0)


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "test_tagger_time_jump", TaggerTimeJump)
