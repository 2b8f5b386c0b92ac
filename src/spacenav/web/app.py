"""The web application: the REST API (FastAPI) and the single-page UI's assets.

    spacenav serve [--host 127.0.0.1] [--port 8000] [--db spacenav.sqlite] [--token T] [--max-queued-jobs 64]
    app = create_app(Path("runs.sqlite"))          # e.g. fastapi.testclient.TestClient(app)

The endpoints, their bodies and examples are in ``docs/web-api.md`` (and in the OpenAPI document,
``/openapi.json``, browsable at ``/docs``). Every computation is the engine's (``Environment``,
``optimize``); every input is read by the project's readers, so a bad upload gets the message the
command line prints, as ``{"detail": "..."}`` with a 4xx status, and the server keeps serving;
a reader's crash on an input is a 4xx naming it (:func:`~spacenav.web.uploads.reader_guard`), any
other failure a one-line 500 (:class:`InternalErrors`). With a token (``create_app(token=...)``) every
``/api`` request needs it; the security headers are :mod:`spacenav.web.security`'s.
"""

from __future__ import annotations

import functools
import logging
import re
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Annotated, Any, TypeVar

from fastapi import APIRouter, Depends, FastAPI, HTTPException, Query, Request, Security
from fastapi import Path as PathParam
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.security import HTTPBearer
from fastapi.staticfiles import StaticFiles
from fastapi_offline import FastAPIOffline
from pydantic import BaseModel, ValidationError
from starlette.concurrency import run_in_threadpool
from starlette.datastructures import Headers
from starlette.datastructures import UploadFile as StarletteUploadFile
from starlette.types import ASGIApp, Receive, Scope, Send

from .. import __version__
from ..agents import AGENTS, get_agent
from ..engine import Environment
from ..epochs import mjd2000_to_iso, parse_epoch
from ..errors import FormatError, SpaceNavError
from ..generator import generate_situations
from ..io.ccsds_plan import opm_text
from ..io.inputs import (
    ACCEPTED,
    Submission,
    UnsupportedUploadError,
    UploadedFile,
    plan_from_file,
    plan_from_text,
    safe_name,
    situation_from_files,
    situation_from_json,
)
from ..io.plans import dumps_plan, plan_from_json_data
from ..io.scenario import loads_toml, parse_json, situation_from_dict, situation_to_dict
from ..model import ManeuverPlan, Situation
from ..planning import simulate as simulate_plan
from . import schemas
from .jobs import DEFAULT_MAX_QUEUED, JobRequest, JobRunner, QueueFullError
from .security import BearerToken, SecurityHeaders, check_exposure, inline_script_hashes, page_policy
from .store import FINISHED_WITH_PLAN, INTERRUPTED, RUN_ID, RunStore, situation_key
from .uploads import (
    CONTROL_FLOW,
    catalog_summary,
    cdm_assessments,
    is_tle_set,
    read_catalog,
    reader_guard,
)
from .views import build_view

logger = logging.getLogger("spacenav.web")

#: Largest request body accepted (bytes): 5 MB, far above any scenario or set of CDMs.
MAX_REQUEST_BYTES = 5_000_000
DEFAULT_DB = Path("spacenav.sqlite")
STATIC_DIR = Path(__file__).parent / "static"
EXAMPLES = resources.files("spacenav") / "data" / "examples"

M = TypeVar("M", bound=BaseModel)


# ----------------------------------------------------------------------------- request plumbing

class BodySizeLimit:
    """ASGI middleware: 413 for a request body over ``max_bytes``, from its Content-Length before reading
    it, or while reading a body sent without one (chunked)."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.message = f"the request is larger than the {max_bytes / 1e6:g} MB limit ({max_bytes} bytes)"

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = Headers(scope=scope).get("content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            await JSONResponse({"detail": self.message}, status_code=413)(scope, receive, send)
            return
        received = 0

        async def limited() -> dict:
            nonlocal received
            message = await receive()
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise HTTPException(413, self.message)
            return message

        await self.app(scope, limited, send)


class InternalErrors:
    """ASGI middleware: a request's unexpected failure, an Exception or a BaseException of a compiled
    extension (pyo3's ``PanicException``), is logged with its traceback and answered
    ``500 {"detail": "internal error (<type>): <message>"}`` (one line) while the answer has not
    started; the interpreter's own stops (KeyboardInterrupt, SystemExit, cancellation) pass."""

    def __init__(self, app: ASGIApp) -> None:
        self.app = app

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def tracked(message: dict) -> None:
            nonlocal started
            started = started or message["type"] == "http.response.start"
            await send(message)

        try:
            await self.app(scope, receive, tracked)
        except CONTROL_FLOW:
            raise
        except BaseException as err:
            logger.error("%s %s failed", scope.get("method"), scope.get("path"), exc_info=err)
            if started:
                raise
            message = " ".join(str(err).split())[:300]
            await JSONResponse({"detail": f"internal error ({type(err).__name__}): {message}"},
                               status_code=500)(scope, receive, send)


@dataclass
class RequestData:
    """A request body: multipart files and text fields, or parsed JSON."""

    files: dict[str, list[UploadedFile]] = field(default_factory=dict)
    fields: dict[str, str] = field(default_factory=dict)
    json: Any = None
    is_json: bool = False


async def read_request(request: Request, *, json_allowed: bool = True) -> RequestData:
    """The body of a multipart/form-data or (when allowed) application/json request."""
    content_type = request.headers.get("content-type", "").split(";")[0].strip().lower()
    if content_type == "multipart/form-data":
        data = RequestData()
        async with request.form() as form:
            for key, value in form.multi_items():
                if isinstance(value, StarletteUploadFile):
                    data.files.setdefault(key, []).append(UploadedFile(safe_name(value.filename), await value.read()))
                else:
                    data.fields[key] = value
        return data
    if json_allowed and (content_type == "application/json" or content_type.endswith("+json")):
        try:
            text = (await request.body()).decode("utf-8")
        except UnicodeDecodeError:
            raise FormatError("not UTF-8 text", source="request body") from None
        with reader_guard(source="request body"):
            return RequestData(json=parse_json(text, "request body"), is_json=True)
    accepted = "multipart/form-data (files in the field 'file')" + (" or application/json" if json_allowed else "")
    raise UnsupportedUploadError(f"send {accepted}", field="Content-Type", value=content_type or None,
                                 has_value=bool(content_type))


def validated(model: type[M], data: Any) -> M:
    """``model`` from ``data``; the first problem as a one-line SpaceNavError (field, value, reason)."""
    try:
        return model.model_validate(data)
    except ValidationError as err:
        raise _user_error(err.errors()[0]) from None


def _user_error(error: dict) -> SpaceNavError:
    """A pydantic error as the command line words a bad value."""
    where = ".".join(str(p) for p in error["loc"] if p not in ("body", "query", "path"))
    return SpaceNavError(error["msg"][:1].lower() + error["msg"][1:], field=where or None, value=error.get("input"),
                         has_value=bool(where) and error["type"] != "missing")


def form_fields(data: RequestData, model: type[M], file_fields: tuple[str, ...] = ("file",)) -> M:
    """The text fields of a multipart body as ``model``; files only in ``file_fields``."""
    if "file" in data.fields:
        raise SpaceNavError("must be a file part, not text", field="file", value=data.fields["file"][:80])
    for name in data.files:
        if name not in file_fields:
            raise SpaceNavError(f"unexpected file part (files go in: {', '.join(file_fields)})", field=name,
                                value=[f.name for f in data.files[name]])
    return validated(model, data.fields)


def json_submission(body: Any, model: type[M]) -> tuple[Submission, M]:
    """A JSON body: ``{"scenario": {...}, <settings>}`` (``model``), or a bare native scenario dict."""
    if isinstance(body, dict) and "scenario" in body:
        settings = validated(model, body)
        return situation_from_json(settings.scenario, where="scenario"), settings
    submission = situation_from_json(body)
    return submission, model.model_validate({"scenario": body})


def uploaded_situation(files: list[UploadedFile], hbr_m: float | None) -> Submission:
    """The situation of the ``file`` parts (``situation_from_files``); a reader's crash names the files."""
    with reader_guard(source=", ".join(f.name for f in files) or None):
        return situation_from_files(files, hbr_m=hbr_m)


def environment(submission: Submission) -> Environment:
    """The submission's Environment (its set-up errors name the file, as the command line's)."""
    try:
        return Environment(submission.situation)
    except SpaceNavError as err:
        raise err.with_source(submission.source) from None


def _request_body(description: str, form: type[BaseModel], json_model: type[BaseModel] | None = None) -> dict:
    """OpenAPI requestBody of an endpoint taking multipart files (and JSON)."""
    properties = {"file": {"type": "array", "items": {"type": "string", "format": "binary"},
                           "description": f"{ACCEPTED}: one or several parts named 'file'"},
                  **form.model_json_schema()["properties"]}
    content: dict[str, Any] = {"multipart/form-data": {"schema": {"type": "object", "required": ["file"],
                                                                  "properties": properties}}}
    if json_model is not None:
        content["application/json"] = {"schema": json_model.model_json_schema()}
    return {"requestBody": {"required": True, "description": description, "content": content}}


def _errors(*codes: int) -> dict[int | str, dict[str, Any]]:
    words = {404: "unknown id or name", 409: "the run has no plan yet", 413: "request body over the size limit",
             415: "unsupported file type or content type",
             422: "invalid input: the command line's one-line message (file, field, value, reason)",
             429: "the job queue is full: try again after the Retry-After header's seconds"}
    return {code: {"model": schemas.ErrorResponse, "description": words[code]} for code in codes}


# ----------------------------------------------------------------------------- dependencies

def get_store(request: Request) -> RunStore:
    return request.app.state.store


def get_jobs(request: Request) -> JobRunner:
    return request.app.state.jobs


StoreDep = Annotated[RunStore, Depends(get_store)]
JobsDep = Annotated[JobRunner, Depends(get_jobs)]

router = APIRouter(prefix="/api")


# ----------------------------------------------------------------------------- small endpoints

@router.get("/health", response_model=schemas.Health)
def health() -> dict:
    """The server is up."""
    return {"status": "ok", "version": __version__}


@router.get("/agents", response_model=schemas.Agents)
def agents() -> dict:
    """The maneuver agents (docs/agents.md) and the default one."""
    return {"agents": list(AGENTS), "default": schemas.DEFAULT_AGENT}


@functools.cache
def bundled_examples() -> dict[str, Situation]:
    """The scenarios shipped in ``spacenav/data/examples`` (see its README), by file stem."""
    out = {}
    for entry in sorted(EXAMPLES.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".toml"):
            text = entry.read_text(encoding="utf-8")
            out[entry.name.removesuffix(".toml")] = loads_toml(text, source=f"spacenav/data/examples/{entry.name}")
    return out


def _title(situation: Situation) -> str:
    model = situation.model
    return (f"{situation.name}: {len(situation.objects)} objects, {model.propagator} propagator, "
            f"{model.pc_method} Pc")


@router.get("/examples", response_model=schemas.Examples)
def examples() -> dict:
    """The bundled example scenarios."""
    return {"examples": [{"name": name, "title": _title(s)} for name, s in bundled_examples().items()]}


@router.get("/examples/{name}", response_model=schemas.ScenarioDocument, responses=_errors(404))
def example(name: str) -> dict:
    """One bundled example in the native scenario schema."""
    found = bundled_examples().get(name)
    if found is None:
        raise HTTPException(404, f"unknown example {name!r} (known: {', '.join(bundled_examples())})")
    return {"name": name, "scenario": situation_to_dict(found)}


@router.post("/generate", response_model=schemas.Generated, responses=_errors(422))
def generate(body: schemas.GenerateRequest = schemas.GenerateRequest()) -> dict:  # noqa: B008 (a constant default)
    """A random dangerous situation of the paper's experiment (``spacenav generate``)."""
    return {"scenario": situation_to_dict(generate_situations(body.seed, 1, body.objects)[0])}


@router.post("/scenario", response_model=schemas.UploadDocument, responses=_errors(413, 415, 422),
             openapi_extra=_request_body("A scenario file or CDMs to turn into the native schema, or a TLE set "
                                         "(a catalog)", schemas.ScenarioUploadForm))
async def scenario(request: Request) -> dict:
    """Read an upload (a .toml/.json/.env scenario, or CCSDS CDMs of one primary) into the native schema,
    so the UI keeps one representation; CDMs come with their assessments as ``spacenav cdm`` shows
    them. A TLE set (a ``.tle`` file, or a ``.txt`` file that is not a CDM) is read as a catalog."""
    data = await read_request(request, json_allowed=False)

    def work() -> dict:
        options = form_fields(data, schemas.ScenarioUploadForm)
        files = data.files.get("file", [])
        if any(is_tle_set(f) for f in files):
            if len(files) > 1:
                raise SpaceNavError("give a TLE set alone, not with other files", field="file",
                                    value=[f.name for f in files])
            catalog = read_catalog(files[0], options.duplicates)
            return {"kind": "catalog", "name": files[0].name, "scenario": None, "warnings": [],
                    "catalog": catalog_summary(catalog, options.duplicates)}
        submission = uploaded_situation(files, options.hbr_m)
        return {"kind": "scenario", "name": submission.name, "scenario": situation_to_dict(submission.situation),
                "warnings": list(submission.warnings),
                "cdm": cdm_assessments(files, options.hbr_m, submission.situation.model.pc_method)}

    return await run_in_threadpool(work)


@router.post("/catalog", response_model=schemas.CatalogSummary, responses=_errors(413, 415, 422),
             openapi_extra=_request_body("One TLE/OMM catalog file (.tle, .txt, .csv, .json, .xml)",
                                         schemas.CatalogForm))
async def catalog(request: Request) -> dict:
    """Read a catalog to re-screen plans against (``spacenav optimize --catalog``): what it holds, or
    the reader's message (file, line, field)."""
    data = await read_request(request, json_allowed=False)

    def work() -> dict:
        options = form_fields(data, schemas.CatalogForm)
        files = data.files.get("file", [])
        if len(files) != 1:
            raise SpaceNavError("give one catalog file", field="file", value=[f.name for f in files],
                                has_value=bool(files))
        return catalog_summary(read_catalog(files[0], options.duplicates), options.duplicates)

    return await run_in_threadpool(work)


# ----------------------------------------------------------------------------- simulate

def simulate_submission(submission: Submission, read_plan_for: Callable[[Environment], ManeuverPlan] | None,
                        plan_source: str, store: RunStore) -> dict:
    """Simulate without and with the plan ``read_plan_for(env)`` (None: no plan), store the run, return it."""
    start = time.perf_counter()
    env = environment(submission)
    sim = simulate_plan(env, read_plan_for(env) if read_plan_for is not None else None, source=plan_source)
    result = {
        **sim.to_json_dict(),
        "view": build_view(env, sim.plan, nominal=sim.batch_without_maneuver, maneuvered=sim.batch),
        "wall_s": time.perf_counter() - start,
        "message": "",
    }
    scenario = situation_to_dict(submission.situation)
    key = situation_key(scenario)
    run_id = store.create(kind="simulate", name=submission.name, scenario=scenario, result=result, situation=key)
    return {"run_id": run_id, "name": submission.name, "situation": key, **result}


def _plan_file(upload: UploadedFile, env: Environment) -> ManeuverPlan:
    """The plan of a ``plan`` file part; a reader's crash names the file."""
    with reader_guard(source=upload.name):
        return plan_from_file(upload, env)


def _plan_text(text: str, env: Environment) -> ManeuverPlan:
    """The plan of the ``plan`` text field; a reader's crash names the field."""
    with reader_guard(field="plan"):
        return plan_from_text(text, env)


@router.post("/simulate", response_model=schemas.SimulateResult, responses=_errors(413, 415, 422),
             openapi_extra=_request_body("A scenario upload (and a plan), or a JSON body: a native scenario dict "
                                         "or {scenario, plan}", schemas.SimulateForm, schemas.SimulateJSON))
async def simulate(request: Request, store: StoreDep) -> dict:
    """Simulate a situation without and with a plan: conjunctions, result values and the view. Stored
    as a run of kind ``simulate``."""
    data = await read_request(request)

    def work() -> dict:
        if data.is_json:
            submission, body = json_submission(data.json, schemas.SimulateJSON)
            read = (lambda env: plan_from_json_data(body.plan, env, source="plan")) if body.plan else None
            return simulate_submission(submission, read, "plan", store)
        options = form_fields(data, schemas.SimulateForm, ("file", "plan"))
        submission = uploaded_situation(data.files.get("file", []), options.hbr_m)
        plan_files = data.files.get("plan", [])
        text = (options.plan or "").strip()
        if len(plan_files) > 1 or (plan_files and text):
            raise SpaceNavError("give one plan, as text or as one file", field="plan", has_value=False)
        if plan_files:
            return simulate_submission(submission, lambda env: _plan_file(plan_files[0], env), plan_files[0].name,
                                       store)
        read = (lambda env: _plan_text(text, env)) if text else None
        return simulate_submission(submission, read, "plan", store)

    return await run_in_threadpool(work)


# ----------------------------------------------------------------------------- optimize and jobs

def with_earliest_burn(situation: Situation, earliest: str | None) -> Situation:
    """The situation with its maneuver window opening at ``earliest`` (UTC or MJD2000 days; None: as it
    is), as ``spacenav cdm --earliest`` opens it; the window keeps its end."""
    if earliest is None or not earliest.strip():
        return situation
    opens = parse_epoch(earliest.strip(), "earliest")
    start, closes = situation.start_mjd2000, situation.maneuver_window[1]
    if not start <= opens < closes:
        raise SpaceNavError(f"the earliest burn must lie between the situation start {mjd2000_to_iso(start, 0)} and "
                            f"the end of the maneuver window {mjd2000_to_iso(closes, 0)}", field="earliest",
                            value=earliest)
    return situation.with_requirements(maneuver_window_mjd2000=(opens, closes))


def _rescreen_catalog(data: RequestData, options: schemas.OptimizeForm, situation: Situation):
    """The catalog part of a multipart optimize request (None without one), checked to hold the
    protected object near the situation's days, as ``spacenav optimize --catalog`` checks it first."""
    from ..rescreen import protected_catalog_index

    uploads = data.files.get("catalog", [])
    if not uploads:
        return None
    if len(uploads) > 1:
        raise SpaceNavError("give one catalog file", field="catalog", value=[f.name for f in uploads])
    catalog = read_catalog(uploads[0], options.duplicates)
    try:
        protected_catalog_index(situation, catalog)
    except SpaceNavError as err:
        raise err.with_source(uploads[0].name) from None
    return catalog


@router.post("/optimize", status_code=202, response_model=schemas.JobCreated, responses=_errors(413, 415, 422, 429),
             openapi_extra=_request_body("A scenario upload with the agent's settings as form fields (and a file part "
                                         "'catalog' to re-screen the plan against), or a JSON body {scenario, agent, "
                                         "seed, maneuvers, return_impulse, objective, pc_max, earliest}",
                                         schemas.OptimizeForm, schemas.OptimizeJSON))
async def optimize(request: Request, store: StoreDep, jobs: JobsDep) -> dict:
    """Start an optimization job (202 with its id; poll ``GET /api/jobs/{id}``). The scenario, the agent
    and the settings are checked first: bad input is a 4xx, not a failed job. A full queue is a 429
    with ``Retry-After``; nothing is stored then."""
    data = await read_request(request)

    def work() -> str:
        catalog, rescreen = None, {}
        if data.is_json:
            submission, options = json_submission(data.json, schemas.OptimizeJSON)
            get_agent(options.agent)
        else:
            options = form_fields(data, schemas.OptimizeForm, ("file", "catalog"))
            get_agent(options.agent)
            submission = uploaded_situation(data.files.get("file", []), options.hbr_m)
            rescreen = {"rescreen_km": options.rescreen_km, "max_rounds": options.max_rounds}
        # the plan is for the situation as submitted (its key, as /simulate gives it), whatever the settings
        key = situation_key(situation_to_dict(submission.situation))
        planned = with_earliest_burn(submission.situation.with_objective(options.objective, options.pc_max),
                                     options.earliest)
        submission = replace(submission, situation=planned)
        if not data.is_json:
            catalog = _rescreen_catalog(data, options, planned)
        env = environment(submission)

        def queued_job() -> JobRequest:
            run_id = store.create(kind="optimize", name=submission.name,
                                  scenario=situation_to_dict(submission.situation), agent=options.agent,
                                  seed=options.seed, maneuvers=options.maneuvers, situation=key)
            return JobRequest(run_id, env, options.agent, options.seed, options.maneuvers, options.return_impulse,
                              catalog=catalog, **rescreen)

        return {"id": jobs.submit(queued_job).run_id, "situation": key}

    return await run_in_threadpool(work)


def run_id_param(run_id: Annotated[str, PathParam(description="a run id as /simulate and /optimize return it (32 "
                                                                "lowercase hex digits)")]) -> str:
    """The ``{run_id}`` of a route, checked against the form the store creates: anything else is a 404
    before the store is asked."""
    if not RUN_ID.fullmatch(run_id):
        shown = run_id if len(run_id) <= 40 else run_id[:37] + "..."
        raise HTTPException(404, f"no run with id {shown!r} (a run id is 32 lowercase hex digits)")
    return run_id


RunIdDep = Annotated[str, Depends(run_id_param)]


def _run_or_404(store: RunStore, run_id: str, *, scenario: bool = True) -> dict:
    record = store.get(run_id, scenario=scenario)
    if record is None:
        raise HTTPException(404, f"no run with id {run_id!r}")
    return record


@router.get("/jobs/{run_id}", response_model=schemas.Job, responses=_errors(404))
def job(run_id: RunIdDep, store: StoreDep) -> dict:
    """A job's status and progress; when done, its plan, outcome, outcome without a maneuver and view."""
    return _run_or_404(store, run_id, scenario=False)


# ----------------------------------------------------------------------------- runs

@router.get("/runs", response_model=schemas.Runs)
def runs(store: StoreDep,
         name: Annotated[str | None, Query(description="only the runs of situations of this name")] = None,
         situation: Annotated[str | None, Query(pattern="^[0-9a-f]{64}$", description="only the runs made for the "
                                                "situation of this key (as /simulate and /optimize return it: a "
                                                "hash of its content, 64 hex digits)")] = None,
         limit: Annotated[int, Query(ge=1, le=1000)] = 100) -> dict:
    """The stored runs (simulations and jobs), newest first. Match plans to a situation by ``situation``:
    situations of one name may differ in objects, epochs or requirements."""
    return {"runs": store.runs(name=name, situation=situation, limit=limit)}


@router.get("/runs/{run_id}", response_model=schemas.RunDetail, responses=_errors(404))
def run(run_id: RunIdDep, store: StoreDep) -> dict:
    """Everything stored about a run, its scenario included."""
    return _run_or_404(store, run_id)


def _done_run(store: RunStore, run_id: str) -> tuple[dict, ManeuverPlan]:
    record = _run_or_404(store, run_id)
    if record["status"] not in FINISHED_WITH_PLAN:
        reason = f": {record['error']}" if record["error"] else ""
        raise HTTPException(409, f"run {run_id} has no plan: it is {record['status']}{reason}")
    return record, plan_from_json_data(record["plan"], source=f"run {run_id}")


def _attachment(record: dict, suffix: str) -> dict[str, str]:
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", record["name"]).strip("_.") or "spacenav"
    return {"Content-Disposition": f'attachment; filename="{stem}-plan{suffix}"'}


@router.get("/runs/{run_id}/plan.json", response_class=Response, responses={
    200: {"content": {"application/json": {}}, "description": "the plan file, as `spacenav optimize --out plan.json` "
          "writes it"}, **_errors(404, 409)})
def plan_json(run_id: RunIdDep, store: StoreDep) -> Response:
    """The run's plan as a plan JSON file."""
    record, plan = _done_run(store, run_id)
    return Response(dumps_plan(plan, "json"), media_type="application/json", headers=_attachment(record, ".json"))


@router.get("/runs/{run_id}/plan.opm", response_class=Response, responses={
    200: {"content": {"text/plain": {}}, "description": "a CCSDS OPM (KVN) with one maneuver block per impulse"},
    **_errors(404, 409, 422)})
def plan_opm(run_id: RunIdDep, store: StoreDep,
             mass_kg: Annotated[float, Query(gt=0, description="spacecraft mass for MAN_DELTA_MASS")] = 1000.0,
             isp_s: Annotated[float, Query(gt=0, description="specific impulse for MAN_DELTA_MASS")] = 220.0,
             ) -> Response:
    """The run's plan as a CCSDS OPM (``spacenav cdm --opm``): the protected state at the situation start
    and one impulsive maneuver block per impulse (RTN)."""
    record, plan = _done_run(store, run_id)
    env = Environment(situation_from_dict(record["scenario"], source=f"run {run_id}"))
    text = opm_text(env, plan, mass_kg=mass_kg, isp_s=isp_s)
    return Response(text, media_type="text/plain", headers=_attachment(record, ".opm"))


# ----------------------------------------------------------------------------- the application

_NO_UI = """<!doctype html><html><head><meta charset="utf-8"><title>SpaceNav</title></head><body>
<h1>SpaceNav</h1><p>The UI assets are not built: <code>spacenav/web/static/index.html</code> is missing from this
installation. The REST API works: see <a href="/docs">/docs</a>.</p></body></html>"""


async def _on_user_error(request: Request, err: Exception) -> JSONResponse:
    status = 415 if isinstance(err, UnsupportedUploadError) else 422
    return JSONResponse({"detail": str(err)}, status_code=status)


async def _on_validation_error(request: Request, err: Exception) -> JSONResponse:
    assert isinstance(err, RequestValidationError)
    return JSONResponse({"detail": str(_user_error(err.errors()[0]))}, status_code=422)


async def _on_queue_full(request: Request, err: Exception) -> JSONResponse:
    assert isinstance(err, QueueFullError)
    return JSONResponse({"detail": str(err)}, status_code=429, headers={"Retry-After": str(err.retry_after_s)})


def create_app(db_path: str | Path = DEFAULT_DB, *, max_request_bytes: int = MAX_REQUEST_BYTES,
               max_queued_jobs: int = DEFAULT_MAX_QUEUED, token: str | None = None) -> FastAPI:
    """The SpaceNav web application on the SQLite file ``db_path`` (created with its schema if missing).

    Runs a previous server left queued or running are marked failed ("interrupted: ...") here, before
    any request. On shutdown the running job stops at its next iteration and is marked failed too.
    At most ``max_queued_jobs`` jobs wait (429 beyond). ``token``: every ``/api`` request must send
    ``Authorization: Bearer <token>`` (None: the API is open, for a server on loopback).
    """
    store = RunStore(db_path)
    interrupted = store.fail_unfinished(INTERRUPTED)
    if interrupted:
        logger.warning("%d job(s) of a previous server were cut off: marked failed", interrupted)
    jobs = JobRunner(store, max_queued_jobs)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        yield
        await run_in_threadpool(jobs.shutdown)
        store.close()

    # FastAPIOffline: FastAPI whose /docs and /redoc pages load Swagger UI and ReDoc from files shipped in
    # the fastapi-offline package (FastAPI's own pages load them from a CDN: blank without a network)
    app = FastAPIOffline(title="SpaceNav", version=__version__, lifespan=lifespan,
                  description="Satellite collision-avoidance maneuver planning: simulate situations, optimize "
                              "maneuvers as background jobs, browse stored runs. See docs/web-api.md.")
    app.state.store = store
    app.state.jobs = jobs
    # the last added is the outermost: every answer, a 401, 413 or 500 too, gets the security headers
    app.add_middleware(BodySizeLimit, max_bytes=max_request_bytes)
    if token is not None:
        app.add_middleware(BearerToken, token=token)
    app.add_middleware(InternalErrors)
    page = STATIC_DIR / "index.html"
    app.add_middleware(SecurityHeaders, page_csp=page_policy(inline_script_hashes(page.read_text(encoding="utf-8"))
                                                             if page.is_file() else ()))
    app.add_exception_handler(SpaceNavError, _on_user_error)
    app.add_exception_handler(RequestValidationError, _on_validation_error)
    app.add_exception_handler(QueueFullError, _on_queue_full)
    # with a token, the OpenAPI document declares the Bearer scheme (the /docs page's Authorize button);
    # BearerToken enforces it
    app.include_router(router, dependencies=[Security(HTTPBearer(auto_error=False))] if token is not None else [])
    if STATIC_DIR.is_dir():
        app.mount("/static", StaticFiles(directory=STATIC_DIR), name="static")

    @app.get("/", include_in_schema=False, response_model=None)
    def index() -> FileResponse | HTMLResponse:
        return FileResponse(page) if page.is_file() else HTMLResponse(_NO_UI)

    return app


def serve(host: str = "127.0.0.1", port: int = 8000, db_path: str | Path = DEFAULT_DB, *, token: str | None = None,
          max_queued_jobs: int = DEFAULT_MAX_QUEUED) -> None:
    """Run the web application with uvicorn until interrupted (``spacenav serve``). A ``host`` other
    than loopback needs a ``token`` (SpaceNavError naming ``--host`` otherwise)."""
    import uvicorn

    check_exposure(host, token)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s:     %(name)s: %(message)s")
    app = create_app(Path(db_path), max_queued_jobs=max_queued_jobs, token=token)
    access = "the API needs the token" if token is not None else "no token: the API is open to this machine"
    logger.info("SpaceNav %s on http://%s:%d/ (runs stored in %s; %s)", __version__, host, port, db_path, access)
    uvicorn.run(app, host=host, port=port)
