"""Where a sweep's trials run: a local process pool (in-process for one worker) or Ray tasks.

Both yield rows batch by batch as batches finish; trials are deterministic, so the rows do
not depend on the executor or the number of workers.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator, Sequence
from typing import Any

from terrain_speed.data.rows import run_batch, run_one
from terrain_speed.trials.kind import Grid

Rows = list[dict[str, Any]]


def _batches(todo: Sequence[dict[str, Any]], size: int) -> list[Rows]:
    return [list(todo[i : i + size]) for i in range(0, len(todo), size)]


def _ignore_sigint() -> None:
    # Workers leave Ctrl-C to the parent, which saves the completed rows and stops them.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _star_batch(args: tuple[str, Rows, Grid]) -> Rows:
    return run_batch(*args)


def local_results(
    kind: str, todo: Sequence[dict[str, Any]], grid: Grid, workers: int, batch_trials: int
) -> Iterator[Rows]:
    """Yields rows batch by batch from a local process pool (or in-process for 1 worker)."""
    if workers <= 1:
        for inputs in todo:
            yield [run_one(kind, inputs, grid)]
        return
    import multiprocessing

    # spawn: a fresh interpreter per worker, no MuJoCo state inherited through fork.
    ctx = multiprocessing.get_context("spawn")
    pool = ctx.Pool(workers, initializer=_ignore_sigint)
    try:
        args = [(kind, b, grid) for b in _batches(todo, batch_trials)]
        yield from pool.imap_unordered(_star_batch, args)
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def ray_results(
    kind: str,
    todo: Sequence[dict[str, Any]],
    grid: Grid,
    workers: int,
    batch_trials: int,
    address: str | None,
) -> Iterator[Rows]:
    """Yields rows batch by batch from Ray tasks (a local instance of `workers` CPUs, or the
    cluster at `address`)."""
    import ray  # optional extra: terrain-speed[ray]

    if address:
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    else:
        ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    try:
        remote = ray.remote(num_cpus=1, max_retries=0)(run_batch)
        grid_ref = ray.put(grid)
        pending = [remote.remote(kind, b, grid_ref) for b in _batches(todo, batch_trials)]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                yield ray.get(ref)
    finally:
        ray.shutdown()
