"""Every module imports only its own layer's package and the layers below it, and the install is one package."""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# Bottom to top (DESIGN.md). Packages on one rank may not import each other; learning may use the
# rank below it (gesture_retarget, perception), as the design allows.
LAYERS = {
    "base": 0,
    "models": 1,
    "sim": 2,
    "controllers": 3,
    "gesture_retarget": 4,
    "perception": 4,
    "learning": 5,
    "cli": 6,
}
OLD_TOP_LEVEL = set(LAYERS) - {"base", "cli"}


def _modules() -> list[Path]:
    return sorted(p for folder in LAYERS for p in (ROOT / folder).rglob("*.py") if ".venv" not in p.parts)


def imported_packages(source: str) -> list[tuple[int, str]]:
    """(line, top folder) of every `ari_twin.<folder>` import in a module, wherever it sits (functions too)."""
    found = []
    for node in ast.walk(ast.parse(source)):
        names = []
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names = [node.module] + [f"{node.module}.{alias.name}" for alias in node.names if node.module == "ari_twin"]
        for name in names:
            parts = name.split(".")
            if parts[0] == "ari_twin" and len(parts) > 1:
                found.append((node.lineno, parts[1]))
            elif parts[0] in OLD_TOP_LEVEL:
                found.append((node.lineno, f"<top-level {parts[0]}>"))
    return found


def layer_violations(folder: str, source: str) -> list[str]:
    """What in `source` (a module of `folder`) goes up a layer, sideways, or past the namespace."""
    wrong = []
    for line, target in imported_packages(source):
        if target not in LAYERS:
            wrong.append(f"line {line}: import of {target} (use ari_twin.<package>)")
        elif LAYERS[target] > LAYERS[folder] or (LAYERS[target] == LAYERS[folder] and target != folder):
            wrong.append(f"line {line}: {folder} (layer {LAYERS[folder]}) imports {target} (layer {LAYERS[target]})")
    return wrong


def test_the_checker_sees_upward_sideways_and_unnamespaced_imports():
    assert layer_violations("sim", "from ari_twin.controllers.ari import AriController") != []
    assert layer_violations("sim", "def f():\n    import ari_twin.learning.envs\n") != []
    assert layer_violations("perception", "from ari_twin.gesture_retarget import ik") != []
    assert layer_violations("controllers", "from sim.robot import load_model") != []
    assert layer_violations("learning", "from ari_twin.perception import x\nfrom ari_twin.base.errors import E") == []
    assert layer_violations("cli", "from ari_twin import learning") == []


@pytest.mark.parametrize("path", _modules(), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_module_imports_up_a_layer(path: Path):
    folder = path.relative_to(ROOT).parts[0]
    assert layer_violations(folder, path.read_text()) == []


def test_the_package_list_covers_every_folder_with_an_init():
    """pyproject's explicit package list (needed with package-dir) misses no sub-package."""
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    mapping = config["package-dir"]
    expected = {"ari_twin"}
    for package, folder in mapping.items():
        for init in (ROOT / folder).rglob("__init__.py"):
            relative = init.parent.relative_to(ROOT / folder).parts
            expected.add(".".join((package, *relative)))
    assert set(config["packages"]) == expected
    assert set(mapping) == {"ari_twin"} | {f"ari_twin.{folder}" for folder in LAYERS}
