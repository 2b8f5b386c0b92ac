"""The web application's persistence: one SQLite file (standard library ``sqlite3``).

One table, ``runs``: every simulation and every optimization job, with the situation it ran on
(the native scenario schema as JSON) and that situation's key (:func:`situation_key`: a hash of its
content, by which plans are matched to situations, never by name), its status, progress, error,
timestamps and result (JSON).
A job is a run of kind ``optimize``; a simulation is stored as a run of kind ``simulate`` that
is done when it is created.

The schema is created on first use (``PRAGMA user_version`` holds its version). The file is
opened in WAL mode and shared by the request threads and the job thread through one connection
guarded by a lock. Timestamps are ISO-8601 UTC strings with milliseconds (``...T12:00:00.123Z``).
"""

from __future__ import annotations

import hashlib
import json
import re
import sqlite3
import threading
import uuid
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Literal

from ..errors import SpaceNavError

SCHEMA_VERSION = 2  # 2: the situation key and the status "unmitigated" (a version-1 file is rebuilt on opening)

RunKind = Literal["simulate", "optimize"]
#: ``unmitigated``: the job made a plan, but it leaves the total Pc above the threshold (spacenav.verdict)
RunStatus = Literal["queued", "running", "done", "unmitigated", "failed"]
FINISHED_WITH_PLAN = ("done", "unmitigated")

#: The form of a run id (:meth:`RunStore.create`: ``uuid4().hex``); routes refuse any other.
RUN_ID = re.compile(r"[0-9a-f]{32}")

#: The error of a job that a server stop cut off (set on shutdown and on the next start).
INTERRUPTED = "interrupted: the server stopped before the job finished"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id         TEXT PRIMARY KEY,
    kind       TEXT NOT NULL CHECK (kind IN ('simulate', 'optimize')),
    name       TEXT NOT NULL,
    agent      TEXT,
    seed       INTEGER,
    maneuvers  INTEGER,
    status     TEXT NOT NULL CHECK (status IN ('queued', 'running', 'done', 'unmitigated', 'failed')),
    progress   TEXT,            -- JSON {"iteration", "best_reward", "evaluations"}
    error      TEXT,
    created    TEXT NOT NULL,
    started    TEXT,
    finished   TEXT,
    scenario   TEXT NOT NULL,   -- JSON, the native scenario schema
    situation  TEXT,            -- situation_key of the situation the run was made for
    result     TEXT,            -- JSON {"plan", "outcome", "outcome_without_maneuver", "view", ...}
    total_pc   REAL,            -- from result.outcome, for the run list
    reward     REAL,
    fuel_mps   REAL
);
CREATE INDEX IF NOT EXISTS runs_created ON runs (created);
CREATE INDEX IF NOT EXISTS runs_name ON runs (name);
CREATE INDEX IF NOT EXISTS runs_situation ON runs (situation);
"""

#: Columns of the run list (no scenario, no result).
_SUMMARY = ("id", "kind", "name", "situation", "agent", "seed", "maneuvers", "status", "progress", "error", "created",
            "started", "finished", "total_pc", "reward", "fuel_mps")


def situation_key(scenario: dict[str, Any]) -> str:
    """The identity of a situation's content: the SHA-256 (hex) of its native scenario dict as
    canonical JSON (sorted keys, no spaces). Two situations of one name but other objects, epochs
    or requirements have different keys."""
    text = json.dumps(scenario, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def now_utc() -> str:
    """The current time as an ISO-8601 UTC string with milliseconds."""
    return datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def _dumps(value: Any) -> str:
    """Strict JSON (a NaN here is a bug upstream: fail loudly rather than store invalid JSON)."""
    return json.dumps(value, allow_nan=False, separators=(",", ":"))


class RunStore:
    """Runs (simulations and optimization jobs) in one SQLite file.

    Parameters
    ----------
    path : the database file; created with its schema when missing.

    Raises
    ------
    SpaceNavError naming ``--db`` when the file cannot be opened or is not a SpaceNav database.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._lock = threading.Lock()
        try:
            self._db = sqlite3.connect(self.path, check_same_thread=False, isolation_level=None)
            self._db.row_factory = sqlite3.Row
            version = self._db.execute("PRAGMA user_version").fetchone()[0]
            if version > SCHEMA_VERSION:
                raise SpaceNavError(f"the database was written by a newer SpaceNav (schema {version}, this one reads "
                                    f"{SCHEMA_VERSION})", field="--db", value=str(self.path))
            self._db.execute("PRAGMA journal_mode = WAL")
            if version == 1:
                self._upgrade_from_1()
            self._db.executescript(_SCHEMA)
            self._db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
        except sqlite3.Error as err:
            raise SpaceNavError(f"cannot open the database: {err}", field="--db", value=str(self.path)) from None

    def _upgrade_from_1(self) -> None:
        """Rebuild a version-1 table (SQLite cannot change a CHECK constraint in place): the new
        schema, every row copied, each run's situation key computed from its stored scenario."""
        old = ", ".join(c for c in (*_SUMMARY, "scenario", "result") if c != "situation")
        self._db.execute("BEGIN")
        try:
            self._db.execute("ALTER TABLE runs RENAME TO runs_v1")
            self._db.execute("DROP INDEX IF EXISTS runs_created")
            self._db.execute("DROP INDEX IF EXISTS runs_name")
            for statement in _SCHEMA.split(";"):  # not executescript: it would commit the transaction
                if statement.strip():
                    self._db.execute(statement)
            self._db.execute(f"INSERT INTO runs ({old}) SELECT {old} FROM runs_v1")
            self._db.execute("DROP TABLE runs_v1")
            for row in self._db.execute("SELECT id, scenario FROM runs").fetchall():
                self._db.execute("UPDATE runs SET situation = ? WHERE id = ?",
                                 (situation_key(json.loads(row["scenario"])), row["id"]))
            self._db.execute("COMMIT")
        except sqlite3.Error:
            self._db.execute("ROLLBACK")
            raise

    def close(self) -> None:
        with self._lock:
            self._db.close()

    def _write(self, sql: str, params: tuple = ()) -> int:
        """Run one statement (autocommit); the number of rows it changed."""
        with self._lock:
            return self._db.execute(sql, params).rowcount

    def _query(self, sql: str, params: tuple = ()) -> list[sqlite3.Row]:
        with self._lock:
            return self._db.execute(sql, params).fetchall()

    # ------------------------------------------------------------------ writing

    def create(self, *, kind: RunKind, name: str, scenario: dict[str, Any], agent: str | None = None,
               seed: int | None = None, maneuvers: int | None = None, result: dict[str, Any] | None = None,
               situation: str | None = None) -> str:
        """Add a run and return its id: ``queued`` without a result, ``done`` with one (a simulation).
        ``situation``: the key of the situation the run was made for (default: ``situation_key`` of
        ``scenario``; an optimization passes the key of the situation as submitted, before its
        objective was applied)."""
        run_id = uuid.uuid4().hex
        situation = situation or situation_key(scenario)
        created = now_utc()
        done = result is not None
        outcome = (result or {}).get("outcome") or {}
        self._write(
            "INSERT INTO runs (id, kind, name, situation, agent, seed, maneuvers, status, progress, created, started, "
            "finished, scenario, result, total_pc, reward, fuel_mps) "
            "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
            (run_id, kind, name, situation, agent, seed, maneuvers, "done" if done else "queued",
             _dumps(empty_progress()), created, created if done else None, created if done else None, _dumps(scenario),
             _dumps(result) if done else None, outcome.get("total_pc"), outcome.get("reward"),
             outcome.get("fuel_mps")))
        return run_id

    def start(self, run_id: str) -> None:
        """Mark a queued run as running."""
        self._write("UPDATE runs SET status = 'running', started = ? WHERE id = ?", (now_utc(), run_id))

    def set_progress(self, run_id: str, progress: dict[str, Any]) -> None:
        """Record a running job's progress ``{"iteration", "best_reward", "evaluations"}``."""
        self._write("UPDATE runs SET progress = ? WHERE id = ?", (_dumps(progress), run_id))

    def finish(self, run_id: str, result: dict[str, Any], progress: dict[str, Any] | None = None,
               status: RunStatus = "done") -> None:
        """Mark a run as finished with its result (``outcome`` gives the list's total Pc, reward and
        fuel): ``done``, or ``unmitigated`` for a plan that leaves the situation dangerous."""
        if status not in FINISHED_WITH_PLAN:
            raise ValueError(f"a finished run is done or unmitigated, not {status!r}")
        outcome = result.get("outcome") or {}
        self._write(
            "UPDATE runs SET status = ?, finished = ?, result = ?, total_pc = ?, reward = ?, fuel_mps = ?, "
            "progress = COALESCE(?, progress) WHERE id = ?",
            (status, now_utc(), _dumps(result), outcome.get("total_pc"), outcome.get("reward"),
             outcome.get("fuel_mps"), None if progress is None else _dumps(progress), run_id))

    def fail(self, run_id: str, error: str) -> None:
        """Mark a run as failed with a one-line message."""
        self._write("UPDATE runs SET status = 'failed', finished = ?, error = ? WHERE id = ?",
                    (now_utc(), error, run_id))

    def fail_unfinished(self, error: str = INTERRUPTED) -> int:
        """Mark every queued or running run as failed (a server stop cut them off); returns how many."""
        return self._write("UPDATE runs SET status = 'failed', finished = ?, error = ? "
                           "WHERE status IN ('queued', 'running')", (now_utc(), error))

    # ------------------------------------------------------------------ reading

    def get(self, run_id: str, *, scenario: bool = True) -> dict[str, Any] | None:
        """One run as a flat dict (the result's keys at the top level), or None when unknown."""
        columns = ", ".join(_SUMMARY + ("result",) + (("scenario",) if scenario else ()))
        rows = self._query(f"SELECT {columns} FROM runs WHERE id = ?", (run_id,))
        if not rows:
            return None
        (row,) = rows
        record = _summary(row)
        if scenario:
            record["scenario"] = json.loads(row["scenario"])
        if row["result"] is not None:
            result = json.loads(row["result"])
            if "nominal" in result:  # a run stored before the outcome got its one name
                result.setdefault("outcome_without_maneuver", result.pop("nominal"))
            record.update(result)
        return record

    def runs(self, *, name: str | None = None, situation: str | None = None, limit: int = 100) -> list[dict[str, Any]]:
        """Run summaries, newest first; ``name``: only the runs of situations of that name;
        ``situation``: only the runs made for the situation of that key (:func:`situation_key`)."""
        clauses = [(column, value) for column, value in (("name", name), ("situation", situation)) if value is not None]
        where = ("WHERE " + " AND ".join(f"{column} = ?" for column, _ in clauses)) if clauses else ""
        rows = self._query(f"SELECT {', '.join(_SUMMARY)} FROM runs {where} ORDER BY created DESC, rowid DESC LIMIT ?",
                           (*(value for _, value in clauses), limit))
        return [_summary(row) for row in rows]


def empty_progress() -> dict[str, Any]:
    """The progress of a job that has not iterated yet."""
    return {"iteration": 0, "best_reward": None, "evaluations": 0}


def _summary(row: sqlite3.Row) -> dict[str, Any]:
    record = {key: row[key] for key in _SUMMARY}
    record["progress"] = json.loads(record["progress"]) if record["progress"] else empty_progress()
    return record
