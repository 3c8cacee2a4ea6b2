"""`ari-twin`: the parser over every command module, and the entry point."""

from __future__ import annotations

import argparse
import signal
import sys
from collections.abc import Sequence
from types import ModuleType
from typing import NoReturn, Protocol, cast

from ari_twin.base.errors import AriTwinError
from ari_twin.cli import (
    check_limits,
    dataset,
    demo,
    eval_perception,
    export_urdf,
    gesture,
    gesture_corpus,
    info,
    nav_bench,
    play_motion,
    render,
    retarget,
    run_policy,
    track,
    train_perception,
)


class Command(Protocol):
    """What a command module declares (the module itself satisfies it)."""

    NAME: str
    HELP: str

    def add_arguments(self, parser: argparse.ArgumentParser) -> None:
        """Declare the command's arguments on its sub-parser."""

    def run(self, args: argparse.Namespace) -> int:
        """Do the work; returns the exit status."""


_MODULES: tuple[ModuleType, ...] = (
    info,
    play_motion,
    export_urdf,
    retarget,
    check_limits,
    render,
    dataset,
    train_perception,
    eval_perception,
    track,
    gesture_corpus,
    gesture,
    run_policy,
    nav_bench,
    demo,
)
COMMANDS: dict[str, Command] = {m.NAME: cast(Command, m) for m in _MODULES}


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors as one line on stderr (no usage block): `ari-twin CMD: error: ...`, exit 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `ari-twin` (its sub-parsers are OneLineParsers too)."""
    parser = OneLineParser(prog="ari-twin", description="MuJoCo digital twin of PAL Robotics' ARI")
    commands = parser.add_subparsers(dest="command", required=True)
    for name, command in COMMANDS.items():
        command.add_arguments(commands.add_parser(name, help=command.HELP, description=command.HELP))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status: 0 ok, 1 limits violated (check-limits), 2 bad input (one-line message)."""
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as stop:  # argparse: --help (0) or a bad argument (2, its one-line message printed)
        return int(stop.code or 0)
    previous = signal.signal(signal.SIGTERM, _interrupt)  # a kill cleans up like Ctrl-C: no partial files
    try:
        return COMMANDS[args.command].run(args)
    except AriTwinError as err:
        print(f"ari-twin: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ari-twin: interrupted; no partial output was left", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)


def _interrupt(signum: int, frame: object) -> None:
    """SIGTERM handler: raise KeyboardInterrupt, so that every atomic write removes its temporary file."""
    raise KeyboardInterrupt


if __name__ == "__main__":
    sys.exit(main())
