#!/usr/bin/env bash
# Builds the catkin workspace whose source space is the repository root.
# Outputs: build/ and devel/ at the repository root (git-ignored); then `source devel/setup.bash`.
# Usage: scripts/build.sh [extra catkin_make arguments, e.g. run_tests]
set -euo pipefail
source "$(dirname "$0")/env.sh"
cd "$REPO_ROOT"
mkdir -p build devel
# catkin searches the source space for packages: keep it out of the build outputs.
touch build/CATKIN_IGNORE devel/CATKIN_IGNORE
JOBS="${JOBS:-$(nproc)}"
# ccache, when installed (developer machines), makes rebuilds and other checkouts cheap; CI has none.
LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then
  export CCACHE_BASEDIR="$REPO_ROOT"
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
catkin_make --source "$REPO_ROOT" --build "$REPO_ROOT/build" \
  -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" -DPYTHON_EXECUTABLE=/usr/bin/python3 \
  -DCATKIN_ENABLE_TESTING=ON "${LAUNCHER[@]}" -j"$JOBS" "$@"
