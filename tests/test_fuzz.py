"""Property-based fuzzing of every input reader (issue 15, item 3).

The property, for every reader: a file (mutated seed, or one built from arbitrary values) is either
refused with a :class:`~spacenav.errors.SpaceNavError`, or accepted as a *sane* object — finite numbers,
epochs in 1957..2100, positions 6,300..400,000 km, speeds up to 12 km/s, radii 0..1000 m, Pc threshold
at least 1e-15, NORAD ids 1..999,999,999, no negative miss distance or relative speed, no identical
duplicate objects, a CDM's Pc finite in [0, 1] — whose JSON (what the command line prints) is strict.
Any other exception is a failure.

Readers covered: scenarios (``read_scenario`` for .toml / .json, ``loads_toml`` / ``loads_json``, the
original's ``.env``), plans (``read_plan``: JSON, CSV, action tables), CDMs (``read_cdm`` / ``parse_cdm``
in KVN and XML, then ``assess`` and ``situation_from_cdms``), catalogs (``load_catalog``: OMM CSV,
JSON, XML, TLE) and web uploads (``situation_from_files``).

The seeds, mutation operators and sanity rules are those of the fuzzer, ``tools/fuzz_mutations.py``
(loaded by path: ``tools/`` is not a package). Hypothesis runs derandomized and without a database,
so the examples, and a failure's minimal example, are the same on every run.
"""

from __future__ import annotations

import contextlib
import copy
import importlib.util
import json
import random
import signal
import sys
import tempfile
import warnings
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from spacenav.errors import SpaceNavError

ROOT = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location("fuzz_mutations", ROOT / "tools" / "fuzz_mutations.py")
fm = importlib.util.module_from_spec(_SPEC)
sys.modules.setdefault("fuzz_mutations", fm)
_SPEC.loader.exec_module(fm)

SEEDS = fm.load_seeds()


def _settings(n: int):
    return settings(max_examples=n, deadline=None, database=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


# ----------------------------------------------------------------------------- the property

#: an input that takes longer than this (s) hangs the reader (the readers take milliseconds)
HANG_S = 3.0


class HangError(AssertionError):
    """The reader did not answer within HANG_S seconds."""


@contextlib.contextmanager
def time_limit(seconds: float = HANG_S):
    """Fail (``HangError``) when the block takes longer than ``seconds`` (SIGALRM; the regex engine and Python
    code check it, so a catastrophic backtracking stops too)."""
    def expire(signum, frame):
        raise HangError(f"no answer within {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)



def assert_sane_or_refused(fmt: str, name: str, data: bytes, *, scenario: str | None = None,
                           extra: tuple[tuple[str, bytes], ...] = ()) -> None:
    """Run the reader of ``fmt`` (and assess / situation_from_cdms for CDMs) on ``data``; the input must be
    refused with a SpaceNavError or give a sane result. Any other exception propagates (a failure)."""
    probe = fm.Probe()
    with tempfile.TemporaryDirectory(prefix="spacenav-fuzz-") as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(SpaceNavError), time_limit():
            fm.run_target(fmt, name, data, Path(tmp), probe, scenario=scenario, evaluate=False, extra_uploads=extra)
    assert not probe.problems, f"accepted but not sane ({probe.stages[0]}): " + "; ".join(probe.problems[:4])


def _mutations():
    """One to three (operator, rng seed) pairs: shrinking drops operators and lowers the seeds."""
    return st.lists(st.tuples(st.sampled_from(fm.MUTATOR_NAMES), st.integers(0, 2**32 - 1)), min_size=1, max_size=3)


def _mutated(seed, fmt: str, mutations) -> bytes:
    data = seed.data
    for name, n in mutations:
        data = fm.mutate(random.Random(n), data, fmt, [name])
    return data


def _ids(seeds) -> list[str]:
    return [f"{k}-{s.name}" for k, s in enumerate(seeds)]


# ----------------------------------------------------------------------------- every seed as it is

ALL_SEEDS = [s for fmt in fm.FORMATS for s in SEEDS[fmt]]


@pytest.mark.parametrize("seed", ALL_SEEDS, ids=[f"{s.fmt}-{k}-{s.name}" for k, s in enumerate(ALL_SEEDS)])
def test_seed_is_sane(seed):
    """The unmutated seeds (real files) are accepted and sane, or refused with a SpaceNavError."""
    assert_sane_or_refused(seed.fmt, seed.name, seed.data, scenario=seed.scenario)


# ----------------------------------------------------------------------------- mutated seeds, per reader

ENV_SEEDS = [s for s in SEEDS["env"] if s.name in ("collision.env", "complex.env", "test.env",
                                                   "generated_collision_5_debris.env")]
PLAN_SEEDS = [SEEDS["plan"][k] for k in (0, 1, 2, 5)]
UPLOAD_SEEDS = [s for s in SEEDS["upload"] if s.name in (
    "five_debris.toml", "sun_synchronous_covariance.json", "collision.env", "cara_AlfanoTestCase01.cdm",
    "orekit_ION_SCV8_vs_STARLINK_1233.txt", "orekit_CDMExample2_cdm.xml")]


def _mutation_test(fmt: str, seeds, n: int):
    @pytest.mark.parametrize("seed", seeds, ids=_ids(seeds))
    @_settings(n)
    @given(mutations=_mutations())
    def test(seed, mutations):
        assert_sane_or_refused(fmt, seed.name, _mutated(seed, fmt, mutations), scenario=seed.scenario)

    test.__doc__ = f"Mutated {fmt} seeds: refused with a SpaceNavError or read as a sane object."
    return test


test_toml_scenario_mutated = _mutation_test("toml", SEEDS["toml"], 80)
test_json_scenario_mutated = _mutation_test("json", SEEDS["json"], 80)
test_env_scenario_mutated = _mutation_test("env", ENV_SEEDS, 60)
test_plan_mutated = _mutation_test("plan", PLAN_SEEDS, 60)
test_cdm_kvn_mutated = _mutation_test("cdm-kvn", SEEDS["cdm-kvn"], 50)
test_cdm_xml_mutated = _mutation_test("cdm-xml", SEEDS["cdm-xml"], 50)
test_omm_csv_mutated = _mutation_test("omm-csv", SEEDS["omm-csv"], 120)
test_omm_json_mutated = _mutation_test("omm-json", SEEDS["omm-json"], 120)
test_omm_xml_mutated = _mutation_test("omm-xml", SEEDS["omm-xml"], 120)
test_tle_mutated = _mutation_test("tle", SEEDS["tle"], 80)


@pytest.mark.parametrize("seed", UPLOAD_SEEDS, ids=_ids(UPLOAD_SEEDS))
@_settings(60)
@given(mutations=_mutations(), second=st.booleans())
def test_upload_mutated(seed, mutations, second):
    """situation_from_files (the web upload) of a mutated scenario or CDM, with the unmutated CDM as a second
    file sometimes: refused with a SpaceNavError or a sane situation."""
    inner = {".toml": "toml", ".json": "json", ".env": "env", ".xml": "cdm-xml"}.get(Path(seed.name).suffix, "cdm-kvn")
    extra = (("second" + Path(seed.name).suffix, seed.data),) if second and inner.startswith("cdm") else ()
    assert_sane_or_refused("upload", seed.name, _mutated(seed, inner, mutations), extra=extra)


# ----------------------------------------------------------------------------- structured values

#: numbers and non-numbers a field may be given
VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(),
    st.sampled_from([10**5000, -(10**5000), 2**63, -(2**63) - 1, 2**64, 0, -1, 10**9, 1e-320, -0.0, 1e308, -1e308]),
    st.booleans(),
    st.none(),
    st.text(max_size=6),
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
)
#: number literals that Python's JSON / TOML readers turn into inf, 0 or -0
RAW_LITERALS = ("1e309", "-1e309", "1e-400", "-0", "-0.0", "1E+999")

SCENARIO_TREES = {s.name: json.loads(s.data) for s in SEEDS["json"]}
SCENARIO_LEAVES = [(name, path) for name, tree in SCENARIO_TREES.items() for path in fm._leaves(tree) if path]


def _big_ints():
    """Python's default limit on integer digits, lifted while writing (a file may hold any number of digits)."""
    class Lift:
        def __enter__(self):
            self.old = sys.get_int_max_str_digits()
            sys.set_int_max_str_digits(0)

        def __exit__(self, *exc):
            sys.set_int_max_str_digits(self.old)
    return Lift()


@_settings(300)
@given(leaf=st.sampled_from(SCENARIO_LEAVES), value=VALUES, raw=st.none() | st.sampled_from(RAW_LITERALS),
       as_toml=st.booleans())
def test_scenario_with_any_value(leaf, value, raw, as_toml):
    """loads_toml / loads_json of a scenario with one field set to any value (NaN, inf, huge integers, a string,
    a list...): a SpaceNavError or a sane situation."""
    import tomli_w

    from spacenav.io.scenario import loads_json, loads_toml

    name, path = leaf
    tree = copy.deepcopy(SCENARIO_TREES[name])
    fm._get(tree, path[:-1])[path[-1]] = "__RAW__" if raw else value
    with _big_ints():
        if as_toml:
            try:
                text = tomli_w.dumps(fm._toml_ready(tree))
            except (TypeError, ValueError):  # a value TOML cannot hold
                return
        else:
            text = json.dumps(tree, allow_nan=True)
    text = text.replace('"__RAW__"', raw or "")
    probe = fm.Probe()
    try:
        with time_limit():
            situation = loads_toml(text, source="s.toml") if as_toml else loads_json(text, source="s.json")
    except SpaceNavError:
        return
    fm.check_situation(situation, probe)
    assert not probe.problems, "; ".join(probe.problems[:4])


CDM_NUMBER_LINES = [(s.name, k) for s in SEEDS["cdm-kvn"] for k, line in enumerate(s.data.decode().splitlines())
                    if fm._KEY_VALUE.match(line) and fm._NUMBER.search(line.split("=", 1)[-1])]


def _cdm_number(x) -> str:
    return repr(x) if isinstance(x, float) else str(x)


@_settings(300)
@given(line=st.sampled_from(CDM_NUMBER_LINES),
       value=st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(_cdm_number), st.integers().map(str),
                       st.sampled_from(["1e309", fm.HUGE_INT, str(2**63), "-0", "1e-320", "", "1.2.3", "NaN"])))
def test_cdm_with_any_number(line, value):
    """parse_cdm of a KVN CDM with one numeric keyword set to any number, then assess and situation_from_cdms:
    a SpaceNavError or a sane conjunction with a finite Pc in [0, 1]."""
    from spacenav.io.cdm import parse_cdm

    name, k = line
    lines = next(s for s in SEEDS["cdm-kvn"] if s.name == name).data.decode().splitlines()
    m = fm._KEY_VALUE.match(lines[k])
    key = m.group(1)
    unit = m.group(3) if "[" in m.group(3) else ""
    lines[k] = f"{key}{value} {unit.strip()}".rstrip()
    probe = fm.Probe()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(SpaceNavError), time_limit():
            conjunction = parse_cdm("\n".join(lines) + "\n", source=name)
            probe.accepted = True
            fm.cdm_followups([conjunction], probe)
    assert not probe.problems, "; ".join(probe.problems[:4])


OMM_KEYS = sorted(json.loads(SEEDS["omm-json"][0].data)[0])


@_settings(300)
@given(record=st.integers(0, 19), key=st.sampled_from(OMM_KEYS), value=VALUES | st.sampled_from(
    ["1957-01-01T00:00:00", "1800-01-01T00:00:00", "3000-01-01T00:00:00", "2026-07-10T03:44:00+05:00", "2026-366"]))
def test_omm_json_with_any_value(record, key, value):
    """load_catalog of an OMM JSON catalog with one keyword of one record set to any value: a SpaceNavError or
    a sane catalog."""
    records = json.loads(SEEDS["omm-json"][0].data)
    records[record][key] = value
    with _big_ints():
        data = json.dumps(records, allow_nan=True).encode()
    assert_sane_or_refused("omm-json", "omm.json", data)


TLE_FIELDS = sorted(fm._TLE_FIELDS)


@_settings(200)
@given(field=st.sampled_from(TLE_FIELDS), text=st.data())
def test_tle_with_any_field(field, text):
    """load_catalog of a TLE file with one field set to any text of its width (checksum repaired)."""
    number, a, b = field
    value = text.draw(st.text(alphabet="0123456789.+- eE", min_size=b - a + 1, max_size=b - a + 1))
    seed = SEEDS["tle"][0]
    data = fm._tle_field(random.Random(0), seed.data, number, (a, b), value)
    assert_sane_or_refused("tle", seed.name, data)


PLAN_NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(),
                         st.sampled_from([10**5000, 2**63, 6600.5, 6601.0, -0.0, 1e308]))


@_settings(200)
@given(epoch=PLAN_NUMBERS, dv=st.lists(PLAN_NUMBERS, min_size=3, max_size=3), as_csv=st.booleans(),
       frame=st.sampled_from(["dv_rtn_mps", "dv_eci_mps"]))
def test_plan_with_any_numbers(epoch, dv, as_csv, frame):
    """read_plan of a one-impulse JSON or CSV plan with any numbers, for examples/five_debris.toml."""
    with _big_ints():
        if as_csv:
            columns = "dv_r_mps,dv_t_mps,dv_n_mps" if frame == "dv_rtn_mps" else "dv_x_mps,dv_y_mps,dv_z_mps"
            data = f"epoch_mjd2000,{columns}\n{','.join(repr(x) for x in [epoch, *dv])}\n".encode()
        else:
            data = json.dumps([{"epoch_mjd2000": epoch, frame: dv}], allow_nan=True).encode()
    assert_sane_or_refused("plan", "p.csv" if as_csv else "p.json", data, scenario="examples/five_debris.toml")
