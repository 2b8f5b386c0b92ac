"""Batch optimization on Dask: one task per situation, results streamed to a directory.

>>> from spacenav.batch import batch_inputs, run_batch
>>> summary = run_batch(batch_inputs(["a.toml", "b.toml"]), "ce-out-of-plane-auto", "results/", workers=2)

- **Where it runs.** With neither ``workers`` nor ``scheduler`` an embedded Dask scheduler with
  one worker thread in this process (no cluster to start); ``workers=N`` starts a
  :class:`dask.distributed.LocalCluster` of N single-threaded worker processes;
  ``scheduler="tcp://HOST:PORT"`` joins a running cluster (``dask scheduler`` / ``dask worker``,
  docs/scaling.md). A task carries its input files' *contents*, so workers on other hosts need no
  shared disk.
- **Results.** Every finished task is written by this process (never by a worker) as one JSON line
  of ``DIR/results.jsonl`` — ``{"situation", "agent", "status": "done" | "unmitigated" | "failed",
  "plan", "objective", "pc_max", "outcome", "verdict", "warnings", "wall_s", ...}`` (``unmitigated``: a plan was
  made but leaves the total Pc above the threshold, :mod:`spacenav.verdict`) — flushed and fsynced at once, plus
  ``DIR/plans/<situation>.<agent>.json`` (``<situation>.<agent>.<objective>.json`` for min-dv).
  A line is written only for a task's final result, so each (situation, agent, objective)
  appears once.
- **Resume.** A rerun into the same DIR skips every (situation, agent, objective) that has a line;
  ``retry_failed=True`` drops the failed lines first and runs those again.
- **Failures.** A bad input or an exception in an agent gives a ``failed`` line with the error and
  the batch goes on. A worker that dies is replaced (LocalCluster's nanny) and Dask reruns its
  tasks elsewhere; a task that kills workers repeatedly fails with Dask's KilledWorker message.

The paper's benchmark (:func:`spacenav.benchmark.run_benchmark`) runs through
:func:`map_tasks`, the same engine.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from . import strict_json
from .errors import SpaceNavError
from .io.inputs import CDM_SUFFIXES, SCENARIO_SUFFIXES, UploadedFile

__all__ = ["BatchInput", "BatchSummary", "batch_inputs", "check_pool", "map_tasks", "run_batch", "run_situation"]

RESULTS_FILE = "results.jsonl"
PLANS_DIR = "plans"


@dataclass(frozen=True)
class BatchInput:
    """One situation of a batch: its name in the results and its input files (names and bytes).

    key : unique in the batch (the scenario's path as given, or ``cdm:<primary>`` for a CDM group).
    files : one scenario file, or the CDM files of one primary object.
    """

    key: str
    files: tuple[UploadedFile, ...]


def batch_inputs(paths: Iterable[str | Path]) -> list[BatchInput]:
    """The situations of ``paths``: each scenario file (.toml, .json, .env) is one; CDM files (.cdm,
    .kvn, .xml, .txt) are grouped by their primary object (one situation per primary, as
    ``spacenav cdm --optimize``); a directory stands for the files in it (sorted).

    Raises SpaceNavError naming the path for a missing file or an unknown extension; a CDM that
    cannot be read becomes its own (failing) situation, so the rest of the batch still runs.
    """
    from .io.cdm import CdmWarning, parse_cdm

    files: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            files.extend(sorted(p for p in path.iterdir() if p.suffix.lower() in SCENARIO_SUFFIXES + CDM_SUFFIXES))
        elif path.is_file():
            files.append(path)
        else:
            raise SpaceNavError("no such file or directory", field="INPUTS", value=str(raw))
    out: list[BatchInput] = []
    cdm_groups: dict[str, list[UploadedFile]] = {}
    for path in files:
        suffix = path.suffix.lower()
        data = path.read_bytes()
        upload = UploadedFile(str(path), data)
        if suffix in SCENARIO_SUFFIXES:
            out.append(BatchInput(str(path), (upload,)))
        elif suffix in CDM_SUFFIXES:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", CdmWarning)  # the situation's task reports them
                    primary = parse_cdm(data.decode("utf-8", errors="replace"), source=str(path)).primary.label
            except SpaceNavError:
                out.append(BatchInput(str(path), (upload,)))  # fails in its task, with the reader's message
                continue
            cdm_groups.setdefault(f"cdm:{primary}", []).append(upload)
        else:
            raise SpaceNavError("unknown input type (scenario .toml/.json/.env or CCSDS CDM .cdm/.kvn/.xml/.txt)",
                                field="INPUTS", value=str(path))
    out.extend(BatchInput(key, tuple(group)) for key, group in cdm_groups.items())
    keys = [item.key for item in out]
    if len(set(keys)) != len(keys):
        dup = next(k for k in keys if keys.count(k) > 1)
        raise SpaceNavError("given twice", field="INPUTS", value=dup)
    return out


def run_situation(item: BatchInput, agent: str, seed: int = 0, maneuvers: int = 1, objective: str = "reward",
                  pc_max: float | None = None, ccsds: bool = False) -> dict[str, Any]:
    """Optimize one situation (runs on a worker) for ``objective`` (``Situation.with_objective``);
    with ``ccsds`` the record also carries the plan's OPM and OEM texts (key ``"_ccsds"``, written to
    files by the client). Never raises for a bad input or an agent's exception: the record then has
    ``status = "failed"`` and ``error``."""
    from .agents import optimize
    from .engine import Environment
    from .io.inputs import situation_from_files
    from .planning import plan_situation

    t0 = time.perf_counter()
    record: dict[str, Any] = {"situation": item.key, "agent": agent, "seed": seed, "maneuvers": maneuvers,
                              "objective": objective, "pc_max": pc_max}
    try:
        submission = situation_from_files(item.files)
        env = Environment(submission.situation.with_objective(objective, pc_max))
        planned = plan_situation(env, lambda e: optimize(e, agent, seed=seed, maneuvers=maneuvers),
                                 ccsds_names=submission.ccsds_names)
        answer = {k: v for k, v in planned.to_json_dict().items() if k not in record}  # the task keeps its keys
        record.update(answer, name=submission.situation.name, warnings=list(submission.warnings),
                      status="done" if planned.result.verdict.mitigated else "unmitigated")
        if ccsds:
            record["_ccsds"] = {"opm": planned.opm_text(), "oem": planned.oem_text()}
    except SpaceNavError as err:
        record.update(status="failed", error=str(err))
    except Exception as err:  # an agent's or the engine's bug must not stop the batch
        record.update(status="failed", error=f"{type(err).__name__}: {err}")
    record["wall_s"] = time.perf_counter() - t0
    record["worker_pid"] = os.getpid()
    return record


def check_pool(workers: int | None, scheduler: str | None) -> None:
    """Raise SpaceNavError when both a local pool and a cluster are asked for."""
    if workers is not None and scheduler is not None:
        raise SpaceNavError("give --workers or --scheduler, not both", field="--workers", value=workers)


@contextlib.contextmanager
def _client(workers: int | None, scheduler: str | None, client: Any = None) -> Iterator[Any]:
    """A dask.distributed Client: the one given, a running cluster's, a LocalCluster's or an
    embedded one (one worker thread in this process)."""
    if client is not None:
        yield client
        return
    from dask.distributed import Client, LocalCluster

    check_pool(workers, scheduler)
    if scheduler is not None:
        try:
            own = Client(scheduler, timeout="5s")
        except OSError as err:
            raise SpaceNavError(f"cannot reach the Dask scheduler: {err}", field="--scheduler",
                                value=scheduler) from None
        with own:
            yield own
        return
    if workers is not None and workers >= 1:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
    else:
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    with cluster, Client(cluster) as own:
        yield own


def map_tasks(function: Callable[..., Any], items: Sequence[Any], *args: Any, workers: int | None = None,
              scheduler: str | None = None, client: Any = None) -> Iterator[tuple[int, Any, BaseException | None]]:
    """Run ``function(item, *args)`` for every item as one Dask task each; yield ``(index, result,
    error)`` in completion order (``error`` is the exception when the task itself failed, e.g. a
    worker killed again and again). ``workers``/``scheduler``/``client``: see the module text."""
    from dask.distributed import as_completed

    with _client(workers, scheduler, client) as dask_client:
        futures = {dask_client.submit(function, item, *args, pure=False): k for k, item in enumerate(items)}
        for future in as_completed(futures):
            k = futures[future]
            try:
                yield k, future.result(), None
            except Exception as err:  # the task could not run (KilledWorker, lost scheduler)
                yield k, None, err
            future.release()


@dataclass
class BatchSummary:
    """What a batch did: situations planned (``done``: mitigated; ``unmitigated``: a plan that leaves
    the total Pc above the threshold, with its verdict line), failed (with reasons), skipped as
    already done, wall time."""

    done: int = 0
    unmitigated: list[tuple[str, str]] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)
    skipped: int = 0
    wall_s: float = 0.0
    out: Path | None = None

    def to_json_dict(self) -> dict[str, Any]:
        return {"done": self.done, "unmitigated": [{"situation": s, "verdict": v} for s, v in self.unmitigated],
                "failed": [{"situation": s, "error": e} for s, e in self.failed],
                "skipped": self.skipped, "wall_s": self.wall_s, "results": str(self.out / RESULTS_FILE)}


def _task_key(record: dict[str, Any]) -> tuple[str, str, str]:
    """What a results line is the answer to: (situation, agent, objective) — the objective with its
    Pc limit when one was given (lines of before the objective existed: the reward)."""
    objective = record.get("objective") or "reward"
    if record.get("pc_max") is not None:
        objective += f"@{record['pc_max']:.6g}"
    return record["situation"], record["agent"], objective


def _read_results(path: Path, retry_failed: bool) -> set[tuple[str, str, str]]:
    """Task keys (:func:`_task_key`) already in ``results.jsonl``; with ``retry_failed`` the failed lines
    are removed from the file first (rewritten atomically). A torn last line (a crash mid-write) is
    dropped."""
    if not path.exists():
        return set()
    kept, finished = [], set()
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            continue
        if retry_failed and record.get("status") == "failed":
            continue
        kept.append(line)
        finished.add(_task_key(record))
    tmp = path.with_suffix(".jsonl.tmp")
    tmp.write_text("".join(f"{line}\n" for line in kept), encoding="utf-8")
    os.replace(tmp, path)
    return finished


def _plan_file(out: Path, record: dict[str, Any]) -> Path:
    situation, agent, objective = _task_key(record)
    safe = re.sub(r"[^A-Za-z0-9._@-]+", "_", situation).strip("_") or "situation"
    return out / PLANS_DIR / (f"{safe}.{agent}.json" if objective == "reward" else f"{safe}.{agent}.{objective}.json")


def run_batch(inputs: Sequence[BatchInput], agent: str, out: str | Path, *, seed: int = 0, maneuvers: int = 1,
              objective: str = "reward", pc_max: float | None = None, workers: int | None = None,
              scheduler: str | None = None, client: Any = None,
              retry_failed: bool = False, ccsds: bool = False,
              on_result: Callable[[dict[str, Any], int, int], None] | None = None) -> BatchSummary:
    """Optimize every input with ``agent`` for ``objective`` (``Situation.with_objective``) as one
    Dask task each; stream the results to ``out``. With ``ccsds``, each plan is also written as a
    CCSDS OPM and its maneuvered trajectory as an OEM beside its JSON plan file
    (:func:`spacenav.io.ccsds_plan.opm_text`, 1000 kg and 220 s for MAN_DELTA_MASS).

    ``on_result(record, finished, total)`` is called after each line is written (for progress bars).
    Returns the summary; see the module text for the files, resume and failure semantics.
    """
    from .agents import get_agent
    from .model import check_objective

    get_agent(agent)
    objective, pc_max = check_objective(objective, pc_max)
    out = Path(out)
    try:
        (out / PLANS_DIR).mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SpaceNavError(f"cannot create the directory: {err.strerror}", field="--out", value=str(out)) from None
    t0 = time.perf_counter()
    results = out / RESULTS_FILE
    finished = _read_results(results, retry_failed)
    pending = [item for item in inputs
               if _task_key({"situation": item.key, "agent": agent, "objective": objective, "pc_max": pc_max})
               not in finished]
    summary = BatchSummary(skipped=len(inputs) - len(pending), out=out)
    with results.open("a", encoding="utf-8") as sink:
        for count, (k, record, error) in enumerate(
                map_tasks(run_situation, pending, agent, seed, maneuvers, objective, pc_max, ccsds, workers=workers,
                          scheduler=scheduler, client=client), 1):
            if record is None:
                record = {"situation": pending[k].key, "agent": agent, "seed": seed, "objective": objective,
                          "pc_max": pc_max, "status": "failed",
                          "error": f"the task could not run: {type(error).__name__}: {error}", "wall_s": None}
            if record["status"] in ("done", "unmitigated"):
                plan_file = _plan_file(out, record)
                plan_file.write_text(strict_json.dumps(record["plan"], indent=2) + "\n", encoding="utf-8")
                for kind, text in record.pop("_ccsds", {}).items():
                    plan_file.with_suffix(f".{kind}").write_text(text, encoding="utf-8")
                    record.setdefault("written", []).append(str(plan_file.with_suffix(f".{kind}")))
                if record["status"] == "done":
                    summary.done += 1
                else:
                    summary.unmitigated.append((record["situation"], record["verdict"]["line"]))
            else:
                summary.failed.append((record["situation"], record["error"]))
            sink.write(strict_json.dumps(record) + "\n")
            sink.flush()
            os.fsync(sink.fileno())
            if on_result is not None:
                on_result(record, count, len(pending))
    summary.wall_s = time.perf_counter() - t0
    return summary
