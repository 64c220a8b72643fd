"""Tests of the test accounting itself (scripts/test_summary.py, docs/CONTRACTS.md 8.5).

Synthetic results folders for each counting rule, and one end-to-end run of a real rostest (own
master, free port) whose test node fails a planted assertion: rostest's wrapper passes, the
summary must not.
"""
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(SCRIPTS))
import test_summary  # noqa: E402


def write(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(textwrap.dedent(text).lstrip())


def wrapper(pkg_dir: Path, file_stem: str, test_name: str, outcome: str = "pass") -> None:
    body = {"pass": "",
            "fail": '<failure message="test [x] did not generate test results" type="" />',
            "error": '<error message="timed out" type="" />'}[outcome]
    write(pkg_dir / f"rostest-{file_stem}.xml", f"""
        <?xml version="1.0" encoding="utf-8"?>
        <testsuite errors="0" failures="0" name="unittest.suite.TestSuite" tests="1" time="1.0">
          <testcase classname="{pkg_dir.name}.rostest.RosTest" name="test{test_name}" time="1.0">{body}</testcase>
        </testsuite>""")


def inner(pkg_dir: Path, test_name: str, outcomes) -> None:
    cases = []
    for i, o in enumerate(outcomes):
        body = {"pass": "", "fail": '<failure type="AssertionError">1 != 2</failure>',
                "error": '<error type="RuntimeError">boom</error>', "skip": "<skipped/>"}[o]
        cases.append(f'<testcase classname="t.T" name="test_{i}" time="0.1">{body}</testcase>')
    write(pkg_dir / f"rosunit-{test_name}.xml", f"""
        <?xml version="1.0" encoding="utf-8"?>
        <testsuite name="{test_name}" tests="{len(cases)}">
        {"".join(cases)}
        </testsuite>""")


def gtest(pkg_dir: Path, name: str, outcomes) -> None:
    cases = []
    for i, o in enumerate(outcomes):
        body = '<failure message="x" type=""/>' if o == "fail" else ""
        status = "notrun" if o == "notrun" else "run"
        cases.append(f'<testcase name="Case{i}" status="{status}" classname="G">{body}</testcase>')
    write(pkg_dir / f"gtest-{name}.xml", f"""
        <?xml version="1.0" encoding="UTF-8"?>
        <testsuites tests="{len(cases)}"><testsuite name="G">{"".join(cases)}</testsuite></testsuites>""")


def counts(d: Path):
    s = test_summary.summarize(d)
    return s.passed, s.failed, s.skipped, s.ok


def test_failing_inner_rostest_case_with_passing_wrapper_fails(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a")
    inner(pkg, "a", ["pass", "fail", "pass"])
    assert counts(tmp_path) == (2, 1, 0, False)
    assert test_summary.main(["x", str(tmp_path)]) == 1


def test_erroring_inner_case_fails(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a")
    inner(pkg, "a", ["error"])
    assert counts(tmp_path) == (0, 1, 0, False)


def test_passing_rostest_counts_inner_cases_not_the_wrapper(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a")
    inner(pkg, "a", ["pass", "pass", "skip"])
    gtest(pkg, "core", ["pass", "pass", "notrun"])
    assert counts(tmp_path) == (4, 0, 2, True)
    assert test_summary.main(["x", str(tmp_path)]) == 0


def test_failed_wrapper_counts_once_and_hides_its_inner_file(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a", outcome="error")
    inner(pkg, "a", ["fail", "fail"])  # e.g. partial results of a test that then timed out
    wrapper(pkg, "test_rostest_b", "b", outcome="fail")  # no inner file at all
    assert counts(tmp_path) == (0, 2, 0, False)


def test_passing_wrapper_without_inner_results_fails(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a")
    assert counts(tmp_path) == (0, 1, 0, False)


def test_inner_file_without_cases_fails(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a", "a")
    inner(pkg, "a", [])
    assert counts(tmp_path) == (0, 1, 0, False)


def test_two_wrappers_sharing_a_test_name_fail(tmp_path):
    pkg = tmp_path / "pkg"
    wrapper(pkg, "test_rostest_a__scenario_x", "a")
    wrapper(pkg, "test_rostest_a__scenario_y", "a")
    inner(pkg, "a", ["pass"])
    passed, failed, _, ok = counts(tmp_path)
    assert failed == 1 and not ok


def test_unreadable_file_and_empty_folder_fail(tmp_path):
    (tmp_path / "pkg").mkdir()
    assert test_summary.main(["x", str(tmp_path)]) == 1  # nothing ran
    (tmp_path / "pkg" / "gtest-x.xml").write_text("<testsuite><testcase")
    assert counts(tmp_path)[1] == 1


# --- a real rostest with a planted assertion -----------------------------------------------------

PLANTED_NODE = '''#!/usr/bin/env python3
import sys
import unittest
import rostest

OUTCOME = [a for a in sys.argv[1:] if a.startswith("outcome=")][0].split("=", 1)[1]


class Planted(unittest.TestCase):
    def test_always_passes(self):
        self.assertTrue(True)

    def test_planted(self):
        self.assertEqual(OUTCOME, "pass", "planted failing assertion")


if __name__ == "__main__":
    rostest.rosrun("planted_pkg", "planted", Planted)
'''

PLANTED_TEST = '''<launch>
  <arg name="outcome"/>
  <test test-name="planted" pkg="planted_pkg" type="planted_node.py" args="outcome=$(arg outcome)"
        time-limit="60"/>
</launch>
'''

PLANTED_PACKAGE = '''<?xml version="1.0"?>
<package format="2">
  <name>planted_pkg</name><version>0.0.0</version><description>planted</description>
  <maintainer email="x@example.com">x</maintainer><license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
'''


def run_planted_rostest(tmp_path: Path, outcome: str) -> Path:
    pkg = tmp_path / "src" / "planted_pkg"
    pkg.mkdir(parents=True)
    (pkg / "package.xml").write_text(PLANTED_PACKAGE)
    node = pkg / "planted_node.py"
    node.write_text(PLANTED_NODE)
    node.chmod(0o755)
    (pkg / "planted.test").write_text(PLANTED_TEST)
    results = tmp_path / "results"
    env = dict(os.environ)
    env["ROS_PACKAGE_PATH"] = f"{tmp_path / 'src'}:{env.get('ROS_PACKAGE_PATH', '')}"
    env["ROS_HOME"] = str(tmp_path / "ros_home")
    env["ROS_LOG_DIR"] = str(tmp_path / "ros_home" / "log")
    proc = subprocess.run(
        [sys.executable, "/usr/bin/rostest", "--package=planted_pkg", f"--pkgdir={pkg}",
         "--results-filename", "test_planted.xml", "--results-base-dir", str(results),
         str(pkg / "planted.test"), f"outcome:={outcome}"],
        env=env, capture_output=True, text=True, timeout=120)
    print(proc.stdout[-3000:], proc.stderr[-3000:])
    return results


@pytest.mark.parametrize("outcome", ["pass", "fail"])
def test_real_rostest_with_planted_assertion(tmp_path, outcome):
    results = run_planted_rostest(tmp_path, outcome)
    wrapper_file = results / "planted_pkg" / "rostest-test_planted.xml"
    inner_file = results / "planted_pkg" / "rosunit-planted.xml"
    assert wrapper_file.is_file() and inner_file.is_file()
    s = test_summary.summarize(results)
    if outcome == "pass":
        assert (s.passed, s.failed, s.ok) == (2, 0, True)
    else:
        # rostest's wrapper says only that the node ran: it passes even though an assertion failed.
        assert "<failure" not in wrapper_file.read_text() and "<error" not in wrapper_file.read_text()
        assert (s.passed, s.failed, s.ok) == (1, 1, False)
        assert any("test_planted" in f for f in s.failures)
        assert test_summary.main(["x", str(results)]) == 1


def test_failure_message_is_printed_under_its_line(tmp_path, capsys):
    """CI shows only the tail of the run: each FAILED line carries the assertion's own words."""
    pkg = tmp_path / "pkg"
    wrapper(pkg, "a", "a")
    inner(pkg, "a", ["pass", "fail"])
    gtest(pkg, "g", ["fail"])
    assert test_summary.main(["x", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert "FAILED: pkg/rosunit-a.xml: t.T.test_1\n    1 != 2" in out
    assert "FAILED: pkg/gtest-g.xml: G.Case0\n    x" in out
    long = "y" * (3 * test_summary.MESSAGE_CHARS)
    write(pkg / "pytest-long.xml", f"""
        <?xml version="1.0" encoding="utf-8"?>
        <testsuites><testsuite name="p"><testcase classname="p" name="t">
        <failure message="m">{long}</failure></testcase></testsuite></testsuites>""")
    test_summary.main(["x", str(tmp_path)])
    line = [ln for ln in capsys.readouterr().out.splitlines() if ln.startswith("    ...")]
    assert line and len(line[0]) <= test_summary.MESSAGE_CHARS + 8
