"""numba when it is installed (the "fast" extra), else plain Python: the one switch for the
compiled loops of the wheel contact (:mod:`rover_env.wheel_contact`) and the height maps
(:mod:`rover_env.height_map`). The terramechanics subpackage keeps its own (it imports nothing
from the env's modules)."""

from __future__ import annotations

__all__ = ["HAVE_NUMBA", "jit"]

try:
    import numba as _numba

    HAVE_NUMBA = True

    def jit(fn):
        """``fn`` compiled by numba (nopython, cached on disk)."""
        return _numba.njit(cache=True)(fn)
except ImportError:  # pragma: no cover - only without the "fast" extra
    HAVE_NUMBA = False

    def jit(fn):
        """``fn`` itself: without numba the loops run as Python."""
        return fn
