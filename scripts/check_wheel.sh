#!/usr/bin/env bash
# Build the wheel, install it into a fresh virtual environment, and run `ari-twin info` from outside
# the checkout: the model files must come from the installed package, not from the source tree.
set -euo pipefail
python=${PYTHON:-python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$python" -m pip wheel --quiet --no-deps --no-build-isolation -w "$work/dist" .
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet "$work"/dist/ari_twin-*.whl
cd "$work"
MUJOCO_GL=egl "$work/venv/bin/ari-twin" info --json > info.json
"$work/venv/bin/python" - <<'PY'
import importlib.util, json, pathlib, sys, zipfile
from ari_twin import models
info = json.loads(pathlib.Path("info.json").read_text())
assert len(info["actuators"]) == 14, info["actuators"]
assert "site-packages" in str(models.SCENE_XML), models.SCENE_XML
wheel = next(pathlib.Path("dist").glob("ari_twin-*.whl"))
tops = {name.split("/")[0] for name in zipfile.ZipFile(wheel).namelist() if ".dist-info/" not in name}
assert tops == {"ari_twin"}, f"the wheel installs more than one top-level package: {sorted(tops)}"
for generic in ("sim", "models", "learning", "controllers", "perception", "gesture_retarget", "base", "cli"):
    assert importlib.util.find_spec(generic) is None, f"'import {generic}' finds something after installing the wheel"
print(f"wheel OK: one top-level package (ari_twin), {len(info['joints'])} joints, model files from {models.ARI_MJCF_DIR}")
PY
