"""CLI hygiene of the stack's C++ command-line tools (issue 11), on the built binaries in devel/:
every number is parsed whole and must be finite and in range, an output that cannot be written
is found before any work, and every such problem is one clear line on stderr with exit status 2,
never an abort ("terminate called ...") or a traceback; nothing is left behind.

(generate_trajectory: trajectory_gen/test/test_cli.py; fw_sim: firmware/test/sim/test_fw_sim.py;
sample_model: models/test/test_models.py.)
"""
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEVEL_LIB = ROOT / "devel" / "lib"


def binary(pkg, name):
    path = DEVEL_LIB / pkg / name
    if not path.is_file():
        pytest.fail(f"{path} not built (scripts/build.sh)")
    return str(path)


def run(cmd, timeout=120):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


def assert_clean_refusal(proc, fragment, what):
    err = proc.stderr
    assert proc.returncode == 2, (what, proc.returncode, err)
    assert fragment in err, (what, err)
    for bad in ("terminate called", "Traceback", "Aborted", "what():"):
        assert bad not in err, (what, err)
    # the first line says what is wrong; a usage text may follow
    assert fragment in err.strip().splitlines()[0], (what, err)


BAD_NUMBERS = ["5x", "2abc", " 5", "nan", "inf", "-inf", "1e999", ""]


@pytest.fixture
def nodir(tmp_path):
    return str(tmp_path / "no_such_dir" / "out")


# ------------------------------------------------------------------------------------ make_bag
def test_make_bag(tmp_path, nodir):
    exe = binary("turbine_sim", "make_bag")
    out = tmp_path / "a.bag"
    base = [exe, "--scenario", "paper_os1_64", "--out", str(out)]
    for v in BAD_NUMBERS:
        assert_clean_refusal(run(base + ["--duration-s", v]), "--duration-s '%s'" % v, v)
        assert_clean_refusal(run(base + ["--seed", v]), "--seed '%s'" % v, v)
    for v in ("-1", "0"):
        assert_clean_refusal(run(base + ["--duration-s", v]), "must be in (0, inf]", v)
    assert_clean_refusal(run(base + ["--seed", "-2"]), "--seed '-2': must be in [0,", "seed")
    assert_clean_refusal(run(base + ["--seed", "2.0"]), "not an integer", "seed 2.0")
    assert_clean_refusal(run(base + ["--compression", "zip"]), "must be one of {lz4, bz2, none}",
                         "compression")
    assert_clean_refusal(run(base + ["--seed"]), "--seed needs a value", "missing value")
    assert_clean_refusal(run(base + ["--bogus", "1"]), "unknown argument '--bogus'", "unknown")
    assert_clean_refusal(run([exe, "--out", str(out)]), "--scenario and --out are required", "req")
    assert_clean_refusal(run([exe, "--scenario", "paper_os1_64", "--out", nodir]),
                         "cannot write --out '%s'" % nodir, "unwritable")
    assert_clean_refusal(run([exe, "--scenario", "paper_os1_64", "--out", str(tmp_path)]),
                         "is a directory", "directory")
    assert not out.exists() and not (tmp_path / "a.truth.yaml").exists()
    # and a good command line still works (3 scans)
    ok = run(base + ["--duration-s", "0.3", "--seed", "7", "--compression", "none"])
    assert ok.returncode == 0, ok.stderr
    assert out.is_file() and (tmp_path / "a.truth.yaml").is_file()


# ------------------------------------------------------------------------ make_rangefinder_stream
def test_make_rangefinder_stream(tmp_path, nodir):
    exe = binary("turbine_sim", "make_rangefinder_stream")
    out = tmp_path / "a.bin"
    base = [exe, "--distance-m", "20", "--radial-m", "10", "--rpm", "15", "--duration-s", "1",
            "--out", str(out)]
    for flag in ("--distance-m", "--radial-m", "--rpm", "--duration-s", "--rate-hz",
                 "--aim-angle-deg", "--corrupt-prob"):
        for v in ("5x", "nan", "inf", " 1"):
            assert_clean_refusal(run(base + [flag, v]), "%s '%s'" % (flag, v), (flag, v))
    for flag, v in (("--duration-s", "-1"), ("--rate-hz", "0"), ("--corrupt-prob", "1"),
                    ("--distance-m", "0"), ("--rpm", "-3")):
        assert_clean_refusal(run(base + [flag, v]), "%s '%s': must be in" % (flag, v), (flag, v))
    assert_clean_refusal(run(base + ["--seed", "-3"]), "--seed '-3': must be in", "seed")
    assert_clean_refusal(run(base + ["--seed", "1.5"]), "--seed '1.5': not an integer", "seed")
    assert_clean_refusal(run(base + ["--csv", nodir]), "cannot write --csv", "csv")
    assert_clean_refusal(run(base[:-2] + ["--out", nodir]), "cannot write --out", "out")
    assert not out.exists()
    ok = run(base + ["--csv", str(tmp_path / "a.csv")])
    assert ok.returncode == 0, ok.stderr
    assert out.stat().st_size > 0


# ---------------------------------------------------------------------------------- bench_scan
def test_bench_scan():
    exe = binary("turbine_sim", "bench_scan")
    for v in ("5x", "0", "-1", "2.5", "nan"):
        assert_clean_refusal(run([exe, "--scans", v]), "--scans '%s'" % v, v)
    assert_clean_refusal(run([exe, "--bogus", "1"]), "unknown argument '--bogus'", "unknown")


# ----------------------------------------------------------------------------------- match_bag
def test_match_bag_arguments(tmp_path, nodir):
    exe = binary("turbine_matching", "match_bag")
    bag = str(tmp_path / "none.bag")
    for v in ("2abc", "0", "-5", "1e3", "nan"):
        assert_clean_refusal(run([exe, "--bag", bag, "--max-scans", v]), "--max-scans '%s'" % v, v)
    assert_clean_refusal(run([exe, "--bag", bag, "--json", nodir]), "cannot write --json", "json")
    assert_clean_refusal(run([exe]), "--bag is required", "bag")
    assert_clean_refusal(run([exe, "--bag", bag, "--bogus"]), "unknown argument '--bogus'", "unk")
    assert_clean_refusal(run([exe, "--bag"]), "--bag needs a value", "missing")


# ------------------------------------------------- match_bag, rotor_bag, bench_stages: the config
MATCHING_YAML = ROOT / "turbine_matching" / "config" / "matching.yaml"
BAD_CONFIGS = [  # (what, edit of config/matching.yaml, the key named in the one line)
    ("typo", ("    leaf_size_m: 0.5 ", "    leaf_sise_m: 0.5 "),
     "map_builder/map/leaf_sise_m: unknown parameter"),
    ("typo (nodelet-only key)", ("  tf_timeout_s: 0.05 ", "  tf_timeout: 0.05 "),
     "map_builder/tf_timeout: unknown parameter"),
    ("missing", ("    stale_after_s: 3.0 ", "    #stale_after_s: 3.0 "),
     "matcher/states/stale_after_s: required parameter missing"),
    ("wrong type (string)", ("  min_points: 50 ", "  min_points: fifty "),
     "clusterer/clustering/min_points = fifty: wrong type"),
    ("wrong type (float for int)", ("    iterations: 200 ", "    iterations: 200.5 "),
     "ground_filter/ground/iterations = 200.5"),
    ("wrong type (quoted number)", ("  tolerance_m: 1.5 ", "  tolerance_m: '1.5' "),
     "clusterer/clustering/tolerance_m = 1.5: wrong type: string"),
    ("not finite", ("    max_range_m: 120.0 ", "    max_range_m: .nan "),
     "map_builder/filter/max_range_m"),
    ("wrong type (bool)", ("  deskew: true ", "  deskew: 1 "), "map_builder/deskew = 1: wrong type"),
]


def bad_config(tmp_path, edit):
    text = MATCHING_YAML.read_text()
    old, new = edit
    assert text.count(old) == 1, old
    path = tmp_path / "bad.yaml"
    path.write_text(text.replace(old, new))
    return str(path)


@pytest.mark.parametrize("tool", ["match_bag", "rotor_bag", "bench_stages"])
def test_offline_tools_refuse_a_bad_config(tmp_path, tool):
    """The tools' YamlSource is the strict loader (param_loader::StrictLoader on the YAML): a
    missing key, a wrong type, a non-finite value or an unknown key is one line naming the
    section and the key, exit 2, before the bag is opened."""
    exe = binary("turbine_matching", tool)
    bag = str(tmp_path / "none.bag")
    for what, edit, fragment in BAD_CONFIGS:
        if tool != "match_bag" and what == "wrong type (bool)":
            continue  # deskew is match_bag's (ignored by name by the others)
        proc = run([exe, "--bag", bag, "--config", bad_config(tmp_path, edit)])
        assert_clean_refusal(proc, fragment, (tool, what))
        assert "bad config" in proc.stderr.splitlines()[0], (tool, what, proc.stderr)
        assert len(proc.stderr.strip().splitlines()) == 1, (tool, what, proc.stderr)
    # the shipped config passes the check (the tool goes on to the missing bag)
    ok = run([exe, "--bag", bag, "--config", str(MATCHING_YAML)])
    assert "bad config" not in ok.stderr, (tool, ok.stderr)
    assert "terminate called" not in ok.stderr, (tool, ok.stderr)


def test_rotor_bag_and_bench_stages_arguments(tmp_path, nodir):
    bag, cfg = str(tmp_path / "none.bag"), str(MATCHING_YAML)
    exe = binary("turbine_matching", "bench_stages")
    for v in ("5x", "0", "-1", "2.5", "nan", " 3"):
        assert_clean_refusal(run([exe, "--bag", bag, "--config", cfg, "--reps", v]),
                             "--reps '%s'" % v, v)
    assert_clean_refusal(run([exe, "--bag", bag]), "--bag and --config are required", "req")
    assert_clean_refusal(run([exe, "--bag", bag, "--config", cfg, "--bogus", "1"]),
                         "unknown argument '--bogus'", "unknown")
    assert_clean_refusal(run([exe, "--bag", bag, "--config", str(tmp_path / "no.yaml")]),
                         "cannot read --config", "config")
    exe = binary("turbine_matching", "rotor_bag")
    assert_clean_refusal(run([exe, "--bag", bag, "--config", cfg, "--json", nodir]),
                         "cannot write --json", "json")
    assert_clean_refusal(run([exe, "--bag", bag, "--config", cfg, "--pose", "best"]),
                         "--pose 'best': must be one of {matched, apparent, true}", "pose")
    assert_clean_refusal(run([exe, "--config", cfg]), "--bag and --config are required", "req")
    assert_clean_refusal(run([exe, "--bag", bag, "--config", cfg, "--bogus"]),
                         "unknown argument '--bogus'", "unknown")


# ------------------------------------------------------------------------------------- fw_host
def test_fw_host(tmp_path, nodir):
    exe = binary("turbine_inspection", "fw_host")
    stream = tmp_path / "in.bin"
    stream.write_bytes(b"\x59\x59" + bytes(7))
    base = [exe, "--uart1-in", str(stream), "--duration-s", "0.1"]
    for flag in ("--duration-s", "--uart1-rate-hz", "--uart1-start-s", "--uart1-chunk"):
        for v in ("5x", "nan", "inf", "1e999", " 1", "-1"):
            assert_clean_refusal(run(base + [flag, v]), "bad value for " + flag, (flag, v))
    assert_clean_refusal(run(base + ["--uart1-chunk", "2.5"]), "bad value for --uart1-chunk", "c")
    for flag in ("--uart0-out", "--pin8-csv"):
        assert_clean_refusal(run(base + [flag, nodir]), "fw_host: cannot write '%s'" % nodir, flag)
    ok = run(base + ["--uart0-out", str(tmp_path / "out.txt")])
    assert ok.returncode == 0, ok.stderr


# ----------------------------------------------------------------------------- clock_benchmark
def test_clock_benchmark():
    exe = binary("camera_trigger", "clock_benchmark")
    for args, fragment in ((["5x"], "runs '5x': not an integer"), (["0"], "runs '0': must be in"),
                           (["1", "nan"], "up_jitter_mean_ms 'nan'"),
                           (["1", "-4"], "up_jitter_mean_ms '-4': must be in"),
                           (["1", "4", "inf"], "down_jitter_mean_ms 'inf'"),
                           (["1", "4", "4", "9"], "too many arguments")):
        assert_clean_refusal(run([exe] + args), fragment, args)
    ok = run([exe, "1", "4", "4"])
    assert ok.returncode == 0, ok.stderr


# ------------------------------------------------------------------------ Python tools, scripts/
PY = "/usr/bin/python3"


def assert_one_line_refusal(proc, fragment, what, code=2):
    assert proc.returncode == code, (what, proc.returncode, proc.stderr)
    assert fragment in proc.stderr, (what, proc.stderr)
    assert "Traceback" not in proc.stderr, (what, proc.stderr)


def test_render_bag(tmp_path, nodir):
    script = str(ROOT / "turbine_sim" / "scripts" / "render_bag.py")
    bag = str(tmp_path / "none.bag")
    out = str(tmp_path / "a.png")
    for flag in ("--every", "--max-points", "--dpi"):
        for v in ("5x", "2.0", " 5", "1_0"):
            assert_one_line_refusal(run([PY, script, bag, "--out", out, flag, v]),
                                    "render_bag: argument %s: %r: not an integer" % (flag, v),
                                    (flag, v))
        for v in ("0", "-1"):
            assert_one_line_refusal(run([PY, script, bag, "--out", out, flag, v]),
                                    "render_bag: argument %s: %r: must be in [1, inf)" % (flag, v),
                                    (flag, v))
    assert_one_line_refusal(run([PY, script, bag, "--out", nodir]), "cannot write --out", "out")
    assert_one_line_refusal(run([PY, script, bag, "--out", out]), "cannot read", "bag", code=1)
    assert not (tmp_path / "a.png").exists()


def test_static_checks_unwritable_results(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run([PY, str(ROOT / "scripts" / "static_checks.py"), "--results",
                str(blocker / "sub")])
    assert_one_line_refusal(proc, "cannot write --results", "static_checks")


def test_demo_unwritable_output(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    proc = run(["bash", str(ROOT / "scripts" / "demo.sh"), str(blocker / "out")])
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip() == "demo.sh: cannot write the output folder %s" % (blocker / "out")


def test_test_summary_usage(tmp_path):
    script = str(ROOT / "scripts" / "test_summary.py")
    assert_one_line_refusal(run([PY, script]), "usage: test_summary.py RESULTS_DIR", "usage")
    assert_one_line_refusal(run([PY, script, str(tmp_path / "none")]), "no results folder",
                            "missing", code=1)


def test_bag_tools(tmp_path):
    script = str(ROOT / "turbine_sim" / "scripts" / "bag_tools.py")
    assert_one_line_refusal(run([PY, script]), "usage: bag_tools.py FILE.bag", "usage")
    assert_one_line_refusal(run([PY, script, str(tmp_path / "none.bag")]), "cannot read", "bag",
                            code=1)


# ------------------------------------- Python benchmark scripts (param_loader.cli: strict types)
BAD_INTS = ["5x", " 5", "1_0", "2.0", "nan", "inf", ""]
BAD_FLOATS = ["5x", " 1", "1_0", "nan", "inf", "-inf", "1e999", ""]


def test_benchmark_py(tmp_path):
    script = str(ROOT / "turbine_matching" / "scripts" / "benchmark.py")
    bags = str(tmp_path / "bags")
    for v in BAD_INTS + ["0", "-3"]:
        p = run([PY, script, "--bags", bags, "--naive-scans=" + v])
        assert_one_line_refusal(p, "argument --naive-scans: %r" % v, v)
        assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    for v in (",", "a,,b", "", "vlp16, clutter_mast"):
        assert_one_line_refusal(run([PY, script, "--bags", bags, "--scenarios=" + v]),
                                "argument --scenarios", v)
    assert not (tmp_path / "bags").exists()  # refused before any work
    blocker = tmp_path / "file"
    blocker.write_text("x")
    p = run([PY, script, "--bags", str(blocker / "bags"), "--no-stages"])
    assert_one_line_refusal(p, "benchmark.py: cannot write --bags", "bags")
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr


def test_rotor_accuracy_py(tmp_path):
    script = str(ROOT / "turbine_matching" / "tools" / "rotor_accuracy.py")
    for v in BAD_INTS + ["-1"]:
        assert_one_line_refusal(run([PY, script, "--seed=" + v]), "argument --seed: %r" % v, v)
    assert_one_line_refusal(run([PY, script, "--pose", "best"]), "argument --pose", "pose")
    blocker = tmp_path / "file"
    blocker.write_text("x")
    import os
    env = dict(os.environ, TURBINE_TEST_BAGS=str(blocker / "bags"))
    p = subprocess.run([PY, script, "paper_os1_64"], capture_output=True, text=True, env=env,
                       timeout=120)
    assert_one_line_refusal(p, "rotor_accuracy.py: cannot write TURBINE_TEST_BAGS", "bags")


def test_measure_latency_py(tmp_path):
    script = str(ROOT / "firmware" / "scripts" / "measure_latency.py")
    for v in BAD_INTS + ["0", "-1"]:
        assert_one_line_refusal(run([PY, script, "--passes=" + v]), "argument --passes: %r" % v, v)
    for v in BAD_FLOATS + ["0", "-0.5"]:
        assert_one_line_refusal(run([PY, script, "--period-s=" + v]),
                                "argument --period-s: %r" % v, v)
    assert_one_line_refusal(run([PY, script, "--build-dir", str(tmp_path)]),
                            "no fw_sim in --build-dir", "build dir", code=1)


def test_benchmark_safety_check_takes_no_arguments():
    script = str(ROOT / "trajectory_gen" / "scripts" / "benchmark_safety_check")
    assert_one_line_refusal(run([PY, script, "--reps", "5"]), "takes no arguments", "args")
