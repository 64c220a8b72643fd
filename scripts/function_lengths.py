#!/usr/bin/env python3
"""Production functions longer than a limit (issue 13: "no production function is longer than about
100 lines unless a comment says why it must be one piece").

C/C++ (.h .hpp .cpp .c .ino) is measured by Debian's `pmccabe` (lines from the function's first to
its last line); Python by `ast` (the `def` line to the last line of the body, decorators excluded).
Tests, build trees and generated files are not production code and are skipped: any path with a
part named `test`, `tests`, `build`, `devel` or `install`.

A function may be longer when a comment within the three lines above its definition (or on the
line itself) starts with `one piece:` and says why, e.g. `// one piece: the state machine's table`.

    scripts/function_lengths.py [--limit 100] [--all]

prints `LINES path:line name` for every function over the limit (with `--all` also the ones that
carry a `one piece:` reason) and exits 1 when an unexplained one is found.
"""
import argparse
import ast
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SKIP_PARTS = {"test", "tests", "build", "devel", "install", ".git"}
CXX_EXT = {".h", ".hpp", ".cpp", ".c", ".ino"}
REASON = re.compile(r"(//|#)\s*one piece:\s*\S")


def tracked_files(root):
    out = subprocess.run(["git", "ls-files"], cwd=root, capture_output=True, text=True, check=True)
    for rel in out.stdout.splitlines():
        p = root / rel
        if SKIP_PARTS & set(Path(rel).parts) or not p.is_file() or p.is_symlink():
            continue
        yield p


def is_python(p: Path) -> bool:
    if p.suffix == ".py":
        return True
    if p.suffix:
        return False
    try:
        with open(p, "rb") as f:
            first = f.readline()
    except OSError:
        return False
    return first.startswith(b"#!") and b"python" in first


def python_functions(p: Path):
    """(name, first line, length) of every function and method."""
    try:
        tree = ast.parse(p.read_text(encoding="utf-8"), filename=str(p))
    except (SyntaxError, UnicodeDecodeError):
        return
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            yield node.name, node.lineno, node.end_lineno - node.lineno + 1


def cxx_functions(paths, root):
    """(path, name, first line, length) from pmccabe's default columns:
    modified CC, CC, statements, first line, lines, `file(line): name`."""
    if not paths:
        return
    try:
        out = subprocess.run(["pmccabe"] + [str(p) for p in paths], cwd=root, capture_output=True,
                             text=True)
    except FileNotFoundError:
        sys.exit("function_lengths.py: pmccabe is not installed (apt-get install pmccabe)")
    line_re = re.compile(r"^\d+\t\d+\t\d+\t(\d+)\t(\d+)\t(.+?)\((\d+)\): (.*)$")
    for line in out.stdout.splitlines():
        m = line_re.match(line)
        if m:
            yield Path(m.group(3)), m.group(5), int(m.group(1)), int(m.group(2))


def has_reason(lines, first):
    """A `one piece:` comment on the definition's line or the three above it (1-based `first`)."""
    lo = max(0, first - 4)
    return any(REASON.search(l) for l in lines[lo:first])


def scan(limit, root=ROOT):
    found = []  # (length, rel, line, name, explained)
    cxx = []
    for p in tracked_files(root):
        if p.suffix in CXX_EXT:
            cxx.append(p)
        elif is_python(p):
            lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
            for name, first, n in python_functions(p):
                if n > limit:
                    found.append((n, p.relative_to(root), first, name, has_reason(lines, first)))
    for path, name, first, n in cxx_functions(cxx, root):
        if n > limit:
            full = path if path.is_absolute() else root / path
            lines = full.read_text(encoding="utf-8", errors="replace").splitlines()
            found.append((n, full.relative_to(root), first, name, has_reason(lines, first)))
    return sorted(found, key=lambda f: -f[0])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--limit", type=int, default=100, help="longest allowed function, lines")
    ap.add_argument("--all", action="store_true", help="also list the explained ones")
    ap.add_argument("--root", type=Path, default=ROOT, help="git checkout to scan (default: this one)")
    args = ap.parse_args()
    found = scan(args.limit, args.root.resolve())
    bad = [f for f in found if not f[4]]
    for n, rel, first, name, explained in found:
        if explained and not args.all:
            continue
        print(f"{n:5d} {rel}:{first} {name}{'  (one piece: explained)' if explained else ''}")
    print(f"{len(bad)} production function(s) over {args.limit} lines without a `one piece:` reason"
          f" ({len(found) - len(bad)} explained)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
