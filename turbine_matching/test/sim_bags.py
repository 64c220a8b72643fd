"""Simulator bags for turbine_matching's integration tests, made on the fly and cached.

All tests share one cache (TURBINE_TEST_BAGS, default /tmp/turbine_matching_test_bags) with the
same file names, so CI generates each scenario once. Written to a temporary name and renamed, so an
interrupted run never leaves a half-written bag behind.
"""
import os
import subprocess

import yaml

BAG_DIR = os.environ.get("TURBINE_TEST_BAGS", "/tmp/turbine_matching_test_bags")


def make_bag(scenario, seed):
    """Returns (bag path, truth dict) for `rosrun turbine_sim make_bag --scenario S --seed N`."""
    os.makedirs(BAG_DIR, exist_ok=True)
    # a scenario file (path) is cached under its base name, never beside the file
    name = os.path.splitext(os.path.basename(scenario))[0]
    bag = os.path.join(BAG_DIR, f"{name}_seed{seed}.bag")
    truth = bag[:-4] + ".truth.yaml"
    if not (os.path.exists(bag) and os.path.exists(truth)):
        cmd = ["rosrun", "turbine_sim", "make_bag", "--scenario", scenario, "--out", bag + ".tmp.bag",
               "--seed", str(seed)]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        os.replace(bag + ".tmp.bag", bag)
        os.replace(bag + ".tmp.truth.yaml", truth)
    with open(truth) as f:
        return bag, yaml.safe_load(f)
