"""Every package README's parameter table against the package's YAML (docs/CONTRACTS.md 8.1:
defaults live once, in config/*.yaml with the unit in a comment; the README documents them).

A parameter table is a Markdown table whose header has `default` and a first column `name` or
`parameter` (turbine_sim's scenario-file table, `key`, documents the scenario schema, not a node).
Each row names one or more keys (`a`, `b`; `group/{a, b}`; a later name relative to the first's
group: `map_builder/filter/min_range_m`, `max_range_m`) and their default(s). The test fails when
  - a row names a key that no YAML of the package holds (a renamed or removed key),
  - a row's default differs from the YAML's value,
  - a row's unit (the `unit` column, or the first word of `unit / meaning` when it is a unit)
    differs from the unit the YAML's comment gives,
  - a YAML key is in no row of the README (an undocumented parameter).
Every mismatch is listed with the README line and the YAML value.
"""
import math
import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]

# package -> its YAML files whose keys the README documents (every key of each)
PACKAGES = {
    "camera_trigger": ["config/trigger_bridge.yaml", "config/image_tagger.yaml"],
    "trajectory_gen": ["config/trajectory.yaml"],
    "turbine_inspection": ["config/executive.yaml", "config/mission.yaml", "config/uav_sim.yaml"],
    "turbine_matching": ["config/matching.yaml", "config/odometry_to_tf.yaml"],
    "turbine_sim": ["config/sim_node.yaml"],
}
UNITS = {"m", "s", "deg", "rad", "Hz", "m/s", "m/s^2", "m^2", "ms", "mm", "px", "rpm", "rad/s",
         "bit/s", "ppm", "m/s2", "deg/s", "rev/min", "kB", "MB", "B", "%"}


def yaml_leaves(path, with_comments=False):
    """{key: (value, unit or None)} of a YAML file; the unit is the first word of the line's
    comment when it is a unit. with_comments: {key: (value, unit, comment text)}."""
    text = path.read_text()
    data = yaml.safe_load(text) or {}
    comments = {}
    stack = []  # (indent, key)
    for line in text.splitlines():
        m = re.match(r"^(\s*)([A-Za-z0-9_]+):(.*)$", line)
        if not m:
            continue
        indent = len(m.group(1))
        while stack and stack[-1][0] >= indent:
            stack.pop()
        stack.append((indent, m.group(2)))
        key = "/".join(k for _, k in stack)
        rest = m.group(3)
        c = re.search(r"\s#\s*(.*)$", rest)
        if c:
            word = re.split(r"[\s,(]", c.group(1).strip(), 1)[0]
            comments[key] = (word if word in UNITS else None, c.group(1).strip())
    out = {}

    def walk(v, prefix):
        if isinstance(v, dict) and v:
            for k, x in v.items():
                walk(x, f"{prefix}/{k}" if prefix else str(k))
        else:
            unit, comment = comments.get(prefix, (None, ""))
            out[prefix] = (v, unit, comment) if with_comments else (v, unit)
    walk(data, "")
    return out


def expand_names(cell):
    """`a`, `b` / `g/{a, b}` / `a` ... -> [names]"""
    names = []
    for tok in re.findall(r"`([^`]+)`", cell):
        m = re.match(r"^(.*)\{([^}]*)\}(.*)$", tok)
        if m:
            names += [m.group(1) + p.strip() + m.group(3) for p in m.group(2).split(",")]
        else:
            names.append(tok.strip())
    return [n.lstrip("~") for n in names]


def resolve(names, leaves):
    """A later name of a row that is no key is read relative to the first name's groups."""
    out = []
    for k, n in enumerate(names):
        if k and n not in leaves:
            parts = names[0].split("/")[:-1]
            for depth in range(len(parts), 0, -1):
                cand = "/".join(parts[:depth] + [n])
                if cand in leaves:
                    n = cand
                    break
        out.append(n)
    return out


def split_defaults(cell, n):
    """One default text per name: a list ([0, 0, 0]) is one value; several names take
    comma- (or ' / '-) separated defaults, or all the one given. A note in parentheses after a
    default is not part of it; a default that is only a note (e.g. '(10 topics)') is None."""
    cell = cell.strip()
    parts = [cell]
    if n > 1:
        for sep in (r",(?![^\[(]*[\])])", r"\s/\s"):
            cand = [p.strip() for p in re.split(sep, cell)]
            if len(cand) == n:
                parts = cand
                break
    parts = parts if len(parts) == n else [cell] * n
    out = []
    for p in parts:
        if p.startswith("("):
            out.append(None)
            continue
        out.append(re.sub(r"\s+\(.*\)$", "", p).strip())
    return out


def same_value(text, value):
    t = text.strip().strip("`").strip()
    if isinstance(value, bool):
        return t.lower() == str(value).lower()
    if isinstance(value, (int, float)):
        try:
            return math.isclose(float(t), float(value), rel_tol=1e-9, abs_tol=1e-12)
        except ValueError:
            return False
    if isinstance(value, list):
        try:
            got = yaml.safe_load(t)
        except yaml.YAMLError:
            return False
        return isinstance(got, list) and len(got) == len(value) and all(
            same_value(str(g), v) for g, v in zip(got, value))
    if isinstance(value, str):
        return t.strip("'\"") == value or (value == "" and t in ('""', "''", "(empty)", ""))
    return False


def tables(readme):
    """[(line number, header cells, [(line number, cells)])] of the parameter tables."""
    lines = readme.read_text().splitlines()
    out, i = [], 0
    while i < len(lines):
        cells = [c.strip().lower() for c in lines[i].strip().strip("|").split("|")]
        if lines[i].startswith("|") and "default" in cells and cells[0] in ("name", "parameter"):
            rows, j = [], i + 2
            while j < len(lines) and lines[j].startswith("|"):
                rows.append((j + 1, [c.strip() for c in lines[j].strip().strip("|").split("|")]))
                j += 1
            out.append((i + 1, cells, rows))
            i = j
        else:
            i += 1
    return out


def check_package(pkg):
    """Every mismatch between the package README's parameter tables and its YAML files. Each
    table documents one YAML (the one most of its names are keys of)."""
    files = {rel: yaml_leaves(ROOT / pkg / rel) for rel in PACKAGES[pkg]}
    readme = ROOT / pkg / "README.md"
    problems, documented = [], {rel: set() for rel in files}
    for tline, header, rows in tables(readme):
        def hits(rel):
            return sum(n in files[rel] for _, c in rows for n in resolve(expand_names(c[0]),
                                                                          files[rel]))
        rel = max(files, key=hits)
        if hits(rel) == 0:
            continue  # a table of something else (launch args, CLI options)
        leaves = files[rel]
        di = header.index("default")
        ui = header.index("unit") if "unit" in header else (
            header.index("unit / meaning") if "unit / meaning" in header else None)
        separate_unit = "unit" in header
        for ln, cells in rows:
            if len(cells) <= di:
                continue
            names = resolve(expand_names(cells[0]), leaves)
            if not names or not all(n in leaves for n in names):
                missing = [n for n in names if n not in leaves]
                problems.append(f"README.md:{ln}: {', '.join(missing) or cells[0]}: no such key in "
                                f"{rel} (the table at line {tline} documents it)")
                continue
            defaults = split_defaults(cells[di], len(names))
            unit_text = None
            if ui is not None and ui < len(cells):
                word = cells[ui].strip() if separate_unit else re.split(r"[\s,(]", cells[ui].strip(), 1)[0]
                unit_text = word if word in UNITS else ("" if separate_unit and not word else None)
            for name, d in zip(names, defaults):
                documented[rel].add(name)
                value, unit = leaves[name]
                if d is not None and not same_value(d, value):
                    problems.append(f"README.md:{ln}: {name}: default {d!r} but {rel} has "
                                    f"{value!r}")
                # a unit is compared on one-key rows (a row of several keys may list several units)
                if len(names) == 1 and unit is not None and unit_text is not None and \
                        unit_text != unit:
                    problems.append(f"README.md:{ln}: {name}: unit {unit_text or '(none)'!r} but "
                                    f"{rel}'s comment says {unit!r}")
    for rel, leaves in files.items():
        undocumented = sorted(set(leaves) - documented[rel])
        if undocumented:
            problems.append(f"keys of {rel} in no README row: " + ", ".join(undocumented))
    return problems


@pytest.mark.parametrize("pkg", sorted(PACKAGES))
def test_readme_parameter_table_matches_the_yaml(pkg):
    problems = check_package(pkg)
    assert not problems, f"{pkg}: {len(problems)} mismatches:\n  " + "\n  ".join(problems)


def test_the_check_sees_a_wrong_default_a_wrong_unit_and_a_missing_row(tmp_path, monkeypatch):
    """The checker itself: a README that disagrees with its YAML is refused, naming why."""
    pkg = tmp_path / "pkg"
    (pkg / "config").mkdir(parents=True)
    (pkg / "config" / "p.yaml").write_text(
        "rate_hz: 10.0   # Hz, how often\nlimit_m: 2.0   # m, how far\ngroup:\n  n: 3\n"
        "undocumented_s: 1.0  # s\n")
    (pkg / "README.md").write_text(
        "| name | type | default | unit / meaning |\n|---|---|---|---|\n"
        "| `rate_hz` | double | 5.0 | Hz, how often |\n| `limit_m` | double | 2.0 | s, how far |\n"
        "| `group/{n}` | int | 3 | count |\n| `gone_key` | int | 1 | removed |\n")
    monkeypatch.setattr(__import__(__name__), "ROOT", tmp_path)
    monkeypatch.setitem(PACKAGES, "pkg", ["config/p.yaml"])
    problems = "\n".join(check_package("pkg"))
    assert "rate_hz: default '5.0' but config/p.yaml has 10.0" in problems, problems
    assert "limit_m: unit 's' but config/p.yaml's comment says 'm'" in problems, problems
    assert "gone_key: no such key" in problems, problems
    assert "keys of config/p.yaml in no README row: undocumented_s" in problems, problems
    assert "group/n" not in problems, problems


def missing_rows(pkg):
    """README rows (the package's table format) for the YAML keys no row documents, from the
    YAML's values and comments: `python3 scripts/test/test_readme_params.py PKG`."""
    separate_unit = any("unit" in h for _, h, _ in tables(ROOT / pkg / "README.md")[:1])
    out = []
    undocumented = {}
    for p in check_package(pkg):
        m = re.match(r"keys of (\S+) in no README row: (.*)$", p)
        if m:
            undocumented[m.group(1)] = set(m.group(2).split(", "))
    for rel, keys in undocumented.items():
        out.append("%s:" % rel)
        for key, (value, unit, comment) in yaml_leaves(ROOT / pkg / rel, True).items():
            if key not in keys:
                continue
            t = ("bool" if isinstance(value, bool) else "int" if isinstance(value, int) else
                 "double" if isinstance(value, float) else "string" if isinstance(value, str) else
                 "double[%d]" % len(value) if isinstance(value, list) and value and
                 all(isinstance(x, (int, float)) for x in value) else "string[]")
            shown = ("`%s`" % value if isinstance(value, str) and value else '`""`'
                     if value == "" else str(value).lower() if isinstance(value, bool) else
                     str(value))
            comment = comment.replace("|", "/")
            if separate_unit:
                meaning = re.sub(r"^" + re.escape(unit) + r",?\s*", "", comment) if unit else comment
                out.append("| `%s` | %s | %s | %s | %s |" % (key, t, shown, unit or "", meaning))
            else:
                out.append("| `%s` | %s | %s | %s |" % (key, t, shown, comment))
    return out


if __name__ == "__main__":
    import sys
    print("\n".join(missing_rows(sys.argv[1])))
