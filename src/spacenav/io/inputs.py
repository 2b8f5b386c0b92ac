"""Files given as names and bytes (uploads, batch inputs) and JSON bodies to situations and plans,
with the command line's error messages (used by the web application and by ``spacenav batch``).

Everything is read by the project's own text readers (:func:`spacenav.io.scenario.loads_scenario`,
:func:`spacenav.io.original.loads_env`, :func:`spacenav.io.cdm.loads_cdm`,
:func:`spacenav.io.plans.loads_plan`) from the uploaded bytes, with the upload's name as the
``source`` the messages name, as the command line names the file it was given; no file is written.
"""

from __future__ import annotations

import dataclasses
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import PurePosixPath
from typing import Any

from ..errors import FormatError, SpaceNavError
from ..model import ManeuverPlan, Situation
from .cdm import CdmWarning, loads_cdm, situation_from_cdms
from .plans import loads_plan, plan_from_json_data
from .scenario import loads_scenario, parse_json, situation_from_dict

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

    def text(self) -> str:
        """The file's UTF-8 text; other bytes are a :class:`FormatError` naming the file."""
        try:
            return self.data.decode("utf-8")
        except UnicodeDecodeError:
            raise FormatError("not a text file (cannot decode it as UTF-8)", source=self.name) from None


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


def _suffix(name: str) -> str:
    return PurePosixPath(name).suffix.lower()


def _named(situation: Situation, name: str) -> Situation:
    """The situation, named after its file when it has no name."""
    return situation if situation.name else dataclasses.replace(situation, name=PurePosixPath(name).stem)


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
        situation = _named(loads_scenario(upload.text(), upload.name), upload.name)  # a .env: named by loads_env
        return Submission(situation, situation.name, upload.name)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CdmWarning)  # kept in each conjunction's warnings, returned below
        conjunctions = [loads_cdm(u.text(), u.name) for u in files]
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
    """A plan file (``.json``, ``.csv`` or an original action table) read by :func:`spacenav.io.plans.loads_plan`."""
    if _suffix(upload.name) not in PLAN_SUFFIXES:
        raise UnsupportedUploadError("unsupported plan file type (accepted: .json, .csv)", source=upload.name)
    return loads_plan(upload.text(), upload.name, env)

