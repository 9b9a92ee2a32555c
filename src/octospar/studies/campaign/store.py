"""``results.sqlite``: one row per run key, written by the run itself (WAL mode, ``INSERT OR IGNORE``).

Every writer opens its own short connection with a busy timeout, so worker processes and the
campaign process may write at once, and a result is on disk as soon as its run has finished.
"""

from __future__ import annotations

import json
import sqlite3
from contextlib import closing
from pathlib import Path
from typing import Any

_COLUMNS = ("key", "run_index", "cell", "draws", "seed", "success", "error", "metrics", "wall_s", "worker",
            "finished_at")  # fmt: skip
_SCHEMA = """CREATE TABLE IF NOT EXISTS results (
    key TEXT PRIMARY KEY, run_index INTEGER, cell TEXT, draws TEXT, seed INTEGER, success INTEGER NOT NULL,
    error TEXT, metrics TEXT, wall_s REAL, worker TEXT, finished_at REAL)"""
_JSON = ("cell", "draws", "metrics")
#: how long a writer waits for another's lock [ms]
BUSY_TIMEOUT_MS = 60_000


def _connect(path: Path | str) -> sqlite3.Connection:
    conn = sqlite3.connect(path, timeout=BUSY_TIMEOUT_MS / 1000)
    conn.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
    return conn


def init(path: Path | str) -> None:
    """Create the database (WAL mode) and its table if they do not exist yet."""
    with closing(_connect(path)) as conn, conn:
        conn.execute("PRAGMA journal_mode = WAL")
        conn.execute(_SCHEMA)


def record(path: Path | str, row: dict[str, Any]) -> bool:
    """Insert a result unless its key is already there; True when this call stored it.

    Parameters
    ----------
    row
        The columns of ``results`` (``cell``, ``draws`` and ``metrics`` as JSON-ready objects).
    """
    values = [json.dumps(row.get(c), default=float) if c in _JSON else row.get(c) for c in _COLUMNS]
    with closing(_connect(path)) as conn, conn:
        cur = conn.execute(
            f"INSERT OR IGNORE INTO results ({', '.join(_COLUMNS)}) VALUES ({', '.join('?' * len(_COLUMNS))})", values
        )
        return cur.rowcount == 1


def keys(path: Path | str) -> set[str]:
    """The keys that have a result."""
    with closing(_connect(path)) as conn:
        return {k for (k,) in conn.execute("SELECT key FROM results")}


def load(path: Path | str) -> dict[str, dict[str, Any]]:
    """Every stored result by key (``success`` as a bool, JSON columns decoded)."""
    with closing(_connect(path)) as conn:
        rows = conn.execute(f"SELECT {', '.join(_COLUMNS)} FROM results").fetchall()
    out = {}
    for values in rows:
        row = dict(zip(_COLUMNS, values))
        for c in _JSON:
            row[c] = json.loads(row[c]) if row[c] is not None else None
        row["success"] = bool(row["success"])
        out[row["key"]] = row
    return out
