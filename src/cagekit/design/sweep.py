"""The one sweep framework used by every design study (planar, passive, asymmetric, spatial).

A study provides a stable list of designs ``(id, params)`` and a top-level scoring function
``score_batch(batch) -> list[DesignResult]``.  :func:`run_sweep` skips designs already in the
store (resume), sends batches to an executor, and writes each finished batch in one transaction,
so killing the process loses at most the batches in flight.  Scores are pure functions of the
design and the configuration: the same inputs give the same results for any number of workers.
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

__all__ = ["SweepSummary", "run_sweep"]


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


def _batches(seq: Sequence, size: int) -> list:
    return [list(seq[i:i + size]) for i in range(0, len(seq), size)]


def run_sweep(kind: str, designs: Sequence[tuple[str, dict]], score_batch: Callable[..., list[DesignResult]],
              out: str | Path, config: dict, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, batch_size: int = 8, progress: bool = True,
              limit: int | None = None, stage: str = "") -> SweepSummary:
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
        fn = partial(score_batch, config=config)
        computed = 0
        with progress_bar(disable=not progress) as bar:
            task = bar.add_task(f"{kind} {stage or 'sweep'}", total=already + len(todo), completed=already)
            # Test hook: a pause per batch lets the kill-and-resume test interrupt mid-sweep.
            delay = float(os.environ.get("CAGEKIT_SWEEP_DELAY_S", "0") or 0)
            for _, res in run_items(fn, _batches(todo, batch_size), workers=workers, scheduler=scheduler):
                computed += store.write(res)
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
