"""Strict command lines for the stack's Python tools (issue 11), the Python side of
`param_loader/strict_cli.h`: a number is parsed whole ('5x', ' 5', '1_0' are refused, not read as
5), must be finite ('nan', 'inf', '1e999' are refused) and in its range; an output is checked
writable before any work (no file left behind, none truncated); a refusal is one line on stderr
naming the flag and the value, exit status 2, never a traceback.

    from param_loader import cli
    ap = cli.ArgumentParser(prog="benchmark.py")
    ap.add_argument("--naive-scans", type=cli.integer(minimum=1), default=150)
    ap.add_argument("--period-s", type=cli.number(above=0.0), default=0.6)
    a = ap.parse_args()
    cli.require_writable_dir(ap.prog, "--bags", a.bags)   # mkdir -p, or one line + exit 2

ROS-free (no rospy import).
"""
import argparse
import math
import os
import re
import sys

__all__ = ["ArgumentParser", "integer", "number", "names", "cannot_write", "cannot_write_dir",
           "refuse", "require_writable", "require_writable_dir"]

_INT = re.compile(r"[-+]?[0-9]+")
_FLOAT = re.compile(r"[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?")


def _range_text(minimum, maximum, above, below):
    lo = ("[%g" % minimum) if minimum is not None else ("(%g" % above) if above is not None \
        else "(-inf"
    hi = ("%g]" % maximum) if maximum is not None else ("%g)" % below) if below is not None \
        else "inf)"
    return "%s, %s" % (lo, hi)


def _check_range(text, v, minimum, maximum, above, below):
    if (minimum is not None and v < minimum) or (maximum is not None and v > maximum) or \
            (above is not None and not v > above) or (below is not None and not v < below):
        raise argparse.ArgumentTypeError("%r: must be in %s" % (
            text, _range_text(minimum, maximum, above, below)))


def integer(minimum=None, maximum=None):
    """argparse type: the whole text a base-10 integer within [minimum, maximum]."""
    def parse(text):
        if not _INT.fullmatch(text):
            raise argparse.ArgumentTypeError("%r: not an integer" % text)
        v = int(text)
        _check_range(text, v, minimum, maximum, None, None)
        return v
    parse.__name__ = "integer"
    return parse


def number(minimum=None, maximum=None, above=None, below=None):
    """argparse type: the whole text a finite decimal number in range."""
    def parse(text):
        if not _FLOAT.fullmatch(text):
            raise argparse.ArgumentTypeError("%r: not a number" % text)
        v = float(text)
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError("%r: not a finite number" % text)
        _check_range(text, v, minimum, maximum, above, below)
        return v
    parse.__name__ = "number"
    return parse


def names(text):
    """argparse type: a comma-separated list of non-empty names ('a,,b' and '' are refused)."""
    parts = text.split(",")
    if not text or any(not p.strip() or p != p.strip() for p in parts):
        raise argparse.ArgumentTypeError("%r: not a comma-separated list of names" % text)
    return parts


class ArgumentParser(argparse.ArgumentParser):
    """argparse, but a bad command line is ONE line on stderr ('PROG: argument --x: ...'),
    exit status 2 (argparse's own prints the usage first)."""

    def error(self, message):
        refuse(self.prog, message)


def refuse(prog, message, status=2):
    print("%s: %s" % (prog, message), file=sys.stderr)
    sys.exit(status)


def cannot_write(path):
    """None if the file `path` can be written, else the reason (nothing is left behind, an
    existing file is not truncated)."""
    if os.path.isdir(path):
        return "is a directory"
    existed = os.path.lexists(path)
    try:
        with open(path, "a"):
            pass
    except OSError as e:
        return e.strerror or str(e)
    if not existed:
        os.unlink(path)
    return None


def cannot_write_dir(path):
    """None if the folder `path` exists (or can be made) and is writable, else the reason."""
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        return e.strerror or str(e)
    if not os.access(path, os.W_OK | os.X_OK):
        return "not writable"
    return None


def require_writable(prog, flag, path):
    why = cannot_write(path)
    if why:
        refuse(prog, "cannot write %s %r: %s" % (flag, path, why))


def require_writable_dir(prog, flag, path):
    why = cannot_write_dir(path)
    if why:
        refuse(prog, "cannot write %s %r: %s" % (flag, path, why))
