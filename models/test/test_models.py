"""Tests of models/: the Blender generator, make_model.sh, sample_model on the OBJ, and the
committed Pometeno Brdo defaults. The Blender tests are skipped (with the reason) when `blender`
is not installed; CI installs it (scripts/install_deps.sh).

Chamfer bound: two independent uniform samplings of the same surface at density rho points/m^2
(spacing s = 1/sqrt(rho)) have a mean nearest-neighbour distance of about s/2 (2-D Poisson process:
E[d] = 1 / (2 sqrt(rho))). The Blender and the directly built meshes are both inscribed
64-gons; they differ by at most the chord sag R (1 - cos(pi/64)) = 3.6 cm at R = 30 m, far below
s = 0.5 m. So the Blender-vs-direct Chamfer must be within 10 % (+1 cm) of the direct-vs-direct
baseline measured in the same run, and below 0.6 s absolutely. A misplaced part (e.g. the disc
0.5 m off along x, or a Y-up axis flip) breaks the bound: test_chamfer_detects_geometry_errors.
"""
import math
import os
import random
import stat
import subprocess
from pathlib import Path

import numpy as np
import pytest

from modeltools import (DEFAULTS, GENERATOR, MAKE_MODEL, MODELS_DIR, PART_LABELS, blender_path,
                        chamfer, expected_boxes, find_sample_model, flags, read_obj, read_pcd,
                        run_blender, surface_areas)

needs_blender = pytest.mark.skipif(
    blender_path() is None,
    reason="blender not installed (sudo apt-get install blender): Blender tests skipped")

DENSITY = 4.0  # points/m^2 -> spacing 0.5 m, the matcher's default spacing
SPACING = 1.0 / math.sqrt(DENSITY)
# A turbine that differs from the defaults in every dimension, so swapped parameters show.
CUSTOM = {"hub_height": 60.0, "rotor_radius": 25.0, "rotor_width": 3.0, "rotor_overhang": 5.0,
          "rotor_tilt_deg": 6.0, "tower_diameter_foot": 5.0, "tower_diameter_top": 3.0,
          "nacelle_length": 8.0, "nacelle_width": 3.0, "nacelle_height": 4.0}


@pytest.fixture(scope="session")
def sample_model():
    path = find_sample_model()
    if path is None:
        pytest.fail("sample_model not found: build turbine_matching (catkin_make) and source "
                    "devel/setup.bash, or set SAMPLE_MODEL=/path/to/sample_model")
    return path


def run_sampler(sample_model, args):
    return subprocess.run([sample_model] + [str(a) for a in args], capture_output=True, text=True,
                          timeout=120)


@pytest.fixture(scope="session")
def custom_obj(tmp_path_factory):
    if blender_path() is None:
        pytest.skip("blender not installed (sudo apt-get install blender)")
    out = tmp_path_factory.mktemp("blender") / "custom.obj"
    proc = run_blender(flags(CUSTOM) + ["--out", out])
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


# ------------------------------------------------------------------ Blender: geometry and frame
@needs_blender
def test_obj_bounding_boxes_match_the_parameters(custom_obj):
    objects = read_obj(custom_obj)
    assert set(objects) == {"tower", "rotor_disc", "nacelle"}
    # Vertices lie on the circles (inscribed 64-gons whose vertices include the 4 axis points).
    for name, (lo, hi) in expected_boxes(CUSTOM).items():
        v = objects[name][0]
        np.testing.assert_allclose(v.min(axis=0), lo, atol=0.01, err_msg=name)
        np.testing.assert_allclose(v.max(axis=0), hi, atol=0.01, err_msg=name)


@needs_blender
def test_obj_frame_is_the_turbine_frame(custom_obj):
    """+x out of the front face: disc at +overhang, nacelle behind it; z up; no Y-up flip."""
    objects = read_obj(custom_obj)
    disc, tower, nacelle = (objects[k][0] for k in ("rotor_disc", "tower", "nacelle"))
    centre = 0.5 * (disc.min(axis=0) + disc.max(axis=0))
    np.testing.assert_allclose(centre, [CUSTOM["rotor_overhang"], 0.0, CUSTOM["hub_height"]],
                               atol=1e-3)
    assert nacelle[:, 0].mean() < 0.0 < centre[0]
    assert tower[:, 2].min() == pytest.approx(0.0, abs=1e-4)  # foot on the ground, z up
    # The rotor axis is the normal of the disc faces: tilted up by rotor_tilt_deg, pointing +x.
    rim = disc - centre
    _, _, vt = np.linalg.svd(rim, full_matrices=False)
    normal = vt[2] * np.sign(vt[2][0])
    t = math.radians(CUSTOM["rotor_tilt_deg"])
    np.testing.assert_allclose(normal, [math.cos(t), 0.0, math.sin(t)], atol=1e-3)


@needs_blender
def test_no_nacelle_and_segments(tmp_path):
    out = tmp_path / "bare.obj"
    proc = run_blender(flags(DEFAULTS, no_nacelle=True) + ["--segments", 16, "--out", out])
    assert proc.returncode == 0, proc.stderr
    objects = read_obj(out)
    assert set(objects) == {"tower", "rotor_disc"}
    assert len(objects["tower"][0]) == 2 * 16
    # The tower still ends at the (absent) nacelle's bottom, as in docs/CONTRACTS.md.
    assert objects["tower"][0][:, 2].max() == pytest.approx(45.0 - 1.75, abs=1e-4)


# ------------------------------------------------------------------ Blender: bad input
BAD_INPUTS = [
    (["--hub-height", "0"], "hub_height (0 m) must be in (0, 300] m"),
    (["--rotor-width", "-2"], "rotor_width (-2 m) must be in (0, 20] m"),
    (["--tower-diameter-top", "nan"], "tower_diameter_top (nan m) must be in (0, 20] m"),
    (["--rotor-radius", "50"], "rotor_radius (50 m) + 2 m must be below hub_height (45 m): "
                               "the blade tips would hit the ground"),
    (["--rotor-overhang", "1.5"], "the disc would cut the tower"),
    (["--tower-diameter-top", "5", "--rotor-overhang", "6"], "must not exceed tower_diameter_foot"),
    (["--rotor-tilt-deg", "45"], "rotor_tilt_deg (45 deg) must be in [0, 15] deg"),
    (["--hub-height", "10", "--rotor-radius", "5", "--nacelle-height", "19"],
     "the tower would be 1 m tall or less"),
    (["--rotor-tilt-deg", "20"], "rotor_tilt_deg (20 deg) must be in [0, 15] deg"),
    (["--segments", "4"], "segments (4) must be in [8, 4096]"),
    (["--hub-height", "abc"], "argument --hub-height: invalid float value: 'abc'"),
]


@pytest.mark.parametrize("extra,message", BAD_INPUTS, ids=[m[:30] for _, m in BAD_INPUTS])
def test_bad_dimensions_exit_nonzero_with_message(tmp_path, extra, message):
    """The script validates before it touches bpy, so the plain python3 run checks every rule fast
    (and without Blender); test_bad_dimensions_through_blender checks the same path in Blender."""
    out = tmp_path / "bad.obj"
    args = flags({k: DEFAULTS[k] for k in ("hub_height", "rotor_radius", "rotor_width")})
    proc = subprocess.run(["/usr/bin/python3", GENERATOR] + args + extra + ["--out", out],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert message in proc.stderr, proc.stderr
    assert not out.exists()


def test_generator_outside_blender_says_so(tmp_path):
    proc = subprocess.run(["/usr/bin/python3", GENERATOR] + flags(DEFAULTS) +
                          ["--out", tmp_path / "a.obj"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "run me inside Blender" in proc.stderr and "apt-get install blender" in proc.stderr


@needs_blender
@pytest.mark.parametrize("extra,message", [BAD_INPUTS[0], BAD_INPUTS[3], BAD_INPUTS[-1]],
                         ids=["zero", "ground", "garbage"])
def test_bad_dimensions_through_blender(tmp_path, extra, message):
    out = tmp_path / "bad.obj"
    args = flags({k: DEFAULTS[k] for k in ("hub_height", "rotor_radius", "rotor_width")})
    proc = run_blender(args + extra + ["--out", out])
    assert proc.returncode == 2
    assert message in proc.stderr, proc.stderr
    assert not out.exists()


@needs_blender
def test_missing_required_flag(tmp_path):
    proc = run_blender(["--hub-height", "45", "--rotor-radius", "30", "--out", tmp_path / "a.obj"])
    assert proc.returncode != 0
    assert "the following arguments are required: --rotor-width" in proc.stderr


@needs_blender
def test_unwritable_output(tmp_path):
    base = flags(DEFAULTS)
    proc = run_blender(base + ["--out", tmp_path / "no" / "such" / "dir" / "a.obj"])
    assert proc.returncode != 0
    assert "does not exist" in proc.stderr, proc.stderr
    proc = run_blender(base + ["--out", tmp_path])
    assert proc.returncode != 0
    assert "is a directory" in proc.stderr, proc.stderr
    if os.geteuid() != 0:  # root may write anywhere
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(stat.S_IRUSR | stat.S_IXUSR)
        proc = run_blender(base + ["--out", ro / "a.obj"])
        assert proc.returncode != 0
        assert "permission denied" in proc.stderr, proc.stderr


# ------------------------------------------------------------------ sampling the Blender OBJ
@needs_blender
def test_sampled_pcd_density_per_part(custom_obj, sample_model, tmp_path):
    out = tmp_path / "custom.pcd"
    proc = run_sampler(sample_model, ["--obj", custom_obj, "--density", DENSITY, "--seed", 5,
                                      "--out", out])
    assert proc.returncode == 0, proc.stderr
    xyz, labels = read_pcd(out)
    areas = surface_areas(CUSTOM, 64)
    total = sum(areas.values())
    assert len(xyz) == round(total * DENSITY)
    for name, area in areas.items():
        n = int(np.sum(labels == PART_LABELS[name]))
        # Multinomial count: 5 sigma of Binomial(N, area/total).
        p = area / total
        sigma = math.sqrt(len(xyz) * p * (1 - p))
        assert abs(n - len(xyz) * p) < 5 * sigma, f"{name}: {n} points on {area:.1f} m^2 (seed 5)"
    # Every point is inside its part's bounding box.
    for name, (lo, hi) in expected_boxes(CUSTOM).items():
        pts = xyz[labels == PART_LABELS[name]]
        assert np.all(pts >= lo - 1e-3) and np.all(pts <= hi + 1e-3), name


@pytest.fixture(scope="session")
def blender_and_direct(sample_model, custom_obj, tmp_path_factory):
    """Clouds: the Blender OBJ sampled (seed 1), the direct C++ mesh sampled with seeds 2 and 3."""
    tmp_path = tmp_path_factory.mktemp("chamfer")
    clouds = []
    for i, (source, seed) in enumerate(zip(("obj", "direct", "direct"), (1, 2, 3))):
        out = tmp_path / f"{source}{i}.pcd"
        args = ["--obj", custom_obj] if source == "obj" else flags(CUSTOM)
        proc = run_sampler(sample_model, args + ["--density", DENSITY, "--seed", seed,
                                                 "--out", out])
        assert proc.returncode == 0, proc.stderr
        clouds.append(read_pcd(out))
    return clouds


@needs_blender
def test_chamfer_blender_vs_direct_is_within_sampling_noise(blender_and_direct):
    (b_xyz, b_lab), (d_xyz, d_lab), (e_xyz, e_lab) = blender_and_direct
    baseline = chamfer(d_xyz, e_xyz)  # same surface, different seeds: pure sampling noise
    got = chamfer(b_xyz, d_xyz)
    print(f"Chamfer blender-vs-direct {got:.4f} m, direct-vs-direct {baseline:.4f} m, "
          f"spacing {SPACING} m (seeds 1, 2, 3)")
    assert baseline < 0.6 * SPACING
    assert got < 1.1 * baseline + 0.01
    assert got < 0.6 * SPACING
    # Per part, with the part labels: the parts are the same, not just the union.
    for name, label in PART_LABELS.items():
        c = chamfer(b_xyz[b_lab == label], d_xyz[d_lab == label])
        c0 = chamfer(e_xyz[e_lab == label], d_xyz[d_lab == label])
        assert c < 1.15 * c0 + 0.01, f"{name}: {c:.4f} m vs baseline {c0:.4f} m"


@needs_blender
def test_chamfer_detects_geometry_errors(blender_and_direct):
    """The bound above is not vacuous: a 0.5 m disc shift or a Y-up flip fail it."""
    (b_xyz, b_lab), (d_xyz, _), (e_xyz, _) = blender_and_direct
    baseline = chamfer(d_xyz, e_xyz)
    shifted = b_xyz.copy()
    shifted[b_lab == PART_LABELS["rotor_disc"], 0] += SPACING
    assert chamfer(shifted, d_xyz) > 1.1 * baseline + 0.01
    y_up = b_xyz[:, [0, 2, 1]] * np.array([1.0, 1.0, -1.0])  # what forward -Z / up Y would give
    assert chamfer(y_up, d_xyz) > 10 * SPACING


# ------------------------------------------------------------------ make_model.sh
@needs_blender
def test_make_model_writes_obj_and_pcd(sample_model, tmp_path):
    env = dict(os.environ, SAMPLE_MODEL=sample_model)
    base = tmp_path / "m"
    proc = subprocess.run(["bash", MAKE_MODEL, base, "--density", "1", "--no-nacelle"],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert set(read_obj(f"{base}.obj")) == {"tower", "rotor_disc"}
    _, labels = read_pcd(f"{base}.pcd")
    assert set(np.unique(labels)) == {0, 1}


@needs_blender
def test_make_model_reports_bad_dimensions(sample_model, tmp_path):
    env = dict(os.environ, SAMPLE_MODEL=sample_model)
    proc = subprocess.run(["bash", MAKE_MODEL, tmp_path / "m", "--rotor-radius", "44"],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 2
    assert "the blade tips would hit the ground" in proc.stderr


def test_make_model_without_blender_says_how_to_install(tmp_path):
    """Simulated machine without Blender: PATH holds every tool of /usr/bin and /bin but blender."""
    fake_bin = tmp_path / "bin"
    fake_bin.mkdir()
    for d in ("/usr/bin", "/bin"):
        for name in os.listdir(d):
            if name != "blender" and not (fake_bin / name).exists():
                (fake_bin / name).symlink_to(os.path.join(d, name))
    env = dict(os.environ, PATH=str(fake_bin))
    proc = subprocess.run([str(fake_bin / "bash"), MAKE_MODEL, tmp_path / "m"],
                          capture_output=True, text=True, env=env, timeout=60)
    assert proc.returncode == 3
    assert "install it with: sudo apt-get install blender" in proc.stderr
    assert not (tmp_path / "m.obj").exists()


# ------------------------------------------------------------------ committed defaults
def test_committed_pcd_is_small_and_dense_as_documented():
    pcd = MODELS_DIR / "pometeno_brdo.pcd"
    assert pcd.stat().st_size < 3 * 1024 * 1024
    xyz, labels = read_pcd(pcd)
    areas = surface_areas(DEFAULTS, 64)
    for name, (lo, hi) in expected_boxes(DEFAULTS).items():
        pts = xyz[labels == PART_LABELS[name]]
        density = len(pts) / areas[name]
        assert abs(density - DENSITY) < 0.1 * DENSITY, f"{name}: {density:.2f} points/m^2"
        assert np.all(pts >= lo - 1e-3) and np.all(pts <= hi + 1e-3), name


def test_committed_pcd_is_regenerated_by_the_documented_command(sample_model, tmp_path):
    """make_model.sh samples with --density 4 --seed 1: the same bytes as the committed PCD."""
    out = tmp_path / "again.pcd"
    proc = run_sampler(sample_model, ["--obj", MODELS_DIR / "pometeno_brdo.obj", "--density",
                                      DENSITY, "--seed", 1, "--out", out])
    assert proc.returncode == 0, proc.stderr
    assert out.read_bytes() == (MODELS_DIR / "pometeno_brdo.pcd").read_bytes()


@needs_blender
def test_committed_obj_is_regenerated_by_the_documented_command(tmp_path):
    out = tmp_path / "again.obj"
    proc = run_blender(flags({k: DEFAULTS[k] for k in ("hub_height", "rotor_radius",
                                                       "rotor_width")}) + ["--out", out])
    assert proc.returncode == 0, proc.stderr

    def body(path):  # without the "# Blender x.y" header comments
        return [l for l in Path(path).read_text().splitlines() if not l.startswith("#")]
    assert body(out) == body(MODELS_DIR / "pometeno_brdo.obj")


# ------------------------------------------------------------------ sample_model bad input
@pytest.mark.parametrize("args,message,code", [
    (["--obj", "/no/such.obj", "--density", "1"], "cannot open OBJ file '/no/such.obj'", 2),
    (["--hub-height", "45", "--rotor-radius", "50", "--rotor-width", "2", "--density", "1"],
     "the blade tips would hit the ground", 2),  # turbine_description's message
    (["--obj", "X.obj", "--density", "0"], "--density must be > 0", 2),
    (["--obj", "X.obj", "--density", "nan"], "--density expects a finite number, got 'nan'", 2),
    (["--obj", "X.obj"], "--density PTS_PER_M2 is required", 2),
    (["--obj", "X.obj", "--hub-height", "45", "--density", "1"], "not both", 2),
    (["--hub-height", "45", "--density", "1"], "at least --hub-height, --rotor-radius", 2),
    (["--bogus", "1"], "unknown option '--bogus'", 2),
    (["--matching-model", "-1"], "--matching-model must be > 0 m", 2),
    (["--obj", "X.obj", "--density", " 1"], "--density expects a finite number, got ' 1'", 2),
    (["--obj", "X.obj", "--density", "1x"], "--density expects a finite number, got '1x'", 2),
    (["--obj", "X.obj", "--density", "1", "--seed", "2.0"], "--seed expects an integer", 2),
])
def test_sample_model_bad_input(sample_model, tmp_path, args, message, code):
    proc = run_sampler(sample_model, args + ["--out", tmp_path / "a.pcd"])
    assert proc.returncode == code
    assert message in proc.stderr, proc.stderr


def test_sample_model_garbage_obj_and_unwritable_out(sample_model, tmp_path):
    garbage = tmp_path / "garbage.obj"
    noise = random.Random(0).randbytes(2048)  # fixed seed 0
    garbage.write_bytes(b"x " + noise.replace(b"\n", b" ") + b"\nf 1 2 3\n")
    proc = run_sampler(sample_model, ["--obj", garbage, "--density", 1, "--out", tmp_path / "a"])
    assert proc.returncode == 2
    assert "out of range" in proc.stderr or "has no faces" in proc.stderr, proc.stderr
    proc = run_sampler(sample_model, ["--obj", MODELS_DIR / "pometeno_brdo.obj", "--density", 1,
                                      "--out", tmp_path / "no" / "dir" / "a.pcd"])
    assert proc.returncode == 2  # CLI hygiene (issue 11): an unwritable output is exit 2
    assert "cannot write" in proc.stderr


def test_sample_model_zero_area_leaves_no_file(sample_model, tmp_path):
    flat = tmp_path / "flat.obj"
    flat.write_text("o tower\nv 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")
    out = tmp_path / "a.pcd"
    proc = run_sampler(sample_model, ["--obj", flat, "--density", 10, "--out", out])
    assert proc.returncode == 2
    assert "gives no points" in proc.stderr
    assert not out.exists()


def test_matching_model_mode_writes_a_labelled_volume(sample_model, tmp_path):
    out = tmp_path / "mm.pcd"
    proc = run_sampler(sample_model, ["--matching-model", 0.5, "--out", out])
    assert proc.returncode == 0, proc.stderr
    assert "build time" in proc.stdout
    xyz, labels = read_pcd(out)
    assert set(np.unique(labels)) == {0, 1, 2}
    t = math.radians(DEFAULTS["rotor_tilt_deg"])
    axis = np.array([math.cos(t), 0.0, math.sin(t)])
    along = (xyz[labels == 1] - [DEFAULTS["rotor_overhang"], 0, DEFAULTS["hub_height"]]) @ axis
    assert len(np.unique(np.round(along, 3))) == 5  # layers across the 2 m width at 0.5 m
