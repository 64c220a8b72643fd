"""Simulator bags for turbine_matching's integration tests, made on the fly and cached.

All tests share one cache (TURBINE_TEST_BAGS, default /tmp/turbine_matching_test_bags) with the
same file names, so CI generates each scenario once. Written to a temporary name and renamed, so an
interrupted run never leaves a half-written bag behind.

Every cached file name carries the generator's fingerprint (`_g<10 hex>`): a hash of the built
`make_bag`, the workspace libraries it loads (the simulator core) and every scenario file. A bag
made by another build of the simulator (an older checkout, a cache left in /tmp by an earlier run)
is therefore never read as this build's fixture: CI once failed on exactly that, a cached truth file
without the keys the tests read and a drift bag from an older simulator. Cached files of another
fingerprint older than an hour are deleted when a bag is made, so the cache holds about one
generation.
"""
import glob
import hashlib
import os
import re
import subprocess
import time

import yaml

BAG_DIR = os.environ.get("TURBINE_TEST_BAGS", "/tmp/turbine_matching_test_bags")
_FINGERPRINT = None
OTHER_GENERATION_MIN_AGE_S = 3600.0
_TAGGED = re.compile(r"_g([0-9a-f]{10})(?=[._])")


def _make_bag_executable():
    """The make_bag `rosrun turbine_sim make_bag` runs: <prefix>/lib/turbine_sim/make_bag of the
    first CMAKE_PREFIX_PATH entry that has one (catkin_find --libexec's rule)."""
    for prefix in filter(None, os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep)):
        path = os.path.join(prefix, "lib", "turbine_sim", "make_bag")
        if os.access(path, os.X_OK):
            return path
    raise RuntimeError("sim_bags: turbine_sim's make_bag is not built in any CMAKE_PREFIX_PATH entry "
                       f"({os.environ.get('CMAKE_PREFIX_PATH', '')!r}); build and source the workspace")


def _workspace_libraries(exe):
    """The shared libraries `exe` loads from outside /usr and /lib (the workspace's own: the
    simulator core), found with ldd."""
    out = subprocess.run(["ldd", exe], check=True, capture_output=True, text=True).stdout
    libs = []
    for line in out.splitlines():
        m = re.search(r"=>\s*(/\S+)", line)
        if m and not m.group(1).startswith(("/usr/", "/lib/", "/lib64/")):
            libs.append(m.group(1))
    return sorted(libs)


def _scenario_dir():
    out = subprocess.run(["rospack", "find", "turbine_sim"], capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(f"sim_bags: rospack find turbine_sim failed: {out.stderr.strip()}")
    return os.path.join(out.stdout.strip(), "scenarios")


def fingerprint():
    """10 hex digits of SHA-256 over make_bag, the workspace libraries it loads and every scenario
    file (name + content): equal exactly when the same simulator would make the same bag."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        exe = _make_bag_executable()
        h = hashlib.sha256()
        files = [exe, *_workspace_libraries(exe)]
        files += sorted(glob.glob(os.path.join(_scenario_dir(), "*.yaml")))
        for path in files:
            h.update(os.path.basename(path).encode() + b"\0")
            with open(path, "rb") as f:
                h.update(hashlib.sha256(f.read()).digest())
        _FINGERPRINT = h.hexdigest()[:10]
    return _FINGERPRINT


def cache_path(stem, suffix=".bag"):
    """BAG_DIR/<stem>_g<fingerprint><suffix>: the cache name of a file this simulator build makes."""
    return os.path.join(BAG_DIR, f"{stem}_g{fingerprint()}{suffix}")


def drop_other_generations(min_age_s=OTHER_GENERATION_MIN_AGE_S):
    """Deletes cached bags and truth files of another fingerprint, and untagged ones (written before
    names carried a fingerprint), so stale fixtures neither get read nor fill the disk. Files of
    this fingerprint are kept, and so are other generations' files younger than `min_age_s`: another
    workspace (another fingerprint) may be running its tests from the same folder right now."""
    mine, now = fingerprint(), time.time()
    for path in glob.glob(os.path.join(BAG_DIR, "*")):
        base = os.path.basename(path)
        if not (base.endswith((".bag", ".truth.yaml")) or ".tmp." in base):
            continue
        m = _TAGGED.search(base)
        if m and m.group(1) == mine:
            continue
        if m or re.search(r"_seed\d+", base):  # ours: another generation, or untagged
            try:
                if now - os.path.getmtime(path) >= min_age_s:
                    os.remove(path)
            except FileNotFoundError:
                pass  # another test removed it first


def make_bag(scenario, seed, duration_s=None, extra=()):
    """Returns (bag path, truth dict) for `rosrun turbine_sim make_bag --scenario S --seed N
    [--duration-s T] [extra...]` (the cache name says the duration, the extra arguments and the
    generator's fingerprint)."""
    os.makedirs(BAG_DIR, exist_ok=True)
    # a scenario file (path) is cached under its base name, never beside the file
    name = os.path.splitext(os.path.basename(scenario))[0]
    tag = (f"_d{duration_s:g}" if duration_s else "") + "".join(
        "_" + a.strip("-/").replace("/", "_") for a in extra)
    if os.path.isfile(scenario):  # a file outside the scenario folder: its content is in the name
        with open(scenario, "rb") as f:
            tag += "_s" + hashlib.sha256(f.read()).hexdigest()[:6]
    bag = cache_path(f"{name}_seed{seed}{tag}")
    truth = bag[:-4] + ".truth.yaml"
    if not (os.path.exists(bag) and os.path.exists(truth)):
        drop_other_generations()
        cmd = ["rosrun", "turbine_sim", "make_bag", "--scenario", scenario, "--out", bag + ".tmp.bag",
               "--seed", str(seed), *(["--duration-s", str(duration_s)] if duration_s else []), *extra]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        os.replace(bag + ".tmp.bag", bag)
        os.replace(bag + ".tmp.truth.yaml", truth)
    with open(truth) as f:
        return bag, yaml.safe_load(f)
