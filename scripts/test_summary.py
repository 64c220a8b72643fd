#!/usr/bin/env python3
"""Sums every JUnit XML below a results folder and prints one closing line 'N passed, N failed'.

Usage: test_summary.py RESULTS_DIR   (exit 1 if anything failed or errored, or no test ran)

Counting rules (docs/CONTRACTS.md 8.5):
- gtest, pytest, static checks, catkin's MISSING-*.xml: every test case counts.
- rostest: the assertions are in the inner `rosunit-<test-name>.xml` files; those cases count.
  rostest's own wrapper `rostest-*.xml` holds one case `test<test-name>` per <test>, which only says
  that the test node launched and wrote a results file (rostest does not assert on the inner
  results). A wrapper case is therefore not counted when it passes; when it reports a failure or an
  error (fixture failed to launch, the test node never ran, crashed, timed out or wrote nothing)
  it counts as exactly one failure, and its inner file (if any) is ignored so nothing counts twice.
- A passing wrapper case whose inner file is missing or holds no test case is a failure: the
  rostest checked nothing (e.g. two wrappers sharing one test-name overwrite each other's results).
- A results file that cannot be parsed, or holds no test case at all, is a failure.
Limit: rosunit's XML writer for Python rostest nodes has no "skipped": a skipTest() inside a
rostest node is written (and so counted) as a pass. Do not skip inside rostests; assert instead.
"""
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple


@dataclass
class Summary:
    passed: int = 0
    failed: int = 0
    skipped: int = 0
    failures: List[str] = field(default_factory=list)

    def fail(self, what: str) -> None:
        self.failed += 1
        self.failures.append(what)

    @property
    def ok(self) -> bool:
        return self.failed == 0 and self.passed > 0


def _parse(xml: Path, summary: Summary) -> Optional[ET.Element]:
    try:
        return ET.parse(xml).getroot()
    except ET.ParseError as exc:
        summary.fail(f"{xml}: unreadable result file ({exc})")
        return None


def _outcome(case: ET.Element) -> str:
    if case.find("failure") is not None or case.find("error") is not None:
        return "failed"
    if case.find("skipped") is not None or case.get("status") == "notrun":
        return "skipped"  # pytest/gtest skip; gtest's DISABLED_ tests are 'notrun'
    return "passed"


def _cases(root: ET.Element) -> List[ET.Element]:
    return list(root.iter("testcase"))


MESSAGE_CHARS = 1500  # of each failure's message, printed under its FAILED line (CI shows only the tail)


def _label(xml: Path, case: ET.Element) -> str:
    return f"{xml.parent.name}/{xml.name}: {case.get('classname', '')}.{case.get('name', '')}"


def _message(case: ET.Element) -> str:
    """The failure's own words (message attribute and text), indented, cut to MESSAGE_CHARS."""
    parts = []
    for tag in ("failure", "error"):
        for el in case.findall(tag):
            parts += [el.get("message") or "", el.text or ""]
    text = " | ".join(" ".join(p.split()) for p in parts if p and p.strip())
    if len(text) > MESSAGE_CHARS:
        text = "..." + text[-MESSAGE_CHARS:]
    return f"\n    {text}" if text else ""


def _count_file(xml: Path, root: ET.Element, summary: Summary) -> None:
    cases = _cases(root)
    if not cases:
        summary.fail(f"{xml.parent.name}/{xml.name}: no test case in the results file")
        return
    for case in cases:
        outcome = _outcome(case)
        if outcome == "failed":
            summary.fail(_label(xml, case) + _message(case))
        elif outcome == "skipped":
            summary.skipped += 1
        else:
            summary.passed += 1


def summarize(results_dir: Path) -> Summary:
    summary = Summary()
    files = sorted(p for p in Path(results_dir).rglob("*.xml") if p.is_file())
    inner: Dict[Path, Path] = {}  # rosunit file -> the wrapper file that refers to it
    wrappers: List[Tuple[Path, ET.Element]] = []
    others: List[Path] = []
    for xml in files:
        if xml.name.startswith("rostest-"):
            root = _parse(xml, summary)
            if root is not None:
                wrappers.append((xml, root))
        elif not xml.name.startswith("rosunit-"):
            others.append(xml)

    # rostest wrappers: a failing wrapper case is one failure and replaces its inner results.
    ignored_inner = set()
    for xml, root in wrappers:
        cases = _cases(root)
        if not cases:
            summary.fail(f"{xml.parent.name}/{xml.name}: rostest wrapper holds no test case")
            continue
        for case in cases:
            name = case.get("name", "")
            test_name = name[len("test"):] if name.startswith("test") else name
            inner_file = xml.parent / f"rosunit-{test_name}.xml"
            if inner_file in inner:
                summary.fail(f"{xml.parent.name}/{xml.name}: test-name '{test_name}' is also used "
                             f"by {inner[inner_file].name}; its inner results were overwritten")
                ignored_inner.add(inner_file)
                continue
            inner[inner_file] = xml
            outcome = _outcome(case)
            if outcome == "failed":
                summary.fail(_label(xml, case) + " (the test node did not run to completion)" + _message(case))
                ignored_inner.add(inner_file)
            elif outcome == "skipped":
                summary.skipped += 1
                ignored_inner.add(inner_file)
            elif not inner_file.is_file():
                summary.fail(f"{xml.parent.name}/{xml.name}: {name} passed but wrote no "
                             f"{inner_file.name}")
                ignored_inner.add(inner_file)

    # Inner results of rostests, and rosunit files of tests run by `rosunit` directly.
    for xml in files:
        if xml.name.startswith("rosunit-") and xml not in ignored_inner:
            root = _parse(xml, summary)
            if root is not None:
                _count_file(xml, root, summary)

    for xml in others:
        root = _parse(xml, summary)
        if root is not None:
            _count_file(xml, root, summary)
    return summary


def main(argv: List[str]) -> int:
    if len(argv) != 2:
        print("usage: test_summary.py RESULTS_DIR", file=sys.stderr)
        return 2
    results_dir = Path(argv[1])
    if not results_dir.is_dir():
        print(f"test_summary.py: no results folder {results_dir}", file=sys.stderr)
        return 1
    summary = summarize(results_dir)
    for f in summary.failures:
        print(f"FAILED: {f}")
    print(f"{summary.passed} passed, {summary.failed} failed, {summary.skipped} skipped")
    return 0 if summary.ok else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
