#!/usr/bin/env bash
# Fetch the MuJoCo 3.17.0 runtime (libmujoco.so.3.17.0) from the official PyPI wheel into
# .mujoco/lib/ of this checkout, where .cargo/config.toml points mujoco-rs at it
# (MUJOCO_DYNAMIC_LINK_DIR) and every crate's build script adds it as an rpath.
# Idempotent: does nothing when the library is already there. Needs python3 with pip.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
lib="$root/.mujoco/lib"
so="$lib/libmujoco.so.3.17.0"
if [ -f "$so" ] && [ -L "$lib/libmujoco.so" ]; then
  exit 0
fi
mkdir -p "$lib" "$root/.mujoco/wheel"
echo "fastgrasp setup: downloading mujoco==3.17.0 wheel from PyPI (no dependencies)..." >&2
python3 -m pip download --quiet --no-deps --only-binary=:all: mujoco==3.17.0 -d "$root/.mujoco/wheel" \
  || { echo "error: could not download the mujoco==3.17.0 wheel with pip; check network access to PyPI" >&2; exit 1; }
whl=$(ls "$root"/.mujoco/wheel/mujoco-3.17.0-*.whl | head -n 1)
python3 - "$whl" "$so" <<'PY'
import sys, zipfile, shutil
whl, out = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(whl) as z:
    with z.open("mujoco/libmujoco.so.3.17.0") as src, open(out + ".tmp", "wb") as dst:
        shutil.copyfileobj(src, dst)
import os
os.replace(out + ".tmp", out)
PY
ln -sf libmujoco.so.3.17.0 "$lib/libmujoco.so"
echo "fastgrasp setup: MuJoCo runtime at $lib" >&2
