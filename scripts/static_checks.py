#!/usr/bin/env python3
"""catkin_lint on every package, clang-format on every C/C++ source, no merge-conflict markers in
any tracked file and no production function over 100 lines without a reason
(scripts/function_lengths.py), as JUnit test cases."""
import argparse
import subprocess
import sys
from pathlib import Path
from xml.sax.saxutils import escape

ROOT = Path(__file__).resolve().parent.parent
SKIP_PARTS = {"build", "devel", "install"}


def run(cmd):
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    return proc.returncode, (proc.stdout + proc.stderr).strip()


def conflict_markers():
    """(ok, report): a merge left `<<<<<<< `, `=======` or `>>>>>>> ` lines in a tracked file."""
    rc, out = run(["git", "grep", "-n", "-I", "-E", "^(<<<<<<< |=======$|>>>>>>> )", "--", "."])
    if rc not in (0, 1):  # 1 = nothing found; anything else: not a git checkout or git failed
        return False, f"git grep failed ({rc}): {out[:500]}"
    return rc == 1, out[:2000]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    args = ap.parse_args()
    out_dir = Path(args.results)
    try:  # an unwritable results folder: one line and exit 2, before the checks run
        out_dir.mkdir(parents=True, exist_ok=True)
        with open(out_dir / "static_checks.xml", "a"):
            pass
    except OSError as e:
        print(f"static_checks.py: cannot write --results {str(out_dir)!r}: {e.strerror or e}",
              file=sys.stderr)
        return 2
    cases = []
    packages = sorted(p.parent for p in ROOT.glob("*/package.xml"))
    for pkg in packages:
        rc, out = run(["catkin_lint", "-W1", "--strict", "--ignore", "missing_directory",
                       str(pkg)])
        cases.append((f"catkin_lint.{pkg.name}", rc == 0, out))
    sources = []
    # Every package's C/C++ (the firmware is package trigger_firmware, folder firmware/).
    for d in [p.name for p in packages]:
        for ext in ("*.h", "*.hpp", "*.cpp", "*.c", "*.ino"):
            sources += [p for p in (ROOT / d).rglob(ext) if not SKIP_PARTS & set(p.parts)]
    for src in sorted(sources):
        rc, out = run(["clang-format", "--dry-run", "--Werror", str(src)])
        cases.append((f"clang_format.{src.relative_to(ROOT)}", rc == 0, out[:2000]))
    cases.append(("no_conflict_markers", *conflict_markers()))
    # issue 13: no production function over ~100 lines unless a `one piece:` comment says why
    rc, out = run([sys.executable, str(ROOT / "scripts" / "function_lengths.py")])
    cases.append(("function_lengths", rc == 0, out[:2000]))
    failed = sum(1 for _, ok, _ in cases if not ok)
    with open(out_dir / "static_checks.xml", "w") as f:
        f.write(f'<testsuite name="static_checks" tests="{len(cases)}" failures="{failed}">\n')
        for name, ok, out in cases:
            f.write(f'  <testcase classname="static" name="{escape(name)}">')
            if not ok:
                f.write(f'<failure message="check failed">{escape(out)}</failure>')
            f.write("</testcase>\n")
        f.write("</testsuite>\n")
    for name, ok, out in cases:
        if not ok:
            print(f"[static] FAIL {name}\n{out}\n")
    print(f"[static] {len(cases) - failed}/{len(cases)} checks passed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
