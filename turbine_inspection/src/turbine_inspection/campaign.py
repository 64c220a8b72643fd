"""Campaign layout on disk (issue 18.4): OUTPUT/<farm>/<turbine_id>/<date-time>/ with images/,
report.html, report.json, trajectory/ and the bag of the matching topics when recorded. An
inspection folder is created with mkdir (never exist_ok): an earlier inspection is never reused
or overwritten; two starts in the same second get -p<pid>, then -<n>."""
import os
import re
import shutil
import time
from typing import Optional

_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


def safe_name(s: str, what: str) -> str:
    if not s or not _NAME.match(s) or s in (".", ".."):
        raise ValueError("%s %r must be non-empty letters, digits, '_', '-', '.'" % (what, s))
    return s


def inspection_dir(root: str, farm: str, turbine_id: str, now_s: Optional[float] = None) -> str:
    """Creates and returns root/farm/turbine_id/YYYYMMDDTHHMMSSZ (UTC wall clock)."""
    parent = os.path.join(os.path.abspath(root), safe_name(farm, "farm"),
                          safe_name(turbine_id, "turbine_id"))
    os.makedirs(parent, exist_ok=True)
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime(time.time() if now_s is None else now_s))
    for k in range(100):
        name = stamp if k == 0 else ("%s-p%d" % (stamp, os.getpid()) if k == 1
                                     else "%s-p%d-%d" % (stamp, os.getpid(), k))
        path = os.path.join(parent, name)
        try:
            os.mkdir(path)
            return path
        except FileExistsError:
            continue
    raise FileExistsError("no free inspection folder name under %s for %s" % (parent, stamp))


def file_trajectory(staging_dir: str, inspection: str) -> str:
    """Copies the trajectory_gen output (CSV files) into inspection/trajectory/ (never over a
    file). Returns that folder."""
    dst = os.path.join(inspection, "trajectory")
    os.makedirs(dst, exist_ok=True)
    if os.path.isdir(staging_dir):
        for n in sorted(os.listdir(staging_dir)):
            src = os.path.join(staging_dir, n)
            if os.path.isfile(src) and not os.path.exists(os.path.join(dst, n)):
                shutil.copy2(src, os.path.join(dst, n))
    return dst
