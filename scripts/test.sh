#!/usr/bin/env bash
# Builds the workspace and runs every test: gtest and rostest (catkin run_tests), Python tests,
# launch-file checks, firmware tests (host + the real AVR ELF in simavr), the Blender model test,
# catkin_lint and the clang-format check. Installs missing Debian packages first (idempotent).
# Exits non-zero on any failing or erroring test case; the last line is 'N passed, N failed, N skipped'
# counted by scripts/test_summary.py (the inner cases of every rostest, docs/CONTRACTS.md 8.5).
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$REPO_ROOT"
[ "${SKIP_INSTALL:-0}" = 1 ] || bash scripts/install_deps.sh
RESULTS="$REPO_ROOT/build/test_results"
rm -rf "$RESULTS"
bash scripts/build.sh
source_devel
status=0
# catkin run_tests: every package's gtests, rostests, launch checks and pytest targets.
bash scripts/build.sh run_tests -j1 || status=1
# Tests of the scripts themselves: the test accounting (scripts/test_summary.py) and the scripts' CLIs.
python3 -m pytest -q -p no:cacheprovider "$REPO_ROOT/scripts/test" \
  --junitxml="$RESULTS/scripts/pytest-scripts.xml" || status=1
# Static checks, reported as test cases too.
python3 scripts/static_checks.py --results "$RESULTS/static" || status=1
python3 scripts/test_summary.py "$RESULTS" || status=1
exit $status
