"""Progress bars of the long commands (evaluation, the demo, the best-fixed search, the
margin study, the soak): tqdm (a base dependency) when stdout is a terminal, otherwise objects
with tqdm's methods that draw nothing. Every command turns them off with ``--no-progress-bar``.

While a bar is drawn, lines printed to stdout and the root logger's console lines go through
tqdm's ``external_write_mode`` (what ``tqdm.write`` does): the bars are cleared, the line is
written, the bars are drawn again under it, so no line lands on a bar's line."""

from __future__ import annotations

import argparse
import contextlib
import logging
import sys
from collections.abc import Iterable, Mapping
from typing import Any

__all__ = ["ProgressBars", "add_progress_bar_flag", "progress_bar", "progress_enabled"]


class _LinesBesideBars:
    """A text stream that writes whole lines inside tqdm's ``external_write_mode`` for the bars
    drawn on ``bar_stream`` (cleared before the line, redrawn after it); a partial line waits
    for its end (or for :meth:`close`)."""

    def __init__(self, wrapped, tqdm_class, bar_stream) -> None:
        self._wrapped, self._tqdm, self._bar_stream = wrapped, tqdm_class, bar_stream
        self._pending = ""

    @property
    def wrapped(self):
        """The stream the lines go to (a logging handler already writing to it is redirected
        too, so that its lines also wait for the bars)."""
        return self._wrapped

    def write(self, text: str) -> int:
        lines, newline, self._pending = (self._pending + text).rpartition("\n")
        if newline:
            with self._tqdm.external_write_mode(file=self._bar_stream):
                self._wrapped.write(lines + newline)
                self._wrapped.flush()
        return len(text)

    def flush(self) -> None:
        self._wrapped.flush()

    def close(self) -> None:
        """Write what is left of a partial line (the wrapped stream stays open)."""
        if self._pending:
            self._wrapped.write(self._pending)
            self._pending = ""
        self._wrapped.flush()

    def __getattr__(self, name: str):
        return getattr(self._wrapped, name)


class _BesideBars:
    """Routes stdout and the root logger's console handlers through :class:`_LinesBesideBars`
    while at least one bar is open (``enter`` on each bar's start, ``leave`` on its close)."""

    def __init__(self) -> None:
        self._open = 0
        self._stack: contextlib.ExitStack | None = None

    def enter(self, tqdm_class, bar_stream) -> None:
        self._open += 1
        if self._open > 1:
            return
        stack = contextlib.ExitStack()
        stdout = _LinesBesideBars(sys.stdout, tqdm_class, bar_stream)
        stack.callback(stdout.close)
        stack.enter_context(contextlib.redirect_stdout(stdout))
        for handler in logging.getLogger().handlers:
            if type(handler) is logging.StreamHandler and handler.stream in (sys.__stdout__,
                                                                           sys.__stderr__,
                                                                           stdout.wrapped):
                stream = _LinesBesideBars(handler.stream, tqdm_class, bar_stream)
                original = handler.setStream(stream)
                stack.callback(handler.setStream, original)
                stack.callback(stream.close)
        self._stack = stack

    def leave(self) -> None:
        self._open -= 1
        if self._open == 0 and self._stack is not None:
            self._stack.close()
            self._stack = None


_BESIDE_BARS = _BesideBars()


def _bar_class():
    """tqdm's bar, opening and closing :data:`_BESIDE_BARS` with each bar it draws."""
    from tqdm.auto import tqdm

    class Bar(tqdm):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            self._beside_bars = not self.disable
            if self._beside_bars:
                _BESIDE_BARS.enter(tqdm, self.fp)

        def close(self) -> None:
            try:
                super().close()
            finally:
                if getattr(self, "_beside_bars", False):
                    self._beside_bars = False
                    _BESIDE_BARS.leave()

    return Bar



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
        bar_class = _bar_class()
    except ImportError:  # tqdm removed from the install: no bar
        return _NoBar(iterable)
    kwargs.setdefault("dynamic_ncols", True)
    return bar_class(iterable, total=total, desc=desc, unit=unit, **kwargs)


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
