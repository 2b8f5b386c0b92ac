"""Optimization jobs: run in the background, one at a time, their state in the :class:`RunStore`.

A job is queued when submitted, running while its agent iterates (progress written to the
database at most every ``PROGRESS_INTERVAL_S``), then done with its result or failed with a
one-line message; nothing is lost silently:

- a :class:`SpaceNavError` (bad input the checks before the job could not see) fails the job with
  the same message the command line prints;
- any other exception fails it with a one-line message, its traceback goes to the server log (so
  does a BaseException of a compiled extension, e.g. pyo3's ``PanicException``);
- on server shutdown the running job stops at its next iteration and it and every queued job are
  marked failed with :data:`~spacenav.web.store.INTERRUPTED`; a job cut off by a crash is marked
  so at the next start (:func:`~spacenav.web.app.create_app`).

One worker thread: numba releases the GIL in the kernels, so requests stay responsive, and one
job at a time keeps each job's wall time predictable on a small machine. At most ``max_queued``
jobs wait behind the running one: :meth:`JobRunner.submit` raises :class:`QueueFullError` (HTTP 429)
beyond, instead of letting the queue grow without bound.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..agents import optimize
from ..catalog import Catalog
from ..engine import Environment
from ..errors import SpaceNavError
from ..planning import plan_situation
from .store import INTERRUPTED, RunStore
from .uploads import CONTROL_FLOW
from .views import build_view

logger = logging.getLogger("spacenav.web")

#: Least time between two progress writes of one job (s).
PROGRESS_INTERVAL_S = 0.25
#: Jobs that may wait behind the running one (``spacenav serve --max-queued-jobs``).
DEFAULT_MAX_QUEUED = 64


class JobInterruptedError(Exception):
    """Raised inside a running job when the server stops."""


class QueueFullError(Exception):
    """The job queue holds its maximum of waiting jobs; ``retry_after_s``: when a place should be free
    (the last job's wall time: one place frees whenever a job ends)."""

    def __init__(self, waiting: int, retry_after_s: int) -> None:
        self.waiting, self.retry_after_s = waiting, retry_after_s
        super().__init__(f"the job queue is full ({waiting} jobs waiting): try again in {retry_after_s} s")


@dataclass(frozen=True)
class JobRequest:
    """What a job optimizes: the situation's environment and the agent's settings."""

    run_id: str
    env: Environment
    agent: str
    seed: int
    maneuvers: int
    return_impulse: bool = False
    catalog: Catalog | None = None  #: re-screen the plan against it and plan again (spacenav.rescreen)
    rescreen_km: float = 10.0
    max_rounds: int = 3


class _ProgressTracker:
    """Turns the agent's per-run progress into one monotone count over all its runs (CE agents run
    twice, each run counting from iteration 1) and writes it, throttled, to the store."""

    def __init__(self, store: RunStore, run_id: str, stopping: threading.Event) -> None:
        self.store, self.run_id, self.stopping = store, run_id, stopping
        self.base_iteration = self.base_evaluations = 0
        self.last_iteration = self.last_evaluations = 0
        self.best = -np.inf
        self.written_at = -np.inf

    def __call__(self, iteration: int, best_reward: float, evaluations: int) -> None:
        if self.stopping.is_set():
            raise JobInterruptedError
        if iteration <= self.last_iteration:  # the agent's next run started
            self.base_iteration += self.last_iteration
            self.base_evaluations += self.last_evaluations
        self.last_iteration, self.last_evaluations = iteration, evaluations
        if np.isfinite(best_reward):
            self.best = max(self.best, float(best_reward))
        now = time.monotonic()
        if now - self.written_at >= PROGRESS_INTERVAL_S:
            self.written_at = now
            self.store.set_progress(self.run_id, self.state())

    def state(self, best_reward: float | None = None, evaluations: int | None = None) -> dict[str, Any]:
        best = self.best if best_reward is None else best_reward
        return {"iteration": self.base_iteration + self.last_iteration,
                "best_reward": float(best) if np.isfinite(best) else None,
                "evaluations": self.base_evaluations + self.last_evaluations if evaluations is None else evaluations}


def optimization_result(env: Environment, request: JobRequest, progress=None) -> dict[str, Any]:
    """Plan (with a catalog: re-screened, planning again while it meets a dangerous object outside
    the situation, as ``spacenav optimize --catalog``: :func:`spacenav.planning.plan_situation`) and
    return the stored result: :meth:`spacenav.planning.Planned.to_json_dict` and the view."""
    def plan(on: Environment):
        return optimize(on, request.agent, seed=request.seed, maneuvers=request.maneuvers,
                        return_impulse=request.return_impulse, progress=progress)

    rescreen = {} if request.catalog is None else {"catalog": request.catalog, "max_rounds": request.max_rounds,
                                                   "rescreen_m": request.rescreen_km * 1e3}
    planned = plan_situation(env, plan, **rescreen)  # the final situation holds the objects a re-screen added
    return {**planned.to_json_dict(), "view": build_view(planned.environment, planned.result.plan)}


class JobRunner:
    """Runs optimization jobs on one background thread and records them in ``store``; at most
    ``max_queued`` wait behind the running one."""

    def __init__(self, store: RunStore, max_queued: int = DEFAULT_MAX_QUEUED) -> None:
        if max_queued < 1:
            raise ValueError(f"max_queued must be at least 1, not {max_queued}")
        self.store = store
        self.max_queued = max_queued
        self._stopping = threading.Event()
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="spacenav-job")
        self._lock = threading.Lock()
        self._waiting = 0
        self._last_wall_s = 1.0

    def submit(self, create: Callable[[], JobRequest]) -> JobRequest:
        """Queue the job ``create()`` returns (it creates the job's run in the store, status ``queued``),
        or raise :class:`QueueFullError` without calling it when ``max_queued`` jobs are waiting."""
        with self._lock:
            if self._waiting >= self.max_queued:
                raise QueueFullError(self._waiting, min(60, max(1, math.ceil(self._last_wall_s))))
            request = create()
            self._waiting += 1
            self._executor.submit(self._run, request)
        return request

    def shutdown(self) -> None:
        """Stop: the running job ends at its next iteration; it and the queued ones are marked failed."""
        self._stopping.set()
        self._executor.shutdown(wait=True, cancel_futures=True)
        self.store.fail_unfinished(INTERRUPTED)

    def _run(self, request: JobRequest) -> None:
        run_id = request.run_id
        with self._lock:
            self._waiting -= 1
        started = time.monotonic()
        try:
            if self._stopping.is_set():
                raise JobInterruptedError
            self.store.start(run_id)
            tracker = _ProgressTracker(self.store, run_id, self._stopping)
            result = optimization_result(request.env, request, tracker)
            self.store.finish(run_id, result, tracker.state(result["outcome"]["reward"], result["evaluations"]),
                              status="done" if result["verdict"]["mitigated"] else "unmitigated")
        except JobInterruptedError:
            self.store.fail(run_id, INTERRUPTED)
        except SpaceNavError as err:
            self.store.fail(run_id, str(err))
        except CONTROL_FLOW:
            self.store.fail(run_id, INTERRUPTED)
            raise
        except BaseException as err:  # an Exception, or an extension's BaseException (PanicException)
            logger.exception("job %s (%s) failed", run_id, request.agent)
            self.store.fail(run_id, f"internal error ({type(err).__name__}): {' '.join(str(err).split())}"[:500])
        finally:
            self._last_wall_s = time.monotonic() - started
