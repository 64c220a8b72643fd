#!/usr/bin/env bash
# The main job: installs the Debian packages (idempotent), builds, and runs the simulated
# inspection mission end to end (launch/demo.launch): the UAV climbs in front of the turning
# turbine, the pipeline locks on, the trajectory is generated and flown, the real firmware (in
# simavr) fires the camera at every station; the report lands in out/demo/ (report.json, report.md,
# images, coverage picture).   Usage: scripts/demo.sh [OUTPUT_DIR] [extra roslaunch args, e.g. rviz:=true]
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$REPO_ROOT"
OUT="$(realpath -m "${1:-out/demo}")"
shift || true
# An unwritable output folder: one line and exit 2, before installing or building anything.
if ! mkdir -p "$OUT" 2>/dev/null || [ ! -w "$OUT" ]; then
  echo "demo.sh: cannot write the output folder $OUT" >&2
  exit 2
fi
[ "${SKIP_INSTALL:-0}" = 1 ] || bash scripts/install_deps.sh
bash scripts/build.sh
source_devel
echo "demo: running launch/demo.launch, output in $OUT"
roslaunch launch/demo.launch output:="$OUT" "$@"
echo "demo: done; report: $OUT/report.md"
[ -f "$OUT/report.md" ] && cat "$OUT/report.md"
