"""Where sweep work runs: a local process pool (default) or a Dask distributed cluster.

Both take a top-level (picklable) function and a list of work items, and yield
``(item_index, result)`` as items complete, in completion order.  Results must not depend on
which worker ran them; the store orders them by id.  On a Dask cluster a worker lost mid-sweep costs
time only: its tasks run again elsewhere (:func:`run_dask`).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from cagekit.errors import UserError

__all__ = ["run_local", "run_dask", "run_items"]


def _single_thread_env() -> None:
    # Each worker process is one core's worth of work: keep BLAS and Numba from oversubscribing.
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    _die_with_parent()


def _die_with_parent() -> None:
    """Linux: ask the kernel to end this worker when the sweep process dies (killed, or terminated
    without cleanup), so no orphaned worker keeps computing results nobody will store."""
    import sys

    if not sys.platform.startswith("linux"):
        return
    import ctypes
    import signal

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # no prctl: the worker may outlive a killed parent
        return
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


def run_local(fn: Callable, items: Sequence, workers: int | None = None) -> Iterator[tuple[int, object]]:
    """Run ``fn(item)`` on a local process pool of ``workers`` processes (default: CPU count).

    ``workers=1`` runs in this process (no pool), which is easiest to debug and profile.
    At most ``2 * workers`` items are in flight, so an interrupt loses little.
    """
    workers = workers or os.cpu_count() or 1
    if workers == 1:
        for i, it in enumerate(items):
            yield i, fn(it)
        return
    import multiprocessing as mp

    ctx = mp.get_context("spawn")  # fork after Numba/threads is unsafe
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_single_thread_env) as pool:
        pending: dict = {}
        nxt = 0
        try:
            while nxt < len(items) or pending:
                while nxt < len(items) and len(pending) < 2 * workers:
                    pending[pool.submit(fn, items[nxt])] = nxt
                    nxt += 1
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    i = pending.pop(fut)
                    yield i, fut.result()
        except BaseException:
            for fut in pending:
                fut.cancel()
            raise


def run_dask(fn: Callable, items: Sequence, scheduler: str, *, item_bytes: int | None = None,
             memory_option: str = "--per-joint") -> Iterator[tuple[int, object]]:
    """Run ``fn(item)`` on the Dask distributed cluster at ``scheduler`` (e.g. ``tcp://host:8786``).

    **Lost workers.**  A worker that dies mid-sweep (killed, out of memory, its machine gone) loses the
    tasks it was running and the results it held; the scheduler runs them again on the other workers (and
    on the worker its nanny restarts), and the results are the same, since ``fn`` is a pure function of
    its item (``tests/design/test_dask_faults.py`` kills a worker of a planar sweep and compares the store
    with an uninterrupted run's, value for value).  Only a task that was running on a dying worker more
    than ``distributed.scheduler.allowed-failures`` times (Dask's setting, default 3) is given up: Dask
    raises ``KilledWorker`` and this run stops with a UserError; what was stored is kept (``--resume``).
    Tasks that raise an exception are not retried (the exception is the design's, not the cluster's).

    ``item_bytes`` (a task's estimated peak memory): refuse, before submitting anything, when a worker's
    threads times it exceed that worker's memory limit (workers without a limit are not checked).
    """
    try:
        from distributed import Client, KilledWorker, as_completed
    except ImportError:
        raise UserError("running on a cluster needs Dask: pip install 'cagekit[dask]'", source="--scheduler") from None
    try:
        client = Client(scheduler, timeout=os.environ.get("CAGEKIT_DASK_CONNECT_TIMEOUT", "10s"))
    except (OSError, TimeoutError) as exc:
        raise UserError(f"cannot connect to the Dask scheduler {scheduler!r}: {exc}", source="--scheduler") from None
    try:
        if item_bytes:
            _check_worker_memory(client, int(item_bytes), len(items), memory_option)
        futures = client.map(fn, list(items), pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            try:
                result = fut.result()
            except KilledWorker as exc:
                why = " ".join(str(exc).split())  # one line
                raise UserError(f"Dask gave up a task after the workers running it died repeatedly ({why}); the "
                                "designs stored so far are kept: find why the workers die (memory, a crash), then "
                                "rerun with --resume", source="--scheduler") from None
            yield index[fut.key], result
            fut.release()
    finally:
        client.close()


def _check_worker_memory(client, item_bytes: int, n_items: int, option: str) -> None:
    """UserError when some worker's memory limit is below its threads (at most ``n_items``) times ``item_bytes``."""
    from cagekit.metrics.memory import check_memory

    for addr, w in sorted(client.scheduler_info(n_workers=-1).get("workers", {}).items()):
        limit = int(w.get("memory_limit") or 0)
        if limit <= 0:
            continue
        threads = max(1, min(int(w.get("nthreads") or 1), n_items))
        check_memory(threads * item_bytes, what=f"a Dask worker ({addr}, {threads} thread{'s' if threads > 1 else ''})",
                     lower=f"{option} or the worker's threads (or give it more memory)", source=option.split()[0],
                     available=limit)


def run_items(fn: Callable, items: Sequence, workers: int | None = None,
              scheduler: str | None = None, *, item_bytes: int | None = None,
              memory_option: str = "--per-joint") -> Iterator[tuple[int, object]]:
    """Dispatch to :func:`run_dask` when a scheduler address is given, else :func:`run_local`
    (``item_bytes``, ``memory_option``: the Dask cluster's memory check of :func:`run_dask`)."""
    if scheduler:
        return run_dask(fn, items, scheduler, item_bytes=item_bytes, memory_option=memory_option)
    return run_local(fn, items, workers)
