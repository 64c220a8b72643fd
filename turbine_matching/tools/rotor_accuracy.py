#!/usr/bin/env python3
"""Accuracy table of the rotor estimator (README "Rotor state"): for each scenario, makes the
simulator bag (cached in TURBINE_TEST_BAGS like the tests), runs `rotor_bag` on it and prints one
markdown row. A command printing figures, not a test (the rostest asserts the bars).

  python3 turbine_matching/tools/rotor_accuracy.py [--pose matched|apparent|true] [SCENARIO ...]
(from the repository root, workspace sourced; not installed: it needs the test fixtures)
"""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "test"))
import sim_bags  # noqa: E402

try:
    from param_loader import cli
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, os.path.join(HERE, "..", "..", "param_loader", "src"))
    from param_loader import cli

PKG = os.path.dirname(HERE)
DEFAULT = ["paper_os1_64", "vlp16", "stopped_rotor", "off_axis_60",
           os.path.join(PKG, "test/scenarios/rotor_20rpm.yaml"),
           os.path.join(PKG, "test/scenarios/rotor_off_axis_45.yaml"),
           os.path.join(PKG, "test/scenarios/rotor_ccw_vlp16_far.yaml"),
           os.path.join(PKG, "test/scenarios/h4_stopped_vlp16.yaml")]


def main():
    ap = cli.ArgumentParser(prog="rotor_accuracy.py")  # one line + exit 2 on a bad value
    ap.add_argument("--pose", choices=("matched", "apparent", "true"), default="matched")
    ap.add_argument("--seed", type=cli.integer(minimum=0), default=1)
    ap.add_argument("scenarios", nargs="*")
    a = ap.parse_args()
    bags = os.environ.get("TURBINE_TEST_BAGS", "/tmp/turbine_matching_test_bags")
    cli.require_writable_dir(ap.prog, "TURBINE_TEST_BAGS", bags)  # where the bags are made
    print("| scenario | sensor | true rpm | accepted at | valid after acceptance | max / rms rpm error | "
          "max / rms azimuth error | meets the bars |")
    print("|---|---|---|---|---|---|---|---|")
    for sc in a.scenarios or DEFAULT:
        bag, _ = sim_bags.make_bag(sc, a.seed)
        out = subprocess.run(["rosrun", "turbine_matching", "rotor_bag", "--bag", bag, "--config",
                              os.path.join(PKG, "config/matching.yaml"), "--pose", a.pose],
                             check=True, capture_output=True, text=True).stdout
        r = dict(line.split(": ", 1) for line in out.splitlines() if ": " in line)
        print(f"| {r['scenario']} | {r['sensor']} | {float(r['true_rpm']):.1f} "
              f"({'stopped' if float(r['true_rpm']) == 0 else ('cw' if float(r['true_angular_velocity_rad_s']) < 0 else 'ccw')}) "
              f"| {float(r['first_accept_s']):.1f} s | {float(r['valid_after_accept_s']):.1f} s | "
              f"{float(r['max_rpm_error']):.3f} / {float(r['rms_rpm_error']):.3f} rpm | "
              f"{float(r['max_azimuth_error_deg']):.2f} / {float(r['rms_azimuth_error_deg']):.2f} deg | "
              f"{r['meets_bars']} |", flush=True)


if __name__ == "__main__":
    main()
