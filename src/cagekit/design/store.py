"""SQLite result store of a design sweep: written as work completes, read back for resume and plots.

Tables::

    meta(key TEXT PRIMARY KEY, value TEXT)              -- kind, config (JSON), config hash, version
    designs(id TEXT PRIMARY KEY, params TEXT, score REAL, extra TEXT)
    results(design_id TEXT, item TEXT, values_json TEXT, PRIMARY KEY(design_id, item))
    timings(design_id TEXT PRIMARY KEY, seconds REAL)   -- wall time of scoring each design, where measured

A second *stage* of the same study (the planar sweep's refinement, :mod:`cagekit.design.refine`)
lives in the same file under a prefix: tables ``refine_designs``, ``refine_results`` and
``refine_timings``, meta keys ``refine_kind``, ``refine_config``, ``refine_config_hash``.

A design's rows (its per-object results and its score) are written in one transaction, so a killed
sweep never holds half a design.  WAL journaling keeps readers and the writer apart.  Timings are not
results: :meth:`SweepStore.dump` leaves them out, and stores written before they existed get the table when
resumed.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from cagekit.errors import UserError
from cagekit.paths import check_output_path

__all__ = ["DesignResult", "STAGES", "SweepStore", "config_hash", "read_store", "read_timings"]

#: The stages a sweep file can hold: the sweep itself (""), the planar sweep's refinement with uniform inputs
#: ("refine") and the one refined to a tolerance ("refine_tol", ``--refine-tol``); both refinements may share a
#: file, so an existing screening can be refined to a tolerance with ``--resume``.
STAGES = ("", "refine", "refine_tol")


@dataclass(frozen=True)
class DesignResult:
    """One scored design: ``score`` plus per-item (e.g. per-object) values."""

    id: str
    params: dict
    score: float
    items: dict  # item name -> dict of values
    extra: dict


def config_hash(config: dict) -> str:
    """Stable hash of a sweep configuration (canonical JSON)."""
    return hashlib.sha256(json.dumps(config, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _finite(x):
    """JSON has no NaN: store None so that a NaN never passes silently as a number."""
    if isinstance(x, float) and x != x:
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


class SweepStore:
    """An open SQLite store.  Use :meth:`create` for a new sweep and :meth:`open` to resume or read."""

    def __init__(self, path: Path, con: sqlite3.Connection, stage: str = ""):
        if stage not in STAGES:
            raise ValueError(f"unknown stage {stage!r}; allowed: {STAGES}")
        self.path = path
        self.con = con
        self.stage = stage
        self._p = f"{stage}_" if stage else ""

    @classmethod
    def create(cls, path: str | Path, kind: str, config: dict, *, resume: bool = False,
               stage: str = "") -> "SweepStore":
        """Create a store (or a further ``stage`` in an existing one), or reopen it when ``resume``.

        Resuming needs the same kind and configuration (hash).  A later stage is created in the
        file of the first; creating one that exists needs ``resume`` too.  A stage that holds no
        designs yet (a sweep that failed or was stopped before its first batch was stored) counts as
        new: it is created again, with this configuration, whatever ``resume`` says.
        """
        from cagekit import __version__

        path = Path(path)
        check_output_path(path, str(path))
        on_disk = path.exists() and path.stat().st_size > 0
        if stage and not on_disk:
            raise UserError(f"the {stage} stage needs the sweep's first stage in this file", source=str(path))
        try:
            con = cls._connect(path)
        except sqlite3.DatabaseError as exc:
            raise cls._not_a_store(path, exc) from None
        store = cls(path, con, stage)
        p = store._p
        try:
            tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
            if on_disk and tables and "meta" not in tables:  # another program's database: never write into it
                con.close()
                raise cls._not_a_store(path, f"it has tables {', '.join(sorted(tables))} and no sweep metadata")
            exists = on_disk and store.has_stage() and store._has_designs()
            if exists and not resume:
                con.close()
                raise UserError("already exists; pass --resume to continue that sweep, or choose another --out",
                                source=str(path))
            meta = store.meta() if exists else {}
            if exists:
                store._create_timings()
        except sqlite3.DatabaseError as exc:
            con.close()
            raise cls._not_a_store(path, exc) from None
        h = config_hash(config)
        if exists:
            if meta.get("kind") != kind or meta.get("config_hash") != h:
                con.close()
                raise UserError(f"holds a different sweep{' ' + stage + ' stage' if stage else ''} (kind "
                                f"{meta.get('kind')!r}, config hash {meta.get('config_hash')}); resume needs the same "
                                f"inputs (kind {kind!r}, hash {h})", source=str(path))
            return store
        with con:
            con.executescript(
                f"""
                CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
                CREATE TABLE IF NOT EXISTS {p}designs(id TEXT PRIMARY KEY, params TEXT NOT NULL, score REAL,
                                                      extra TEXT);
                CREATE TABLE IF NOT EXISTS {p}results(design_id TEXT NOT NULL, item TEXT NOT NULL,
                                                      values_json TEXT NOT NULL, PRIMARY KEY(design_id, item));
                """
            )
            con.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                            [(f"{p}kind", kind), (f"{p}config", json.dumps(config, sort_keys=True, default=str)),
                             (f"{p}config_hash", h), (f"{p}version", __version__)])
        store._create_timings()
        return store

    @classmethod
    def open(cls, path: str | Path, stage: str = "") -> "SweepStore":
        """Open an existing store at ``path`` (``stage`` of it: "" the first stage) to read or resume.

        Raises
        ------
        UserError
            The file does not exist or is not a cagekit sweep database.
        """
        path = Path(path)
        if not path.is_file():
            raise UserError("sweep results file not found", source=str(path))
        con = None
        try:
            con = cls._connect(path)
            store = cls(path, con, stage)
            store.meta()
        except sqlite3.DatabaseError as exc:
            if con is not None:
                con.close()
            raise cls._not_a_store(path, exc) from None
        return store

    @staticmethod
    def _not_a_store(path: Path, exc: Exception) -> UserError:
        return UserError(f"not a cagekit sweep database ({exc}); give a file written by 'cagekit sweep', or a new "
                         "path", source=str(path))

    def has_stage(self) -> bool:
        """Whether this store's stage was created (always true for the first stage of a sweep file)."""
        return not self.stage or f"{self._p}config_hash" in dict(self.con.execute("SELECT key, value FROM meta"))

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        con = sqlite3.connect(str(path), timeout=60)
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        return con

    def meta(self) -> dict:
        """This stage's meta: kind, config (parsed), config_hash, version."""
        rows = dict(self.con.execute("SELECT key, value FROM meta").fetchall())
        p = self._p
        stages = [f"{s}_" for s in STAGES if s]
        out = ({k[len(p):]: v for k, v in rows.items() if k.startswith(p)} if p else
               {k: v for k, v in rows.items() if not any(k.startswith(q) for q in stages)})
        if "config" in out:
            out["config"] = json.loads(out["config"])
        return out

    def _has_designs(self) -> bool:
        """Whether this stage's designs table holds at least one design."""
        try:
            return self.con.execute(f"SELECT 1 FROM {self._p}designs LIMIT 1").fetchone() is not None
        except sqlite3.OperationalError:  # no designs table: nothing stored
            return False

    def done_ids(self) -> set[str]:
        """Ids of the designs stored in this stage (empty when the stage was never created)."""
        if not self.has_stage():
            return set()
        return {r[0] for r in self.con.execute(f"SELECT id FROM {self._p}designs")}

    def _create_timings(self) -> None:
        """The stage's timings table, created for a new stage and for one written before timings existed."""
        with self.con:
            self.con.execute(f"CREATE TABLE IF NOT EXISTS {self._p}timings(design_id TEXT PRIMARY KEY, seconds REAL)")

    def write(self, results: Iterable[DesignResult], seconds: Iterable[float] | None = None) -> int:
        """Write a batch of designs in one transaction, with the seconds each took to score when given; returns the
        number written."""
        results = list(results)
        with self.con:
            if seconds is not None:
                self.con.executemany(f"INSERT OR REPLACE INTO {self._p}timings VALUES (?, ?)",
                                     [(r.id, float(t)) for r, t in zip(results, seconds)])
            for r in results:
                self.con.execute(f"INSERT OR REPLACE INTO {self._p}designs VALUES (?, ?, ?, ?)",
                                 (r.id, json.dumps(_finite(r.params), sort_keys=True),
                                  None if r.score != r.score else float(r.score),
                                  json.dumps(_finite(r.extra), sort_keys=True)))
                self.con.executemany(
                    f"INSERT OR REPLACE INTO {self._p}results VALUES (?, ?, ?)",
                    [(r.id, item, json.dumps(_finite(v), sort_keys=True)) for item, v in r.items.items()],
                )
        return len(results)

    def designs(self) -> list[dict]:
        """All scored designs, ordered by id: dicts with id, params, score, extra (none for a missing stage)."""
        if not self.has_stage():
            return []
        rows = self.con.execute(f"SELECT id, params, score, extra FROM {self._p}designs ORDER BY id").fetchall()
        return [{"id": i, "params": json.loads(p), "score": s, "extra": json.loads(e or "{}")} for i, p, s, e in rows]

    def results(self) -> list[tuple[str, str, dict]]:
        """Per-item results of this stage as ``(design_id, item, values)`` tuples, sorted by design id
        then item (e.g. one item per object spec with its ``H_O``, ``Q``, ...); empty when the stage was
        never created."""
        if not self.has_stage():
            return []
        rows = self.con.execute(f"SELECT design_id, item, values_json FROM {self._p}results "
                                "ORDER BY design_id, item").fetchall()
        return [(d, i, json.loads(v)) for d, i, v in rows]

    def timings(self) -> dict[str, float]:
        """Seconds each design of this stage took to score, by id (the designs scored since timings were stored)."""
        try:
            return dict(self.con.execute(f"SELECT design_id, seconds FROM {self._p}timings ORDER BY design_id"))
        except sqlite3.OperationalError:  # a store written before timings existed, opened read-only
            return {}

    def dump(self) -> dict:
        """Everything but timing, in a canonical order: equal dumps mean identical results."""
        return {"designs": self.designs(), "results": self.results()}

    def close(self) -> None:
        """Close the database connection."""
        self.con.close()


def read_timings(path: str | Path, stage: str = "") -> dict[str, float]:
    """:meth:`SweepStore.timings` of a stage of the store at ``path``, opened and closed again."""
    st = SweepStore.open(path, stage)
    try:
        return st.timings()
    finally:
        st.close()


def read_store(path: str | Path, stage: str = "") -> tuple[dict, list[dict]]:
    """(meta, designs) of a stage of the store at ``path``, opened and closed again (:meth:`SweepStore.designs`).

    A stage that was never created gives ({}, []).
    """
    st = SweepStore.open(path, stage)
    try:
        return st.meta(), st.designs()
    finally:
        st.close()
