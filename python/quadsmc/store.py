"""Incremental study results (``montecarlo(..., out=...)``, ``sweep(..., out=...)``).

A study's runs are written to an SQLite file chunk by chunk as they finish, beside the study's
full definition (what ran, with which draws, seeds and controllers, and the project version), so
that nothing finished is lost when the study stops: Ctrl-C, SIGTERM, a killed job or a lost
worker. ``resume=True`` continues from the file, skipping the runs already there, and refuses a
definition that differs from the stored one, naming what differs.

SQLite and not Parquet: it comes with Python (no extra dependency), each chunk is one
transaction (a crash leaves the file at the last committed chunk, never half a chunk), a reader
may open the file while the study writes, and a resumed study appends to the same file; the
final table is exported as CSV (and Parquet when pyarrow is installed) by the command.
"""

from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple

SCHEMA_VERSION = 1


def _json_default(v):
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, float):
        return v
    return repr(v)


def _encode(result: Mapping[str, Any]) -> str:
    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return {"__float__": repr(x)}
        if isinstance(x, Mapping):
            return {k: clean(v) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [clean(v) for v in x]
        return x

    return json.dumps(clean(dict(result)), default=_json_default)


def _decode(text: str) -> Dict[str, Any]:
    def back(x):
        if isinstance(x, dict):
            if set(x) == {"__float__"}:
                return float(x["__float__"])
            return {k: back(v) for k, v in x.items()}
        if isinstance(x, list):
            return [back(v) for v in x]
        return x

    return back(json.loads(text))


class ResultStore:
    """One study's results in an SQLite file: the definition, and one row per finished run."""

    def __init__(self, path, definition: Mapping[str, Any], resume: bool):
        self.path = Path(path)
        self.definition = {k: definition[k] for k in sorted(definition)}
        exists = self.path.exists() and self.path.stat().st_size > 0
        if exists and not resume:
            raise ValueError(f"{self.path} already holds a study; pass resume=True (--resume) to continue it, "
                             "or choose another output")
        try:
            self.db = sqlite3.connect(str(self.path), timeout=30)
            if exists:
                self._check_existing()
            else:
                with self.db:
                    self.db.execute("CREATE TABLE study (key TEXT PRIMARY KEY, value TEXT NOT NULL)")
                    self.db.execute("CREATE TABLE runs (idx INTEGER PRIMARY KEY, result TEXT NOT NULL)")
                    self.db.executemany("INSERT INTO study VALUES (?, ?)",
                                        [("schema", str(SCHEMA_VERSION))] +
                                        [(k, json.dumps(v, default=_json_default, sort_keys=True))
                                         for k, v in self.definition.items()])
        except sqlite3.DatabaseError as e:
            raise ValueError(f"{self.path} is not a readable quadsmc results file ({e}); it was left as it is") from None

    def _check_existing(self) -> None:
        try:
            rows = dict(self.db.execute("SELECT key, value FROM study").fetchall())
            self.db.execute("SELECT COUNT(*) FROM runs").fetchone()
            bad = self.db.execute("PRAGMA quick_check").fetchone()[0]
        except sqlite3.DatabaseError as e:
            raise ValueError(f"{self.path} is not a readable quadsmc results file ({e}); it was left as it is") from None
        if bad != "ok":
            raise ValueError(f"{self.path} is damaged (SQLite quick_check: {bad}); it was left as it is")
        if rows.get("schema") != str(SCHEMA_VERSION):
            raise ValueError(f"{self.path} holds results of schema {rows.get('schema')!r}, this quadsmc writes "
                             f"{SCHEMA_VERSION}; it was left as it is")
        stored = {k: json.loads(v) for k, v in rows.items() if k != "schema"}
        given = json.loads(json.dumps(self.definition, default=_json_default, sort_keys=True))
        differs = sorted(k for k in set(stored) | set(given) if stored.get(k) != given.get(k))
        if differs:
            raise ValueError(f"{self.path} holds a different study: {', '.join(differs)} differ from the stored "
                             "definition; resume with the same arguments, or choose another output")

    def done(self) -> Dict[int, Dict[str, Any]]:
        """The finished runs, by index."""
        return {i: _decode(r) for i, r in self.db.execute("SELECT idx, result FROM runs")}

    def indices(self) -> set:
        """The indices of the finished runs (without loading their results)."""
        return {i for (i,) in self.db.execute("SELECT idx FROM runs")}

    def results(self) -> Iterable[Dict[str, Any]]:
        """Every stored result in run order, one at a time (a cursor, not a list)."""
        for (r,) in self.db.execute("SELECT result FROM runs ORDER BY idx"):
            yield _decode(r)

    def add(self, results: Iterable[Tuple[int, Mapping[str, Any]]]) -> None:
        """One chunk, in one transaction: either all of it is on disk or none."""
        with self.db:
            self.db.executemany("INSERT OR REPLACE INTO runs VALUES (?, ?)", [(int(i), _encode(r)) for i, r in results])

    def close(self) -> None:
        self.db.close()


def read_results(path) -> List[Dict[str, Any]]:
    """Every stored run of a results file, in run order (for inspection while a study runs)."""
    db = sqlite3.connect(f"file:{Path(path)}?mode=ro", uri=True)
    try:
        return [_decode(r) for (r,) in db.execute("SELECT result FROM runs ORDER BY idx")]
    finally:
        db.close()
