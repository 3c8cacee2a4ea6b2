"""argparse types that check a value before any work starts: each failure is argparse's one-line error (exit 2)."""

from __future__ import annotations

import argparse
import math
import os
from collections.abc import Callable
from pathlib import Path


def finite_float(text: str) -> float:
    """A finite number (nan and inf are refused)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got '{text}'") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got '{text}'")
    return value


def float_in(low: float, high: float, *, low_open: bool = False) -> Callable[[str], float]:
    """A finite number in [low, high] (or (low, high] with low_open)."""

    def parse(text: str) -> float:
        value = finite_float(text)
        if value > high or value < low or (low_open and value == low):
            bracket = "(" if low_open else "["
            raise argparse.ArgumentTypeError(f"expected a number in {bracket}{low:g}, {high:g}], got '{text}'")
        return value

    return parse


def int_in(low: int, high: int) -> Callable[[str], int]:
    """An integer in [low, high]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got '{text}'") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected an integer in [{low}, {high}], got '{text}'")
        return value

    return parse


def _check_writable_place(text: str, path: Path) -> None:
    """The nearest existing folder above `path` must be a folder we may write to (missing ones get made)."""
    ancestor = path.parent
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise argparse.ArgumentTypeError(f"cannot write '{text}': '{ancestor}' is a file, not a folder")
    if not os.access(ancestor, os.W_OK):
        raise argparse.ArgumentTypeError(f"cannot write '{text}': '{ancestor}' is not writable (permission denied)")


def output_file(*suffixes: str) -> Callable[[str], Path]:
    """A file to write: one of `suffixes`, not a directory, somewhere we may write (missing folders get made)."""

    def parse(text: str) -> Path:
        path = Path(text)
        if path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"'{text}' must end in {' or '.join(suffixes)}")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"'{text}' is a directory, not a file")
        if path.exists() and not os.access(path, os.W_OK):
            raise argparse.ArgumentTypeError(f"cannot write '{text}' (permission denied)")
        _check_writable_place(text, path)
        return path

    return parse


def input_file(*suffixes: str) -> Callable[[str], Path]:
    """An existing, readable file with one of `suffixes`."""

    def parse(text: str) -> Path:
        path = Path(text)
        if suffixes and path.suffix.lower() not in suffixes:
            raise argparse.ArgumentTypeError(f"'{text}': expected a {' or '.join(suffixes)} file")
        if not path.is_file():
            raise argparse.ArgumentTypeError(f"'{text}' is not a file" if path.exists() else f"'{text}' does not exist")
        if not os.access(path, os.R_OK):
            raise argparse.ArgumentTypeError(f"cannot read '{text}' (permission denied)")
        return path

    return parse


def output_folder(text: str) -> Path:
    """A folder to write into: not a file, somewhere we may write (missing folders get made)."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"'{text}' is a file, not a folder")
    _check_writable_place(text, path)
    return path
