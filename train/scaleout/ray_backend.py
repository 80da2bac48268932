"""Ray as a backend for the job lists of ``train.evaluate``: each job one Ray task.

    python -m train.evaluate --policy closed_loop best_fixed_12rpm --backend ray --out DIR
    python -m train.evaluate ... --backend ray --address HEAD_IP:6379     # an existing cluster

Why a separate module: Ray is an optional extra (``pip install -e ".[ray]"``); ``train.evaluate``
only dispatches to :func:`map_jobs`, and imports this module (and so Ray) only when
``--backend ray`` is asked for. The results are handed on as they finish (the progress bars)
and returned in the order of the jobs, so the CSV and the report are those of the local backend
for the same seeds.

On a cluster every node needs the project installed (the tasks import ``train.evaluate`` by
name) and any model ``.zip`` at the same absolute path (a shared file system).
"""

from __future__ import annotations

import importlib.util
import logging
import os
from collections.abc import Callable, Sequence
from typing import Any

log = logging.getLogger(__name__)

#: What to run to get Ray, in the error raised when it is missing.
INSTALL_HINT = 'pip install -c constraints.txt -e ".[ray]"'


def ray_available() -> bool:
    """Whether Ray can be imported (checked without importing it: that takes seconds)."""
    return importlib.util.find_spec("ray") is not None


def require_ray() -> None:
    """Raise ImportError with the install command when Ray is not installed."""
    if not ray_available():
        raise ImportError(f"Ray is not installed; install the ray extra: {INSTALL_HINT}")


def init(address: str | None = None) -> bool:
    """Connect to Ray: reuse a running session (e.g. a test's), else join the cluster at
    ``address``, else start a local Ray with this machine's cores. Returns whether this call
    started the session (and so should shut it down)."""
    import ray

    if ray.is_initialized():
        if address is not None:
            log.info("Ray is already initialized: using it, not address=%r", address)
        return False
    if address is None:
        # "local": always a new local Ray, never a `ray start` cluster found on this machine
        ray.init(address="local", num_cpus=os.cpu_count())
    else:
        ray.init(address=address)
    return True


def map_jobs(fn: Callable[[Any], Any], jobs: Sequence[Any], address: str | None = None,
             num_cpus: float = 1,
             on_done: Callable[[int, Any], None] | None = None) -> list[Any]:
    """``[fn(job) for job in jobs]``, each call a Ray task reserving ``num_cpus`` CPUs; in the
    order of ``jobs``. ``on_done(index, result)`` is called as each task finishes, in the order
    they finish (a progress bar). ``fn`` must be importable by name on the workers (a
    module-level function). A Ray session started here is shut down at the end."""
    require_ray()
    import ray

    started = init(address)
    try:
        task = ray.remote(num_cpus=num_cpus)(fn)
        resources = ray.cluster_resources().get("CPU", 0)
        log.info("Ray: %d jobs on %g CPUs", len(jobs), resources)
        refs = [task.remote(job) for job in jobs]
        index_of = {ref: k for k, ref in enumerate(refs)}
        results: list[Any] = [None] * len(refs)
        pending = list(refs)
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                k = index_of[ref]
                results[k] = ray.get(ref)
                if on_done is not None:
                    on_done(k, results[k])
        return results
    finally:
        if started:
            ray.shutdown()
