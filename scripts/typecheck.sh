#!/usr/bin/env bash
# mypy over the whole `ari_twin` package. The package maps folders with setuptools' package-dir, and
# the editable install finds them through an import hook that mypy cannot follow, so this links the
# folders into build/typecheck/ari_twin (directory symlinks: new modules are seen without a reinstall)
# and checks that tree. Errors name the checkout's own files.
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-.venv/bin/python}
[[ $python == /* || $python != */* ]] || python=$PWD/$python  # absolute: mypy runs from the link tree
tree=build/typecheck/ari_twin
rm -rf build/typecheck
mkdir -p "$tree"
ln -s ../../../ari_twin/__init__.py "$tree/__init__.py"
for folder in base models sim controllers gesture_retarget perception learning cli; do
    ln -s "../../../$folder" "$tree/$folder"
done
cd build/typecheck
set -o pipefail
# Report the checkout's paths (sim/world.py), not the link tree's (ari_twin/sim/world.py).
"$python" -m mypy --config-file ../../pyproject.toml -p ari_twin | sed -E 's#^ari_twin/([a-z_]+/)#\1#'
