"""Catalog loading: CelesTrak OMM CSV/JSON/XML and TLE files, ids beyond Alpha-5, bad input.

The loaded element sets are checked against sgp4's own readers (``sgp4.omm`` and
``Satrec.twoline2rv``): same positions to 1e-9 km. Every broken input must raise
ScenarioError naming the file, the line (or record), the field and the value.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from sgp4 import omm
from sgp4.api import Satrec

from spacenav.catalog import (
    MAX_SGP4_SATNUM,
    Catalog,
    dumps_omm_csv,
    dumps_omm_xml,
    load_catalog,
    loads_catalog,
    write_omm_csv,
)
from spacenav.errors import ScenarioError, SpaceNavError

DATA = Path(__file__).parent / "data" / "catalog"
ROOT_FUZZ = Path(__file__).parent / "data" / "fuzz"
CSV_PATH = DATA / "celestrak_active_omm_2026-07-10.csv"
TLE_PATH = DATA / "stations.tle"
F9_PATH = DATA / "f9_upper_stage_62878_decay_2025-02.txt"
JD_TEST = 2461232.5  # 2026-07-11 00:00 UTC


@pytest.fixture(scope="module")
def real() -> Catalog:
    return load_catalog(CSV_PATH)


def _csv_rows(n: int | None = None) -> tuple[list[str], list[dict[str, str]]]:
    with open(CSV_PATH, newline="") as f:
        reader = csv.DictReader(f)
        rows = [r for _, r in zip(range(n or 10**9), reader, strict=False)]
        return list(reader.fieldnames), rows


def _write_csv(path: Path, header: list[str], rows: list[dict[str, str]]) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=header)
        w.writeheader()
        w.writerows(rows)
    return path


def _positions(sats: list[Satrec], at_epoch: bool = False) -> np.ndarray:
    """Positions (km) on 2026-07-11 06:00 UTC, or 0.1 day after each element epoch."""
    return np.array([s.sgp4(s.jdsatepoch, s.jdsatepochF + 0.1)[1] if at_epoch else s.sgp4(JD_TEST, 0.25)[1]
                     for s in sats])


def _fix_checksum(line: str) -> str:
    body = line[:68]
    return body + str(sum(int(c) if c.isdigit() else (1 if c == "-" else 0) for c in body) % 10)


# ----------------------------------------------------------------------------- good input


def test_data_files_are_the_documented_copies():
    text = (DATA / "PROVENANCE.md").read_text()
    for path in (CSV_PATH, TLE_PATH, F9_PATH):
        assert f"{hashlib.sha256(path.read_bytes()).hexdigest()}  {path.name}" in text


def test_real_omm_csv_matches_sgp4_reader(real):
    assert len(real) == 15985
    assert real.norad.dtype == np.int64 and len(real.names) == len(real.satrecs) == len(real)
    assert len(real.satrec_array) == len(real)
    i = real.index_of(25544)
    assert real.names[i] == "ISS (ZARYA)"
    # ISS: perigee ~410 km, apogee ~420 km altitude; epochs around 2026-07-10 (MJD2000 9687)
    assert 6.77e6 < real.perigee_radius_m[i] < real.apogee_radius_m[i] < 6.81e6
    assert 9600 < np.median(real.epoch_mjd2000) < 9700
    assert np.all(real.perigee_radius_m <= real.apogee_radius_m)
    with open(CSV_PATH) as f:
        ref = []
        for fields in omm.parse_csv(f):
            s = Satrec()
            omm.initialize(s, fields)
            ref.append(s)
    sample = slice(None, None, 37)
    assert np.abs(_positions(real.satrecs[sample]) - _positions(ref[sample])).max() < 1e-9  # km
    assert [s.satnum for s in ref] == real.norad.tolist()


def test_three_line_tle(real):
    cat = load_catalog(TLE_PATH)
    assert len(cat) == 90
    assert cat.names[0] == "ISS (ZARYA)" and cat.norad[0] == 25544
    lines = [x.rstrip() for x in TLE_PATH.read_text().splitlines() if x.strip()]
    ref = [Satrec.twoline2rv(lines[k + 1], lines[k + 2]) for k in range(0, len(lines), 3)]
    assert np.abs(_positions(cat.satrecs, True) - _positions(ref, True)).max() < 1e-9
    # epoch 17330.71460648: 2017 day 330.7146; 2017-01-01 is MJD2000 6210
    assert cat.epoch_mjd2000[0] == pytest.approx(6210 + 329.71460648, abs=1e-8)


def test_two_line_tle_and_space_track_names(tmp_path):
    lines = [x.rstrip() for x in TLE_PATH.read_text().splitlines() if x.strip()][:9]
    two = tmp_path / "two.txt"
    two.write_text("\n".join(x for k, x in enumerate(lines) if k % 3) + "\n")
    cat = load_catalog(two)
    assert cat.names == ["", "", ""] and cat.norad.tolist() == [25544, 37820, 41313]
    three = tmp_path / "three.3le"
    three.write_text("\n".join(("0 " + x.strip()) if k % 3 == 0 else x for k, x in enumerate(lines)) + "\n")
    assert load_catalog(three).names[:2] == ["ISS (ZARYA)", "TIANGONG 1"]


def test_omm_json_and_xml_equal_csv(tmp_path):
    header, rows = _csv_rows(40)
    csv_cat = load_catalog(_write_csv(tmp_path / "a.csv", header, rows))
    # CelesTrak JSON: numbers as numbers, names as strings
    js = [{k: (v if k in ("OBJECT_NAME", "OBJECT_ID", "EPOCH", "CLASSIFICATION_TYPE") else
               (int(v) if k in ("NORAD_CAT_ID", "EPHEMERIS_TYPE", "ELEMENT_SET_NO", "REV_AT_EPOCH") else float(v)))
           for k, v in r.items()} for r in rows]
    (tmp_path / "a.json").write_text(json.dumps(js, indent=1))
    (tmp_path / "a.xml").write_text(dumps_omm_xml(rows))
    for name in ("a.json", "a.xml"):
        cat = load_catalog(tmp_path / name)
        assert cat.norad.tolist() == csv_cat.norad.tolist() and cat.names == csv_cat.names
        assert np.abs(_positions(cat.satrecs) - _positions(csv_cat.satrecs)).max() < 1e-9
    # the XML agrees with sgp4's own OMM XML reader too
    ref = []
    for fields in omm.parse_xml(io.StringIO(dumps_omm_xml(rows))):
        s = Satrec()
        omm.initialize(s, fields)
        ref.append(s)
    assert np.abs(_positions(ref) - _positions(csv_cat.satrecs)).max() < 1e-9


def test_format_detected_from_content(tmp_path):
    header, rows = _csv_rows(3)
    (tmp_path / "gp.txt").write_text((_write_csv(tmp_path / "x.csv", header, rows)).read_text())
    (tmp_path / "gp.dat").write_text(dumps_omm_xml(rows))
    (tmp_path / "gp").write_text(TLE_PATH.read_text())
    assert len(load_catalog(tmp_path / "gp.txt")) == 3
    assert len(load_catalog(tmp_path / "gp.dat")) == 3
    assert len(load_catalog(tmp_path / "gp")) == 90


def test_norad_ids_beyond_alpha5(tmp_path):
    header, rows = _csv_rows(1)
    ids = [270000, 339999, 340000, 123456789]
    big = [dict(rows[0], NORAD_CAT_ID=str(n)) for n in ids]
    cat = load_catalog(_write_csv(tmp_path / "big.csv", header, big + rows))
    assert cat.norad.tolist() == [*ids, int(rows[0]["NORAD_CAT_ID"])]
    assert [s.satnum for s in cat.satrecs] == [270000, 339999, 0, 0, int(rows[0]["NORAD_CAT_ID"])]
    assert MAX_SGP4_SATNUM == 339999
    assert cat.index_of(123456789) == 3 and cat.index_of(340000) == 2
    # the id does not change the orbit
    pos = _positions(cat.satrecs)
    assert np.abs(pos - pos[-1]).max() == 0.0


def test_index_of_and_duplicates(real, tmp_path):
    with pytest.raises(ScenarioError, match=r"no object with this NORAD id.*") as e:
        real.index_of(99_999_999)
    assert "99999999" in str(e.value) and "norad" in str(e.value)
    with pytest.raises(ScenarioError, match="not an integer"):
        real.index_of("ISS")
    lines = F9_PATH.read_text().splitlines()
    with pytest.raises(ScenarioError, match=r"f9_upper.*:3, field 'NORAD_CAT_ID', value 62878: NORAD id occurs again"):
        load_catalog(F9_PATH)
    keep = load_catalog(F9_PATH, duplicates="keep")
    assert len(keep) == len(lines) // 2
    with pytest.raises(ScenarioError, match="25 element sets of this object"):
        keep.index_of(62878)
    latest = load_catalog(F9_PATH, duplicates="latest")
    assert len(latest) == 1 and latest.epoch_mjd2000[0] == keep.epoch_mjd2000.max()
    sub = real.subset([real.index_of(25544), 0])
    assert sub.norad.tolist() == [25544, real.norad[0]]
    both = sub.concatenate(sub)
    assert len(both) == 4


# ----------------------------------------------------------------------------- bad input


def _expect(path: Path, *parts: str) -> ScenarioError:
    with pytest.raises(ScenarioError) as e:
        load_catalog(path)
    msg = str(e.value)
    assert isinstance(e.value, SpaceNavError) and isinstance(e.value, ValueError)
    for p in parts:
        assert p in msg, f"{p!r} not in {msg!r}"
    return e.value


@pytest.mark.parametrize(("column", "value", "reason"), [
    ("MEAN_MOTION", "fifteen", "is not a number"),
    ("MEAN_MOTION", "", "is empty"),
    ("MEAN_MOTION", "-15.5", "must be positive"),
    ("ECCENTRICITY", "1.2", "must be in [0, 1)"),
    ("INCLINATION", "190", "must be in [0, 180]"),
    ("BSTAR", "nan", "is not a number"),
    ("EPOCH", "2026-13-40T00:00:00", "is not an ISO-8601"),
    ("NORAD_CAT_ID", "25544.5", "is not an integer"),
    ("EPHEMERIS_TYPE", "4", "SGP4-XP"),
])
def test_bad_csv_value(tmp_path, column, value, reason):
    header, rows = _csv_rows(4)
    rows[2] = dict(rows[2], **{column: value})
    err = _expect(_write_csv(tmp_path / "bad.csv", header, rows), "bad.csv:4", f"field '{column}'", repr(value),
                  reason)
    assert err.field == column and err.value == value


def test_bad_csv_structure(tmp_path):
    header, rows = _csv_rows(3)
    _write_csv(tmp_path / "nocol.csv", [h for h in header if h != "BSTAR"],
               [{k: v for k, v in r.items() if k != "BSTAR"} for r in rows])
    _expect(tmp_path / "nocol.csv", "nocol.csv:1", "field 'BSTAR'", "column is missing")
    text = _write_csv(tmp_path / "short.csv", header, rows).read_text().splitlines()
    text[2] = text[2].rsplit(",", 2)[0]
    (tmp_path / "short.csv").write_text("\n".join(text) + "\n")
    _expect(tmp_path / "short.csv", "short.csv:3", "row has 15 fields but the header has 17")
    (tmp_path / "empty.csv").write_text("")
    _expect(tmp_path / "empty.csv", "empty.csv", "empty file")
    _expect(tmp_path / "missing.csv", "missing.csv", "cannot read file")


def test_bad_json(tmp_path):
    _, rows = _csv_rows(3)
    js = [dict(r) for r in rows]
    js[1]["MEAN_MOTION"] = "x15"
    (tmp_path / "bad.json").write_text(json.dumps(js))
    _expect(tmp_path / "bad.json", "bad.json (record 2)", "field 'MEAN_MOTION'", "'x15'", "is not a number")
    del js[1]["MEAN_MOTION"]
    (tmp_path / "bad.json").write_text(json.dumps(js))
    _expect(tmp_path / "bad.json", "(record 2)", "field 'MEAN_MOTION'", "is missing")
    (tmp_path / "syntax.json").write_text('[\n{"EPOCH": "2026-07-10T00:00:00",\n "MEAN_MOTION": 15.5,,}\n]')
    _expect(tmp_path / "syntax.json", "syntax.json:3", "not valid JSON")


def test_bad_xml(tmp_path):
    _, rows = _csv_rows(3)
    rows[1] = dict(rows[1], MEAN_MOTION="15.5x")
    text = dumps_omm_xml(rows)
    line = next(k for k, x in enumerate(text.splitlines(), start=1) if "15.5x" in x)
    (tmp_path / "bad.xml").write_text(text)
    _expect(tmp_path / "bad.xml", f"bad.xml:{line} (OMM #2)", "field 'MEAN_MOTION'", "'15.5x'")
    (tmp_path / "frame.xml").write_text(dumps_omm_xml(rows[:1]).replace("<REF_FRAME>TEME", "<REF_FRAME>GCRF"))
    _expect(tmp_path / "frame.xml", "frame.xml:", "field 'REF_FRAME'", "'GCRF'", "must be TEME")
    (tmp_path / "broken.xml").write_text(dumps_omm_xml(rows[:1]).replace("</meanElements>", "</meanElement>"))
    _expect(tmp_path / "broken.xml", "broken.xml:", "not well-formed XML")


def _tle_lines() -> list[str]:
    return [x.rstrip() for x in TLE_PATH.read_text().splitlines() if x.strip()]


@pytest.mark.parametrize(("edit", "where", "parts"), [
    # one digit of the inclination changed: the checksum no longer matches
    (lambda ls: ls.__setitem__(5, ls[5][:9] + "3" + ls[5][10:]), 6, ("field 'checksum'", "bad checksum")),
    # a character lost: wrong length
    (lambda ls: ls.__setitem__(4, ls[4][:30] + ls[4][31:]), 5, ("field 'line 1'", "69 characters, it has 68")),
    # a non-numeric mean motion with a consistent checksum
    (lambda ls: ls.__setitem__(5, _fix_checksum(ls[5][:52] + "15.9x821351" + ls[5][63:])), 6,
     ("field 'MEAN_MOTION'", "'15.9x821351'", "columns 53-63")),
    (lambda ls: ls.__setitem__(5, _fix_checksum(ls[5][:2] + "37821" + ls[5][7:])), 6,
     ("field 'NORAD_CAT_ID'", "satellite number '37820'")),
    (lambda ls: ls.__delitem__(5), 6, ("field 'line 2'", "'AGGIESAT 4'", "TLE line 1 is not followed by a line 2")),
    (lambda ls: ls.__delitem__(4), 5, ("a name line must be followed by TLE line 1",)),
])
def test_bad_tle(tmp_path, edit, where, parts):
    lines = _tle_lines()[:9]
    edit(lines)
    (tmp_path / "bad.tle").write_text("\n".join(lines) + "\n")
    _expect(tmp_path / "bad.tle", f"bad.tle:{where}", *parts)


def test_bad_tle_line2_first(tmp_path):
    lines = _tle_lines()[:3]
    (tmp_path / "bad.tle").write_text("\n".join([lines[2], lines[1]]) + "\n")
    _expect(tmp_path / "bad.tle", "bad.tle:1", "TLE line 2 without a line 1")


# ----------------------------------------------------------------------------- hostile catalogs (issue 15)

@pytest.mark.parametrize(("column", "value", "reason"), [
    ("EPOCH", "1800-01-01T00:00:00", "between 1957-01-01 and 2100-01-01"),
    ("EPOCH", "3000-01-01T00:00:00", "between 1957-01-01 and 2100-01-01"),
    ("NORAD_CAT_ID", str(2**63), "between 1 and 999,999,999"),
    ("NORAD_CAT_ID", "9" * 5000, "between 1 and 999,999,999"),
    ("MEAN_MOTION", "0.0001", "semi-major axis"),
    ("MEAN_MOTION", "1" + "0" * 5000, "is not finite"),
])
def test_csv_values_outside_the_accepted_ranges(tmp_path, column, value, reason):
    """Before: epochs of 1800/3000 were screened, a NORAD id >= 2**63 raised OverflowError, 5000 digits
    ValueError ('Exceeds the limit'); now each is the one-line error naming the record and field."""
    header, rows = _csv_rows(3)
    rows[1] = dict(rows[1], **{column: value})
    err = _expect(_write_csv(tmp_path / "bad.csv", header, rows), "bad.csv:3", f"field '{column}'", reason)
    assert "\n" not in str(err) and len(str(err)) < 600


def test_json_catalog_with_huge_integers_or_deep_nesting(tmp_path):
    _, rows = _csv_rows(2)
    js = [dict(r) for r in rows]
    js[0]["NORAD_CAT_ID"] = 2**70
    (tmp_path / "big.json").write_text(json.dumps(js))
    _expect(tmp_path / "big.json", "(record 1)", "field 'NORAD_CAT_ID'", "between 1 and 999,999,999")
    (tmp_path / "digits.json").write_text('[{"NORAD_CAT_ID": ' + "1" * 5000 + "}]")
    _expect(tmp_path / "digits.json", "not valid JSON")
    (tmp_path / "deep.json").write_text("[" * 100_000 + "]" * 100_000)
    _expect(tmp_path / "deep.json", "nested too deeply")


def test_a_nul_byte_in_a_tle_column_is_a_clear_error(tmp_path):
    lines = _tle_lines()[:3]
    lines[1] = lines[1][:20] + "\x00" + lines[1][21:]
    (tmp_path / "nul.tle").write_text("\n".join(lines) + "\n")
    _expect(tmp_path / "nul.tle", "nul.tle:2", "non-printable character in column 21")


def test_elements_that_are_no_orbit_at_their_epoch_are_refused(tmp_path):
    """Fuzzing found: MEAN_MOTION 1e-300 divided by zero (its square underflows), BSTAR 1e308 gave a NaN
    SGP4 state with error code 0, a TLE day of year past 366 an epoch in 2101, and OMM JSON records
    took duplicate keys. Each is now the one-line error naming the record."""
    header, rows = _csv_rows(3)
    for column, value, words in (("MEAN_MOTION", "1e-300", "semi-major axis of inf"),
                                 ("BSTAR", "1e308", "SGP4 gives no state")):
        bad = [dict(r) for r in rows]
        bad[1][column] = value
        _expect(_write_csv(tmp_path / f"{column}.csv", header, bad), f"{column}.csv:3", words)
    lines = _tle_lines()[:3]
    lines[1] = _fix_checksum(lines[1][:20] + "000000031000" + lines[1][32:])
    (tmp_path / "day.tle").write_text("\n".join(lines) + "\n")
    _expect(tmp_path / "day.tle", "day.tle:2", "epoch must lie between 1957-01-01 and 2100-01-01")
    (tmp_path / "dup.json").write_text(json.dumps([dict(rows[0])])[:-2] + ', "MEAN_MOTION": 15.0}]')
    _expect(tmp_path / "dup.json", "duplicate key", "MEAN_MOTION")


# ----------------------------------------------------------------------------- text forms


def _same_catalog(a: Catalog, b: Catalog, *, written: bool = False) -> None:
    """The same objects; ``written``: ``b`` read back from omm_record's keywords (the epoch to the
    microsecond, positions to a few millimetres), else exactly."""
    assert a.norad.tolist() == b.norad.tolist() and a.names == b.names
    np.testing.assert_allclose(a.epoch_mjd2000, b.epoch_mjd2000, rtol=0, atol=1e-10 if written else 0)
    gap_km = np.abs(_positions(a.satrecs, at_epoch=True) - _positions(b.satrecs, at_epoch=True)).max()
    assert gap_km < (1e-5 if written else 1e-12), gap_km


def test_loads_catalog_is_load_catalog_of_the_text_or_bytes(tmp_path):
    header, rows = _csv_rows(30)
    csv_path = _write_csv(tmp_path / "a.csv", header, rows)
    xml_path = tmp_path / "a.xml"
    xml_path.write_text(dumps_omm_xml(rows))
    for path in (TLE_PATH, csv_path, xml_path):
        expected = load_catalog(path)
        assert expected.source == str(path)
        text, raw = path.read_text(), path.read_bytes()
        for given in (text, raw, "\ufeff" + text, b"\xef\xbb\xbf" + raw):
            got = loads_catalog(given, str(path))
            _same_catalog(got, expected)
            assert got.source == str(path)
        assert loads_catalog(path.read_bytes(), "upload").source == "upload"  # the format from the content then
        _same_catalog(loads_catalog(path.read_text(), "upload"), expected)
    assert len(loads_catalog(F9_PATH.read_text(), F9_PATH.name, duplicates="latest")) == len(
        load_catalog(F9_PATH, duplicates="latest")) == 1
    _same_catalog(loads_catalog(TLE_PATH.read_text(), "x.csv", fmt="tle"), load_catalog(TLE_PATH))


def test_loads_catalog_errors_name_the_source(tmp_path):
    lines = _tle_lines()[:9]
    lines[5] = lines[5][:9] + "3" + lines[5][10:]  # a changed digit: the checksum no longer matches
    text = "\n".join(lines) + "\n"
    with pytest.raises(ScenarioError) as err:
        loads_catalog(text, "mine.tle")
    assert str(err.value).startswith("mine.tle:6, field 'checksum'")
    (tmp_path / "mine.tle").write_text(text)
    _expect(tmp_path / "mine.tle", f"{tmp_path / 'mine.tle'}:6, field 'checksum'")
    with pytest.raises(ScenarioError, match=r"^mine\.tle: not a UTF-8 text file \(byte 2\)$"):
        loads_catalog(b"1 \xff", "mine.tle")
    (tmp_path / "latin.tle").write_bytes(b"1 \xff")
    _expect(tmp_path / "latin.tle", f"{tmp_path / 'latin.tle'}: not a UTF-8 text file (byte 2)")
    with pytest.raises(ScenarioError, match=r"^mine\.txt:3, field 'NORAD_CAT_ID', value 62878: NORAD id occurs again "
                                            r"\(first at mine\.txt:1\)"):
        loads_catalog(F9_PATH.read_bytes(), "mine.txt")
    with pytest.raises(ScenarioError, match=r"^mine\.txt, field 'dup', value 'newest'"):
        loads_catalog(F9_PATH.read_bytes(), "mine.txt", duplicates="newest", option="dup")


def test_dumps_omm_csv_is_what_write_omm_csv_writes(tmp_path):
    cat = load_catalog(TLE_PATH)
    text = dumps_omm_csv(cat)
    path = write_omm_csv(cat, tmp_path / "omm.csv")
    assert path.read_bytes() == text.encode()
    assert text.splitlines()[0].startswith("OBJECT_NAME,NORAD_CAT_ID,EPOCH,")
    _same_catalog(loads_catalog(text, "omm.csv"), cat, written=True)
    _same_catalog(load_catalog(path), cat, written=True)


def test_dumps_omm_xml_of_a_catalog_reads_back(tmp_path):
    """One OMM XML writer (CelesTrak's layout) for the library, the tests and tools/fuzz.py's seeds;
    a catalog's objects are written as omm_record gives them, names escaped."""
    cat = load_catalog(TLE_PATH).subset(range(12))
    names = ["A & B <1>", *cat.names[1:]]
    cat = Catalog.from_satrecs(cat.satrecs, cat.norad, names, source=cat.source)
    text = dumps_omm_xml(cat)
    assert "<OBJECT_NAME>A &amp; B &lt;1&gt;</OBJECT_NAME>" in text and "<OBJECT_ID>" not in text
    back = loads_catalog(text, "omm.xml")
    _same_catalog(back, cat, written=True)
    assert back.names[0] == "A & B <1>"
    (tmp_path / "omm.xml").write_text(text)
    _same_catalog(load_catalog(tmp_path / "omm.xml"), back)
    assert (ROOT_FUZZ / "omm_small.xml").read_text() == dumps_omm_xml(_csv_rows(20)[1])  # tools/fuzz.py --make-seeds
