#!/usr/bin/env bash
# Speed comparison of FastGrasp's Rust PPO against rsl_rl (Python) on the known-answer tasks
# (pendulum, cartpole-swingup) at 1 and 2 threads: end-to-end, rollout-only and update-only
# steps/s, medians over interleaved repeats, plus both sides' final training return as a check
# that they learn alike. What is measured and how: scripts/compare_rsl_rl.py (its header) and
# docs/ppo.md ("Against rsl_rl").
#
#   scripts/compare-rsl-rl.sh                 # defaults: 3 repeats, pendulum 80 it, cart-pole 60 it
#   scripts/compare-rsl-rl.sh --repeats 1 --tasks cartpole-swingup --threads 1 --iterations 20
#
# Any arguments go to compare_rsl_rl.py. Results: a Markdown table on stdout (the last line is
# one JSON object) and results.csv / runs.csv / results.json / table.md in --out
# (default runs/compare-rsl-rl/).
#
# Environment:
#   VENV=DIR            Python venv to use (default .venv-compare/ at the repo root, gitignored,
#                       created on first use and reused; pip-installs the pins below from PyPI;
#                       the PyPI torch wheel pulls CUDA packages, the runs use the CPU only).
#                       A VENV you name is only checked, never modified.
#   PYTHON=python3      interpreter that creates the default venv (needs Python >= 3.11).
#   FASTGRASP_BIN=PATH  use this fastgrasp binary instead of `cargo build --release --locked -p fastgrasp`.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

pins=(torch==2.15.0 rsl-rl-lib==6.1.0 mujoco==3.17.0)
default_venv="$root/.venv-compare"
venv="${VENV:-$default_venv}"

check_venv() {
  "$1/bin/python" - "${pins[@]}" <<'PY'
import sys
from importlib.metadata import version, PackageNotFoundError
if sys.version_info < (3, 11):
    sys.exit(f"Python {sys.version.split()[0]}: need >= 3.11")
bad = []
for pin in sys.argv[1:]:
    name, want = pin.split("==")
    try:
        got = version(name)
    except PackageNotFoundError:
        got = None
    # torch's PyPI wheel reports e.g. 2.15.0+cu132
    if got is None or got.split("+")[0] != want:
        bad.append(f"{name} {got or 'missing'} (want {want})")
if bad:
    sys.exit("venv mismatch: " + ", ".join(bad))
PY
}

if [ "$venv" = "$default_venv" ]; then
  if [ ! -x "$venv/bin/python" ]; then
    echo "compare-rsl-rl: creating $venv" >&2
    "${PYTHON:-python3}" -m venv "$venv"
  fi
  if ! check_venv "$venv" 2>/dev/null; then
    echo "compare-rsl-rl: installing ${pins[*]} into $venv (from PyPI)" >&2
    "$venv/bin/python" -m pip install --quiet "${pins[@]}"
  fi
fi
check_venv "$venv" || { echo "compare-rsl-rl: $venv does not hold ${pins[*]}" >&2; exit 1; }

if [ -z "${FASTGRASP_BIN:-}" ]; then
  "$root/scripts/setup-mujoco.sh"
  echo "compare-rsl-rl: cargo build --release --locked -p fastgrasp" >&2
  cargo build --release --locked -p fastgrasp
  # cargo puts it under CARGO_TARGET_DIR when that is set (CI keeps a persistent one).
  target_dir="${CARGO_TARGET_DIR:-$root/target}"
  case "$target_dir" in /*) ;; *) target_dir="$root/$target_dir" ;; esac
  FASTGRASP_BIN="$target_dir/release/fastgrasp"
fi
export FASTGRASP_BIN

exec "$venv/bin/python" "$root/scripts/compare_rsl_rl.py" --bin "$FASTGRASP_BIN" --python "$venv/bin/python" "$@"
