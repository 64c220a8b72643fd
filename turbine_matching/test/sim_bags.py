"""Simulator bags for turbine_matching's integration tests, made on the fly and cached.

All tests share one cache (TURBINE_TEST_BAGS, default /tmp/turbine_matching_test_bags) with the
same file names, so CI generates each scenario once. Written to a temporary name and renamed, so an
interrupted run never leaves a half-written bag behind.
"""
import os
import subprocess

import yaml

BAG_DIR = os.environ.get("TURBINE_TEST_BAGS", "/tmp/turbine_matching_test_bags")


def make_bag(scenario, seed, duration_s=None, extra=()):
    """Returns (bag path, truth dict) for `rosrun turbine_sim make_bag --scenario S --seed N
    [--duration-s T] [extra...]` (the cache name says the duration and the extra arguments)."""
    os.makedirs(BAG_DIR, exist_ok=True)
    # a scenario file (path) is cached under its base name, never beside the file
    name = os.path.splitext(os.path.basename(scenario))[0]
    tag = (f"_d{duration_s:g}" if duration_s else "") + "".join(
        "_" + a.strip("-/").replace("/", "_") for a in extra)
    bag = os.path.join(BAG_DIR, f"{name}_seed{seed}{tag}.bag")
    truth = bag[:-4] + ".truth.yaml"
    if not (os.path.exists(bag) and os.path.exists(truth)):
        cmd = ["rosrun", "turbine_sim", "make_bag", "--scenario", scenario, "--out", bag + ".tmp.bag",
               "--seed", str(seed), *(["--duration-s", str(duration_s)] if duration_s else []), *extra]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        os.replace(bag + ".tmp.bag", bag)
        os.replace(bag + ".tmp.truth.yaml", truth)
    with open(truth) as f:
        return bag, yaml.safe_load(f)
