"""The generate_trajectory command line: exit codes, messages, CSV output."""
import os
import subprocess
import sys

from trajectory_gen import csv_io
from trajectory_gen.cli import main

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "scripts", "generate_trajectory")


def run(args):
    # This package's sources first, then the workspace (turbine_description, param_loader).
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.join(HERE, "..", "src")] + [p for p in [os.environ.get("PYTHONPATH")] if p]))
    return subprocess.run([sys.executable, SCRIPT] + args, capture_output=True, text=True, env=env)


def test_cli_writes_csv(tmp_path):
    out = tmp_path / "traj.csv"
    r = run(["--hub-height", "45", "--rotor-radius", "30", "--safe-distance", "15", "--out",
             str(out)])
    assert r.returncode == 0, r.stderr
    assert "radial coverage" in r.stdout and "safety:" in r.stdout
    c = csv_io.read_csv(out)
    assert len(c["t_x"]) > 100 and c["station_id"].max() >= 11


def test_cli_rejects_infeasible(tmp_path):
    out = tmp_path / "traj.csv"
    r = run(["--safe-distance", "0.5", "--out", str(out)])
    assert r.returncode == 2
    assert "smaller than the disc half width" in r.stderr
    assert not out.exists()
    r = run(["--overlap", "1.5", "--camera-hfov-deg", "200", "--out", str(out)])
    assert r.returncode == 2 and "overlap" in r.stderr and "camera_hfov_deg" in r.stderr
    r = run(["--hub-height", "abc", "--out", str(out)])
    assert r.returncode == 2 and "argument --hub-height: 'abc': not a number" in r.stderr


def test_cli_world_pose_and_plot(tmp_path):
    out, png = tmp_path / "w.csv", tmp_path / "w.png"
    assert main(["--turbine-pose", "10", "20", "0", "1.0", "--out", str(out), "--plot",
                 str(png)]) == 0
    assert out.stat().st_size > 0 and png.stat().st_size > 10000


def test_cli_strict_numbers_and_unwritable_output(tmp_path):
    """CLI hygiene (issue 11): no partial parse, no NaN/inf, an unwritable output is one line and
    exit 2, never a traceback; nothing is written on any of these."""
    out = tmp_path / "traj.csv"
    for args, msg in (
            (["--turbine-pose", "nan", "0", "0", "0"], "'nan': not a number"),
            (["--turbine-pose", "0", "inf", "0", "0"], "'inf': not a number"),
            (["--turbine-pose", "0", "0", "1e999", "0"], "'1e999': not a finite number"),
            (["--v-max", "5x"], "'5x': not a number"),
            (["--v-max", " 2"], "' 2': not a number"),
            (["--hub-height", "2abc"], "'2abc': not a number"),
            (["--blades", "3.0"], "'3.0': not an integer"),
            (["--blades", "1_0"], "'1_0': not an integer"),
            (["--v-max", "-1"], "v_max"),  # parsed, then refused as infeasible
    ):
        r = run(args + ["--out", str(out)])
        assert r.returncode == 2, (args, r.returncode, r.stderr)
        assert msg in r.stderr, (args, r.stderr)
        assert "Traceback" not in r.stderr, r.stderr
        assert not out.exists(), args
    for flag in ("--out", "--plot"):
        bad = str(tmp_path / "no_such_dir" / "x")
        args = ["--out", bad] if flag == "--out" else ["--out", str(out), "--plot", bad]
        r = run(args)
        assert r.returncode == 2, (flag, r.returncode, r.stderr)
        assert r.stderr.strip().splitlines() == [
            f"generate_trajectory: cannot write {flag} '{bad}': No such file or directory"], r.stderr
        assert not out.exists()
    r = run(["--out", str(tmp_path)])  # a directory
    assert r.returncode == 2 and "is a directory" in r.stderr and "Traceback" not in r.stderr


def test_cli_defaults_are_the_yaml_files(tmp_path):
    """Defaults once: the flags default to trajectory_gen's config/trajectory.yaml (inspection)
    and turbine_description's default turbine, the files the nodes load."""
    import yaml
    from trajectory_gen.cli import build_parser, default_turbine_file
    a = build_parser(["--out", "x.csv"]).parse_args(["--out", "x.csv"])
    cfg = yaml.safe_load(open(os.path.join(HERE, "..", "config", "trajectory.yaml")))["inspection"]
    for k, v in cfg.items():
        assert getattr(a, k) == v, (k, getattr(a, k), v)
    turbine = yaml.safe_load(open(default_turbine_file()))
    assert (a.hub_height, a.rotor_radius, a.file_dimensions["blades"]) == (
        turbine["hub_height"], turbine["rotor_radius"], turbine["blades"])


def test_cli_turbine_file_and_its_refusal(tmp_path):
    import yaml
    from trajectory_gen.cli import default_turbine_file
    d = yaml.safe_load(open(default_turbine_file()))
    d.update(hub_height=80.0, rotor_radius=45.0)
    big = tmp_path / "big.yaml"
    big.write_text(yaml.safe_dump(d))
    out = tmp_path / "t.csv"
    r = run(["--turbine-file", str(big), "--out", str(out)])
    assert r.returncode == 0, r.stderr
    assert csv_io.read_csv(str(out))["t_z"].max() > 80.0  # the above line of the 80 m hub
    d["rotor_tilt_deg"] = 20.0
    big.write_text(yaml.safe_dump(d))
    r = run(["--turbine-file", str(big), "--out", str(tmp_path / "u.csv")])
    assert r.returncode == 2 and "rotor_tilt_deg (20 deg) must be in [0, 15] deg" in r.stderr, \
        r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
    assert not (tmp_path / "u.csv").exists()
