#!/usr/bin/env bash
# Installs the dependencies, builds the package in a fresh-or-reused catkin workspace outside
# the repository ($DFS_WS, default $TMPDIR/dfs_ws), runs every unit test, rostest and the evo
# cross-check, and closes with one line "N passed, N failed, N skipped". Exits non-zero on
# any failure.
set -euo pipefail
source "$(dirname "$0")/common.sh"

"${DFS_ROOT}/scripts/install_deps.sh"
dfs_build
dfs_log "building tests"
(cd "${DFS_WS}" && catkin_make -j"${DFS_JOBS}" tests)
dfs_source_ws

rm -rf "${DFS_WS}/build/test_results"
status=0
dfs_log "running ctest (unit tests, rostests)"
(cd "${DFS_WS}/build" && ctest --output-on-failure -j1) || status=1

dfs_log "cross-checking ATE against evo"
# evo (PyPI) in a venv of its own; without it the cross-check reports SKIPPED.
evo_venv="${DFS_EVO_VENV:-${TMPDIR:-/tmp}/dfs_evo_venv}"
if [ ! -x "${evo_venv}/bin/evo_ape" ]; then
  dfs_log "installing evo into ${evo_venv}"
  (/usr/bin/python3 -m venv "${evo_venv}" && "${evo_venv}/bin/pip" install -q evo) ||
    dfs_log "evo could not be installed; the cross-check will be skipped"
fi
export EVO_APE="${evo_venv}/bin/evo_ape"
evo_log="${DFS_WS}/evo_check.log"
if bash "${DFS_ROOT}/test/evo/compare_with_evo.sh" \
    "${DFS_WS}/devel/lib/dynamic_fusion_slam/evaluate_trajectory" > "${evo_log}" 2>&1; then
  evo_ok=1
else
  evo_ok=0
  status=1
fi
cat "${evo_log}"

summary=$(catkin_test_results "${DFS_WS}/build/test_results" 2>&1 | tail -n 1 || true)
echo "${summary}"
# "Summary: N tests, N errors, N failures, N skipped"
read -r tests errors failures skipped < <(echo "${summary}" |
  sed -E 's/[^0-9]*([0-9]+) tests?, ([0-9]+) errors?, ([0-9]+) failures?, ([0-9]+) skipped.*/\1 \2 \3 \4/')
if ! [[ "${tests:-}" =~ ^[0-9]+$ ]]; then
  echo "could not read the test summary"; tests=0; errors=1; failures=0; skipped=0; status=1
fi
failed=$((errors + failures))
passed=$((tests - failed - skipped))
if grep -q '^SKIPPED' "${evo_log}"; then
  skipped=$((skipped + 1))
elif [ "${evo_ok}" -eq 1 ]; then
  passed=$((passed + 1))
else
  failed=$((failed + 1))
fi
if [ "${failed}" -gt 0 ]; then status=1; fi
echo "${passed} passed, ${failed} failed, ${skipped} skipped"
exit "${status}"
