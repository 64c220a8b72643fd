#!/usr/bin/env python3
"""rostest: sim_node loads through param_loader: its YAML into a fresh namespace, then one key
spoiled, added (a typo) or removed: the node must exit with status 2 naming the key."""
import os
import subprocess
import unittest

import rosparam
import rospkg
import rostest

YAML = os.path.join(rospkg.RosPack().get_path("turbine_sim"), "config", "sim_node.yaml")
CASES = [
    (["_seed:=-2"], "seed = -2: must be in [-1, inf]"),
    (["_seed:=abc"], "seed"),
    (["_publish_clock:=1"], "publish_clock"),
    (["_world_frame:=base_link"], "world_frame and base_frame must differ"),
    (["_scenaro:=vlp16"], "scenaro: unknown parameter"),
    (["DELETE:base_frame"], "base_frame: required parameter missing"),
]


class SimNodeParams(unittest.TestCase):
    def test_refuses_bad_parameters(self):
        for i, (args, expected) in enumerate(CASES):
            name = "turbine_sim_bad_%d" % i
            for params, ns in rosparam.load_file(YAML, default_namespace="/" + name):
                rosparam.upload_params(ns, params)
            for a in [a for a in args if a.startswith("DELETE:")]:
                rosparam.delete_param("/%s/%s" % (name, a[len("DELETE:"):]))
            args = [a for a in args if not a.startswith("DELETE:")]
            proc = subprocess.run(["rosrun", "turbine_sim", "sim_node", "__name:=" + name] + args,
                                  capture_output=True, text=True, timeout=60)
            out = proc.stdout + proc.stderr
            self.assertEqual(proc.returncode, 2, "%s: %s" % (args, out[-800:]))
            self.assertIn("NOT starting", out, out[-800:])
            self.assertIn(expected, out, "%s: %s" % (args, out[-800:]))


if __name__ == "__main__":
    rostest.rosrun("turbine_sim", "sim_node_params", SimNodeParams)
