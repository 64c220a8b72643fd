#!/usr/bin/env python3
"""Measures the shot latency and pulse width of the real ELF in simavr and prints the figures.

usage: measure_latency.py [--passes 40] [--period-s 0.6] [--build-dir firmware/build]
Latency = rising edge of pin 8 - end of the frame that confirms the blade (simulated time).
Also prints simavr's speed (simulated s per wall s) on this machine.
"""
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FW = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(FW / "test" / "sim"))
import rangefinder_stream as rs  # noqa: E402

try:
    from param_loader import cli
except ImportError:  # run from the source tree without the workspace sourced
    sys.path.insert(0, str(FW.parent / "param_loader" / "src"))
    from param_loader import cli


def main():
    # strict command line (param_loader.cli): '5x', 'nan', '0' refused in one line, exit 2
    ap = cli.ArgumentParser(prog="measure_latency.py", description=__doc__.splitlines()[0])
    ap.add_argument("--passes", type=cli.integer(minimum=1, maximum=100000), default=40)
    ap.add_argument("--period-s", type=cli.number(above=0.0, maximum=60.0), default=0.6)
    ap.add_argument("--build-dir", default=str(FW / "build"))
    args = ap.parse_args()
    b = Path(args.build_dir)
    for f in ("fw_sim", "camera_trigger.elf"):
        if not (b / f).is_file():
            cli.refuse(ap.prog, "no %s in --build-dir %r (make -C firmware)" % (f, str(b)), 1)
    s = rs.passes(250.0, args.period_s, dwell_frames=10, count=args.passes, lead_frames=25)
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        (d / "in.bin").write_bytes(s.data())
        dur = 0.5 + len(s.slots) / 250.0 + 0.1
        t0 = time.monotonic()
        subprocess.run([str(b / "fw_sim"), "--elf", str(b / "camera_trigger.elf"), "--uart1-in",
                        str(d / "in.bin"), "--uart1-log", str(d / "u1.csv"), "--pin8-csv",
                        str(d / "pin.csv"), "--duration-s", str(dur), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        wall = time.monotonic() - t0
        ends = [int(r.split(",")[1]) for r in (d / "u1.csv").read_text().splitlines()[1:]]
        edges = [tuple(map(int, r.split(","))) for r in (d / "pin.csv").read_text().splitlines()[1:]]
    rises = [t for t, lvl in edges if lvl == 1]
    falls = [t for t, lvl in edges if lvl == 0]
    entries = s.blade_entries()
    if len(rises) != len(entries):
        print(f"expected {len(entries)} pulses, got {len(rises)}")
        return 1
    lat = [r - ends[e + 1] for r, e in zip(rises, entries)]
    width = [f - r for r, f in zip(rises, falls)]
    print(f"passes: {len(entries)}  simulated {dur:.1f} s in {wall:.1f} s wall (x{dur / wall:.2f})")
    print(f"latency us: min {min(lat)}  median {statistics.median(lat):.0f}  max {max(lat)}")
    print(f"pulse width us: min {min(width)}  median {statistics.median(width):.0f}  max {max(width)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
