"""An energy field computed one y row of the pose grid at a time, so that a progress bar can show its rate and ETA."""

from __future__ import annotations

import numpy as np

from cagekit.energy.field import EnergyField, PoseGrid, compute_field
from cagekit.progress import progress_bar


def compute_field_progress(hand, shape, grid, *, finger_setpoints=None, inputs=None, engine: str = "fast",
                           displaced: bool = True, progress: bool = True, description: str = "energy field",
                           meta: dict | None = None):
    """:func:`cagekit.energy.compute_field`, one y row of the grid at a time, with a progress bar.

    The rows are independent (each pose is solved on its own), so the result equals one call of
    ``compute_field`` over the whole grid; splitting only lets the bar show rate and ETA.  Rows keep
    the whole x range, so the mirror-symmetry reuse of ``compute_field`` still applies.
    """
    parts = []
    with progress_bar(disable=not progress) as bar:
        task = bar.add_task(description, total=len(grid.y))
        for i in range(len(grid.y)):
            sub = PoseGrid(grid.x, grid.y[i:i + 1], grid.beta)
            parts.append(compute_field(hand, shape, sub, finger_setpoints=finger_setpoints, inputs=inputs,
                                       engine=engine, displaced=displaced))
            bar.advance(task)
    first = parts[0]
    nf = len(first.finger_energy)
    energy = tuple(np.concatenate([p.finger_energy[k] for p in parts], axis=2) for k in range(nf))
    disp = (tuple(np.concatenate([p.finger_displaced[k] for p in parts], axis=2) for k in range(nf))
            if displaced else None)
    return EnergyField(hand, shape, grid, first.finger_setpoints, energy, first.index, disp, first.engine,
                       first.version, dict(meta or {}))
