#!/usr/bin/env python3
"""rostest: trigger_bridge and image_tagger reject bad parameters at start, saying which one.

Both load through param_loader (docs/CONTRACTS.md 8.1): the node's YAML is loaded into its
namespace first, then one value is spoiled (or a key is added or removed); it must exit with
status 2 naming the key."""
import os
import subprocess
import unittest

import rosparam
import rospkg
import rospy
import rostest

CONFIG = os.path.join(rospkg.RosPack().get_path("camera_trigger"), "config")
YAML = {"trigger_bridge": os.path.join(CONFIG, "trigger_bridge.yaml"),
        "image_tagger": os.path.join(CONFIG, "image_tagger.yaml")}
# the turbine every launch file loads under ~turbine (turbine_description's default turbine)
TURBINE = os.path.join(rospkg.RosPack().get_path("turbine_description"), "config", "turbines",
                       "default.yaml")

CASES = [
    ("trigger_bridge", ["_baud:=12345"], "baud 12345 unsupported"),
    ("trigger_bridge", ["_port:="], "port = '': must not be empty"),
    ("trigger_bridge", ["_max_turbine_age_s:=0.0"], "max_turbine_age_s = 0: must be in (0, inf]"),
    ("trigger_bridge", ["_turbine_publisher:="], "turbine_publisher = '': must not be empty"),
    ("trigger_bridge", ["_max_turbine_age:=1.0"], "max_turbine_age: unknown parameter"),
    ("trigger_bridge", ["DELETE:max_turbine_age_s"], "max_turbine_age_s: required parameter missing"),
    ("trigger_bridge", ["_arming/disarm_speed_mps:=0.1"], "disarm_speed_mps must be >= arm_speed_mps"),
    ("trigger_bridge", ["_turbine/rotor_radius:=50.0"], "the blade tips would hit the ground"),
    ("trigger_bridge", ["_window/sensor_max_m:=0.1"], "sensor_max_m"),
    ("trigger_bridge", ["_board/mode:=X"], "board/mode"),
    ("trigger_bridge", ["_gimbal_offset_m:=[1.0, 2.0]"], "gimbal_offset_m"),
    ("trigger_bridge", ["_clock/max_drift_ppm:=2000000.0"], "max_drift_ppm"),
    ("trigger_bridge", ["_shutter_lag_ms:=2500"], "shutter_lag_ms = 2500"),
    ("trigger_bridge", ["_board/lag_ms:=80"], "board/lag_ms: unknown parameter"),
    ("trigger_bridge", ["_seed/max_rotor_state_age_s:=0.0"], "seed/max_rotor_state_age_s"),
    ("trigger_bridge", ["_seed/enabled:=maybe"], "seed/enabled"),
    ("image_tagger", ["_jpeg_quality:=0"], "jpeg_quality = 0: must be >= 1"),
    ("image_tagger", ["DELETE:output_dir"], "output_dir: required parameter missing"),
    ("image_tagger", ["_turbine/hub_height:=10.0"], "the blade tips would hit the ground"),
    ("image_tagger", ["DELETE:turbine/blades"], "turbine/blades: required parameter missing"),
    ("trigger_bridge", ["DELETE:turbine/nacelle_length"],
     "turbine/nacelle_length: required parameter missing"),
    ("trigger_bridge", ["_turbine/rotor_tilt_deg:=20.0"], "rotor_tilt_deg (20 deg) must be in [0, 15] deg"),
    ("image_tagger", ["_max_wait:=1.0"], "max_wait: unknown parameter"),
    ("image_tagger", ["DELETE:blur_threshold"], "blur_threshold: required parameter missing"),
    ("image_tagger", ["_pair_tolerance_s:=fast"], "pair_tolerance_s = 'fast': wrong type"),
    ("image_tagger", ["_trajectory_frame:=map"], "trajectory_frame = 'map': must be one of"),
]


class BadParams(unittest.TestCase):
    def test_nodes_refuse_bad_parameters(self):
        rospy.init_node("bad_params")
        for i, (node, args, expected) in enumerate(CASES):
            name = "%s_bad_%d" % (node, i)
            for params, ns in rosparam.load_file(YAML[node], default_namespace="/" + name):
                rosparam.upload_params(ns, params)
            for params, ns in rosparam.load_file(TURBINE, default_namespace="/%s/turbine" % name):
                rosparam.upload_params(ns, params)
            if node == "image_tagger":  # never the default folder
                rosparam.set_param("/%s/output_dir" % name, "/tmp/camera_trigger_bad_%d" % i)
            for a in [a for a in args if a.startswith("DELETE:")]:
                rosparam.delete_param("/%s/%s" % (name, a[len("DELETE:"):]))
            args = [a for a in args if not a.startswith("DELETE:")]
            proc = subprocess.run(["rosrun", "camera_trigger", node, "__name:=" + name] + args,
                                  capture_output=True, text=True, timeout=30)
            out = proc.stdout + proc.stderr
            self.assertNotEqual(proc.returncode, 0, "%s %s started: %s" % (node, args, out[-500:]))
            self.assertEqual(proc.returncode, 2, "%s %s: %s" % (node, args, out[-500:]))
            self.assertEqual(out.count("NOT starting"), 1, out[-800:])  # exactly one error
            self.assertIn(expected, out, "%s %s: %s" % (node, args, out[-800:]))


if __name__ == "__main__":
    rostest.rosrun("camera_trigger", "bad_params", BadParams)
