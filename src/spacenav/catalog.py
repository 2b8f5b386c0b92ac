"""Catalogs of SGP4 mean elements: CelesTrak OMM (CSV, JSON, XML) and TLE files.

>>> from spacenav.catalog import load_catalog, loads_catalog
>>> cat = load_catalog("gp.csv")
>>> cat = loads_catalog(text, "gp.csv")      # the same from the file's text (or bytes)
>>> iss = cat.index_of(25544)
>>> cat.names[iss], cat.perigee_radius_m[iss]

Every record becomes an :class:`sgp4.api.Satrec` initialized with WGS-72 in
Vallado's "improved" mode, exactly as :mod:`sgp4.omm` and ``Satrec.twoline2rv``
do. NORAD catalog numbers are kept in :attr:`Catalog.norad`, outside the
``Satrec``: sgp4 refuses satellite numbers above 339999 (the Alpha-5 limit), so
such objects get ``satnum = 0`` inside sgp4 and keep their real id here.

Bad input raises :class:`~spacenav.errors.ScenarioError` whose message names the
file and line (``gp.csv:17``; ``record 3`` for JSON, ``OMM #3`` for XML), the
field and the offending value. Nothing is skipped silently: a record either loads
or stops the load with such an error. Elements that are well formed but that SGP4
cannot propagate (e.g. an object already decayed) load; the screening reports
them with SGP4's error text.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime, timedelta
from pathlib import Path
from typing import Any, Literal

import numpy as np
from sgp4.api import WGS72, Satrec, SatrecArray

from .constants import MU_EARTH, SECONDS_PER_DAY
from .epochs import JD_MJD2000, mjd2000_to_iso
from .errors import ScenarioError
from .io.files import read_bytes
from .ranges import RANGES, shown

__all__ = ["MAX_SGP4_SATNUM", "OMM_FIELDS", "Catalog", "dumps_omm_csv", "dumps_omm_xml", "load_catalog",
           "loads_catalog", "omm_record", "satrec_from_omm", "satrec_from_tle", "write_omm_csv"]

MAX_SGP4_SATNUM = 339999
"""Largest satellite number sgp4 accepts (Alpha-5 ``Z9999``)."""

_SGP4_EPOCH0 = datetime(1949, 12, 31, tzinfo=UTC)  # origin of sgp4init's epoch (days)
_DEG = math.pi / 180.0
_NDOT_UNITS = 1036800.0 / math.pi  # rev/day^2 -> rad/min^2 (halved, as in SGP4.cpp)
_NDDOT_UNITS = 2985984000.0 / 2.0 / math.pi  # rev/day^3 -> rad/min^3 (sixth, as in SGP4.cpp)

OMM_FIELDS = (
    "NORAD_CAT_ID",
    "EPOCH",
    "MEAN_MOTION",
    "ECCENTRICITY",
    "INCLINATION",
    "RA_OF_ASC_NODE",
    "ARG_OF_PERICENTER",
    "MEAN_ANOMALY",
    "BSTAR",
    "MEAN_MOTION_DOT",
    "MEAN_MOTION_DDOT",
)
"""OMM keys every record must carry (OBJECT_NAME is optional)."""

_FORMATS = ("csv", "json", "xml", "tle")


# ----------------------------------------------------------------------------- the catalog


@dataclass(eq=False)
class Catalog:
    """SGP4 element sets of N objects and the quantities the screening needs.

    Attributes
    ----------
    norad : (N,) int64
        NORAD catalog numbers (also those above 339999, which sgp4 itself cannot hold).
    names : list of N str
        Object names ("" when the file gives none).
    satrecs : list of N ``sgp4.api.Satrec``
        Initialized element sets (WGS-72, improved mode).
    satrec_array : ``sgp4.api.SatrecArray``
        The same objects, for vectorized propagation.
    epoch_mjd2000 : (N,) float
        Element epochs, MJD2000 days (UTC).
    perigee_radius_m, apogee_radius_m : (N,) float
        Radii of perigee and apogee from the mean elements at epoch, ``a (1 -/+ e)``
        with sgp4's un-Kozai'd mean semi-major axis (m). The osculating radius differs
        by SGP4's short-period terms (tens of km) and drifts with drag.
    eccentricity : (N,) float
        Mean eccentricity at epoch.
    source : str or None
        The file the catalog came from.
    """

    norad: np.ndarray
    names: list[str]
    satrecs: list[Satrec]
    satrec_array: SatrecArray = field(repr=False)
    epoch_mjd2000: np.ndarray = field(repr=False)
    perigee_radius_m: np.ndarray = field(repr=False)
    apogee_radius_m: np.ndarray = field(repr=False)
    eccentricity: np.ndarray = field(repr=False)
    source: str | None = None
    _index: dict[int, list[int]] | None = field(default=None, init=False, repr=False)

    def __len__(self) -> int:
        return len(self.satrecs)

    @classmethod
    def from_satrecs(cls, satrecs: Iterable[Satrec], norad: Iterable[int] | None = None,
                     names: Iterable[str] | None = None, source: str | None = None) -> Catalog:
        """Build a catalog from initialized ``Satrec`` objects.

        Parameters
        ----------
        satrecs : N initialized element sets.
        norad : N catalog numbers; by default each ``Satrec``'s ``satnum``.
        names : N names; by default "".
        source : where they came from (for messages).
        """
        sats = list(satrecs)
        ids = np.array([s.satnum for s in sats] if norad is None else list(norad), dtype=np.int64)
        labels = [""] * len(sats) if names is None else [str(n) for n in names]
        if len(ids) != len(sats) or len(labels) != len(sats):
            raise ScenarioError(f"{len(sats)} element sets but {len(ids)} ids and {len(labels)} names",
                                field="norad", value=len(ids), source=source)
        if not sats:
            raise ScenarioError("the catalog holds no objects", source=source)
        radius_m = np.array([s.radiusearthkm for s in sats]) * 1000.0
        a = np.array([s.a for s in sats]) * radius_m
        ecc = np.array([s.ecco for s in sats])
        epoch = np.array([s.jdsatepoch - JD_MJD2000 + s.jdsatepochF for s in sats])
        return cls(norad=ids, names=labels, satrecs=sats, satrec_array=SatrecArray(sats), epoch_mjd2000=epoch,
                   perigee_radius_m=a * (1.0 - ecc), apogee_radius_m=a * (1.0 + ecc), eccentricity=ecc,
                   source=source)

    def concatenate(self, other: Catalog) -> Catalog:
        """A new catalog holding this catalog's objects followed by ``other``'s."""
        return Catalog.from_satrecs(self.satrecs + other.satrecs, np.concatenate([self.norad, other.norad]),
                                    self.names + other.names, source=self.source)

    def subset(self, indices: Iterable[int]) -> Catalog:
        """A new catalog of the objects at ``indices`` (in that order)."""
        idx = [int(i) for i in indices]
        return Catalog.from_satrecs([self.satrecs[i] for i in idx], self.norad[idx], [self.names[i] for i in idx],
                                    source=self.source)

    def index_of(self, norad: int) -> int:
        """Position of the object with NORAD id ``norad``.

        Raises :class:`ScenarioError` when the id is not in the catalog, or when it
        occurs more than once (several element sets of one object).
        """
        if self._index is None:
            index: dict[int, list[int]] = {}
            for i, n in enumerate(self.norad.tolist()):
                index.setdefault(n, []).append(i)
            self._index = index
        try:
            key = int(norad)
        except (TypeError, ValueError):
            raise ScenarioError("is not an integer NORAD id", field="norad", value=norad, source=self.source) from None
        hits = self._index.get(key)
        if not hits:
            raise ScenarioError(f"no object with this NORAD id in the catalog ({len(self)} objects)",
                                field="norad", value=key, source=self.source)
        if len(hits) > 1:
            raise ScenarioError(f"the catalog holds {len(hits)} element sets of this object "
                                f"(positions {hits[:5]}{'...' if len(hits) > 5 else ''})",
                                field="norad", value=key, source=self.source)
        return hits[0]


# ----------------------------------------------------------------------------- entry point


def load_catalog(path: str | Path, *, fmt: str | None = None,
                 duplicates: Literal["error", "latest", "keep"] = "error", option: str = "duplicates") -> Catalog:
    """Read a catalog of SGP4 elements.

    Parameters
    ----------
    path : file name.
        CelesTrak OMM CSV (``.csv``), OMM JSON (``.json``: a list of objects with
        the CSV's keys), CCSDS OMM XML (``.xml``, as CelesTrak serves it) or TLE
        (2-line or 3-line with names, optionally ``0 NAME``). Other extensions
        are recognized by their content.
    fmt : "csv", "json", "xml" or "tle" to override the detection.
    duplicates : what to do when a NORAD id occurs more than once:
        "error" (default), "latest" (keep the element set with the latest epoch;
        ties keep the later record) or "keep" (keep all).
    option : how the caller names the duplicates setting in messages (the CLI: ``--duplicates``).

    Returns
    -------
    Catalog

    Raises
    ------
    ScenarioError
        For a file that cannot be read or parsed, naming file, line (or record),
        field and value.
    """
    return loads_catalog(read_bytes(path, cls=ScenarioError), str(path), fmt=fmt, duplicates=duplicates,
                         option=option)


def loads_catalog(text: str | bytes, source: str = "<catalog>", *, fmt: str | None = None,
                  duplicates: Literal["error", "latest", "keep"] = "error", option: str = "duplicates") -> Catalog:
    """A catalog from the text (or the UTF-8 bytes) of a catalog file: :func:`load_catalog` without
    the file. ``source`` is the file's name: messages name it (with the line or record), its
    extension picks the format as :func:`load_catalog`'s path does (otherwise the content does, or
    ``fmt``), and it becomes :attr:`Catalog.source`. A leading byte-order mark is skipped; bytes that
    are not UTF-8 are a :class:`ScenarioError` naming ``source``."""
    if isinstance(text, bytes | bytearray):
        try:
            text = bytes(text).decode("utf-8-sig")
        except UnicodeDecodeError as err:
            raise ScenarioError(f"not a UTF-8 text file (byte {err.start})", source=source) from None
    else:
        text = text.removeprefix("\ufeff")
    kind = fmt.lower() if fmt else _detect_format(source, text)
    if kind not in _FORMATS:
        raise ScenarioError(f"unknown catalog format (expected one of {', '.join(_FORMATS)})", field="fmt",
                            value=fmt, source=source)
    reader = {"csv": _read_csv, "json": _read_json, "xml": _read_xml, "tle": _read_tle}[kind]
    sats, ids, names, places = reader(text, source)
    if not sats:
        raise ScenarioError(f"no element sets found (read as {kind.upper()})", source=source)
    _check_states_at_epoch(sats, ids, places)
    keep = _resolve_duplicates(sats, ids, places, duplicates, source, option)
    if keep is not None:
        sats = [sats[i] for i in keep]
        ids = [ids[i] for i in keep]
        names = [names[i] for i in keep]
    return Catalog.from_satrecs(sats, ids, names, source=source)


def satrec_from_omm(record: Mapping[str, Any], source: str | None = None) -> tuple[Satrec, int, str]:
    """``(satrec, norad, name)`` of one OMM record (the keys of :data:`OMM_FIELDS`, as in
    CelesTrak's CSV: angles in degrees, MEAN_MOTION in rev/day, EPOCH ISO UTC).

    Raises :class:`ScenarioError` naming ``source``, the key and the value.
    """
    def err(reason: str, key: str, value: Any, has_value: bool = True) -> ScenarioError:
        return ScenarioError(reason, field=key, value=value, source=source, has_value=has_value)

    if not isinstance(record, Mapping):
        raise ScenarioError("must be a table of OMM keywords", field="omm", value=record, source=source)
    return _satrec_from_omm(record, err)


def satrec_from_tle(line1: str, line2: str, source: str | None = None) -> Satrec:
    """The ``Satrec`` of a two-line element set, after the checks of the TLE reader
    (lengths, columns, checksums, matching satellite numbers)."""
    for number, line in ((1, line1), (2, line2)):
        if not isinstance(line, str):
            raise ScenarioError("must be a string", field=f"line {number}", value=line, source=source)
    try:
        sats, _, _, _ = _read_tle(f"{line1.rstrip()}\n{line2.rstrip()}\n", "TLE")
    except ScenarioError as err:  # the reader names a place in its text: name the caller's source instead
        raise ScenarioError(err.reason, field=err.field, value=err.value, source=source,
                            has_value=err.has_value) from None
    return sats[0]


def omm_record(satrec: Satrec, norad: int, name: str = "") -> dict[str, Any]:
    """The OMM keywords (:data:`OMM_FIELDS` and OBJECT_NAME) of an initialized ``Satrec``.

    :func:`satrec_from_omm` of the record rebuilds the element set (the epoch is kept to the
    microsecond: positions agree to a few millimetres).
    """
    epoch = _SGP4_EPOCH0 + timedelta(days=satrec.jdsatepoch - 2433281.5) + timedelta(days=satrec.jdsatepochF)

    def number(x: float) -> float:  # 15 digits: the unit conversions' last-bit noise goes, the file's digits stay
        return float(f"{x:.15g}")

    return {
        "OBJECT_NAME": name,
        "NORAD_CAT_ID": int(norad),
        "EPOCH": epoch.strftime("%Y-%m-%dT%H:%M:%S.%f"),
        "MEAN_MOTION": number(satrec.no_kozai * 720.0 / math.pi),
        "ECCENTRICITY": number(satrec.ecco),
        "INCLINATION": number(satrec.inclo / _DEG),
        "RA_OF_ASC_NODE": number(satrec.nodeo / _DEG),
        "ARG_OF_PERICENTER": number(satrec.argpo / _DEG),
        "MEAN_ANOMALY": number(satrec.mo / _DEG),
        "BSTAR": number(satrec.bstar),
        "MEAN_MOTION_DOT": number(satrec.ndot * _NDOT_UNITS),
        "MEAN_MOTION_DDOT": number(satrec.nddot * _NDDOT_UNITS),
    }


def _omm_records(catalog: Catalog) -> list[dict[str, Any]]:
    return [omm_record(s, n, name) for s, n, name in zip(catalog.satrecs, catalog.norad, catalog.names, strict=True)]


def dumps_omm_csv(catalog: Catalog) -> str:
    """``catalog`` as the text of a CelesTrak-style OMM CSV (the keys of :func:`omm_record`, CRLF line
    ends as the csv module writes them), which :func:`loads_catalog` reads back to the same element sets."""
    rows = _omm_records(catalog)
    buf = io.StringIO(newline="")
    writer = csv.DictWriter(buf, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


def write_omm_csv(catalog: Catalog, path: str | Path) -> Path:
    """Write ``catalog`` as a CelesTrak-style OMM CSV (:func:`dumps_omm_csv`); returns the path."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as f:
        f.write(dumps_omm_csv(catalog))
    return path


_OMM_XML_METADATA = ("OBJECT_NAME", "OBJECT_ID")
_OMM_XML_MEAN = ("EPOCH", "MEAN_MOTION", "ECCENTRICITY", "INCLINATION", "RA_OF_ASC_NODE", "ARG_OF_PERICENTER",
                 "MEAN_ANOMALY")
_OMM_XML_TLE = ("EPHEMERIS_TYPE", "CLASSIFICATION_TYPE", "NORAD_CAT_ID", "ELEMENT_SET_NO", "REV_AT_EPOCH", "BSTAR",
                "MEAN_MOTION_DOT", "MEAN_MOTION_DDOT")


def dumps_omm_xml(records: Catalog | Iterable[Mapping[str, Any]]) -> str:
    """CCSDS OMM XML text laid out as CelesTrak serves it (one element per line): one ``<omm>`` per
    object of a catalog (the keywords of :func:`omm_record`) or per OMM record (a mapping of
    keywords, e.g. a row of CelesTrak's OMM CSV, written as given: ``str`` of each value, escaped).
    The keywords of CelesTrak's XML a record lacks (OBJECT_ID, EPHEMERIS_TYPE, ...) are left out;
    :func:`loads_catalog` reads the text back."""
    from xml.sax.saxutils import escape

    rows = _omm_records(records) if isinstance(records, Catalog) else records

    def elements(record: Mapping[str, Any], keys: tuple[str, ...]) -> list[str]:
        return [f"<{k}>{escape(str(record[k]))}</{k}>" for k in keys if k in record]

    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           '<ndm xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" '
           'xsi:noNamespaceSchemaLocation="https://sanaregistry.org/r/ndmxml_unqualified/ndmxml-2.0.0-master-2.0.xsd">']
    for r in rows:
        out += ['<omm id="CCSDS_OMM_VERS" version="2.0">', "<header><CREATION_DATE/><ORIGINATOR/></header>",
                "<body>", "<segment>", "<metadata>", *elements(r, _OMM_XML_METADATA)]
        out += ["<CENTER_NAME>EARTH</CENTER_NAME>", "<REF_FRAME>TEME</REF_FRAME>", "<TIME_SYSTEM>UTC</TIME_SYSTEM>",
                "<MEAN_ELEMENT_THEORY>SGP4</MEAN_ELEMENT_THEORY>", "</metadata>", "<data>", "<meanElements>"]
        out += [*elements(r, _OMM_XML_MEAN), "</meanElements>", "<tleParameters>", *elements(r, _OMM_XML_TLE)]
        out += ["</tleParameters>", "</data>", "</segment>", "</body>", "</omm>"]
    out.append("</ndm>")
    return "\n".join(out) + "\n"


def _detect_format(source: str, text: str) -> str:
    ext = Path(source).suffix.lower()
    by_ext = {".csv": "csv", ".json": "json", ".xml": "xml", ".tle": "tle", ".3le": "tle", ".2le": "tle"}
    if ext in by_ext:
        return by_ext[ext]
    head = text.lstrip()
    if head.startswith(("[", "{")):
        return "json"
    if head.startswith("<"):
        return "xml"
    first = head.splitlines()[0] if head else ""
    if "," in first and "MEAN_MOTION" in first.upper():
        return "csv"
    return "tle"


def _resolve_duplicates(sats: list[Satrec], ids: list[int], places: list[str], mode: str,
                        source: str, option: str = "duplicates") -> list[int] | None:
    """Indices to keep (None = all) under the duplicate policy (``option``: its name in messages)."""
    if mode not in ("error", "latest", "keep"):
        raise ScenarioError("must be 'error', 'latest' or 'keep'", field=option, value=mode, source=source)
    if mode == "keep":
        return None
    first: dict[int, int] = {}
    best: dict[int, int] = {}
    for i, n in enumerate(ids):
        if n not in first:
            first[n] = best[n] = i
            continue
        if mode == "error":
            hint = (f"{option} latest (the newest set of each object) or {option} keep (all)" if option.startswith("-")
                    else f"{option}='latest' or {option}='keep'")
            raise ScenarioError(f"NORAD id occurs again (first at {places[first[n]]}): an element-set history; "
                                f"give {hint}", field="NORAD_CAT_ID", value=n, source=places[i])
        j = best[n]
        if (sats[i].jdsatepoch + sats[i].jdsatepochF) >= (sats[j].jdsatepoch + sats[j].jdsatepochF):
            best[n] = i
    if len(best) == len(ids):
        return None
    return sorted(best.values())


# ----------------------------------------------------------------------------- OMM records


_NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")
_INTEGER = re.compile(r"^[-+]?\d+$")


def _number(rec: Mapping[str, Any], key: str, err: Callable[..., ScenarioError]) -> float:
    if key not in rec or rec[key] is None:
        raise err("is missing (required)", key, None, has_value=False)
    value = rec[key]
    if isinstance(value, bool):
        raise err("is not a number", key, value)
    if isinstance(value, int | float):
        try:
            x = float(value)
        except OverflowError:
            raise err("is not finite (too large)", key, shown(value)) from None
    else:
        text = str(value).strip()
        if not _NUMBER.match(text):
            raise err("is not a number" if text else "is empty", key, value)
        x = float(text)
    if not math.isfinite(x):
        raise err("is not finite", key, value)
    return x


def _norad(rec: Mapping[str, Any], err: Callable[..., ScenarioError]) -> int:
    key = "NORAD_CAT_ID"
    if key not in rec or rec[key] is None:
        raise err("is missing (required)", key, None, has_value=False)
    value = rec[key]
    if isinstance(value, bool) or (isinstance(value, float) and not (math.isfinite(value) and value.is_integer())):
        raise err("is not an integer", key, value)
    accepted = RANGES["norad"]
    out_of_range = err(f"must be {accepted.describe()} ({accepted.why})", key, shown(value))
    if isinstance(value, int | float):
        n = int(value)
    else:
        text = str(value).strip()
        if not _INTEGER.match(text):
            raise err("is not an integer", key, shown(value))
        if len(text.lstrip("+-0")) > 9:  # NORAD numbers have at most nine digits (and int() of 5000 fails)
            raise out_of_range
        n = int(text)
    if not accepted.low <= n <= accepted.high:
        raise out_of_range
    return n


_ORDINAL = re.compile(r"^(\d{4})-(\d{3})(T.*)?$")


def _epoch(rec: Mapping[str, Any], err: Callable[..., ScenarioError]) -> datetime:
    key = "EPOCH"
    if key not in rec or rec[key] is None:
        raise err("is missing (required)", key, None, has_value=False)
    text = str(rec[key]).strip()
    iso = text[:-1] if text.endswith(("Z", "z")) else text
    try:
        m = _ORDINAL.match(iso)
        if m:  # CCSDS day-of-year form YYYY-DDDThh:mm:ss
            base = datetime.strptime(f"{m.group(1)}-{m.group(2)}", "%Y-%j")
            tail = m.group(3) or "T00:00:00"
            dt = datetime.fromisoformat(base.strftime("%Y-%m-%d") + tail)
        else:
            dt = datetime.fromisoformat(iso)
    except ValueError:
        raise err("is not an ISO-8601 UTC date-time (e.g. 2026-07-10T03:44:00.383136)", key, rec[key]) from None
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=UTC)
    elif dt.utcoffset() != UTC.utcoffset(None):
        raise err("must be UTC", key, rec[key])
    return dt


def _check_states_at_epoch(sats: list[Satrec], ids: list[int], places: list[str]) -> None:
    """Every element set's SGP4 state at its own epoch must exist and lie within the accepted ranges
    (elements SGP4 initializes without an error code can still give NaN, e.g. BSTAR = 1e308), and
    its epoch must lie in the accepted span (a TLE's day of year can point past 2100)."""
    accepted = RANGES["epoch_mjd2000"]
    epochs = np.array([s.jdsatepoch - JD_MJD2000 + s.jdsatepochF for s in sats])
    states = [s.sgp4(s.jdsatepoch, s.jdsatepochF) for s in sats]  # each at its own epoch (~2 us each)
    err = np.array([e for e, _, _ in states])
    with np.errstate(all="ignore"):
        r_m = np.linalg.norm(np.array([r for _, r, _ in states], dtype=float), axis=1) * 1e3
        v_mps = np.linalg.norm(np.array([v for _, _, v in states], dtype=float), axis=1) * 1e3
    position, speed = RANGES["position_m"], RANGES["speed_mps"]
    bad = ~((epochs >= accepted.low) & (epochs <= accepted.high) & (err == 0) & (r_m >= position.low)
            & (r_m <= position.high) & (v_mps <= speed.high))
    if bad.any():
        i = int(np.argmax(bad))
        if not accepted.low <= epochs[i] <= accepted.high:
            reason, field, value = (f"epoch must lie between 1957-01-01 and 2100-01-01 ({accepted.why})", "EPOCH",
                                    mjd2000_to_iso(float(epochs[i])))
        else:
            reason = (f"SGP4 gives no state within the accepted ranges at the element epoch (|r| = {r_m[i]:.6g} m, "
                      f"|v| = {v_mps[i]:.6g} m/s, SGP4 error {int(err[i])}): the elements are not an orbit")
            field, value = "elements", ids[i]
        raise ScenarioError(reason, field=field, value=value, source=places[i])


def _orbit_size_problem(mean_motion_rad_s: float) -> str | None:
    """Why a mean motion (rad/s) is no orbit of the Earth (its semi-major axis, by Kepler's third
    law, outside the accepted range of :mod:`spacenav.ranges`); None when it is one."""
    squared = mean_motion_rad_s**2
    a_m = (MU_EARTH / squared) ** (1.0 / 3.0) if squared > 0.0 else math.inf  # 1e-300 squared is 0
    accepted = RANGES["semi_major_axis_m"]
    if accepted.low <= a_m <= accepted.high:
        return None
    return f"is a semi-major axis of {a_m:.6g} m; it must be {accepted.describe()} (an orbit of the Earth)"


def _satrec_from_omm(rec: Mapping[str, Any], err: Callable[..., ScenarioError]) -> tuple[Satrec, int, str]:
    """Satrec, NORAD id and name of one OMM record (keys as in CelesTrak's CSV)."""
    for key, expected in (("CENTER_NAME", "EARTH"), ("REF_FRAME", "TEME"), ("TIME_SYSTEM", "UTC")):
        value = rec.get(key)
        if value not in (None, "") and str(value).strip().upper() != expected:
            raise err(f"must be {expected} for SGP4 mean elements", key, value)
    theory = rec.get("MEAN_ELEMENT_THEORY")
    if theory not in (None, "") and str(theory).strip().upper() != "SGP4":
        raise err("must be SGP4 (these elements need another propagator)", "MEAN_ELEMENT_THEORY", theory)
    ephtype = rec.get("EPHEMERIS_TYPE")
    if ephtype not in (None, "") and str(ephtype).strip() == "4":
        raise err("is 4 (SGP4-XP elements; SGP4 would propagate them wrongly)", "EPHEMERIS_TYPE", ephtype)
    norad = _norad(rec, err)
    epoch = _epoch(rec, err)
    n_rev_day = _number(rec, "MEAN_MOTION", err)
    if n_rev_day <= 0.0:
        raise err("must be positive (rev/day)", "MEAN_MOTION", rec["MEAN_MOTION"])
    problem = _orbit_size_problem(n_rev_day * 2.0 * math.pi / SECONDS_PER_DAY)
    if problem:
        raise err(problem, "MEAN_MOTION", rec["MEAN_MOTION"])
    ecc = _number(rec, "ECCENTRICITY", err)
    if not 0.0 <= ecc < 1.0:
        raise err("must be in [0, 1)", "ECCENTRICITY", rec["ECCENTRICITY"])
    incl = _number(rec, "INCLINATION", err)
    if not 0.0 <= incl <= 180.0:
        raise err("must be in [0, 180] degrees", "INCLINATION", rec["INCLINATION"])
    raan = _number(rec, "RA_OF_ASC_NODE", err)
    argp = _number(rec, "ARG_OF_PERICENTER", err)
    mean_anomaly = _number(rec, "MEAN_ANOMALY", err)
    bstar = _number(rec, "BSTAR", err)
    ndot = _number(rec, "MEAN_MOTION_DOT", err)
    nddot = _number(rec, "MEAN_MOTION_DDOT", err)
    epoch_days = (epoch - _SGP4_EPOCH0).total_seconds() / SECONDS_PER_DAY  # exactly as sgp4.omm.initialize
    sat = Satrec()
    sat.sgp4init(WGS72, "i", norad if norad <= MAX_SGP4_SATNUM else 0, epoch_days, bstar, ndot / _NDOT_UNITS,
                 nddot / _NDDOT_UNITS, ecc, argp * _DEG, incl * _DEG, mean_anomaly * _DEG,
                 n_rev_day / 720.0 * math.pi, raan * _DEG)
    name = rec.get("OBJECT_NAME")
    return sat, norad, "" if name is None else str(name).strip()


def _collect(records: Iterable[tuple[Mapping[str, Any], str]], source: str):
    """Satrecs, ids, names and places of (record, place) pairs."""
    sats: list[Satrec] = []
    ids: list[int] = []
    names: list[str] = []
    places: list[str] = []
    for rec, place in records:
        def err(reason: str, key: str, value: Any, has_value: bool = True, _place: str = place) -> ScenarioError:
            return ScenarioError(reason, field=key, value=value, source=_place, has_value=has_value)

        sat, norad, name = _satrec_from_omm(rec, err)
        sats.append(sat)
        ids.append(norad)
        names.append(name)
        places.append(place)
    return sats, ids, names, places


def _read_csv(text: str, source: str):
    reader = csv.reader(io.StringIO(text, newline=""))
    try:
        header = next(reader)
    except StopIteration:
        raise ScenarioError("empty file", source=source) from None
    except csv.Error as e:
        raise ScenarioError(f"not valid CSV: {e}", source=f"{source}:1") from None
    header = [h.strip().upper() for h in header]
    for key in OMM_FIELDS:
        if key not in header:
            raise ScenarioError(f"column is missing from the header (columns: {', '.join(header)})", field=key,
                                source=f"{source}:1", has_value=False)

    def records() -> Iterator[tuple[dict[str, str], str]]:
        while True:
            try:
                row = next(reader)
            except StopIteration:
                return
            except csv.Error as e:
                raise ScenarioError(f"not valid CSV: {e}", source=f"{source}:{reader.line_num}") from None
            place = f"{source}:{reader.line_num}"
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise ScenarioError(f"row has {len(row)} fields but the header has {len(header)}",
                                    field="row", value=len(row), source=place)
            yield dict(zip(header, row, strict=True)), place

    return _collect(records(), source)


def _read_json(text: str, source: str):
    def no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        record = dict(pairs)
        if len(record) != len(pairs):
            key = next(k for k in record if [p[0] for p in pairs].count(k) > 1)
            raise ScenarioError("duplicate key in a JSON object", field=key, value=record[key], source=source)
        return record

    try:
        data = json.loads(text, object_pairs_hook=no_duplicates)
    except json.JSONDecodeError as e:
        raise ScenarioError(f"not valid JSON: {e.msg} (column {e.colno})", source=f"{source}:{e.lineno}") from None
    except RecursionError:
        raise ScenarioError("not valid JSON: nested too deeply", source=source) from None
    except ScenarioError:
        raise
    except ValueError as e:  # an integer beyond Python's digit limit
        raise ScenarioError(f"not valid JSON: {e}", source=source) from None
    if isinstance(data, dict):
        data = [data]
    if not isinstance(data, list):
        raise ScenarioError("expected a JSON list of OMM objects", field="(top level)", value=type(data).__name__,
                            source=source)

    def records() -> Iterator[tuple[dict[str, Any], str]]:
        for k, rec in enumerate(data, start=1):
            place = f"{source} (record {k})"
            if not isinstance(rec, dict):
                raise ScenarioError("expected a JSON object with OMM keys", field=f"[{k - 1}]",
                                    value=type(rec).__name__, source=place)
            yield {str(key).upper(): value for key, value in rec.items()}, place

    return _collect(records(), source)


def _local(tag: Any) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


def _read_xml(text: str, source: str):
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        line, col = e.position
        raise ScenarioError(f"not well-formed XML (column {col})", source=f"{source}:{line}") from None
    segments = [el for el in root.iter() if _local(el.tag) == "segment"]
    # line numbers: expat's are not exposed by ElementTree, so find the k-th <segment> in the text
    starts = [m.start() for m in re.finditer(r"<(?:[\w.-]+:)?segment[\s>]", text)]
    if len(starts) != len(segments):
        starts = [0] * len(segments)

    def line_of(pos: int) -> int:
        return text.count("\n", 0, pos) + 1

    def records() -> Iterator[tuple[dict[str, Any], str]]:
        for k, (seg, pos) in enumerate(zip(segments, starts, strict=True), start=1):
            rec: dict[str, Any] = {}
            for el in seg.iter():
                if len(el) == 0 and el is not seg:
                    rec[_local(el.tag).upper()] = (el.text or "").strip()
            place = f"{source}:{line_of(pos)} (OMM #{k})"
            yield _XmlRecord(rec, text, pos, source, k, line_of), place

    sats: list[Satrec] = []
    ids: list[int] = []
    names: list[str] = []
    places: list[str] = []
    for rec, place in records():
        def err(reason: str, key: str, value: Any, has_value: bool = True, _rec: _XmlRecord = rec,
                _place: str = place) -> ScenarioError:
            return ScenarioError(reason, field=key, value=value, source=_rec.place_of(key) or _place,
                                 has_value=has_value)

        sat, norad, name = _satrec_from_omm(rec, err)
        sats.append(sat)
        ids.append(norad)
        names.append(name)
        places.append(place)
    return sats, ids, names, places


class _XmlRecord(dict):
    """The fields of one OMM segment plus a way to find a field's line in the text."""

    def __init__(self, fields: dict[str, Any], text: str, pos: int, source: str, k: int,
                 line_of: Callable[[int], int]) -> None:
        super().__init__(fields)
        self._text, self._pos, self._source, self._k, self._line_of = text, pos, source, k, line_of

    def place_of(self, key: str) -> str | None:
        m = re.compile(rf"<(?:[\w.-]+:)?{re.escape(key)}[\s>]").search(self._text, self._pos)
        close = re.compile(r"</(?:[\w.-]+:)?segment>").search(self._text, self._pos)
        if m is None or (close is not None and m.start() > close.start()):
            return None
        return f"{self._source}:{self._line_of(m.start())} (OMM #{self._k})"


# ----------------------------------------------------------------------------- TLE


_TLE_L1 = (  # (field, first column, last column) 1-based inclusive, and kind
    ("NORAD_CAT_ID", 3, 7, "satnum"),
    ("EPOCH (year)", 19, 20, "int"),
    ("EPOCH (day of year)", 21, 32, "float"),
    ("MEAN_MOTION_DOT", 34, 43, "float"),
    ("MEAN_MOTION_DDOT", 45, 52, "exp"),
    ("BSTAR", 54, 61, "exp"),
    ("EPHEMERIS_TYPE", 63, 63, "ephtype"),
)
_TLE_L2 = (
    ("NORAD_CAT_ID", 3, 7, "satnum"),
    ("INCLINATION", 9, 16, "float"),
    ("RA_OF_ASC_NODE", 18, 25, "float"),
    ("ECCENTRICITY", 27, 33, "digits"),
    ("ARG_OF_PERICENTER", 35, 42, "float"),
    ("MEAN_ANOMALY", 44, 51, "float"),
    ("MEAN_MOTION", 53, 63, "float"),
)
_EXP = re.compile(r"^[-+]?\d{1,5}[-+]\d$")
_FLOAT = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)$")
_SATNUM = re.compile(r"^( *[0-9]+|[A-HJ-NP-Z][0-9]{4})$")  # 5 columns: digits or Alpha-5


def _tle_checksum(line: str) -> int:
    return sum(int(c) if c.isdigit() else (1 if c == "-" else 0) for c in line[:68]) % 10


def _check_tle_line(line: str, number: int, place: str) -> None:
    if len(line) != 69:
        raise ScenarioError(f"TLE line {number} must have 69 characters, it has {len(line)}", field=f"line {number}",
                            value=line, source=place)
    if line[0] != str(number) or line[1] != " ":
        raise ScenarioError(f"TLE line {number} must start with '{number} '", field=f"line {number}", value=line,
                            source=place)
    if not line.isascii() or not line.isprintable():  # a NUL byte or a control character in a column
        column = next(k for k, c in enumerate(line, 1) if not (c.isascii() and c.isprintable()))
        raise ScenarioError(f"TLE line {number} has a non-printable character in column {column}",
                            field=f"line {number}", value=line.encode("unicode_escape").decode(), source=place)
    for key, c0, c1, kind in _TLE_L1 if number == 1 else _TLE_L2:
        text = line[c0 - 1:c1]
        s = text.strip()
        ok = {
            "satnum": bool(_SATNUM.match(text)) and s != "",
            "int": s.isdigit(),
            "float": bool(_FLOAT.match(s)),
            "exp": bool(_EXP.match(s)),
            "digits": text.isdigit(),
            "ephtype": s in ("", "0", "1", "2", "3"),
        }[kind]
        if not ok:
            reason = ("is 4 (SGP4-XP elements; SGP4 would propagate them wrongly)" if kind == "ephtype" and s == "4"
                      else f"is not valid (TLE line {number}, columns {c0}-{c1})")
            raise ScenarioError(reason, field=key, value=text, source=place)
    if not line[68].isdigit():
        raise ScenarioError(f"TLE line {number}: the checksum (column 69) is not a digit", field="checksum",
                            value=line[68], source=place)
    expected = _tle_checksum(line)
    if int(line[68]) != expected:
        raise ScenarioError(f"TLE line {number}: bad checksum (column 69 says {line[68]}, the line sums to "
                            f"{expected}); the line is corrupt", field="checksum", value=line[68], source=place)


def _read_tle(text: str, source: str):
    lines = [(k, raw.rstrip()) for k, raw in enumerate(text.splitlines(), start=1) if raw.strip()]
    sats: list[Satrec] = []
    ids: list[int] = []
    names: list[str] = []
    places: list[str] = []
    i = 0
    while i < len(lines):
        k, line = lines[i]
        name = ""
        is_l1 = line.startswith("1 ") and i + 1 < len(lines) and lines[i + 1][1].startswith("2 ")
        if not is_l1:
            if line.startswith("2 "):
                raise ScenarioError("TLE line 2 without a line 1 before it", field="line 2", value=line,
                                    source=f"{source}:{k}")
            if i + 1 >= len(lines) or not lines[i + 1][1].startswith("1 "):
                nxt = lines[i + 1][1] if i + 1 < len(lines) else "(end of file)"
                if line.startswith("1 "):
                    raise ScenarioError("TLE line 1 is not followed by a line 2", field="line 2", value=nxt,
                                        source=f"{source}:{lines[i + 1][0] if i + 1 < len(lines) else k}")
                raise ScenarioError("a name line must be followed by TLE line 1", field="line 1", value=nxt,
                                    source=f"{source}:{lines[i + 1][0] if i + 1 < len(lines) else k}")
            name = line[2:].strip() if line.startswith("0 ") else line.strip()
            i += 1
            if i + 1 >= len(lines) or not lines[i + 1][1].startswith("2 "):
                nxt = lines[i + 1] if i + 1 < len(lines) else (lines[i][0], "(end of file)")
                raise ScenarioError("TLE line 1 is not followed by a line 2", field="line 2", value=nxt[1],
                                    source=f"{source}:{nxt[0]}")
        (k1, l1), (k2, l2) = lines[i], lines[i + 1]
        _check_tle_line(l1, 1, f"{source}:{k1}")
        _check_tle_line(l2, 2, f"{source}:{k2}")
        if l1[2:7] != l2[2:7]:
            raise ScenarioError(f"line 1 has satellite number {l1[2:7]!r}, line 2 {l2[2:7]!r}",
                                field="NORAD_CAT_ID", value=l2[2:7], source=f"{source}:{k2}")
        incl = float(l2[8:16])
        if not 0.0 <= incl <= 180.0:
            raise ScenarioError("must be in [0, 180] degrees", field="INCLINATION", value=l2[8:16],
                                source=f"{source}:{k2}")
        if float(l2[52:63]) <= 0.0:
            raise ScenarioError("must be positive (rev/day)", field="MEAN_MOTION", value=l2[52:63],
                                source=f"{source}:{k2}")
        sat = Satrec.twoline2rv(l1, l2, WGS72)
        problem = _orbit_size_problem(sat.no_kozai / 60.0)
        if problem:
            raise ScenarioError(problem, field="MEAN_MOTION", value=l2[52:63], source=f"{source}:{k2}")
        sats.append(sat)
        ids.append(int(sat.satnum))
        names.append(name)
        places.append(f"{source}:{k1}")
        i += 2
    return sats, ids, names, places
