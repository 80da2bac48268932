"""What the command lines (``rover_env.soak`` and :mod:`train`) share: the name on their usage
line (:func:`command_prog`), the counts in their messages (:func:`counted`) and argparse value
types, each of which rejects a bad value with argparse's usage error, naming the flag
(``argument --episodes: must be >= 1, got 0``), before any work is done."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .validation import positive

__all__ = ["command_prog", "counted", "int_at_least", "positive_float"]


def command_prog(module: str) -> str:
    """The command's name for its usage line: the console script's (``rover-train``) when the
    process runs as one, else ``python -m <module>``."""
    name = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    return name if name.startswith("rover-") else f"python -m {module}"


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """``n`` and the noun, singular for one: ``counted(1, "episode")`` is ``"1 episode"``,
    ``counted(3, "policy", "policies")`` is ``"3 policies"``."""
    return f"{n} {noun if n == 1 else (plural or noun + 's')}"


def int_at_least(minimum: int, below: int | None = None):
    """An argparse type: an int ``minimum <= value`` (and ``value < below`` if given)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        if below is not None and value >= below:
            raise argparse.ArgumentTypeError(f"must be < {below}, got {value}")
        return value

    parse.__name__ = f"int >= {minimum}"
    return parse


def positive_float(text: str) -> float:
    """An argparse type: a finite float > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    try:
        return positive("value", value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be finite and > 0, got {value!r}") from None
