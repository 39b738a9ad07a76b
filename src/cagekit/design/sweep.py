"""The one sweep framework used by every design study (planar, passive, asymmetric, spatial).

A study provides a stable list of designs ``(id, params)`` and a top-level scoring function
``score_batch(batch) -> list[DesignResult]``.  :func:`run_sweep` skips designs already in the
store (resume), sends batches to an executor, and writes each finished batch in one transaction,
so killing the process loses at most the batches in flight.  Scoring is timed in the worker (:func:`timed_batch`) and the
seconds are stored beside the results (not part of them).  Scores are pure functions of the
design and the configuration: the same inputs give the same results for any number of workers, and
a Dask worker lost mid-sweep changes none of them (its tasks run again elsewhere,
:func:`cagekit.design.executors.run_dask`).  Given a per-design memory estimate, a sweep that would not
fit in memory refuses before it starts.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from cagekit.design.executors import run_items
from cagekit.design.store import DesignResult, SweepStore

__all__ = ["SweepSummary", "run_sweep", "check_local_memory", "design_memory", "local_threads", "timed_batch"]


@dataclass(frozen=True)
class SweepSummary:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    path : Path
        The SQLite store.
    designs : int
        Designs stored in this stage after the run (earlier runs included).
    computed : int
        Designs scored by this run.
    skipped : int
        Designs already in the store (resume), not scored again.
    elapsed_s : float
        Wall time of the run (s).
    """

    path: Path
    designs: int
    computed: int
    skipped: int
    elapsed_s: float


def timed_batch(batch, score_batch: Callable[..., list[DesignResult]], config: dict, each: bool = False
                ) -> tuple[list[DesignResult], list[float]]:
    """``score_batch(batch, config)`` timed: (results, wall seconds per design).  With ``each``, one design at a
    time, each timed (for scorers that score designs independently, whose results are then the batch's); without,
    the batch at once (a scorer may vectorise over it) and each design gets the batch's mean."""
    if not each:
        t = time.perf_counter()
        results = score_batch(batch, config)
        return results, [(time.perf_counter() - t) / max(len(batch), 1)] * len(results)
    results, seconds = [], []
    for item in batch:
        t = time.perf_counter()
        results.extend(score_batch([item], config))
        seconds.append(time.perf_counter() - t)
    return results, seconds


def _batches(seq: Sequence, size: int) -> list:
    return [list(seq[i:i + size]) for i in range(0, len(seq), size)]


def design_memory(todo: Sequence[tuple[str, dict]], config: dict, memory: Callable[..., int], threads: int) -> int:
    """The largest ``memory(params, config, threads)`` (peak bytes of scoring one design) over ``todo``."""
    return max((int(memory(params, config, threads)) for _, params in todo), default=0)


def local_threads(workers: int | None) -> int:
    """Compiled-kernel threads of a design scored on ``workers`` local processes: this process's own for one
    worker (it runs here), else the pool workers' (``NUMBA_NUM_THREADS``, 1 unless set)."""
    if (workers or os.cpu_count() or 1) == 1:
        from cagekit.metrics.memory import kernel_threads

        return kernel_threads()
    return int(os.environ.get("NUMBA_NUM_THREADS") or 1)


def check_local_memory(per_design: int, tasks: int, workers: int | None, *, lower: str,
                       source: str | None = None, available: int | None = None) -> int:
    """UserError, before the sweep starts, when ``tasks`` batches on ``workers`` local processes would need more
    memory than is available: each running worker holds one design at a time (``per_design`` bytes at most)
    plus its own interpreter and compiled kernels (:data:`cagekit.metrics.memory.WORKER_BASELINE_BYTES`);
    one worker runs in this process.  The message says to lower ``lower``, or the workers when fewer would
    fit.  Returns the estimate in bytes."""
    from cagekit.metrics.memory import WORKER_BASELINE_BYTES, available_bytes, check_memory, format_bytes

    w = workers or os.cpu_count() or 1
    running = max(1, min(w, tasks))
    one = per_design if w == 1 else per_design + WORKER_BASELINE_BYTES
    need = one * (1 if w == 1 else running)
    avail = available_bytes() if available is None else available
    what = (f"the sweep ({running} worker{'s' if running > 1 else ''} at once, each up to {format_bytes(per_design)} "
            "per design)")
    if running > 1 and avail is not None and one <= avail:
        lower = f"--workers (at most {max(1, avail // one)} fit) or {lower}"
    return check_memory(need, what=what, lower=lower, source=source, available=avail)


def run_sweep(kind: str, designs: Sequence[tuple[str, dict]], score_batch: Callable[..., list[DesignResult]],
              out: str | Path, config: dict, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, batch_size: int = 8, progress: bool = True,
              limit: int | None = None, stage: str = "", memory: Callable[..., int] | None = None,
              memory_option: str = "--per-joint", time_each: bool = False) -> SweepSummary:
    """Score ``designs`` with ``score_batch(batch, config)`` and store them in SQLite at ``out``.

    Parameters
    ----------
    kind : str
        Study name stored in the database (``planar``, ``passive``, ...).
    designs : sequence of (id, params)
        Stable order and ids; ``params`` are JSON-serialisable.
    score_batch : callable
        Top-level function ``(list of (id, params), config) -> list of DesignResult``.
    config : dict
        Everything besides the design that the score depends on; hashed, and checked on resume.
    limit : int, optional
        Stop after this many new designs (useful to split a long sweep over sessions).
    stage : str
        A further stage of the sweep in ``out`` (:data:`cagekit.design.store.STAGES`), e.g. the
        planar refinement; its own configuration and resume.
    memory : callable, optional
        ``memory(params, config, threads)``: peak bytes of scoring one design with ``threads`` compiled-kernel
        threads (the planar sweep's is ``cagekit.cli.cmd_sweep.planar_design_memory``, from
        :func:`cagekit.metrics.memory.planar_run_bytes`).  Given, the sweep refuses up front (UserError
        saying to lower ``memory_option``, which starts with the option's name) when the designs left to
        score would not fit: on local workers, their count times the largest design's estimate
        (:func:`check_local_memory`); on a Dask cluster, a task's estimate times a worker's threads against
        that worker's memory limit (:func:`cagekit.design.executors.run_dask`).
    time_each : bool
        Time each design of a batch on its own (:func:`timed_batch`; for scorers of independent designs);
        otherwise each design is stored with its batch's mean time.
    """
    from cagekit.progress import progress_bar

    t0 = time.perf_counter()
    new_file = not stage and not Path(out).exists()
    store = SweepStore.create(out, kind, config, resume=resume, stage=stage)
    stored = False
    try:
        done = store.done_ids()
        todo = [d for d in designs if d[0] not in done]
        already = len(designs) - len(todo)
        if limit is not None:
            todo = todo[:limit]
        item_bytes = None
        if memory is not None and todo:
            if scheduler:
                item_bytes = design_memory(todo, config, memory, os.cpu_count() or 1)
            else:
                check_local_memory(design_memory(todo, config, memory, local_threads(workers)),
                                   -(-len(todo) // batch_size),
                                   workers, lower=memory_option, source=memory_option.split()[0])
        fn = partial(timed_batch, score_batch=score_batch, config=config, each=time_each)
        computed = 0
        with progress_bar(disable=not progress) as bar:
            task = bar.add_task(f"{kind} {stage or 'sweep'}", total=already + len(todo), completed=already)
            # Test hook: a pause per batch lets the kill-and-resume test interrupt mid-sweep.
            delay = float(os.environ.get("CAGEKIT_SWEEP_DELAY_S", "0") or 0)
            for _, (res, secs) in run_items(fn, _batches(todo, batch_size), workers=workers, scheduler=scheduler,
                                            item_bytes=item_bytes, memory_option=memory_option):
                computed += store.write(res, secs)
                stored = True
                bar.advance(task, len(res))
                if delay:
                    time.sleep(delay)
        return SweepSummary(Path(out), len(store.done_ids()), computed, already,
                            time.perf_counter() - t0)
    except BaseException:
        if new_file and not stored:  # failed at start (e.g. an unreachable --scheduler): leave no empty store
            store.close()
            Path(out).unlink(missing_ok=True)
        raise
    finally:
        store.close()
