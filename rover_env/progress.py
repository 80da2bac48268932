"""Progress bars of the long commands (evaluation, the demo, the best-fixed search, the
margin study, the soak): tqdm (a base dependency) when stdout is a terminal, otherwise objects
with tqdm's methods that draw nothing. Every command turns them off with ``--no-progress-bar``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["ProgressBars", "add_progress_bar_flag", "progress_bar", "progress_enabled"]



def add_progress_bar_flag(parser: argparse.ArgumentParser) -> None:
    """``--progress-bar`` / ``--no-progress-bar`` (default on; a bar is only drawn when
    stdout is a terminal, :func:`progress_enabled`)."""
    parser.add_argument("--progress-bar", action=argparse.BooleanOptionalAction, default=True,
                        help="show a progress bar when stdout is a terminal (default: on)")


def progress_enabled(flag: bool = True, stream=None) -> bool:
    """Whether to draw a bar: ``flag`` (the command's ``--[no-]progress-bar``) and ``stream``
    (default stdout) a terminal."""
    stream = sys.stdout if stream is None else stream
    try:
        tty = bool(stream.isatty())
    except (AttributeError, ValueError):  # no isatty, or closed
        tty = False
    return bool(flag) and tty


class _NoBar:
    """What :func:`progress_bar` returns when disabled: tqdm's methods, doing nothing."""

    n = 0

    def __init__(self, iterable: Iterable | None = None) -> None:
        self._iterable = iterable

    def __iter__(self):
        return iter(self._iterable if self._iterable is not None else ())

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def update(self, n: int = 1) -> None:
        self.n += n

    def set_description(self, desc: str | None = None, refresh: bool = True) -> None:
        pass

    def set_postfix_str(self, s: str = "", refresh: bool = True) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(iterable: Iterable | None = None, *, total: int | None = None,
                 desc: str | None = None, unit: str = "it", enabled: bool = True, **kwargs):
    """A tqdm bar (``enabled``) or an object with tqdm's ``update``/``set_description``/
    ``close`` that draws nothing (and iterates over ``iterable``)."""
    if not enabled:
        return _NoBar(iterable)
    try:
        from tqdm.auto import tqdm
    except ImportError:  # tqdm removed from the install: no bar
        return _NoBar(iterable)

    return tqdm(iterable, total=total, desc=desc, unit=unit, dynamic_ncols=True, **kwargs)


class ProgressBars:
    """One bar per key (e.g. per condition: episodes done / total), drawn one under another;
    ``update(key, n)`` as results come in. A no-op when not ``enabled``."""

    def __init__(self, totals: Mapping[str, int], *, unit: str = "it", enabled: bool = True,
                 desc: str = "{key}", **bar_kwargs: Any) -> None:
        width = max((len(desc.format(key=k)) for k in totals), default=0)
        # tqdm stacks bars open at once (under any bar already open, e.g. train.demo's)
        self.bars = {key: progress_bar(total=total, desc=desc.format(key=key).ljust(width),
                                       unit=unit, enabled=enabled, **bar_kwargs)
                     for key, total in totals.items()}

    def update(self, key: str, n: int = 1) -> None:
        self.bars[key].update(n)

    def done(self, key: str) -> int:
        """The count reached by ``key``'s bar."""
        return self.bars[key].n

    def close(self) -> None:
        for bar in self.bars.values():
            bar.close()

    def __enter__(self) -> ProgressBars:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
