"""Shared pieces of the SpaceNav input fuzzer (``tools/fuzz.py``) and of ``tests/test_fuzz.py``.

Four stages, each a section of this module:

1. **Seeds** (:func:`load_seeds`): the valid inputs of the repository, per format.
2. **Mutators** (:data:`MUTATORS`): about forty deterministic operators ``(rng, data, fmt) -> bytes``
   (byte flips, truncation, special numbers, wrong units, deep nesting, duplicated objects, ...).
3. **Targets** (:func:`run_target`): each format's reader, run the way the command line runs it,
   followed by what the command line does with the result (``assess`` for CDMs, ``Environment.evaluate``
   for scenarios and plans).
4. **Sanity** (:func:`check_situation` and friends) and **classification** (:func:`crash_key`):
   an accepted input must give finite numbers in physical ranges and strict JSON.

This file is not part of the ``spacenav`` package; ``tools/`` is not a package either. ``tools/fuzz.py``
imports it from its own directory and the tests load it by path.
"""

from __future__ import annotations

import dataclasses
import json
import math
import random
import re
import sys
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FUZZ_DATA = ROOT / "tests" / "data" / "fuzz"

FORMATS = ("toml", "json", "env", "plan", "cdm-kvn", "cdm-xml", "omm-csv", "omm-json", "omm-xml", "tle", "upload")

# ----------------------------------------------------------------------------- sanity ranges

#: 1957-01-01 and 2100-01-01 as MJD2000 days
EPOCH_MIN_MJD2000 = -15705.0
EPOCH_MAX_MJD2000 = 36525.0
POSITION_RANGE_M = (6.3e6, 4.0e8)
MAX_SPEED_MPS = 12e3
RADIUS_RANGE_M = (0.0, 1000.0)
MIN_PC_THRESHOLD = 1e-15
NORAD_RANGE = (1, 999_999_999)
#: hard-body radius given to CDMs that have none (as ``spacenav cdm --hbr 10``)
DEFAULT_HBR_M = 10.0


# ============================================================================= 1. seeds


@dataclass(frozen=True)
class Seed:
    """One valid input file: its format, a file name (the suffix picks the reader), its bytes and,
    for plans, the scenario the plan belongs to."""

    fmt: str
    name: str
    data: bytes = field(repr=False)
    scenario: str | None = None  # path relative to ROOT (plans only)
    #: NORAD id of an object of the catalog (for ``spacenav screen --protected``)
    protected: int | None = None


def _files(pattern: str) -> list[Path]:
    return sorted(p for p in ROOT.glob(pattern) if p.is_file())


def load_seeds(root: Path = ROOT) -> dict[str, list[Seed]]:
    """The seed inputs of every format (read from the repository only)."""
    assert root == ROOT, "seeds are read from the repository this module lives in"

    def seeds(fmt: str, paths: Iterable[Path], **kw: Any) -> list[Seed]:
        return [Seed(fmt, p.name, p.read_bytes(), **kw) for p in paths]

    out: dict[str, list[Seed]] = {}
    out["toml"] = seeds("toml", _files("examples/*.toml") + _files("tests/data/fuzz/*.toml"))
    out["json"] = seeds("json", [p for p in _files("examples/*.json") + _files("tests/data/fuzz/*.json")
                                 if "plan" not in p.name and "omm" not in p.name])
    envs = _files("tests/data/original/**/*.env")
    # every kind of .env but not all twenty generated samples of one kind
    out["env"] = seeds("env", [p for p in envs if not re.search(r"collision_([2-9]|1\d)\.env$", p.name)])
    plan = seeds("plan", _files("examples/*_plan.*"), scenario="examples/five_debris.toml")
    plan += seeds("plan", _files("tests/data/original/retimed/*.csv") + _files("tests/data/original/vr/**/*.csv"),
                  scenario="tests/data/original/vr/examples/test.env")
    out["plan"] = plan
    out["cdm-kvn"] = seeds("cdm-kvn", [p for p in _files("tests/data/cdm/*") if p.suffix in (".cdm", ".txt")])
    out["cdm-xml"] = seeds("cdm-xml", _files("tests/data/fuzz/*_cdm.xml"))
    out["omm-csv"] = seeds("omm-csv", _files("tests/data/fuzz/omm_small.csv"), protected=900)
    out["omm-json"] = seeds("omm-json", _files("tests/data/fuzz/omm_small.json"), protected=900)
    out["omm-xml"] = seeds("omm-xml", _files("tests/data/fuzz/omm_small.xml"), protected=900)
    out["tle"] = (seeds("tle", _files("tests/data/catalog/stations.tle"), protected=25544)
                  + seeds("tle", _files("tests/data/catalog/f9_upper_stage_62878_decay_2025-02.txt"), protected=62878))
    upload = [dataclasses.replace(s, fmt="upload") for f in ("toml", "json", "cdm-kvn", "cdm-xml") for s in out[f]]
    upload += [dataclasses.replace(s, fmt="upload") for s in out["env"][:6]]
    out["upload"] = upload
    missing = [f for f in FORMATS if not out.get(f)]
    if missing:
        raise FileNotFoundError(f"no seeds for {', '.join(missing)} (run tools/fuzz.py --make-seeds)")
    return out


# ============================================================================= 2. mutators

Mutator = Callable[[random.Random, bytes, str], bytes]
MUTATORS: dict[str, Mutator] = {}


def mutator(func: Mutator) -> Mutator:
    """Register a mutation operator under its function name."""
    MUTATORS[func.__name__] = func
    return func


def _text(data: bytes) -> str:
    return data.decode("utf-8", "surrogateescape")


def _bytes(text: str) -> bytes:
    return text.encode("utf-8", "surrogateescape")


def _lines(data: bytes) -> list[bytes]:
    return data.splitlines(keepends=True)


def _pos(rng: random.Random, data: bytes) -> int:
    return rng.randrange(len(data) + 1)


HUGE_INT = "9" * 5000
#: numbers a reader should refuse or handle (spelled the way most parsers read them)
SPECIAL_NUMBERS = ("nan", "NaN", "inf", "-inf", "Infinity", "-Infinity", "+inf", "1e308", "-1e308", "1e309",
                   "-1e309", "1e-320", "0", "-0", "-0.0", "0.0", HUGE_INT, str(2**63), str(-(2**63) - 1), str(2**64),
                   "-1", "-7000000", "1e30", "5e-324")

_NUMBER = re.compile(r"(?<![\w.\-+])[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?(?![\w.])")


def _replace_number(rng: random.Random, data: bytes, make: Callable[[str], str]) -> bytes:
    """Replace one number token of the text by ``make(old)``."""
    text = _text(data)
    matches = list(_NUMBER.finditer(text))
    if not matches:
        return data
    m = rng.choice(matches)
    return _bytes(text[:m.start()] + make(m.group()) + text[m.end():])


def _spelled(fmt: str, kind: str) -> str:
    """NaN / inf / -inf as the format writes them (TOML nan, JSON NaN, KVN NaN)."""
    if fmt in ("json", "omm-json", "plan"):
        return {"nan": "NaN", "inf": "Infinity", "-inf": "-Infinity"}[kind]
    if fmt == "toml":
        return kind
    return {"nan": "NaN", "inf": "Inf", "-inf": "-Inf"}[kind]


# --- bytes ---------------------------------------------------------------------------

@mutator
def flip_bits(rng, data, fmt):
    buf = bytearray(data)
    for _ in range(rng.randint(1, 8)):
        if buf:
            buf[rng.randrange(len(buf))] ^= 1 << rng.randrange(8)
    return bytes(buf)


@mutator
def random_bytes(rng, data, fmt):
    buf = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        if buf:
            buf[rng.randrange(len(buf))] = rng.choice(b"\x00\xff=[]{}<>\"',.-+eE9 \n\t#")
    return bytes(buf)


@mutator
def truncate(rng, data, fmt):
    return data[:_pos(rng, data)]


@mutator
def truncate_line(rng, data, fmt):
    lines = _lines(data)
    return b"".join(lines[:rng.randrange(len(lines) + 1)])


@mutator
def delete_line(rng, data, fmt):
    lines = _lines(data)
    if lines:
        del lines[rng.randrange(len(lines))]
    return b"".join(lines)


@mutator
def duplicate_line(rng, data, fmt):
    lines = _lines(data)
    if lines:
        k = rng.randrange(len(lines))
        lines.insert(k, lines[k])
    return b"".join(lines)


@mutator
def swap_lines(rng, data, fmt):
    lines = _lines(data)
    if len(lines) > 1:
        i, j = rng.sample(range(len(lines)), 2)
        lines[i], lines[j] = lines[j], lines[i]
    return b"".join(lines)


@mutator
def delete_chunk(rng, data, fmt):
    a = _pos(rng, data)
    return data[:a] + data[min(len(data), a + rng.randint(1, 200)):]


@mutator
def duplicate_chunk(rng, data, fmt):
    a = _pos(rng, data)
    b = min(len(data), a + rng.randint(1, 400))
    return data[:b] + data[a:b] + data[b:]


@mutator
def insert_nul(rng, data, fmt):
    a = _pos(rng, data)
    return data[:a] + b"\x00" * rng.choice((1, 1, 3, 100)) + data[a:]


@mutator
def non_utf8(rng, data, fmt):
    a = _pos(rng, data)
    return data[:a] + rng.choice((b"\xff", b"\xc3\x28", b"\xed\xa0\x80", b"\xe2\x82", b"\x80\x80")) + data[a:]


@mutator
def empty_file(rng, data, fmt):
    return rng.choice((b"", b"\n", b" ", b"\x00", b"\xef\xbb\xbf"))


@mutator
def huge_whitespace(rng, data, fmt):
    a = _pos(rng, data)
    return data[:a] + rng.choice((b" ", b"\n", b"\t", b"\r\n")) * rng.choice((1000, 100_000, 1_000_000)) + data[a:]


@mutator
def byte_order_mark(rng, data, fmt):
    return rng.choice((b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff")) + data


@mutator
def line_endings(rng, data, fmt):
    text = data.replace(b"\r\n", b"\n")
    return text.replace(b"\n", rng.choice((b"\r\n", b"\r", b"\n\n", b"\x0b", b"\x85")))


@mutator
def utf16(rng, data, fmt):
    return _text(data).encode("utf-16", "surrogatepass")


# --- numbers -------------------------------------------------------------------------

@mutator
def number_nan(rng, data, fmt):
    return _replace_number(rng, data, lambda old: _spelled(fmt, "nan"))


@mutator
def number_inf(rng, data, fmt):
    return _replace_number(rng, data, lambda old: _spelled(fmt, "inf"))


@mutator
def number_neg_inf(rng, data, fmt):
    return _replace_number(rng, data, lambda old: _spelled(fmt, "-inf"))


@mutator
def number_huge(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice(("1e308", "-1e308", "1e309", "1.7976931348623157e308")))


@mutator
def number_tiny(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice(("1e-320", "5e-324", "-1e-320", "1e-300")))


@mutator
def number_zero(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice(("0", "-0", "0.0", "-0.0")))


@mutator
def number_huge_integer(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice((HUGE_INT, "-" + HUGE_INT, "1" + "0" * 400)))


@mutator
def number_int64_edge(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice((str(2**63), str(-(2**63) - 1), str(2**64),
                                                              str(2**31), str(2**53 + 1), "999999999999")))


@mutator
def number_negate(rng, data, fmt):
    return _replace_number(rng, data, lambda old: old[1:] if old.startswith("-") else "-" + old.lstrip("+"))


@mutator
def number_scale(rng, data, fmt):
    """Unit confusion: a value 1000 times too large or too small (km for m), or degrees for radians."""
    def make(old: str) -> str:
        try:
            return repr(float(old) * rng.choice((1e3, 1e-3, 1e6, 180 / math.pi, 1e-6)))
        except (ValueError, OverflowError):
            return old
    return _replace_number(rng, data, make)


@mutator
def number_special(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice(SPECIAL_NUMBERS))


@mutator
def number_to_text(rng, data, fmt):
    return _replace_number(rng, data, lambda old: rng.choice(('"abc"', "true", "null", "[]", "{}", "", "1,5", "0x10",
                                                              "1_000", "1e", "--1", "١٢", "12 km")))


@mutator
def all_numbers_special(rng, data, fmt):
    """Every number of the file replaced by the same special value."""
    value = rng.choice(SPECIAL_NUMBERS[:16])
    return _bytes(_NUMBER.sub(lambda m: value, _text(data)))


# --- units and epochs ----------------------------------------------------------------

_UNIT_SWAPS = {"[km]": "[m]", "[m]": "[km]", "[km/s]": "[m/s]", "[m/s]": "[km/s]", "[m**2]": "[km**2]",
               "[m**2/s]": "[km**2/s]", "[m**2/s**2]": "[m**2/s]", "[m**2/kg]": "[km**2/kg]",
               'units="km"': 'units="m"', 'units="m"': 'units="km"', 'units="km/s"': 'units="m/s"',
               'units="m/s"': 'units="km/s"', 'units="m**2"': 'units="km**2"'}
_UNIT = re.compile("|".join(re.escape(u) for u in _UNIT_SWAPS))


@mutator
def wrong_unit(rng, data, fmt):
    text = _text(data)
    matches = list(_UNIT.finditer(text))
    if not matches:  # files without units: write one after a number
        return _replace_number(rng, data, lambda old: f"{old} [km]")
    m = rng.choice(matches)
    return _bytes(text[:m.start()] + _UNIT_SWAPS[m.group()] + text[m.end():])


_ISO_YEAR = re.compile(r"(?<!\d)(\d{4})(-\d{2}-\d{2}T|-\d{3}T)")
_MJD_KEYS = re.compile(r"((?:epoch|start|end)[\w\"]*\s*[=:]\s*)(-?[\d.eE+-]+)")


def _epoch_to(rng: random.Random, data: bytes, fmt: str, year: int) -> bytes:
    text = _text(data)
    iso = list(_ISO_YEAR.finditer(text))
    mjd = list(_MJD_KEYS.finditer(text))
    mjd2000 = (year - 2000) * 365.25
    if fmt == "tle":  # two-digit years cannot say 1800: use a day of year beyond the year instead
        return _tle_field(rng, data, 1, (21, 32), rng.choice(("999.99999999", "000.00000000", "367.00000000")))
    if fmt == "env" or (not iso and not mjd):
        return _replace_number(rng, data, lambda old: repr(mjd2000))
    if iso and (not mjd or rng.random() < 0.5):
        m = rng.choice(iso)
        return _bytes(text[:m.start(1)] + str(year) + text[m.end(1):])
    m = rng.choice(mjd)
    return _bytes(text[:m.start(2)] + repr(mjd2000) + text[m.end(2):])


@mutator
def epoch_1800(rng, data, fmt):
    return _epoch_to(rng, data, fmt, rng.choice((1800, 1899, 1950)))


@mutator
def epoch_3000(rng, data, fmt):
    return _epoch_to(rng, data, fmt, rng.choice((3000, 2150, 9999)))


# --- structure -----------------------------------------------------------------------

def _deep(fmt: str, depth: int) -> str:
    if fmt in ("cdm-xml", "omm-xml"):
        return "<a>" * depth + "1" + "</a>" * depth
    if fmt == "toml":
        return "{a = " * depth + "1" + "}" * depth if depth % 2 else "[" * depth + "1" + "]" * depth
    return "[" * depth + "1" + "]" * depth


@mutator
def deep_nesting(rng, data, fmt):
    """A value nested a few thousand levels deep (arrays, tables, XML elements)."""
    depth = rng.choice((1000, 3000, 5000, 50_000))
    text = _text(data)
    if fmt in ("cdm-xml", "omm-xml"):
        m = list(re.finditer(r">([^<>\n]+)<", text))
        if m:
            k = rng.choice(m)
            return _bytes(text[:k.start(1)] + _deep(fmt, depth) + text[k.end(1):])
    if fmt in ("toml", "json", "omm-json", "plan") and rng.random() < 0.7:
        return _replace_number(rng, data, lambda old: _deep(fmt, depth))
    if fmt == "toml":
        return _bytes(f"deep = {_deep(fmt, depth)}\n" + text)
    return _bytes(_deep(fmt, depth) + text)


def _blocks(text: str, fmt: str) -> list[tuple[int, int]]:
    """(start, end) character ranges of the objects of a file: TOML [[objects]] tables, KVN object
    segments, XML <segment>s, OMM/TLE records, .env objects."""
    if fmt == "toml":
        starts = [m.start() for m in re.finditer(r"^\[\[objects\]\]", text, re.M)]
        if not starts:
            starts = [m.start() for m in re.finditer(r"^\[protected\]", text, re.M)]
        ends = [*starts[1:], len(text)]
        return list(zip(starts, ends, strict=True))
    if fmt in ("cdm-kvn",):
        starts = [m.start() for m in re.finditer(r"^\s*OBJECT\s*=", text, re.M)]
        return list(zip(starts, [*starts[1:], len(text)], strict=True))
    if fmt in ("cdm-xml", "omm-xml"):
        tag = "segment" if fmt == "cdm-xml" else "omm"
        return [(m.start(), m.end()) for m in re.finditer(rf"<{tag}[\s>].*?</{tag}>\s*", text, re.S)]
    if fmt == "tle":
        lines = text.splitlines(keepends=True)
        offsets = np.cumsum([0] + [len(x) for x in lines])
        out = []
        for k, line in enumerate(lines):
            if line.startswith("1 ") and k + 1 < len(lines) and lines[k + 1].startswith("2 "):
                start = k - 1 if k and not lines[k - 1].startswith(("1 ", "2 ")) else k
                out.append((int(offsets[start]), int(offsets[k + 2])))
        return out
    if fmt == "omm-csv":
        lines = text.splitlines(keepends=True)
        offsets = np.cumsum([0] + [len(x) for x in lines])
        return [(int(offsets[k]), int(offsets[k + 1])) for k in range(1, len(lines))]
    if fmt == "env":
        lines = text.splitlines(keepends=True)
        offsets = np.cumsum([0] + [len(x) for x in lines])
        body = [k for k, ln in enumerate(lines) if ln.strip()][2:]
        kind = [ln for ln in lines if ln.strip()][1:2]
        per = 5 if kind and "osc" in kind[0] else 6
        return [(int(offsets[body[k]]), int(offsets[body[min(k + per, len(body)) - 1] + 1]))
                for k in range(0, len(body) - per + 1, per)]
    return []


@mutator
def duplicate_object(rng, data, fmt):
    """An object (scenario object, CDM segment, catalog record) written twice; sometimes renamed."""
    text = _text(data)
    if fmt in ("json", "omm-json", "plan"):
        return _json_tree(rng, data, fmt, "duplicate")
    blocks = _blocks(text, fmt)
    if not blocks:
        return duplicate_chunk(rng, data, fmt)
    a, b = rng.choice(blocks)
    copy = text[a:b]
    if rng.random() < 0.5:
        copy = re.sub(r'(name\s*=\s*")([^"]*)"', r'\1\2 COPY"', copy, count=1)
    if not copy.endswith("\n"):
        copy += "\n"
    return _bytes(text[:b] + copy + text[b:])


@mutator
def swap_objects(rng, data, fmt):
    text = _text(data)
    blocks = _blocks(text, fmt)
    if len(blocks) < 2:
        return swap_lines(rng, data, fmt)
    (a1, b1), (a2, b2) = sorted(rng.sample(blocks, 2))
    return _bytes(text[:a1] + text[a2:b2] + text[b1:a2] + text[a1:b1] + text[b2:])


_KEY_VALUE = re.compile(r"^(\s*[\"\w.-]+\s*[=:]\s*)(.*?)(\s*(?:\[[^\]]*\])?\s*,?\s*)$", re.M)
_XML_VALUE = re.compile(r"(<(\w+)(?:\s[^>]*)?>)([^<>]*)(</\2>)")


@mutator
def swap_fields(rng, data, fmt):
    """The values of two fields exchanged (KVN / TOML lines, XML elements, CSV columns)."""
    text = _text(data)
    if fmt in ("cdm-xml", "omm-xml"):
        found = [(m.start(3), m.end(3)) for m in _XML_VALUE.finditer(text)]
    elif fmt == "omm-csv":
        lines = text.splitlines(keepends=True)
        if len(lines) < 2:
            return data
        k = rng.randrange(1, len(lines))
        cells = lines[k].rstrip("\r\n").split(",")
        i, j = rng.sample(range(len(cells)), 2)
        cells[i], cells[j] = cells[j], cells[i]
        lines[k] = ",".join(cells) + "\n"
        return _bytes("".join(lines))
    elif fmt == "tle":
        return swap_lines(rng, data, fmt)
    else:
        found = [(m.start(2), m.end(2)) for m in _KEY_VALUE.finditer(text) if m.group(2)]
    if len(found) < 2:
        return swap_lines(rng, data, fmt)
    (a1, b1), (a2, b2) = sorted(rng.sample(found, 2))
    return _bytes(text[:a1] + text[a2:b2] + text[b1:a2] + text[a1:b1] + text[b2:])


@mutator
def delete_field(rng, data, fmt):
    if fmt in ("json", "omm-json", "plan"):
        return _json_tree(rng, data, fmt, "delete")
    if fmt in ("cdm-xml", "omm-xml"):
        text = _text(data)
        found = list(_XML_VALUE.finditer(text))
        if found:
            m = rng.choice(found)
            return _bytes(text[:m.start()] + text[m.end():])
    return delete_line(rng, data, fmt)


@mutator
def duplicate_field(rng, data, fmt):
    if fmt in ("cdm-xml", "omm-xml"):
        text = _text(data)
        found = list(_XML_VALUE.finditer(text))
        if found:
            m = rng.choice(found)
            return _bytes(text[:m.end()] + m.group() + text[m.end():])
    if fmt in ("json", "omm-json", "plan"):
        text = _text(data)
        found = list(re.finditer(r'^\s*"\w+":\s*[^{\[\n]*?,?$', text, re.M))
        if found:
            m = rng.choice(found)
            line = m.group().rstrip(",") + ","
            return _bytes(text[:m.start()] + line + "\n" + text[m.start():])
    return duplicate_line(rng, data, fmt)


# --- covariances and geometry ---------------------------------------------------------

_CDM_COV = re.compile(r"^(\s*)(C[A-Z]*_[A-Z]+)(\s*=\s*)([-+0-9.eE]+)", re.M)
_XML_COV = re.compile(r"(<(C[A-Z]*_[A-Z]+)(?:\s[^>]*)?>)([^<]*)(</\2>)")


@mutator
def non_psd_covariance(rng, data, fmt):
    """A covariance that is not positive semi-definite: a large off-diagonal term or a negative variance."""
    text = _text(data)
    if fmt in ("cdm-kvn", "cdm-xml"):
        rx, group = (_CDM_COV, 4) if fmt == "cdm-kvn" else (_XML_COV, 3)
        found = list(rx.finditer(text))
        if not found:
            return data
        off = [m for m in found if m.group(2).split("_")[0][1:] != m.group(2).split("_")[1]]
        diag = [m for m in found if m not in off]
        if off and (not diag or rng.random() < 0.6):
            m = rng.choice(off)
            value = rng.choice(("1e12", "-1e12", "1e20", "1e300"))
        else:
            m = rng.choice(diag)
            value = rng.choice(("-1", "-1e6", "0", "1e300", "1e-300"))
        return _bytes(text[:m.start(group)] + value + text[m.end(group):])
    if fmt in ("toml", "json", "upload"):
        if "covariance" in text:
            return _json_or_toml_tree(rng, data, fmt, lambda path: "covariance" in path,
                                      lambda old: rng.choice((-1e12, 1e12, -1.0, 1e30)))
        if "sigma_rtn_m" in text:
            return _json_or_toml_tree(rng, data, fmt, lambda path: "sigma" in path,
                                      lambda old: rng.choice((-1.0, 1e9, 0.0, 1e-320)))
    return number_negate(rng, data, fmt)


_STATE_KEYS = ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")


def _cdm_values(text: str, fmt: str) -> list[dict[str, re.Match]]:
    """Per CDM object, its state-vector matches by key."""
    if fmt == "cdm-kvn":
        rx = re.compile(r"^(\s*)(X|Y|Z|X_DOT|Y_DOT|Z_DOT)(\s*=\s*)([-+0-9.eE]+)", re.M)
        group = 4
    else:
        rx = re.compile(r"(<(X|Y|Z|X_DOT|Y_DOT|Z_DOT)(?:\s[^>]*)?>)([^<]*)(</\2>)")
        group = 3
    objs: list[dict[str, re.Match]] = []
    for m in rx.finditer(text):
        if not objs or m.group(2) in objs[-1]:
            objs.append({})
        objs[-1][m.group(2)] = (m.start(group), m.end(group), m.group(group))
    return objs


@mutator
def zero_relative_velocity(rng, data, fmt):
    """The secondary's state made the primary's (a CDM with zero relative velocity and miss), or only its
    velocity (zero relative velocity); in a scenario, an object given the protected object's state."""
    text = _text(data)
    if fmt in ("cdm-kvn", "cdm-xml"):
        objs = _cdm_values(text, fmt)
        if len(objs) < 2:
            return data
        keys = _STATE_KEYS if rng.random() < 0.6 else _STATE_KEYS[3:]
        edits = sorted(((objs[1][k][0], objs[1][k][1], objs[0][k][2]) for k in keys if k in objs[1] and k in objs[0]),
                       reverse=True)
        for a, b, value in edits:
            text = text[:a] + value + text[b:]
        return _bytes(text)
    if fmt in ("toml", "json"):
        return _json_or_toml_tree(rng, data, fmt, None, None, copy_protected=True)
    return data


@mutator
def hbr_comment(rng, data, fmt):
    """A hard-body radius comment with a strange value (CDMs), or a strange radius elsewhere."""
    value = rng.choice(("-5", "0", "1e308", "1e6", "nan", "inf", "1e-320", HUGE_INT, "15 [km]", "abc"))
    text = _text(data)
    if fmt == "cdm-kvn":
        line = f"COMMENT HBR = {value} [m]\n"
        m = re.search(r"^\s*TCA\s*=", text, re.M)
        a = m.start() if m else 0
        text = re.sub(r"HBR\s*=\s*[-+0-9.eE]+", f"HBR = {value}", text) if "HBR" in text else text[:a] + line + text[a:]
        return _bytes(text)
    if fmt == "cdm-xml":
        if "HBR" in text:
            return _bytes(re.sub(r"HBR\s*=\s*[-+0-9.eE]+", f"HBR = {value}", text))
        return _bytes(text.replace("<TCA>", f"<COMMENT>HBR = {value} [m]</COMMENT><TCA>", 1))
    if fmt in ("toml", "json"):
        return _json_or_toml_tree(rng, data, fmt, lambda p: "radius" in p,
                                  lambda old: rng.choice((-5.0, 1e308, 1e6, 5000.0, math.nan, math.inf)))
    return number_special(rng, data, fmt)


# --- tree mutations (JSON / TOML parsed, changed, written back) -----------------------

def _leaves(node: Any, path: tuple = ()) -> list[tuple]:
    if isinstance(node, dict):
        return [p for k, v in node.items() for p in _leaves(v, (*path, k))] or [path]
    if isinstance(node, list):
        return [p for k, v in enumerate(node) for p in _leaves(v, (*path, k))] or [path]
    return [path]


def _get(node: Any, path: tuple) -> Any:
    for k in path:
        node = node[k]
    return node


def _special_value(rng: random.Random) -> Any:
    return rng.choice((math.nan, math.inf, -math.inf, 1e308, -1e308, 1e-320, 0.0, -0.0, 0, 10**5000, 2**63,
                       -(2**63) - 1, -1, -7e6, True, None, "", "abc", "1e3", [], {}, [1.0, 2.0], 3.5e6, 1e30))


def _dump_json(data: Any) -> str:
    old = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        return json.dumps(data, indent=2, allow_nan=True)
    finally:
        sys.set_int_max_str_digits(old)


def _dump_toml(data: Any) -> str | None:
    import tomli_w

    old = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        return tomli_w.dumps(_toml_ready(data))
    except (TypeError, ValueError):
        return None
    finally:
        sys.set_int_max_str_digits(old)


def _toml_ready(node: Any) -> Any:
    """TOML has no null: drop None values (a missing key is the TOML way of saying it)."""
    if isinstance(node, dict):
        return {k: _toml_ready(v) for k, v in node.items() if v is not None}
    if isinstance(node, list):
        return [_toml_ready(v) for v in node if v is not None]
    return node


def _parse_tree(data: bytes, fmt: str) -> Any:
    import tomllib

    try:
        text = data.decode("utf-8")
        return tomllib.loads(text) if fmt == "toml" else json.loads(text)
    except (ValueError, UnicodeDecodeError, RecursionError):
        return None


def _json_or_toml_tree(rng: random.Random, data: bytes, fmt: str, where: Callable[[str], bool] | None,
                       make: Callable[[Any], Any] | None, copy_protected: bool = False) -> bytes:
    """Change one leaf of a parsed TOML/JSON file (chosen among those whose path matches ``where``)."""
    tree = _parse_tree(data, fmt)
    if tree is None:
        return number_special(rng, data, fmt)
    if copy_protected:
        if not isinstance(tree, dict) or not tree.get("objects") or not isinstance(tree.get("protected"), dict):
            return data
        obj = rng.choice(tree["objects"])
        for key in ("elements", "r_m", "v_mps", "omm", "tle", "epoch_mjd2000"):
            obj.pop(key, None)
            if key in tree["protected"]:
                obj[key] = json.loads(json.dumps(tree["protected"][key]))
        if rng.random() < 0.5:
            obj["radius_m"] = tree["protected"].get("radius_m", 0.0)
    else:
        paths = [p for p in _leaves(tree) if p and (where is None or where(".".join(map(str, p))))]
        if not paths:
            return data
        path = rng.choice(paths)
        _get(tree, path[:-1])[path[-1]] = make(_get(tree, path)) if make else _special_value(rng)
    text = _dump_toml(tree) if fmt == "toml" else _dump_json(tree)
    return data if text is None else _bytes(text)


def _json_tree(rng: random.Random, data: bytes, fmt: str, action: str) -> bytes:
    tree = _parse_tree(data, "json")
    if tree is None:
        return delete_line(rng, data, fmt)
    containers = [p for p in [()] + [p[:k] for p in _leaves(tree) for k in range(1, len(p))]
                  if isinstance(_get(tree, p), (dict, list)) and _get(tree, p)]
    if not containers:
        return data
    node = _get(tree, rng.choice(sorted(set(containers), key=str)))
    if action == "duplicate":
        if isinstance(node, list):
            k = rng.randrange(len(node))
            node.insert(k, json.loads(json.dumps(node[k])))
        else:
            key = rng.choice(list(node))
            node[f"{key}"] = node[key]  # same key: the dump keeps one; the textual duplicate is duplicate_field
    else:
        if isinstance(node, list):
            del node[rng.randrange(len(node))]
        else:
            del node[rng.choice(list(node))]
    return _bytes(_dump_json(tree))


@mutator
def tree_special_value(rng, data, fmt):
    """One leaf of a TOML/JSON document (scenario, plan, OMM JSON) replaced by a special value."""
    if fmt in ("toml", "json", "omm-json", "plan") and data.lstrip()[:1] in (b"{", b"[", b"#", b"s", b"n"):
        return _json_or_toml_tree(rng, data, "toml" if fmt == "toml" else "json", None, None)
    return number_special(rng, data, fmt)


@mutator
def tree_type_confusion(rng, data, fmt):
    """A table where a number is expected, a string for a list, and so on."""
    if fmt in ("toml", "json", "omm-json", "plan"):
        return _json_or_toml_tree(rng, data, "toml" if fmt == "toml" else "json", None,
                                  lambda old: rng.choice(({"a": 1}, [old], str(old), [old] * 5, True, [[1.0]] * 3)))
    return number_to_text(rng, data, fmt)


# --- TLE fields (fixed columns and checksums) ----------------------------------------

def _tle_checksum(line: str) -> str:
    return str(sum(int(c) if c.isdigit() else (1 if c == "-" else 0) for c in line[:68]) % 10)


def _tle_field(rng: random.Random, data: bytes, number: int, cols: tuple[int, int], value: str) -> bytes:
    """Write ``value`` (padded to the width) into columns ``cols`` (1-based) of one line ``number``, checksum fixed."""
    text = _text(data)
    lines = text.splitlines(keepends=True)
    idx = [k for k, ln in enumerate(lines) if ln.startswith(f"{number} ") and len(ln.rstrip("\r\n")) == 69]
    if not idx:
        return data
    k = rng.choice(idx)
    body, end = lines[k].rstrip("\r\n"), lines[k][len(lines[k].rstrip("\r\n")):]
    a, b = cols
    width = b - a + 1
    body = body[:a - 1] + value[:width].rjust(width) + body[b:]
    lines[k] = body[:68] + _tle_checksum(body) + end
    return _bytes("".join(lines))


_TLE_FIELDS = {  # (line, first column, last column): strange values of the field's width
    (2, 53, 63): ("99.99999999", "00.00000001", "0.000000000", "16.00000000", "-1.0000000"),  # mean motion
    (2, 27, 33): ("9999999", "0000000", "9990000"),  # eccentricity
    (2, 9, 16): ("180.0000", "999.9999", "-10.0000", "000.0000"),  # inclination
    (2, 18, 25): ("999.9999", "-99.9999"),  # RAAN
    (1, 54, 61): ("99999+9", "-99999+9", "00000-0", "99999-9"),  # BSTAR
    (1, 34, 43): (".99999999", "-.99999999"),  # ndot
    (1, 19, 20): ("56", "57", "00", "99"),  # epoch year
    (1, 21, 32): ("999.99999999", "000.00000000", "366.99999999"),  # epoch day
    (1, 3, 7): ("00000", "99999", "Z9999", "A0000"),  # satellite number
}


@mutator
def tle_field(rng, data, fmt):
    """A TLE field set to an extreme value of the right width, with a correct checksum (TLE files), else a
    special number."""
    if fmt != "tle":
        return number_special(rng, data, fmt)
    (number, a, b), values = rng.choice(sorted(_TLE_FIELDS.items()))
    return _tle_field(rng, data, number, (a, b), rng.choice(values))


@mutator
def tle_fix_checksums(rng, data, fmt):
    """Recompute every TLE checksum (after other mutations, so they reach the field checks)."""
    if fmt != "tle":
        return duplicate_line(rng, data, fmt)
    lines = _text(data).splitlines(keepends=True)
    for k, ln in enumerate(lines):
        body = ln.rstrip("\r\n")
        if ln[:2] in ("1 ", "2 ") and len(body) == 69:
            lines[k] = body[:68] + _tle_checksum(body) + ln[len(body):]
    return _bytes("".join(lines))


# --- driver --------------------------------------------------------------------------

MUTATOR_NAMES = tuple(MUTATORS)
#: operators that make many later ones pointless (applied only alone)
_TERMINAL = {"empty_file", "utf16", "huge_whitespace", "deep_nesting"}


def mutate(rng: random.Random, data: bytes, fmt: str, names: Iterable[str]) -> bytes:
    """Apply the named mutators in turn (TLE checksums are repaired after most chains)."""
    for name in names:
        try:
            data = MUTATORS[name](rng, data, fmt)
        except (ValueError, IndexError, KeyError, TypeError, RecursionError, UnicodeError):
            data = flip_bits(rng, data, fmt)  # an operator that does not fit this input: a plain bit flip
    return data


def random_chain(rng: random.Random, fmt: str) -> list[str]:
    """One to three mutator names (a terminal one alone)."""
    first = rng.choice(MUTATOR_NAMES)
    if first in _TERMINAL:
        return [first]
    chain = [first] + [n for n in rng.choices(MUTATOR_NAMES, k=rng.choice((0, 0, 1, 2))) if n not in _TERMINAL]
    if fmt == "tle" and rng.random() < 0.7:
        chain.append("tle_fix_checksums")
    return chain


# ============================================================================= 3. targets


class FuzzTimeout(BaseException):
    """Raised by the per-input alarm (a BaseException, so that readers cannot swallow it)."""


@dataclass
class Probe:
    """What a target reached: its stage (for crash locations) and the problems of its result."""

    stage: str = "read"
    problems: list[str] = field(default_factory=list)
    stages: list[str] = field(default_factory=list)  # the stage of each problem
    accepted: bool = False

    def bad(self, pattern: str, detail: Any = None) -> None:
        """Record a sanity problem: ``pattern`` classifies it, ``detail`` shows the value."""
        self.problems.append(f"{pattern}" + (f" [{_short(detail)}]" if detail is not None else ""))
        self.stages.append(self.stage.split(":")[0])


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 100 else text[:97] + "..."


_ENV_CACHE: dict[str, Any] = {}


def plan_environment(scenario: str):
    """The Environment of a plan's scenario (cached per process)."""
    if scenario not in _ENV_CACHE:
        from spacenav.engine import Environment
        from spacenav.io.scenario import read_scenario

        _ENV_CACHE[scenario] = Environment(read_scenario(ROOT / scenario))
    return _ENV_CACHE[scenario]


def run_target(fmt: str, name: str, data: bytes, workdir: Path, probe: Probe, *, scenario: str | None = None,
               evaluate: bool = True, extra_uploads: tuple[tuple[str, bytes], ...] = ()) -> None:
    """Run one input through its reader and what the command line does next; sanity problems go to ``probe``.

    SpaceNavError propagates (the caller counts it clean); so does every other exception (a crash).
    """
    path = workdir / name
    if fmt != "upload":
        path.write_bytes(data)
    if fmt in ("toml", "json", "env"):
        from spacenav.io.scenario import read_scenario

        situation = read_scenario(path)
        probe.accepted = True
        check_situation(situation, probe)
        if evaluate and not probe.problems:
            evaluate_situation(situation, probe)
    elif fmt == "plan":
        from spacenav.io.plans import plan_to_json_data, read_plan
        from spacenav.planning import check_no_escape

        env = plan_environment(scenario or "examples/five_debris.toml")
        plan = read_plan(path, env)
        probe.accepted = True
        probe.stage = "plan.check"
        plan.check(env.situation, source=str(path))
        check_plan(plan, probe)
        check_json(plan_to_json_data(plan, env), probe, "plan JSON")
        if evaluate and not probe.problems:
            probe.stage = "evaluate"
            outcome = env.evaluate(plan)[0]
            check_no_escape(plan, outcome, str(path))
            check_outcome(outcome, probe)
    elif fmt in ("cdm-kvn", "cdm-xml"):
        from spacenav.io.cdm import read_cdm

        conjunction = read_cdm(path)
        probe.accepted = True
        cdm_followups([conjunction], probe)
    elif fmt in ("omm-csv", "omm-json", "omm-xml", "tle"):
        from spacenav.catalog import load_catalog

        mode = "latest" if len(data) % 2 else "error"
        catalog = load_catalog(path, duplicates=mode)
        probe.accepted = True
        check_catalog(catalog, probe)
    elif fmt == "upload":
        from spacenav.io.inputs import UploadedFile, situation_from_files

        files = [UploadedFile(name, data)] + [UploadedFile(n, d) for n, d in extra_uploads]
        submission = situation_from_files(files, hbr_m=DEFAULT_HBR_M)
        probe.accepted = True
        check_situation(submission.situation, probe)
        check_json({"name": submission.name, "warnings": list(submission.warnings)}, probe, "submission")
        if evaluate and not probe.problems:
            evaluate_situation(submission.situation, probe)
    else:
        raise ValueError(f"unknown format {fmt!r}")


def cdm_followups(conjunctions: list, probe: Probe) -> None:
    """What ``spacenav cdm`` and the web application do with CDMs: sanity, ``assess``, ``situation_from_cdms``."""
    from spacenav.io.cdm import assess, situation_from_cdms

    for c in conjunctions:
        check_conjunction(c, probe)
        probe.stage = "assess"
        a = assess(c, "foster", DEFAULT_HBR_M)
        check_assessment(a, probe)
    probe.stage = "situation_from_cdms"
    situation = situation_from_cdms(conjunctions, hbr_m=DEFAULT_HBR_M)
    check_situation(situation, probe)


def evaluate_situation(situation, probe: Probe) -> None:
    """``spacenav simulate --json``: the Environment's outcome without a maneuver."""
    from spacenav.engine import Environment

    probe.stage = "evaluate"
    outcome = Environment(situation).evaluate(None)[0]
    check_outcome(outcome, probe)


# ============================================================================= 4. sanity


def _index_free(path: str) -> str:
    return re.sub(r"\[\d+\]", "[*]", path)


def check_finite(value: Any, path: str, probe: Probe, _depth: int = 0) -> None:
    """Every number reachable from ``value`` (dataclasses, dicts, sequences, arrays) must be finite."""
    if _depth > 12:
        return
    if isinstance(value, bool) or value is None or isinstance(value, (str, bytes)):
        return
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(float(value)):
            probe.bad(f"non-finite number at {_index_free(path)}", value)
        return
    if isinstance(value, (int, np.integer)):
        return
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and not np.all(np.isfinite(value)):
            probe.bad(f"non-finite number at {_index_free(path)}", value.ravel()[~np.isfinite(value.ravel())][:3])
        return
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            if not f.name.startswith("_"):
                check_finite(getattr(value, f.name), f"{path}.{f.name}", probe, _depth + 1)
        return
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{path}.{k}", probe, _depth + 1)
        return
    if isinstance(value, (list, tuple)):
        for k, v in enumerate(value):
            check_finite(v, f"{path}[{k}]", probe, _depth + 1)


def check_json(value: Any, probe: Probe, what: str) -> None:
    """The value must be strict JSON (``json.dumps(..., allow_nan=False)``)."""
    try:
        json.dumps(value, allow_nan=False)
    except (ValueError, TypeError, OverflowError, RecursionError) as err:
        probe.bad(f"{what} is not strict JSON ({type(err).__name__})", str(err)[:80])


def _epoch_ok(x: float, what: str, probe: Probe) -> None:
    if not (math.isfinite(x) and EPOCH_MIN_MJD2000 <= x <= EPOCH_MAX_MJD2000):
        probe.bad(f"epoch outside 1957..2100 at {_index_free(what)}", x)


def _state_ok(r: np.ndarray, v: np.ndarray, what: str, probe: Probe) -> None:
    rn, vn = float(np.linalg.norm(r)), float(np.linalg.norm(v))
    if not (math.isfinite(rn) and POSITION_RANGE_M[0] <= rn <= POSITION_RANGE_M[1]):
        probe.bad(f"|position| outside 6,300..400,000 km at {_index_free(what)}", rn)
    if not (math.isfinite(vn) and vn <= MAX_SPEED_MPS):
        probe.bad(f"|velocity| above 12 km/s at {_index_free(what)}", vn)


def _radius_ok(x: float | None, what: str, probe: Probe) -> None:
    if x is not None and not (math.isfinite(x) and RADIUS_RANGE_M[0] <= x <= RADIUS_RANGE_M[1]):
        probe.bad(f"radius outside 0..1000 m at {_index_free(what)}", x)


def _norad_ok(n: Any, what: str, probe: Probe) -> None:
    if n is not None and not (NORAD_RANGE[0] <= int(n) <= NORAD_RANGE[1]):
        probe.bad(f"NORAD id outside 1..999,999,999 at {_index_free(what)}", n)


def check_situation(situation, probe: Probe, where: str = "situation") -> None:
    """Sanity of a Situation (see the module docstring)."""
    from spacenav.io.scenario import situation_to_dict

    stage = probe.stage
    probe.stage = f"{stage}:sanity"
    check_finite(situation, where, probe)
    _epoch_ok(situation.start_mjd2000, f"{where}.start_mjd2000", probe)
    _epoch_ok(situation.end_mjd2000, f"{where}.end_mjd2000", probe)
    window = situation.requirements.maneuver_window_mjd2000
    for k, x in enumerate(window or ()):
        _epoch_ok(x, f"{where}.maneuver_window_mjd2000[{k}]", probe)
    pc = situation.requirements.thresholds.get("pc")
    if pc is not None and not (MIN_PC_THRESHOLD <= pc <= 1.0):
        probe.bad("Pc threshold outside 1e-15..1", pc)
    _radius_ok(situation.model.hard_body_radius_m, f"{where}.model.hard_body_radius_m", probe)
    objects = [("protected", situation.protected)] + [(f"objects[{k}]", o) for k, o in enumerate(situation.objects)]
    states = []
    for label, obj in objects:
        what = f"{where}.{label}"
        _epoch_ok(obj.epoch_mjd2000, f"{what}.epoch_mjd2000", probe)
        for k, x in enumerate(obj.pass_window_mjd2000 or ()):
            _epoch_ok(x, f"{what}.pass_window_mjd2000[{k}]", probe)
        _radius_ok(obj.radius_m, f"{what}.radius_m", probe)
        _norad_ok(obj.norad, f"{what}.norad", probe)
        sv = np.asarray(obj.state_vector(situation.model.mu), dtype=float)
        if not np.all(np.isfinite(sv)):
            probe.bad(f"non-finite state at {_index_free(what)}", sv)
            continue
        _state_ok(sv[:3], sv[3:], f"{what}.state", probe)
        states.append((label, round(obj.epoch_mjd2000, 9), tuple(sv)))
    seen: dict[tuple, str] = {}
    for label, epoch, sv in states:
        if (epoch, sv) in seen:
            probe.bad("identical duplicate objects (same epoch and state)", f"{seen[(epoch, sv)]} and {label}")
        seen[(epoch, sv)] = label
    check_json(situation_to_dict(situation), probe, "scenario JSON")
    probe.stage = stage


def check_outcome(outcome, probe: Probe) -> None:
    """Sanity of an engine Outcome and of the JSON ``spacenav simulate --json`` prints."""
    check_finite(outcome.conjunctions, "outcome.conjunctions", probe)
    for name in ("total_pc", "fuel_mps", "reward"):
        check_finite(getattr(outcome, name), f"outcome.{name}", probe)
    check_finite(dict(outcome.deviations), "outcome.deviations", probe)
    check_finite(dict(outcome.reward_components), "outcome.reward_components", probe)
    pcs = [c.pc for c in outcome.conjunctions] + [outcome.total_pc]
    if any(not (0.0 <= p <= 1.0) for p in pcs if math.isfinite(p)):
        probe.bad("Pc outside 0..1 in the outcome", [p for p in pcs if not 0.0 <= p <= 1.0][:3])
    for c in outcome.conjunctions:
        if c.miss_distance_m < 0 or c.relative_speed_mps < 0:
            probe.bad("negative miss distance or relative speed in the outcome",
                      (c.miss_distance_m, c.relative_speed_mps))
    check_json(outcome.to_json_dict(), probe, "simulate JSON")


def check_conjunction(c, probe: Probe) -> None:
    """Sanity of a CDM's Conjunction."""
    stage = probe.stage
    probe.stage = f"{stage}:sanity"
    check_finite(c, "conjunction", probe)
    _epoch_ok(c.tca_mjd2000, "conjunction.tca_mjd2000", probe)
    if c.miss_distance_m < 0:
        probe.bad("negative miss distance", c.miss_distance_m)
    if c.relative_speed_mps is not None and c.relative_speed_mps < 0:  # None: the CDM gives no RELATIVE_SPEED
        probe.bad("negative relative speed", c.relative_speed_mps)
    if c.cdm_pc is not None and math.isfinite(c.cdm_pc) and not 0.0 <= c.cdm_pc <= 1.0:
        probe.bad("CDM Pc outside 0..1", c.cdm_pc)
    hbr, _ = c.hbr_m(DEFAULT_HBR_M)
    _radius_ok(hbr, "conjunction.hbr_m", probe)
    for label, obj in (("primary", c.primary), ("secondary", c.secondary)):
        _state_ok(obj.r_eci_m, obj.v_eci_mps, f"conjunction.{label}", probe)
        _norad_ok(obj.norad, f"conjunction.{label}.norad", probe)
        _radius_ok(obj.exclusion_radius_m, f"conjunction.{label}.exclusion_radius_m", probe)
    if np.array_equal(c.primary.r_eci_m, c.secondary.r_eci_m) and np.array_equal(c.primary.v_eci_mps,
                                                                                   c.secondary.v_eci_mps):
        probe.bad("identical duplicate objects (primary and secondary have the same state)")
    probe.stage = stage


def check_assessment(a, probe: Probe) -> None:
    """Our Pc of a CDM: finite, in [0, 1], strict JSON as ``spacenav cdm --json`` prints it."""
    if not (math.isfinite(a.pc) and 0.0 <= a.pc <= 1.0):
        probe.bad("assess Pc not finite or outside 0..1", a.pc)
    _radius_ok(a.hbr_m, "assessment.hbr_m", probe)
    check_json(a.to_json_dict(), probe, "cdm JSON")


def check_plan(plan, probe: Probe) -> None:
    check_finite(plan, "plan", probe)
    for k, imp in enumerate(plan.impulses):
        _epoch_ok(imp.epoch_mjd2000, f"plan.impulses[{k}].epoch_mjd2000", probe)


def check_catalog(catalog, probe: Probe) -> None:
    """Sanity of a Catalog: ids, epochs, finite elements, positions at epoch (when SGP4 can propagate)."""
    stage = probe.stage
    probe.stage = f"{stage}:sanity"
    for name in ("epoch_mjd2000", "perigee_radius_m", "apogee_radius_m", "eccentricity"):
        check_finite(getattr(catalog, name), f"catalog.{name}", probe)
    for k, n in enumerate(catalog.norad.tolist()):
        _norad_ok(n, f"catalog.norad[{k}]", probe)
    for k, x in enumerate(catalog.epoch_mjd2000.tolist()):
        _epoch_ok(x, f"catalog.epoch_mjd2000[{k}]", probe)
    seen: dict[tuple, int] = {}
    for k, s in enumerate(catalog.satrecs):
        err, r, v = s.sgp4(s.jdsatepoch, s.jdsatepochF)
        if err == 0:
            _state_ok(np.array(r) * 1e3, np.array(v) * 1e3, f"catalog[{k}] at epoch", probe)
        elements = (int(catalog.norad[k]), s.jdsatepoch, s.jdsatepochF, s.no_kozai, s.ecco, s.inclo, s.nodeo,
                    s.argpo, s.mo, s.bstar)
        if elements in seen:
            probe.bad("identical duplicate objects (same id and elements)", (seen[elements], k))
        seen[elements] = k
    check_json({"norad": catalog.norad.tolist(), "names": catalog.names,
                "epoch_mjd2000": catalog.epoch_mjd2000.tolist()}, probe, "catalog JSON")
    probe.stage = stage


# ============================================================================= classification


def _pattern(message: str) -> str:
    """A message with its values blanked, so that one bug gives one class."""
    text = re.sub(r"'[^']*'|\"[^\"]*\"", "'…'", message.split("\n")[0])
    text = re.sub(r"/[\w./+-]+", "PATH", text)
    text = re.sub(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", "N", text)
    return text[:140]


def top_frame(tb) -> str:
    """The innermost frame of the traceback inside spacenav (else the innermost frame), as ``file:function``."""
    frames = traceback.extract_tb(tb)
    ours = [f for f in frames if "/spacenav/" in f.filename.replace("\\", "/") and "/tools/" not in f.filename]
    frame = (ours or frames or [None])[-1]
    if frame is None:
        return "?"
    short = frame.filename.replace("\\", "/").split("/spacenav/")[-1]
    return f"{short}:{frame.name}:{frame.lineno}"


def crash_key(err: BaseException, stage: str) -> tuple[str, str, str]:
    """(type, message pattern, location) of a crash."""
    return (type(err).__qualname__, _pattern(str(err)), f"{stage} @ {top_frame(err.__traceback__)}")


def garbage_key(problem: str, stage: str) -> tuple[str, str, str]:
    return ("garbage", problem.split(" [", 1)[0], stage)
