"""Files given as names and bytes (uploads, batch inputs) and JSON bodies to situations and plans,
with the command line's error messages (used by the web application and by ``spacenav batch``).

Everything is read by the project's own readers (:mod:`spacenav.io.scenario`,
:mod:`spacenav.io.original`, :mod:`spacenav.io.cdm`, :mod:`spacenav.io.plans`); this module only
picks the reader by extension and makes every message name the uploaded file, as the command
line names the file it was given. Readers that take a path (the original's ``.env``, plan CSV
and action tables) get a temporary copy under the upload's own name; the temporary directory is
then replaced by that name in the message.
"""

from __future__ import annotations

import dataclasses
import tempfile
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from ..errors import FormatError, PlanError, SpaceNavError
from ..model import ManeuverPlan, Situation
from .cdm import CdmWarning, parse_cdm, situation_from_cdms
from .original import read_env
from .plans import plan_from_json_data, read_plan
from .scenario import loads_json, loads_toml, parse_json, situation_from_dict

SCENARIO_SUFFIXES = (".toml", ".json", ".env")
CDM_SUFFIXES = (".cdm", ".kvn", ".txt", ".xml")
PLAN_SUFFIXES = (".json", ".csv")
ACCEPTED = "one scenario file (.toml, .json, .env) or CCSDS CDM files (.cdm, .kvn, .txt, .xml)"
#: Name of a scenario that has none (a JSON body without "name").
UNTITLED = "untitled"


class UnsupportedUploadError(SpaceNavError):
    """An upload of a kind SpaceNav does not read (HTTP 415)."""


@dataclass(frozen=True)
class UploadedFile:
    """One file of a multipart request."""

    name: str
    data: bytes


@dataclass(frozen=True)
class Submission:
    """A situation from a request, with what its messages call it."""

    situation: Situation
    name: str
    source: str  #: the file name (or "request body") for messages
    warnings: tuple[str, ...] = ()
    #: OBJECT_NAME / OBJECT_ID for OPM/OEM files of the plan (from the CDMs; empty: the defaults)
    ccsds_names: dict[str, str] = dataclasses.field(default_factory=dict)


def safe_name(filename: str | None) -> str:
    """The base name of an uploaded file (no directories; "upload" when there is none)."""
    name = PurePosixPath((filename or "").replace("\\", "/")).name
    return name if name not in ("", ".", "..") else "upload"


def _renamed(err: SpaceNavError, source: str) -> SpaceNavError:
    """The error with ``source`` as its file (a reader saw the temporary copy's path)."""
    err.source = None
    return err.with_source(source)


def _text(upload: UploadedFile) -> str:
    try:
        return upload.data.decode("utf-8")
    except UnicodeDecodeError:
        raise FormatError("not a text file (cannot decode it as UTF-8)", source=upload.name) from None


def _suffix(name: str) -> str:
    return PurePosixPath(name).suffix.lower()


def _named(situation: Situation, name: str) -> Situation:
    """The situation, named after its file when it has no name."""
    return situation if situation.name else dataclasses.replace(situation, name=PurePosixPath(name).stem)


def _temporary_copy(directory: Path, upload: UploadedFile) -> Path:
    """The upload written to ``directory`` under a short name with its extension (never the upload's
    own name: it may be too long for the file system or hold path tricks); messages name the upload."""
    suffix = _suffix(upload.name)
    path = directory / f"upload{suffix if len(suffix) <= 16 else ''}"
    path.write_bytes(upload.data)
    return path


def _read_env(upload: UploadedFile) -> Situation:
    with tempfile.TemporaryDirectory(prefix="spacenav-upload-") as tmp:
        path = _temporary_copy(Path(tmp), upload)
        try:
            situation = read_env(path)
        except SpaceNavError as err:
            raise _renamed(err, upload.name) from None
    if situation.name == path.stem:  # the reader named it after the copy: name it after the upload
        situation = dataclasses.replace(situation, name=PurePosixPath(upload.name).stem)
    return situation


def situation_from_files(files: Sequence[UploadedFile], *, hbr_m: float | None = None) -> Submission:
    """The situation of uploaded files: one scenario (``.toml``, ``.json``, ``.env``), or CCSDS CDMs of
    one primary object (``hbr_m``: hard-body radius for CDMs that give none, as ``spacenav cdm --hbr``).

    Raises
    ------
    UnsupportedUploadError naming the file when its extension is none of those; SpaceNavError with the
    reader's message (file, field, value) when its content is wrong.
    """
    if not files:
        raise SpaceNavError(f"is missing: upload {ACCEPTED}", field="file", has_value=False)
    for upload in files:
        if _suffix(upload.name) not in SCENARIO_SUFFIXES + CDM_SUFFIXES:
            raise UnsupportedUploadError(f"unsupported file type (accepted: {ACCEPTED})", source=upload.name)
    scenarios = [u for u in files if _suffix(u.name) in SCENARIO_SUFFIXES]
    if scenarios and len(files) > 1:
        raise SpaceNavError(f"give {ACCEPTED}, not {len(files)} files of which {len(scenarios)} scenario(s)",
                            field="file", value=[u.name for u in files])
    if scenarios:
        (upload,) = scenarios
        suffix = _suffix(upload.name)
        if suffix == ".env":
            situation = _read_env(upload)
        elif suffix == ".toml":
            situation = loads_toml(_text(upload), source=upload.name)
        else:
            situation = loads_json(_text(upload), source=upload.name)
        situation = _named(situation, upload.name)
        return Submission(situation, situation.name, upload.name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)  # kept in each conjunction's warnings, returned below
        conjunctions = [parse_cdm(_text(u), source=u.name) for u in files]
    situation = situation_from_cdms(conjunctions, hbr_m=hbr_m)
    notes = tuple(f"{c.file}: {note}" for c in conjunctions for note in c.warnings)
    primary = conjunctions[0].primary
    names = {"object_name": primary.name or primary.label, "object_id": primary.ccsds_object_id}
    return Submission(situation, situation.name, files[0].name, notes, names)


def situation_from_json(data: Any, *, where: str | None = None) -> Submission:
    """The situation of a JSON body's native scenario dict (``where``: its key in the body, for messages)."""
    source = "request body"
    try:
        situation = situation_from_dict(data)
    except SpaceNavError as err:
        raise (err.within(where) if where else err).with_source(source) from None
    return Submission(situation, situation.name or UNTITLED, source)


def plan_from_text(text: str, env) -> ManeuverPlan:
    """A plan from the text of plan JSON (a multipart form field ``plan``) for the situation of ``env``."""
    return plan_from_json_data(parse_json(text, "plan"), env, source="plan")


def plan_from_file(upload: UploadedFile, env) -> ManeuverPlan:
    """A plan file (``.json``, ``.csv`` or an original action table) read by :func:`spacenav.io.plans.read_plan`."""
    if _suffix(upload.name) not in PLAN_SUFFIXES:
        raise UnsupportedUploadError("unsupported plan file type (accepted: .json, .csv)", source=upload.name)
    with tempfile.TemporaryDirectory(prefix="spacenav-upload-") as tmp:
        path = _temporary_copy(Path(tmp), upload)
        try:
            return read_plan(path, env)
        except SpaceNavError as err:
            raise _renamed(err, upload.name) from None


def check_no_escape(plan: ManeuverPlan, outcome, source: str) -> None:
    """What ``spacenav simulate`` rejects after simulating: a burn that puts the orbit on an escape path."""
    escape = [v for v in outcome.violations if "escape orbit" in v]
    if escape:
        raise PlanError(escape[0], field="impulses", value=[list(i.dv_rtn_mps) for i in plan.impulses],
                        source=source)
