"""Standard JSON out: non-finite numbers (NaN, inf: a metric that is undefined) become null, written atomically."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ari_twin.base.atomic import atomic_output


def finite_or_null(value: Any) -> Any:
    """`value` with every NaN or infinite float, in any nesting of dicts, lists and tuples, replaced by None."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_or_null(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_or_null(v) for v in value]
    return value


def write_json(path: Path | str, value: Any, indent: int | None = 1) -> Path:
    """Write `value` as standard JSON (NaN and inf as null) to `path`, atomically."""
    text = json.dumps(finite_or_null(value), indent=indent, allow_nan=False)
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return Path(path)
