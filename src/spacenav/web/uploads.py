"""Uploads beside a scenario: CCSDS CDMs shown as ``spacenav cdm`` shows them, and TLE/OMM catalogs.

- :func:`cdm_assessments`: each uploaded CDM's conjunction with our Pc beside the CDM's own, the
  hard-body radius and where it came from, and CARA's 2D-validity flag
  (:func:`spacenav.io.cdm.assess`, what ``spacenav cdm`` prints).
- :func:`is_tle_set`: whether a ``.txt`` file of the scenario upload is a TLE set rather than a CDM
  (the two share the extension: Orekit's example CDMs are ``.txt`` files).
- :func:`read_catalog` / :func:`catalog_summary`: a catalog upload read by
  :func:`spacenav.catalog.loads_catalog` with the ``duplicates`` policy (``--duplicates``).
- :func:`reader_guard`: a reader's crash on an input as a bad-input error naming the input.

Uploads are read from their bytes by the text readers, with the upload's name as the ``source``
messages name: no file is written.
"""

from __future__ import annotations

import asyncio
import warnings
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import PurePosixPath
from typing import Any

from ..catalog import Catalog, loads_catalog
from ..epochs import mjd2000_to_iso
from ..errors import FormatError
from ..io.cdm import CdmWarning, assess, loads_cdm
from ..io.inputs import CDM_SUFFIXES, UnsupportedUploadError, UploadedFile

#: Files of the scenario upload that are a TLE set unless their text is a CDM.
TLE_SUFFIXES = (".txt", ".tle", ".3le", ".2le")
#: Files the catalog field takes (loads_catalog's formats: TLE, CelesTrak OMM CSV / JSON / XML).
CATALOG_SUFFIXES = (".txt", ".tle", ".3le", ".2le", ".csv", ".json", ".xml")
#: The catalog objects listed in a summary.
SAMPLE_OBJECTS = 10
#: What a CDM's text holds and a TLE set's never does: the mandatory first keyword of a KVN CDM, the
#: root element of an XML one.
_CDM_MARKS = ("CCSDS_CDM_VERS", "<cdm")
#: The interpreter's own BaseExceptions, never turned into an answer: they stop the server or a task.
CONTROL_FLOW = (KeyboardInterrupt, SystemExit, GeneratorExit, asyncio.CancelledError)


@contextmanager
def reader_guard(*, source: str | None = None, field: str | None = None) -> Iterator[None]:
    """Around a reader of one input (a file named ``source``, a text ``field``): its crashes become a
    :class:`FormatError` (422) naming that input, not an internal error: a RecursionError (nesting
    deeper than Python's recursion limit, e.g. ``"[" * 5000``), and a BaseException that is not an
    Exception, which compiled extensions raise (pyo3's ``PanicException`` from the CCSDS parser)."""
    try:
        yield
    except RecursionError:
        raise FormatError("nested too deeply to be read", source=source, field=field, has_value=False) from None
    except (Exception, *CONTROL_FLOW):
        raise
    except BaseException as err:
        message = " ".join(str(err).split())[:200]
        raise FormatError(f"cannot be read: the parser failed ({type(err).__name__}: {message})", source=source,
                          field=field, has_value=False) from None


def _suffix(name: str) -> str:
    return PurePosixPath(name).suffix.lower()


def is_tle_set(upload: UploadedFile) -> bool:
    """Whether a file of the scenario upload is a TLE set (a catalog) and not a CDM: a ``.tle`` /
    ``.3le`` / ``.2le`` file, or a ``.txt`` file without a CDM's ``CCSDS_CDM_VERS`` keyword or
    ``<cdm`` element."""
    suffix = _suffix(upload.name)
    if suffix not in TLE_SUFFIXES:
        return False
    if suffix != ".txt":
        return True
    text = upload.data.decode("utf-8", errors="replace")
    return not any(mark.lower() in text.lower() for mark in _CDM_MARKS)


def read_catalog(upload: UploadedFile, duplicates: str = "error") -> Catalog:
    """The catalog of an uploaded TLE/OMM file (messages name the upload and the ``duplicates`` field)."""
    if _suffix(upload.name) not in CATALOG_SUFFIXES:
        raise UnsupportedUploadError(f"unsupported catalog file type (accepted: {', '.join(CATALOG_SUFFIXES)})",
                                     source=upload.name)
    with reader_guard(source=upload.name):  # the reader picks the format by the upload's extension
        return loads_catalog(upload.data, upload.name, duplicates=duplicates, option="duplicates")


def catalog_summary(catalog: Catalog, duplicates: str) -> dict[str, Any]:
    """What the page shows of a catalog: its file, size, epoch span and first objects."""
    epochs = catalog.epoch_mjd2000
    return {"file": catalog.source or "catalog", "objects": len(catalog), "duplicates": duplicates,
            "first_epoch_utc": mjd2000_to_iso(float(epochs.min()), 0),
            "last_epoch_utc": mjd2000_to_iso(float(epochs.max()), 0),
            "sample": [{"norad": int(n), "name": name}
                       for n, name in zip(catalog.norad[:SAMPLE_OBJECTS], catalog.names[:SAMPLE_OBJECTS], strict=True)]}


def cdm_assessments(files: Sequence[UploadedFile], hbr_m: float | None, method: str) -> list[dict[str, Any]]:
    """Each CDM of an upload assessed as ``spacenav cdm --json`` lists it (our Pc with ``method``
    beside the CDM's, the HBR and its source, the 2D-validity flag); [] for a scenario file."""
    out = []
    for upload in files:
        if _suffix(upload.name) not in CDM_SUFFIXES:
            continue
        with warnings.catch_warnings(), reader_guard(source=upload.name):
            warnings.simplefilter("ignore", CdmWarning)  # kept in the conjunction's warnings
            conjunction = loads_cdm(upload.text(), upload.name)
        out.append(assess(conjunction, method, hbr_m).to_json_dict())
    return out
