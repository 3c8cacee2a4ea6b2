"""What every experiment's command line shares: --config and --out, comma-separated list flags, and the
run's resolved config.json and exact command written atomically (flags override fields via resolve_config).

Usage in an experiment's `main()`:
    parser = experiment_parser(__doc__, Path("results/NAME"))
    parser.add_argument("--seeds", type=int_list, ...)
    args = parser.parse_args()
    config = resolve_config(NameConfig, args.config, {"seeds": args.seeds, ...})
    command = start_run(args.out, config)  # writes args.out/config.json; the command goes into the results
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import sys
from pathlib import Path
from typing import Any

from ari_twin.base.atomic import atomic_output


def int_list(text: str) -> tuple[int, ...]:
    """argparse type for "0,1,2": a tuple of ints (a one-line argparse error otherwise)."""
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got '{text}'") from None


def str_list(text: str) -> tuple[str, ...]:
    """argparse type for "a,b": a tuple of the stripped, non-empty names."""
    return tuple(s.strip() for s in text.split(",") if s.strip())


def experiment_parser(doc: str | None, default_out: Path) -> argparse.ArgumentParser:
    """A parser described by the module docstring's first line, with --config FILE and --out DIR."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n")[0])
    parser.add_argument("--config", type=Path, default=None, help="JSON config file, e.g. a run's config.json")
    parser.add_argument("--out", type=Path, default=default_out, help=f"results folder (default: {default_out})")
    return parser


def exact_command() -> str:
    """The command line that started this process, as `python -m module args...`."""
    main = sys.modules.get("__main__")
    spec = getattr(main, "__spec__", None)
    module = spec.name if spec is not None else Path(sys.argv[0]).name
    return shlex.join(["python", "-m", module, *sys.argv[1:]])


def start_run(out: Path, config: Any) -> str:
    """Create `out`, write the resolved config (a dataclass) to out/config.json atomically; the exact command."""
    out.mkdir(parents=True, exist_ok=True)
    with atomic_output(out / "config.json") as tmp:
        tmp.write_text(json.dumps(dataclasses.asdict(config), indent=2))
    return exact_command()
