"""CCSDS Conjunction Data Messages (CDM, CCSDS 508.0-B-1) in KVN and XML.

    from spacenav.io.cdm import loads_cdm, read_cdm, situation_from_cdms
    conjunction = read_cdm("terra.cdm")          # one CdmConjunction per file
    conjunction = loads_cdm(text, "terra.cdm")   # the same from the file's text
    situation = situation_from_cdms([c1, c2, c3])  # one primary, its secondaries

Parsing is done by ``ccsds-ndm-py`` (mandatory keywords, numbers, structure, XML schema
types). What it does not check is done here, on the KVN text: the units in brackets of the
values SpaceNav uses (state vector km and km/s, covariance m**2 / m**2/s / m**2/s**2, miss
distance m, relative speed m/s) must be the standard's; a wrong unit on a value we do not use
is a warning; optional keywords written ``NaN`` (CARA's synthetic files) are dropped with a
warning. The hard-body radius is not a CDM v1 keyword: it is read from the comments,
``COMMENT HBR = 15 [m]`` (CARA: the combined radius) or ``Exclusion Volume Radius = 5 [m]``
(CSpOC: per object, summed).

States are converted to EME2000 (the engine's ECI): EME2000/GCRF/ICRF as given, ITRF through
:func:`spacenav.core.frames.itrf_to_eme2000`. Each object's RTN covariance is turned into an
EME2000 6x6 covariance with the RTN frame of its inertial state (for ITRF that is v + w x r:
docs/design.md, Frames; ~16 % of Pc otherwise on real cases).
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..constants import SECONDS_PER_DAY
from ..core import frames
from ..epochs import JD_MJD2000, iso_to_mjd2000
from ..errors import FormatError, ScenarioError, SpaceNavError
from ..model import DEFAULT_DANGER_PC
from ..ranges import check as check_range
from ..ranges import check_covariance_bounds
from .files import read_text

INERTIAL_FRAMES = ("EME2000", "J2000", "GCRF", "ICRF")
EARTH_FIXED_FRAMES = ("ITRF", "ITRF2000", "ITRF-93", "ITRF-97", "ITRF2008", "ITRF2014", "ITRF2020")

_STATE_UNITS = {"X": "km", "Y": "km", "Z": "km", "X_DOT": "km/s", "Y_DOT": "km/s", "Z_DOT": "km/s"}
_COVARIANCE_ROWS = ("R", "T", "N", "RDOT", "TDOT", "NDOT")
#: units of the values SpaceNav uses: a mismatch is an error
USED_UNITS = {
    "MISS_DISTANCE": "m", "RELATIVE_SPEED": "m/s", **_STATE_UNITS,
    **{f"C{a}_{b}": ("m**2", "m**2/s", "m**2/s**2")[("DOT" in a) + ("DOT" in b)]
       for i, a in enumerate(_COVARIANCE_ROWS) for b in _COVARIANCE_ROWS[: i + 1]},
}
#: units of values SpaceNav does not use: a mismatch is a warning
OTHER_UNITS = {
    "RELATIVE_POSITION_R": "m", "RELATIVE_POSITION_T": "m", "RELATIVE_POSITION_N": "m",
    "RELATIVE_VELOCITY_R": "m/s", "RELATIVE_VELOCITY_T": "m/s", "RELATIVE_VELOCITY_N": "m/s",
}
_UNIT_ALIASES = {"m**2/s**2": ("m**2/s**2", "m^2/s^2"), "m**2/s": ("m**2/s", "m^2/s"), "m**2": ("m**2", "m^2")}
_KVN_KEY = re.compile(r"([A-Z0-9_]+)\s*=(.*)", re.DOTALL)
_HBR = re.compile(r"\bHBR\s*=\s*([-+0-9.eE]+)\s*(?:\[?\s*(m|km)\s*\]?)?", re.IGNORECASE)
_EXCLUSION = re.compile(r"Exclusion\s+Volume\s+Radius\s*=\s*([-+0-9.eE]+)\s*(?:\[?\s*(m|km)\s*\]?)?", re.IGNORECASE)


class CdmWarning(UserWarning):
    """A CDM was read, but something in it was not as the standard says (and not used)."""


@dataclass(frozen=True)
class CdmObject:
    """One of the two objects of a CDM, at TCA.

    r_m, v_mps : (3,) state in the CDM's frame ``ref_frame`` (m, m/s).
    r_eci_m, v_eci_mps : (3,) the same state in EME2000 (m, m/s).
    covariance_rtn : (6, 6) state covariance in the object's RTN frame (m^2, m^2/s, m^2/s^2).
    covariance_eci : (6, 6) the same in EME2000 axes.
    exclusion_radius_m : the object's radius from an ``Exclusion Volume Radius`` comment.
    area_pc_m2 : AREA_PC, the object's area for the Pc (m^2), when given.
    international_designator : INTERNATIONAL_DESIGNATOR (COSPAR, e.g. ``1999-068A``), "" when absent.
    cd_area_over_mass_m2_kg, cr_area_over_mass_m2_kg : CD_AREA_OVER_MASS and CR_AREA_OVER_MASS (m^2/kg),
        the drag and solar-pressure coefficients the originator's orbit determination used, when given.
    """

    designator: str
    name: str
    ref_frame: str
    r_m: np.ndarray
    v_mps: np.ndarray
    r_eci_m: np.ndarray
    v_eci_mps: np.ndarray
    covariance_rtn: np.ndarray
    covariance_eci: np.ndarray
    exclusion_radius_m: float | None = None
    area_pc_m2: float | None = None
    international_designator: str = ""
    cd_area_over_mass_m2_kg: float | None = None
    cr_area_over_mass_m2_kg: float | None = None

    @property
    def norad(self) -> int | None:
        """The designator as a NORAD catalog number, None when it is not one (e.g. ``UNKNOWN``)."""
        text = self.designator.strip()
        if not (text.isdigit() and len(text.lstrip("0")) <= 9):  # NORAD numbers have at most nine digits
            return None
        return int(text) or None

    @property
    def label(self) -> str:
        """Name and designator, e.g. ``TERRA (25994)``."""
        designator = self.designator.lstrip("0") or self.designator
        return f"{self.name} ({designator})" if self.name else designator

    @property
    def ccsds_object_id(self) -> str:
        """OBJECT_ID for the OPM/OEM of this object: the international designator, which CCSDS
        502.0 recommends, else the OBJECT_DESIGNATOR (the catalog number)."""
        known = self.international_designator.upper() not in ("", "UNKNOWN")
        return self.international_designator if known else self.designator.lstrip("0") or self.designator


@dataclass(frozen=True)
class CdmConjunction:
    """What one CDM says: the two objects at TCA and the originator's numbers."""

    file: str
    message_id: str
    creation_date_utc: str
    tca_utc: str
    tca_mjd2000: float
    miss_distance_m: float
    relative_speed_mps: float | None  #: None when the CDM has no RELATIVE_SPEED (optional in CDM 1.0)
    cdm_pc: float | None
    cdm_pc_method: str | None
    hbr_comment_m: float | None
    primary: CdmObject
    secondary: CdmObject
    warnings: tuple[str, ...] = field(default=())

    def hbr_m(self, given: float | None = None) -> tuple[float | None, str]:
        """The hard-body radius (m) and where it comes from, in this order: the CDM's ``HBR``
        comment (CARA), the sum of the objects' ``Exclusion Volume Radius`` comments (CSpOC),
        ``given`` (the user's ``--hbr``), the sum of the objects' radii sqrt(AREA_PC / pi);
        (None, "") when none is known."""
        if self.hbr_comment_m is not None:
            return self.hbr_comment_m, "COMMENT HBR"
        radii = [o.exclusion_radius_m for o in (self.primary, self.secondary)]
        if all(r is not None for r in radii):
            return self._hbr(sum(radii), "the Exclusion Volume Radius comments"), "Exclusion Volume Radius comments"
        if given is not None:
            return check_range("radius_m", given, "--hbr", what="the hard-body radius must be"), "--hbr"
        areas = [o.area_pc_m2 for o in (self.primary, self.secondary)]
        if all(a is not None and a >= 0 for a in areas):
            return self._hbr(sum(math.sqrt(a / math.pi) for a in areas), "AREA_PC"), "AREA_PC of both objects"
        return None, ""

    def _hbr(self, value: float, field: str) -> float:
        return check_range("radius_m", value, field, source=self.file, what="the hard-body radius must be")

    def required_hbr_m(self, given: float | None = None) -> tuple[float, str]:
        """:meth:`hbr_m`, or a ScenarioError naming the file when no hard-body radius is known."""
        hbr, origin = self.hbr_m(given)
        if hbr is None:
            raise ScenarioError("no hard-body radius: the CDM has no HBR or Exclusion Volume Radius comment and no "
                                "AREA_PC; give one (--hbr)", source=self.file, field="HBR", has_value=False)
        return hbr, origin


# ----------------------------------------------------------------------------- reading

def read_cdm(path: str | Path) -> CdmConjunction:
    """Read one CDM file (KVN or XML) into a :class:`CdmConjunction`.

    Raises
    ------
    FormatError naming the file and the keyword, line or value when the message is not a
    valid CDM (truncated, a mandatory keyword missing, a wrong unit on a value SpaceNav uses,
    a number that is not one, a covariance that is not positive semi-definite).
    """
    return loads_cdm(read_text(path), source=str(path))


def loads_cdm(text: str, source: str = "<cdm>") -> CdmConjunction:
    """One CDM (KVN or XML) from its text; ``source`` is the file's name in messages and the
    conjunction's ``file``. The errors are :func:`read_cdm`'s."""
    import ccsds_ndm

    notes: list[str] = []
    if "\x00" in text:
        raise FormatError("has a NUL byte: not a text CDM", source=source, has_value=False)
    is_xml = text.lstrip().startswith("<")
    if not is_xml:
        text = _check_kvn(text, source, notes)
    else:
        _check_xml(text, source, notes)
    try:
        cdm = ccsds_ndm.Cdm.from_str(text)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as err:  # the parser (Rust) panics with a BaseException on some inputs
        raise FormatError(f"is not a valid CDM: {_library_message(err)}", source=source, has_value=False) from None
    comments = _comment_lines(text, is_xml)
    try:
        return _conjunction(cdm, source, comments, notes)
    except (SpaceNavError, KeyboardInterrupt, SystemExit):
        raise
    except BaseException as err:  # a structure the library accepted but is incomplete (a panic is a BaseException)
        raise FormatError(f"is not a complete CDM ({_library_message(err)})", source=source, has_value=False) from None


#: The earlier name of :func:`loads_cdm` (the same function).
parse_cdm = loads_cdm


def _library_message(err: Exception) -> str:
    message = " ".join(str(err).split())
    return message[:400]


def _check_kvn(text: str, source: str, notes: list[str]) -> str:
    """Unit checks and NaN removal on KVN text (what the parser does not check); returns the
    text to parse."""
    kept = []
    for number, line in enumerate(text.splitlines(), 1):
        parsed = _kvn_line(line)
        if parsed is None or parsed[0] == "COMMENT":
            kept.append(line)
            continue
        if _check_value(*parsed, f"line {number}", source, notes):
            kept.append(line)
    return "\n".join(kept) + "\n"


def _kvn_line(line: str) -> tuple[str, str, str | None] | None:
    """(keyword, value, unit or None) of a ``KEY = value [unit]`` line, None for other lines; linear
    in the line's length (a regular expression with optional parts backtracks on long blank runs)."""
    stripped = line.strip()
    if stripped.startswith("COMMENT"):
        return None
    m = _KVN_KEY.match(stripped)
    if m is None:
        return None
    rest = m.group(2).strip()
    unit = None
    if rest.endswith("]") and "[" in rest:
        at = rest.rindex("[")
        rest, unit = rest[:at].strip(), rest[at + 1:-1]
    return m.group(1), rest, unit


_XML_VALUE = re.compile(r"<([A-Za-z0-9_]+)((?:\s+[A-Za-z_:]+\s*=\s*\"[^\"]*\")*)\s*>([^<]*)</\1\s*>")
_XML_UNITS = re.compile(r"\bunits\s*=\s*\"([^\"]*)\"")


def _check_xml(text: str, source: str, notes: list[str]) -> None:
    """The checks of :func:`_check_kvn` on an XML CDM's elements (``<KEY units="...">value</KEY>``):
    units of used values, NaN in used values (an optional NaN element is an error here too: the
    parser would read it as a number)."""
    for m in _XML_VALUE.finditer(text):
        key, attributes, value = m.group(1).upper(), m.group(2), m.group(3).strip()
        unit = _XML_UNITS.search(attributes)
        line = text.count("\n", 0, m.start()) + 1
        if not _check_value(key, value, unit.group(1) if unit else None, f"line {line}", source, notes):
            raise FormatError(f"line {line}: {key} is NaN", source=source, field=key, value=value)


def _check_value(key: str, value: str, unit: str | None, where: str, source: str, notes: list[str]) -> bool:
    """One keyword's value: False for an optional NaN (dropped with a note); raises FormatError for a
    NaN in a keyword SpaceNav uses or a used value in the wrong unit (a note for an unused one)."""
    if value.lower() == "nan":
        if key in USED_UNITS or key in ("TCA", "OBJECT", "OBJECT_DESIGNATOR", "REF_FRAME"):
            raise FormatError(f"{where}: {key} is NaN", source=source, field=key, value=value)
        notes.append(f"{where}: optional keyword {key} = NaN ignored")
        return False
    expected = USED_UNITS.get(key) or OTHER_UNITS.get(key)
    if expected is not None and unit is not None and unit.strip() not in _UNIT_ALIASES.get(expected, (expected,)):
        message = f"{where}: {key} is in [{unit.strip()}], the standard says [{expected}]"
        if key in USED_UNITS:
            raise FormatError(message, source=source, field=key, value=f"{value} [{unit.strip()}]")
        notes.append(message + " (not used)")
    return True


def _comment_lines(text: str, is_xml: bool) -> list[str]:
    if is_xml:
        return re.findall(r"<COMMENT>(.*?)</COMMENT>", text, flags=re.IGNORECASE | re.DOTALL)
    return [line.strip()[len("COMMENT"):] for line in text.splitlines() if line.strip().startswith("COMMENT")]


def _radius(match: re.Match | None, source: str, field: str) -> float | None:
    """A radius comment's value in m (None when the comment is absent), within the accepted range."""
    if match is None:
        return None
    try:
        value = float(match.group(1))
    except ValueError:
        raise FormatError("is not a number", source=source, field=field, value=match.group(1)) from None
    value = value * 1e3 if (match.group(2) or "m").lower() == "km" else value
    return check_range("radius_m", value, field, cls=FormatError, source=source, what="the radius must be")


def _conjunction(cdm, source: str, comments: list[str], notes: list[str]) -> CdmConjunction:
    rel = cdm.body.relative_metadata_data
    tca_text = str(rel.tca)
    tca = _parse_epoch(tca_text, source, "TCA")
    segments = list(cdm.body.segments)
    if len(segments) != 2:
        raise FormatError(f"a CDM has two objects, this one {len(segments)}", source=source, field="OBJECT",
                          value=len(segments))
    hbr = None
    exclusion: list[float] = []
    for line in comments:
        if hbr is None:
            hbr = _radius(_HBR.search(line), source, "COMMENT HBR")
        r = _radius(_EXCLUSION.search(line), source, "COMMENT Exclusion Volume Radius")
        if r is not None:
            exclusion.append(r)
    objects = [_object(seg, k, tca, source, exclusion[k] if len(exclusion) == 2 else None, notes)
               for k, seg in enumerate(segments)]
    relative_speed = np.linalg.norm(objects[1].v_eci_mps - objects[0].v_eci_mps)
    if relative_speed < 1e-6:  # no encounter geometry: the Pc of a conjunction needs the objects to pass
        raise FormatError("the two objects have the same velocity (relative speed < 1e-6 m/s): no encounter to "
                          "assess", source=source, field="OBJECT2.X_DOT..Z_DOT",
                          value=[float(x) for x in objects[1].v_mps / 1e3])
    miss = check_range("miss_distance_m", rel.miss_distance, "MISS_DISTANCE", cls=FormatError, source=source,
                       what="the miss distance must be")
    speed = None  # RELATIVE_SPEED is optional in CDM 1.0
    if rel.relative_speed is not None:
        speed = check_range("relative_speed_mps", rel.relative_speed, "RELATIVE_SPEED", cls=FormatError,
                            source=source, what="the relative speed must be")
    pc = rel.collision_probability
    if pc is not None and not (math.isfinite(float(pc)) and 0.0 <= float(pc) <= 1.0):
        notes.append(f"COLLISION_PROBABILITY = {pc} is not a probability (ignored)")
        pc = None
    method = rel.collision_probability_method
    if notes:
        shown = "; ".join(notes[:3]) + (f"; and {len(notes) - 3} more" if len(notes) > 3 else "")
        warnings.warn(f"{source}: {shown}", CdmWarning, stacklevel=4)
    return CdmConjunction(
        file=source, message_id=str(cdm.header.message_id), creation_date_utc=str(cdm.header.creation_date),
        tca_utc=tca_text, tca_mjd2000=tca, miss_distance_m=miss, relative_speed_mps=speed,
        cdm_pc=None if pc is None else float(pc), cdm_pc_method=None if method is None else str(method),
        hbr_comment_m=hbr, primary=objects[0], secondary=objects[1], warnings=tuple(notes))


def _object(segment, k: int, tca_mjd2000: float, source: str, exclusion_m: float | None,
            notes: list[str]) -> CdmObject:
    meta, data = segment.metadata, segment.data
    label = f"OBJECT{k + 1}"
    frame = str(meta.ref_frame).split(".")[-1].upper()
    state = np.asarray(data.state_vector_numpy, dtype=float) * 1e3  # km, km/s -> m, m/s
    if state.shape != (6,) or not np.all(np.isfinite(state)):
        raise FormatError("state vector must be six finite numbers", source=source, field=f"{label}.X..Z_DOT",
                          value=state.tolist())
    cov = _rtn_covariance(data.covariance_matrix, source, label)
    if not np.all(np.isfinite(cov)):
        raise FormatError("covariance must be finite", source=source, field=f"{label} covariance", value="NaN")
    r, v = state[:3], state[3:]
    check_range("position_m", float(np.linalg.norm(r)), f"{label}.X..Z", cls=FormatError, source=source,
                what="|r| must be")
    check_range("speed_mps", float(np.linalg.norm(v)), f"{label}.X_DOT..Z_DOT", cls=FormatError, source=source,
                what="|v| must be")
    if frame in INERTIAL_FRAMES:
        r_eci, v_eci = r, v
    elif frame in EARTH_FIXED_FRAMES:
        r_eci, v_eci = frames.itrf_to_eme2000(r, v, tca_mjd2000 + JD_MJD2000)
    else:
        raise FormatError(f"reference frame not supported (known: {', '.join(INERTIAL_FRAMES + EARTH_FIXED_FRAMES)})",
                          source=source, field=f"{label}.REF_FRAME", value=frame)
    lowest = float(np.linalg.eigvalsh(cov[:3, :3])[0])
    scale = float(np.abs(cov[:3, :3]).max())
    if lowest < -1e-6 * scale:
        raise FormatError(f"position covariance is not positive semi-definite (smallest eigenvalue {lowest:.6g} m^2)",
                          source=source, field=f"{label}.CR_R..CN_N", value=np.round(cov[:3, :3], 6).tolist())
    # |c_jk| <= sqrt(c_jj c_kk) holds for every covariance; published example CDMs break it by up to
    # 1.44 (Orekit's CDMExample1), so up to 10 it is a warning, beyond it an error
    check_covariance_bounds(cov, f"{label} covariance", cls=FormatError, source=source, rtol=9.0)
    sigma = np.sqrt(np.maximum(np.diag(cov), 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        correlation = np.nan_to_num(np.abs(cov) / np.outer(sigma, sigma), nan=0.0, posinf=0.0)
    if correlation.max() > 1.0 + 1e-3:
        j, i = np.unravel_index(int(np.argmax(correlation)), correlation.shape)
        notes.append(f"{label} covariance [{j}][{i}] is {correlation.max():.3g} times what its variances allow: not "
                     "a valid covariance (used as given)")
    return CdmObject(
        designator=str(meta.object_designator), name=str(meta.object_name or "").strip(), ref_frame=frame,
        r_m=r, v_mps=v, r_eci_m=np.asarray(r_eci), v_eci_mps=np.asarray(v_eci), covariance_rtn=cov,
        covariance_eci=frames.covariance_rtn_to_eci(cov, np.asarray(r_eci), np.asarray(v_eci)),
        exclusion_radius_m=exclusion_m, area_pc_m2=_area_pc(data),
        international_designator=str(meta.international_designator or "").strip(),
        cd_area_over_mass_m2_kg=_additional(data, "cd_area_over_mass"),
        cr_area_over_mass_m2_kg=_additional(data, "cr_area_over_mass"))


def _rtn_covariance(matrix, source: str, label: str) -> np.ndarray:
    """The (6, 6) RTN state covariance from a CDM's CR_R ... CNDOT_NDOT (m^2, m^2/s, m^2/s^2), element
    by element (the library's whole-matrix accessor panics when optional drag/SRP rows are partial)."""
    cov = np.empty((6, 6))
    for i, a in enumerate(_COVARIANCE_ROWS):
        for j, b in enumerate(_COVARIANCE_ROWS[: i + 1]):
            value = getattr(matrix, f"c{a}_{b}".lower(), None)
            if value is None:
                raise FormatError("is missing", source=source, field=f"{label}.C{a}_{b}", has_value=False)
            cov[i, j] = cov[j, i] = float(value)
    return cov


def _additional(data, name: str) -> float | None:
    """An optional ADDITIONAL_PARAMETERS value (``area_pc``, ``cd_area_over_mass``, ...); None when absent,
    not finite or negative."""
    extra = getattr(data, "additional_parameters", None)
    value = getattr(extra, name, None) if extra is not None else None
    return None if value is None or not math.isfinite(float(value)) or float(value) < 0 else float(value)


def _area_pc(data) -> float | None:
    return _additional(data, "area_pc")


def _parse_epoch(text: str, source: str, field: str) -> float:
    """CCSDS epoch (``YYYY-MM-DDThh:mm:ss.d`` or day-of-year ``YYYY-DDDThh:mm:ss.d``, UTC) -> MJD2000."""
    mjd = iso_to_mjd2000(text)
    if mjd is None:
        raise FormatError("is not a CCSDS epoch (YYYY-MM-DDThh:mm:ss[.d] or YYYY-DDDThh:mm:ss[.d])", source=source,
                          field=field, value=text)
    return check_range("epoch_mjd2000", mjd, field, cls=FormatError, source=source, what="the epoch must lie")


# ----------------------------------------------------------------------------- situations

def newest_per_secondary(conjunctions: Sequence[CdmConjunction]) -> list[CdmConjunction]:
    """One CDM per secondary object: the newest (latest creation date, then latest file order)."""
    best: dict[str, tuple[tuple[str, int], CdmConjunction]] = {}
    for order, c in enumerate(conjunctions):
        key = (c.creation_date_utc, order)
        previous = best.get(c.secondary.designator)
        if previous is None or key > previous[0]:
            best[c.secondary.designator] = (key, c)
    return sorted((c for _, c in best.values()), key=lambda c: c.tca_mjd2000)


def check_one_primary(conjunctions: Sequence[CdmConjunction]) -> None:
    """ScenarioError naming the file when the CDMs do not share their primary object."""
    if not conjunctions:
        raise ScenarioError("no CDM given", field="cdm", has_value=False)
    first = conjunctions[0].primary.designator
    for c in conjunctions[1:]:
        if c.primary.designator != first:
            raise ScenarioError(f"all CDMs of one situation must have the same primary object "
                                f"({conjunctions[0].primary.label} in {conjunctions[0].file})",
                                source=c.file, field="OBJECT1.OBJECT_DESIGNATOR", value=c.primary.designator)


@dataclass(frozen=True)
class Encounter:
    """One conjunction as a situation needs it: both EME2000 states at TCA (m, m/s), the combined
    6x6 EME2000 covariance (m^2, m^2/s, m^2/s^2) and the hard-body radius (m)."""

    name: str
    tca_mjd2000: float
    r_primary_m: np.ndarray
    v_primary_mps: np.ndarray
    r_secondary_m: np.ndarray
    v_secondary_mps: np.ndarray
    covariance_eci: np.ndarray
    hbr_m: float
    norad: int | None = None
    #: the secondary's Cd A / m (m^2/kg) for the numerical propagator's drag (CD_AREA_OVER_MASS)
    ballistic_coefficient_m2_kg: float | None = None
    #: the secondary's Cr A / m (m^2/kg) for its solar radiation pressure (CR_AREA_OVER_MASS)
    srp_coefficient_m2_kg: float | None = None


def objects_around(primary_states: np.ndarray, encounters: Sequence[Encounter], radius_m: float | None = None,
                   mu: float = 3.986004418e14) -> list:
    """The secondaries of ``encounters`` as :class:`~spacenav.model.SpaceObject`, each placed at
    its TCA around the primary state of a situation's own trajectory.

    Parameters
    ----------
    primary_states : (E, 6) the situation's primary at each encounter's TCA (m, m/s, ECI).
    encounters : E encounters.
    radius_m : each secondary's radius; default its encounter's hard-body radius.

    Each secondary carries its encounter's covariance (Pc needs only the pair's sum), and counts
    only during its own pass: a quarter of the primary's orbital period (gravitational parameter
    ``mu``) either side of its TCA (``pass_window_mjd2000``). Its state is the encounter's, valid
    near the TCA; two-body motion would otherwise bring it back at the other crossing of the two
    orbits half an orbit later, and every orbit, at miss distances that the real (perturbed)
    motion does not keep (tests/test_rescreen.py: 1.0 and 1.3 km half an orbit before and after
    the TCA in two-body motion, where SGP4 puts the object beyond 10 km and at 6.7 km).
    The encounter's local picture (secondary and covariance around its own primary state) is
    turned from that state's RTN axes into the situation primary's: a rigid rotation, so the
    secondary stays on a valid orbit and the relative geometry at TCA is the encounter's.
    """
    from ..core import kepler
    from ..model import CartesianState, SpaceObject, Uncertainty

    objects = []
    for e, primary_at_tca in zip(encounters, primary_states, strict=True):
        a = kepler.rv_to_elements(primary_at_tca[None, :3], primary_at_tca[None, 3:], mu)[0, 0]
        quarter = 0.25 * float(kepler.orbital_period(a, mu)) / SECONDS_PER_DAY
        turn = (frames.rtn_basis(primary_at_tca[:3], primary_at_tca[3:]).T
                @ frames.rtn_basis(e.r_primary_m, e.v_primary_mps))
        rel_r = turn @ (e.r_secondary_m - e.r_primary_m)
        rel_v = turn @ (e.v_secondary_mps - e.v_primary_mps)
        six = np.kron(np.eye(2), turn)
        combined = six @ e.covariance_eci @ six.T
        objects.append(SpaceObject(
            e.name, e.tca_mjd2000,
            CartesianState(tuple(primary_at_tca[:3] + rel_r), tuple(primary_at_tca[3:] + rel_v)),
            radius_m=e.hbr_m if radius_m is None else radius_m,
            uncertainty=Uncertainty(covariance=tuple(map(tuple, 0.5 * (combined + combined.T))), frame="ECI"),
            norad=e.norad, pass_window_mjd2000=(e.tca_mjd2000 - quarter, e.tca_mjd2000 + quarter),
            ballistic_coefficient_m2_kg=e.ballistic_coefficient_m2_kg, srp_coefficient_m2_kg=e.srp_coefficient_m2_kg))
    return objects


def situation_from_encounters(primary_name: str, encounters: Sequence[Encounter], *, lead_days: float = 1.0,
                              requirements=None, pc_method: str = "foster", name: str = "",
                              primary_norad: int | None = None, propagator: str = "kepler",
                              primary_ballistic_m2_kg: float | None = None, primary_srp_m2_kg: float | None = None,
                              density_model: str = "exponential"):
    """A :class:`~spacenav.model.Situation` that reproduces the geometry of each encounter.

    The primary's state is the one of the earliest encounter; the situation starts ``lead_days``
    before that TCA and ends one orbital period after the latest. Each secondary is placed so that,
    with the situation's propagator, its position and velocity *relative to the primary* at its
    TCA are the encounter's, in the primary's RTN axes (the primary's state of the other encounters
    can differ from the propagated one by orbit-determination and force-model differences; the
    relative geometry is what the Pc depends on). Pc needs only the sum of the two covariances, so
    each secondary carries the combined covariance and the primary none, and each secondary's
    radius is its encounter's hard-body radius. ``propagator`` ("kepler" or "numerical", with the
    primary's ``primary_ballistic_m2_kg`` and each secondary's for the drag, in the atmosphere
    ``density_model``) moves the primary from the earliest TCA to the others and every object in the
    situation.
    """
    from ..core import kepler
    from ..model import CartesianState, ModelSettings, Requirements, Situation, SpaceObject, Uncertainty

    if not encounters:
        raise ScenarioError("no conjunction to build a situation from", field="encounters", has_value=False)
    chosen = sorted(encounters, key=lambda e: e.tca_mjd2000)
    first = chosen[0]
    miss = max(float(np.linalg.norm(e.r_secondary_m - e.r_primary_m)) for e in chosen)
    settings = ModelSettings(pc_method=pc_method, screening_distance_m=max(2000.0, 1.5 * miss + 1000.0),
                             propagator=propagator, density_model=density_model)
    protected = SpaceObject(primary_name, first.tca_mjd2000,
                            CartesianState(tuple(first.r_primary_m), tuple(first.v_primary_mps)), radius_m=0.0,
                            uncertainty=Uncertainty(sigma_rtn_m=(0.0, 0.0, 0.0)), norad=primary_norad,
                            ballistic_coefficient_m2_kg=primary_ballistic_m2_kg,
                            srp_coefficient_m2_kg=primary_srp_m2_kg)
    mu = settings.mu
    start = first.tca_mjd2000 - float(lead_days)
    a = kepler.rv_to_elements(first.r_primary_m[None], first.v_primary_mps[None], mu)[0, 0]
    end = chosen[-1].tca_mjd2000 + float(kepler.orbital_period(a, mu)) / SECONDS_PER_DAY
    # the primary at every TCA with the situation's propagator
    state0 = np.concatenate([first.r_primary_m, first.v_primary_mps])
    dt = np.array([(e.tca_mjd2000 - first.tca_mjd2000) * SECONDS_PER_DAY for e in chosen])
    if propagator == "kepler":
        primary_states = kepler.propagate(state0[None], dt[None], mu)[0]
    else:
        from ..engine import model_plugins

        alone = Situation(protected, (), start, end, model=settings)
        primary_states = model_plugins(settings)[0](alone).propagate(
            state0[None], np.array([(first.tca_mjd2000 - start) * SECONDS_PER_DAY]), (dt + (first.tca_mjd2000 - start)
                                                                                      * SECONDS_PER_DAY)[None])[0]
    objects = objects_around(primary_states, chosen, mu=mu)
    return Situation(protected, tuple(objects), start, end,
                     requirements=requirements if requirements is not None else Requirements(), model=settings,
                     name=name or f"{primary_name}: {len(objects)} conjunction(s)")


def situation_from_cdms(conjunctions: Sequence[CdmConjunction], *, hbr_m: float | None = None, lead_days: float = 1.0,
                        requirements=None, pc_method: str = "foster", name: str = "",
                        earliest_mjd2000: float | None = None, propagator: str = "kepler",
                        density_model: str = "exponential"):
    """One :class:`~spacenav.model.Situation` from the CDMs of one primary object
    (:func:`situation_from_encounters`; several CDMs of one secondary: the newest is used).

    The maneuver window runs from ``earliest_mjd2000`` (default: the situation start) to one
    second before the first TCA: every burn precedes every conjunction.

    Raises
    ------
    ScenarioError naming the file when the primaries differ or a CDM has no hard-body radius,
    or naming ``earliest`` when it is not between the start and the first TCA.
    """
    check_one_primary(conjunctions)
    encounters = []
    for c in newest_per_secondary(conjunctions):
        hbr, _ = c.required_hbr_m(hbr_m)
        encounters.append(Encounter(c.secondary.label, c.tca_mjd2000, c.primary.r_eci_m, c.primary.v_eci_mps,
                                    c.secondary.r_eci_m, c.secondary.v_eci_mps,
                                    c.primary.covariance_eci + c.secondary.covariance_eci, hbr,
                                    c.secondary.norad, c.secondary.cd_area_over_mass_m2_kg,
                                    c.secondary.cr_area_over_mass_m2_kg))
    situation = situation_from_encounters(conjunctions[0].primary.label, encounters, lead_days=lead_days,
                                          requirements=requirements, pc_method=pc_method,
                                          primary_norad=conjunctions[0].primary.norad, propagator=propagator,
                                          density_model=density_model,
                                          primary_ballistic_m2_kg=conjunctions[0].primary.cd_area_over_mass_m2_kg,
                                          primary_srp_m2_kg=conjunctions[0].primary.cr_area_over_mass_m2_kg,
                                          name=name or f"{conjunctions[0].primary.label}: {len(encounters)} CDM "
                                                       "conjunction(s)")
    first_tca = min(e.tca_mjd2000 for e in encounters)
    start = situation.start_mjd2000 if earliest_mjd2000 is None else float(earliest_mjd2000)
    if not situation.start_mjd2000 <= start < first_tca:
        raise ScenarioError(f"the earliest maneuver epoch must lie between the situation start "
                            f"{situation.start_mjd2000:.6f} and the first TCA {first_tca:.6f} (MJD2000; a longer "
                            "lead time starts the situation earlier)", field="earliest", value=earliest_mjd2000)
    return situation.with_requirements(maneuver_window_mjd2000=(start, first_tca - 1.0 / SECONDS_PER_DAY))


#: our Pc and the CDM's disagree when one is more than this many times the other
PC_DISAGREEMENT = 2.0
#: Pc values both below this agree whatever their ratio (numerical noise of the methods)
NEGLIGIBLE_PC = 1e-10


@dataclass(frozen=True)
class Assessment:
    """Our Pc of one CDM's conjunction, beside the CDM's own numbers."""

    conjunction: CdmConjunction
    method: str
    hbr_m: float
    hbr_source: str
    pc: float
    valid_2d: bool
    reasons_2d: tuple[str, ...]

    def ratio_to_cdm(self) -> float | None:
        """max(ours, CDM's) / min(ours, CDM's): how far our Pc is from the CDM's (inf when one of
        them is 0 and the other is not negligible, None when the CDM gives no Pc)."""
        theirs = self.conjunction.cdm_pc
        if theirs is None or not math.isfinite(theirs):
            return None
        low, high = sorted((self.pc, theirs))
        if high < NEGLIGIBLE_PC:
            return 1.0
        return math.inf if low <= 0.0 else high / low

    def disagreement(self) -> str | None:
        """A sentence when our Pc and the CDM's differ by more than :data:`PC_DISAGREEMENT`, with
        the likely cause; None when they agree or the CDM gives no Pc."""
        ratio = self.ratio_to_cdm()
        if ratio is None or ratio <= PC_DISAGREEMENT:
            return None
        c = self.conjunction
        if self.hbr_source.startswith("AREA_PC"):
            cause = ("the hard-body radius was taken from AREA_PC (sqrt(AREA_PC/pi) per object); the originator's "
                     "HBR is likely different: give it with --hbr")
        elif self.hbr_source == "--hbr":
            cause = f"the hard-body radius is the --hbr value ({self.hbr_m:g} m); the originator's is likely different"
        elif not self.valid_2d:
            cause = "the 2D Pc is not valid for this encounter (see the 2D validity check): try --method nc3d"
        elif c.cdm_pc_method and "FOSTER" not in c.cdm_pc_method.upper() and self.method == "foster":
            cause = f"the CDM's Pc is by another method ({c.cdm_pc_method})"
        else:
            cause = "the covariances or the hard-body radius are used differently"
        factor = "a factor over 1e6" if ratio > 1e6 else f"a factor {ratio:.3g}"
        return f"our Pc {self.pc:.4g} and the CDM's {c.cdm_pc:.4g} differ by {factor}: likely {cause}"

    def notes(self, reader_notes: int = 2) -> list[str]:
        """What an operator should read beside the numbers, one sentence each: the reader's notes on the
        file (the first ``reader_notes`` of them, and how many more), the disagreement with the CDM's Pc,
        and that the 2D Pc may be wrong for this encounter (a 2D method only)."""
        from ..collision import get_pc_method

        out = []
        read = self.conjunction.warnings
        if read:
            more = f" (and {len(read) - reader_notes} more)" if len(read) > reader_notes else ""
            out.append("; ".join(read[:reader_notes]) + more)
        disagreement = self.disagreement()
        if disagreement:
            out.append(disagreement)
        if not self.valid_2d and get_pc_method(self.method).inputs == "encounter-plane":
            out.append(f"the 2D Pc may be wrong: {self.reasons_2d[0]} — use the Pc method nc3d")
        return out

    def to_json_dict(self, danger_pc: float = DEFAULT_DANGER_PC) -> dict:
        """JSON-ready form, with the danger flag against ``danger_pc`` and the disagreement with the CDM's Pc."""
        c = self.conjunction
        ratio = self.ratio_to_cdm()
        return {"file": c.file, "primary": c.primary.label, "object": c.secondary.label, "tca_utc": c.tca_utc,
                "tca_mjd2000": c.tca_mjd2000,
                "miss_distance_m": c.miss_distance_m, "relative_speed_mps": c.relative_speed_mps,
                "hbr_m": self.hbr_m, "hbr_source": self.hbr_source, "method": self.method, "pc": self.pc,
                "dangerous": bool(self.pc > danger_pc), "pc_threshold": danger_pc,
                "cdm_pc": c.cdm_pc, "cdm_pc_method": c.cdm_pc_method,
                "pc_ratio_to_cdm": None if ratio is None or not math.isfinite(ratio) else ratio,
                "pc_disagreement": self.disagreement(), "pc_2d_valid": self.valid_2d,
                "pc_2d_reasons": list(self.reasons_2d), "warnings": list(c.warnings), "notes": self.notes()}


def assess(conjunction: CdmConjunction, method: str = "foster", hbr_m: float | None = None) -> Assessment:
    """Our Pc (``method`` of :data:`spacenav.collision.PC_METHODS`) of one conjunction, with the
    hard-body radius of :meth:`CdmConjunction.hbr_m` and CARA's 2D-validity check of the encounter.

    Raises ScenarioError naming the file when no hard-body radius is known.
    """
    from ..collision import check_2d_validity, pc

    hbr, origin = conjunction.required_hbr_m(hbr_m)
    p, s = conjunction.primary, conjunction.secondary
    value = float(pc(p.r_eci_m, p.v_eci_mps, p.covariance_eci, s.r_eci_m, s.v_eci_mps, s.covariance_eci, hbr,
                     method=method))
    validity = check_2d_validity(p.r_eci_m, p.v_eci_mps, p.covariance_eci, s.r_eci_m, s.v_eci_mps, s.covariance_eci,
                                 max(hbr, 1e-3))
    return Assessment(conjunction, method, hbr, origin, value, bool(validity.valid), tuple(validity.reasons))
