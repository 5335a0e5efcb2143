#!/usr/bin/env bash
# Cross-check of evaluate_trajectory's ATE against the independent `evo` package (PyPI).
#
# usage: test/evo/compare_with_evo.sh /path/to/evaluate_trajectory [groundtruth_tum.txt]
#
# Makes perturbed copies of the EuRoC V1_01 ground truth (a known rigid transform plus 1 cm
# Gaussian noise, seeded; a second case with a Sim(3) scale; a third at half rate with 3 ms
# stamp jitter), runs `evo_ape tum GT EST -a` (`-as` for the scale case) and our tool, prints
# both ATE RMSE values and fails when they differ by more than 1e-4 m or 1e-3 relative.
# evo is looked up as $EVO_APE, on PATH, or in /tmp/evo_venv (created with
# `/usr/bin/python3 -m venv /tmp/evo_venv && /tmp/evo_venv/bin/pip install evo`).
# Without evo it prints "SKIPPED: evo not available" and exits 0.
set -u

TOOL="${1:-}"
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
GT="${2:-${DFS_DATA_DIR:-$HERE/../../../shared/data}/euroc_v1_01_micro/groundtruth_tum.txt}"

if [[ -z "$TOOL" || ! -x "$TOOL" ]]; then
  echo "FAILED: give the evaluate_trajectory binary as the first argument (got '$TOOL')" >&2
  exit 1
fi

EVO="${EVO_APE:-}"
if [[ -z "$EVO" ]]; then EVO="$(command -v evo_ape 2>/dev/null || true)"; fi
if [[ -z "$EVO" && -x /tmp/evo_venv/bin/evo_ape ]]; then EVO=/tmp/evo_venv/bin/evo_ape; fi
PY=""
if [[ -n "$EVO" && -x "$(dirname "$EVO")/python" ]]; then PY="$(dirname "$EVO")/python"; fi
if [[ -z "$PY" ]]; then PY="$(command -v python3 || true)"; fi
if [[ -z "$EVO" || -z "$PY" ]] || ! "$PY" -c "import numpy, evo" >/dev/null 2>&1; then
  echo "SKIPPED: evo not available"
  exit 0
fi
if [[ ! -f "$GT" ]]; then
  echo "SKIPPED: ground truth not found at $GT"
  exit 0
fi

WORK="$(mktemp -d /tmp/compare_with_evo.XXXXXX)"
trap 'rm -rf "$WORK"' EXIT

# est = scale * (T_est_gt * (p_gt + noise)), q_est = q_T * q_gt; stamps optionally thinned/jittered
perturb() {  # gt out scale sigma_axis seed stride jitter
  "$PY" - "$@" <<'PYEOF'
import sys
import numpy as np
gt, out, scale, sigma, seed, stride, jitter = sys.argv[1], sys.argv[2], float(sys.argv[3]), \
    float(sys.argv[4]), int(sys.argv[5]), int(sys.argv[6]), float(sys.argv[7])
rows = [l.split() for l in open(gt) if l.strip() and not l.lstrip().startswith('#')]
data = np.array(rows, dtype=float)[::stride]
rng = np.random.default_rng(seed)
axis = np.array([0.3, -1.0, 0.4]); axis /= np.linalg.norm(axis); ang = 0.7
qT = np.array([np.cos(ang / 2), *(np.sin(ang / 2) * axis)])  # w x y z
K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
R = np.eye(3) + np.sin(ang) * K + (1 - np.cos(ang)) * K @ K
t = np.array([-4.0, 12.5, 0.75])
def qmul(a, b):
    w1, x1, y1, z1 = a; w2, x2, y2, z2 = b
    return np.array([w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
                     w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2])
with open(out, 'w') as f:
    f.write('# perturbed copy of %s: scale %g, noise %g m per axis, seed %d\n' % (gt, scale, sigma, seed))
    for row in data:
        stamp = row[0] + (rng.uniform(-jitter, jitter) if jitter > 0 else 0.0)
        p = scale * (R @ (row[1:4] + rng.normal(0.0, sigma, 3)) + t)
        q = qmul(qT, np.array([row[7], row[4], row[5], row[6]]))
        f.write('%.9f %.12f %.12f %.12f %.12f %.12f %.12f %.12f\n' %
                (stamp, p[0], p[1], p[2], q[1], q[2], q[3], q[0]))
PYEOF
}

evo_rmse() {  # gt est flags...   (full precision from the saved results, not the rounded table)
  local gt="$1" est="$2"; shift 2
  rm -f "$WORK/evo.zip"
  "$EVO" tum "$gt" "$est" "$@" --no_warnings --save_results "$WORK/evo.zip" > "$WORK/evo.log" 2>&1
  "$PY" - "$WORK/evo.zip" <<'PYEOF' 2>>"$WORK/evo.log"
import json, sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    print(repr(json.loads(z.read('stats.json'))['rmse']))
PYEOF
}

ours_rmse() {  # gt est align
  "$TOOL" --gt "$1" --est "$2" --align "$3" --json "$WORK/ours.json" > "$WORK/ours.log" 2>&1 || {
    cat "$WORK/ours.log" >&2; echo ""; return; }
  "$PY" -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['ate_m']['rmse']))" \
    "$WORK/ours.json"
}

STATUS=0
run_case() {  # name scale stride jitter evo_flags align seed
  local name="$1" scale="$2" stride="$3" jitter="$4" flags="$5" align="$6" seed="$7"
  local est="$WORK/est_$name.tum"
  perturb "$GT" "$est" "$scale" 0.0057735026918962584 "$seed" "$stride" "$jitter" || {
    echo "FAILED: could not write the perturbed copy"; STATUS=1; return; }
  local e o
  # shellcheck disable=SC2086
  e="$(evo_rmse "$GT" "$est" $flags)"
  o="$(ours_rmse "$GT" "$est" "$align")"
  if [[ -z "$e" || -z "$o" ]]; then
    echo "FAILED [$name]: could not read an RMSE (evo '$e', ours '$o')"
    cat "$WORK/evo.log"
    STATUS=1
    return
  fi
  if "$PY" - "$e" "$o" <<'PYEOF'
import sys
e, o = float(sys.argv[1]), float(sys.argv[2])
d = abs(e - o)
sys.exit(0 if d <= 1e-4 and d <= 1e-3 * abs(e) else 1)
PYEOF
  then
    printf 'OK     [%-6s] evo_ape %-4s ATE RMSE %.12f m   evaluate_trajectory --align %-4s %.12f m   |diff| %.3g m\n' \
      "$name" "$flags" "$e" "$align" "$o" "$("$PY" -c "print(abs($e-$o))")"
  else
    printf 'FAILED [%-6s] evo_ape %s ATE RMSE %s m vs evaluate_trajectory %s m\n' "$name" "$flags" "$e" "$o"
    STATUS=1
  fi
}

echo "ground truth: $GT"
echo "evo: $EVO ($("$PY" -c 'import evo; print(evo.__version__)' 2>/dev/null))"
run_case se3 1.0 1 0 "-a" se3 42
run_case sim3 0.4 1 0 "-as" sim3 7
run_case jitter 1.0 2 0.003 "-a" se3 2024
if [[ $STATUS -eq 0 ]]; then echo "PASSED: evaluate_trajectory agrees with evo"; fi
exit $STATUS
