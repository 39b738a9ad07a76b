"""SQLite result store of a design sweep: written as work completes, read back for resume and plots.

Tables::

    meta(key TEXT PRIMARY KEY, value TEXT)              -- kind, config (JSON), config hash, version
    designs(id TEXT PRIMARY KEY, params TEXT, score REAL, extra TEXT)
    results(design_id TEXT, item TEXT, values_json TEXT, PRIMARY KEY(design_id, item))

A design's rows (its per-object results and its score) are written in one transaction, so a killed
sweep never holds half a design.  WAL journaling keeps readers and the writer apart.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from cagekit.errors import UserError

__all__ = ["DesignResult", "SweepStore", "config_hash", "read_store"]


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

    def __init__(self, path: Path, con: sqlite3.Connection):
        self.path = path
        self.con = con

    @classmethod
    def create(cls, path: str | Path, kind: str, config: dict, *, resume: bool = False) -> "SweepStore":
        """Create a store, or reopen it when ``resume`` (the configuration must match)."""
        from cagekit import __version__

        path = Path(path)
        exists = path.exists() and path.stat().st_size > 0
        if exists and not resume:
            raise UserError("already exists; pass --resume to continue that sweep, or choose another --out",
                            source=str(path))
        con = cls._connect(path)
        store = cls(path, con)
        h = config_hash(config)
        if exists:
            meta = store.meta()
            if meta.get("kind") != kind or meta.get("config_hash") != h:
                raise UserError(f"holds a different sweep (kind {meta.get('kind')!r}, config hash "
                                f"{meta.get('config_hash')}); resume needs the same inputs (kind {kind!r}, hash {h})",
                                source=str(path))
            return store
        with con:
            con.executescript(
                """
                CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
                CREATE TABLE IF NOT EXISTS designs(id TEXT PRIMARY KEY, params TEXT NOT NULL, score REAL,
                                                   extra TEXT);
                CREATE TABLE IF NOT EXISTS results(design_id TEXT NOT NULL, item TEXT NOT NULL,
                                                   values_json TEXT NOT NULL, PRIMARY KEY(design_id, item));
                """
            )
            con.executemany("INSERT OR REPLACE INTO meta VALUES (?, ?)",
                            [("kind", kind), ("config", json.dumps(config, sort_keys=True, default=str)),
                             ("config_hash", h), ("version", __version__)])
        return store

    @classmethod
    def open(cls, path: str | Path) -> "SweepStore":
        path = Path(path)
        if not path.is_file():
            raise UserError("sweep results file not found", source=str(path))
        try:
            con = cls._connect(path)
            store = cls(path, con)
            store.meta()
        except sqlite3.DatabaseError as exc:
            raise UserError(f"not a cagekit sweep database ({exc})", source=str(path)) from None
        return store

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        con = sqlite3.connect(str(path), timeout=60)
        con.execute("PRAGMA journal_mode=WAL")
        con.execute("PRAGMA synchronous=NORMAL")
        return con

    def meta(self) -> dict:
        rows = self.con.execute("SELECT key, value FROM meta").fetchall()
        out = dict(rows)
        if "config" in out:
            out["config"] = json.loads(out["config"])
        return out

    def done_ids(self) -> set[str]:
        return {r[0] for r in self.con.execute("SELECT id FROM designs")}

    def write(self, results: Iterable[DesignResult]) -> int:
        """Write a batch of designs in one transaction; returns the number written."""
        results = list(results)
        with self.con:
            for r in results:
                self.con.execute("INSERT OR REPLACE INTO designs VALUES (?, ?, ?, ?)",
                                 (r.id, json.dumps(_finite(r.params), sort_keys=True),
                                  None if r.score != r.score else float(r.score),
                                  json.dumps(_finite(r.extra), sort_keys=True)))
                self.con.executemany(
                    "INSERT OR REPLACE INTO results VALUES (?, ?, ?)",
                    [(r.id, item, json.dumps(_finite(v), sort_keys=True)) for item, v in r.items.items()],
                )
        return len(results)

    def designs(self) -> list[dict]:
        """All scored designs, ordered by id: dicts with id, params, score, extra."""
        rows = self.con.execute("SELECT id, params, score, extra FROM designs ORDER BY id").fetchall()
        return [{"id": i, "params": json.loads(p), "score": s, "extra": json.loads(e or "{}")} for i, p, s, e in rows]

    def results(self) -> list[tuple[str, str, dict]]:
        rows = self.con.execute("SELECT design_id, item, values_json FROM results ORDER BY design_id, item").fetchall()
        return [(d, i, json.loads(v)) for d, i, v in rows]

    def dump(self) -> dict:
        """Everything but timing, in a canonical order: equal dumps mean identical results."""
        return {"designs": self.designs(), "results": self.results()}

    def close(self) -> None:
        self.con.close()


def read_store(path: str | Path) -> tuple[dict, list[dict]]:
    """(meta, designs) of the store at ``path``, opened and closed again (:meth:`SweepStore.designs`)."""
    st = SweepStore.open(path)
    try:
        return st.meta(), st.designs()
    finally:
        st.close()
