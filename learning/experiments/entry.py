"""What every experiment's command line shares: --config FILE and --out DIR, a flag for every field of the
experiment's config dataclass (help from the field's docstring; nested fields dotted, `--meta.iterations`),
and the run's resolved config.json and exact command written atomically.

Usage in an experiment's `main()`:
    parser = experiment_parser(__doc__, Path("results/NAME"), NameConfig)
    args, config = parse_config(parser, NameConfig)  # file, then flags; validated
    command = start_run(args.out, config)  # writes args.out/config.json; the command goes into the results
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import shlex
import sys
import types
import typing
from pathlib import Path
from typing import Any, Literal, Protocol, TypeVar

from ari_twin.base.argtypes import finite_float
from ari_twin.base.atomic import atomic_output
from ari_twin.learning.experiments.configs import field_docs, resolve_config


class ExperimentConfig(Protocol):
    """A frozen dataclass of an experiment's settings that can check itself."""

    def validate(self) -> None:
        """Raise ValueError naming the first bad field."""


C = TypeVar("C", bound=ExperimentConfig)


def boolean(text: str) -> bool:
    """argparse type for true/false (also yes/no, 1/0)."""
    words = {"true": True, "yes": True, "1": True, "false": False, "no": False, "0": False}
    if text.lower() not in words:
        raise argparse.ArgumentTypeError(f"expected true or false, got '{text}'")
    return words[text.lower()]


def int_list(text: str) -> tuple[int, ...]:
    """argparse type for "0,1,2": a tuple of ints (a one-line argparse error otherwise)."""
    try:
        return tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got '{text}'") from None


def float_list(text: str) -> tuple[float, ...]:
    """argparse type for "0.2,0.8": a tuple of finite floats (a one-line argparse error otherwise)."""
    return tuple(finite_float(s) for s in text.split(",") if s.strip())


def str_list(text: str) -> tuple[str, ...]:
    """argparse type for "a,b": a tuple of the stripped, non-empty names."""
    return tuple(s.strip() for s in text.split(",") if s.strip())


def _flag_kind(kind: Any) -> dict[str, Any]:
    """add_argument's type/choices/metavar for a field annotation."""
    origin, arguments = typing.get_origin(kind), typing.get_args(kind)
    if origin in (typing.Union, types.UnionType):  # X | None: the flag gives an X
        return _flag_kind(next(a for a in arguments if a is not type(None)))
    if origin is Literal:
        return {"type": str, "choices": arguments}
    if origin is tuple:
        lists = {int: (int_list, "N,N,..."), float: (float_list, "X,X,...")}
        parser, metavar = lists.get(arguments[0], (str_list, "A,B,..."))
        return {"type": parser, "metavar": metavar}
    parsers: dict[Any, Any] = {bool: boolean, int: int, float: finite_float, str: str}
    return {"type": parsers[kind], "metavar": {bool: "BOOL", int: "N", float: "X", str: "TEXT"}[kind]}


def config_flags(cls: type, prefix: str = "") -> list[tuple[str, dict[str, Any]]]:
    """(dest, add_argument keywords) for every leaf field of dataclass `cls`; nested fields get dotted dests."""
    hints = typing.get_type_hints(cls)
    docs = field_docs(cls)
    defaults = cls()
    flags: list[tuple[str, dict[str, Any]]] = []
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        dest = prefix + f.name
        if dataclasses.is_dataclass(hints[f.name]):
            flags += config_flags(hints[f.name], dest + ".")  # type: ignore[arg-type]
            continue
        default = getattr(defaults, f.name)
        shown = ",".join(map(str, default)) if isinstance(default, tuple) else default
        help_text = f"{docs.get(f.name, '')} (default: {shown})".replace("%", "%%")
        flags.append((dest, {"dest": dest, "default": None, "help": help_text, **_flag_kind(hints[f.name])}))
    return flags


def experiment_parser(doc: str | None, default_out: Path, config_cls: type) -> argparse.ArgumentParser:
    """A parser described by the module docstring's first line: --config FILE, --out DIR, and one flag per
    field of `config_cls` (`--steps-per-task`, `--agent.epsilon`, ...) that overrides the file's value."""
    parser = argparse.ArgumentParser(description=(doc or "").split("\n")[0])
    parser.add_argument("--config", type=Path, default=None, help="JSON config file, e.g. a run's config.json")
    parser.add_argument("--out", type=Path, default=default_out, help=f"results folder (default: {default_out})")
    fields = parser.add_argument_group(f"{config_cls.__name__} fields (defaults when no --config is given)")
    for dest, keywords in config_flags(config_cls):
        fields.add_argument("--" + dest.replace("_", "-"), **keywords)
    return parser


def parse_config(parser: argparse.ArgumentParser, cls: type[C], argv: list[str] | None = None) -> tuple[Any, C]:
    """Parsed arguments and the config: --config's file (or the defaults), the flags given on top, then
    `validate()`; a bad file or value is a one-line parser error (exit 2)."""
    args = parser.parse_args(argv)
    values = vars(args)
    overrides = {dest: values[dest] for dest, _ in config_flags(cls)}
    try:
        config = resolve_config(cls, args.config, overrides)
        config.validate()
    except (ValueError, TypeError) as err:
        parser.error(str(err))
    return args, config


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
