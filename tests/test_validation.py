"""Bad input gives a SpaceNavError (a ValueError) naming the file, the field and the value."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from spacenav.engine import Environment
from spacenav.errors import PlanError, ScenarioError, SpaceNavError
from spacenav.io.original import read_env
from spacenav.io.plans import read_plan
from spacenav.io.scenario import read_scenario
from spacenav.model import (
    CartesianState,
    Impulse,
    KeplerianElements,
    ManeuverPlan,
    ModelSettings,
    Requirements,
    Situation,
    SpaceObject,
    Uncertainty,
)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sun_synchronous_covariance.toml"


def _edit(tmp_path, old: str, new: str, name: str = "bad.toml") -> Path:
    text = EXAMPLE.read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


CASES = [
    # (old text, new text, field, value shown, words)
    ("e = 0.0012", "e = 1.2", "protected.elements.e", "1.2", "eccentricity"),
    ("e = 0.0012", "e = nan", "protected.elements.e", "nan", "finite"),
    ("a = 6878137.0", "a = inf", "protected.elements.a", "inf", "finite"),
    ('radius_m = 0.5', 'radius_m = -0.5', "objects[0].radius_m", "-0.5", "between 0 and 1000 m"),
    ("[1200.0, 90000.0, 0.0]", "[1300.0, 90000.0, 0.0]", "objects[0].uncertainty.covariance[", "1200.0", "symmetric"),
    ('name = "DEBRIS-B"\n', 'nam = "DEBRIS-B"\n', "objects[1].nam", "DEBRIS-B", "unknown field"),
    ("epoch_mjd2000 = 9500.61\n", "\n", "objects[1].epoch_mjd2000", None, "missing"),
    ('pc_method = "foster"', 'pc_method = "fostr"', "model.pc_method", "fostr", "unknown pc method"),
    ("end_mjd2000 = 9501.0", "end_mjd2000 = 9499.0", "end_mjd2000", "9499.0", "after it starts"),
    ("sigma_rtn_m = [30.0, 120.0, 20.0]", "sigma_rtn_m = [30.0, -120.0, 20.0]",
     "protected.uncertainty.sigma_rtn_m[1]", "-120.0", "must be in [0,"),
    ("fuel = 1.0\n", "fuel = -1.0\n", "requirements.thresholds.fuel", "-1.0", "positive"),
    ("argp = 0.01\n", "argp = 0.01\nperiod = 3.0\n", "requirements.thresholds.period", "3.0",
     "unknown reward component"),
    ("maneuver_window_mjd2000 = [9500.0, 9500.9]", "maneuver_window_mjd2000 = [9500.0, 9502.0]",
     "requirements.maneuver_window_mjd2000", "9502.0", "inside the interval"),
]


@pytest.mark.parametrize(("old", "new", "field", "value", "words"), CASES, ids=[c[2] for c in CASES])
def test_bad_scenario_fields(tmp_path, old, new, field, value, words):
    path = _edit(tmp_path, old, new)
    with pytest.raises(SpaceNavError) as info:
        read_scenario(path)
    err = info.value
    assert isinstance(err, ValueError)
    msg = str(err)
    assert str(path) in msg
    assert field in msg
    if value is not None:
        assert value in msg
    assert words.lower() in msg.lower()
    assert "\n" not in msg


def test_invalid_toml_syntax(tmp_path):
    path = _edit(tmp_path, "[model]", "[model")
    with pytest.raises(SpaceNavError, match="not valid TOML"):
        read_scenario(path)


def test_hyperbolic_cartesian_state():
    with pytest.raises(ScenarioError, match=r"v_mps.*elliptic"):
        Situation(SpaceObject("P", 0.0, CartesianState((7e6, 0, 0), (0, 11000.0, 0))), (), 0.0, 1.0)


def test_object_values_are_checked_when_built():
    with pytest.raises(ScenarioError, match="eccentricity"):
        KeplerianElements(7e6, 1.0, 0, 0, 0, 0)
    with pytest.raises(ScenarioError, match="radius_m"):
        SpaceObject("X", 0.0, KeplerianElements(7e6, 0.0, 0, 0, 0, 0), radius_m=-1)
    with pytest.raises(ScenarioError, match="finite"):
        SpaceObject("X", math.nan, KeplerianElements(7e6, 0.0, 0, 0, 0, 0))
    with pytest.raises(ScenarioError, match="symmetric"):
        Uncertainty(covariance=[[1, 2, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ScenarioError, match="exactly one"):
        Uncertainty()
    with pytest.raises(ScenarioError, match="name of a propagator"):
        ModelSettings(propagator=5)
    with pytest.raises(ScenarioError, match="unknown reward component"):
        Requirements(thresholds={"pcc": 1e-4})


def test_plugin_names_are_checked_where_they_are_looked_up():
    """ModelSettings holds names; the engine looks them up in their registries and a miss names the
    field, the known names and the closest one (Gymnasium's "did you mean")."""
    sit = read_scenario(EXAMPLE)
    for field, bad, hint in (("propagator", "sgp5", "sgp4"), ("pc_method", "fostr", "foster"),
                             ("reward", "treshold", "threshold")):
        with pytest.raises(SpaceNavError) as info:
            Environment(sit.with_model(**{field: bad}))
        assert info.value.field == field and info.value.value == bad
        assert f"did you mean '{hint}'?" in str(info.value)
    with pytest.raises(SpaceNavError) as info:
        Environment(sit.with_model(pc_method="zzzz"))
    assert "did you mean" not in str(info.value) and "known: " in str(info.value)


def test_impulse_outside_interval(tmp_path):
    sit = read_scenario(EXAMPLE)
    env = Environment(sit)
    plan = ManeuverPlan((Impulse(9502.0, (0, 0.1, 0)),))
    with pytest.raises(PlanError, match=r"impulses\[0\]\.epoch_mjd2000.*9502"):
        plan.check(sit)
    with pytest.raises(PlanError, match="outside the situation interval"):
        env.evaluate(plan)
    path = tmp_path / "plan.json"
    path.write_text('[{"epoch_mjd2000": 9502.0, "dv_rtn_mps": [0, 0.1, 0]}]')
    with pytest.raises(PlanError) as info:
        read_plan(path, env).check(sit, source=str(path))
    assert str(path) in str(info.value)


@pytest.mark.parametrize(("text", "field"), [
    ('[{"epoch_mjd2000": 9500.1}]', "dv_rtn_mps"),
    ('[{"epoch_mjd2000": 9500.1, "dv_rtn_mps": [0, 1]}]', "[0].dv_rtn_mps"),
    ('[{"epoch_mjd2000": "soon", "dv_rtn_mps": [0, 1, 0]}]', "[0].epoch_mjd2000"),
    ('[{"epoch_mjd2000": 9500.1, "dv_rtn_mps": [0, 1, 0], "burn": 1}]', "[0].burn"),
    ('[{"epoch_mjd2000": 9500.2, "dv_rtn_mps": [0, 1, 0]}, {"epoch_mjd2000": 9500.1, "dv_rtn_mps": [0, 1, 0]}]',
     "impulses[1].epoch_mjd2000"),
    ('{"epoch": 1', "JSON"),
])
def test_bad_plan_files(tmp_path, text, field):
    path = tmp_path / "plan.json"
    path.write_text(text)
    with pytest.raises(SpaceNavError) as info:
        read_plan(path)
    assert str(path) in str(info.value) and field in str(info.value)


def test_bad_csv_plan(tmp_path):
    path = tmp_path / "plan.csv"
    path.write_text("epoch_mjd2000,dv_r_mps,dv_t_mps,dv_n_mps\n9500.1,0,abc,0\n")
    with pytest.raises(SpaceNavError) as info:
        read_plan(path)
    assert all(words in str(info.value) for words in (str(path), "line 2", "dv_t_mps", "'abc'"))


def test_env_file_errors(tmp_path):
    good = (Path(__file__).parent / "data" / "original" / "examples" / "test.env").read_text().splitlines()
    truncated = tmp_path / "trunc.env"
    truncated.write_text("\n".join(good[:-2]) + "\n")
    with pytest.raises(SpaceNavError, match="truncated"):
        read_env(truncated)
    bad_e = tmp_path / "bad_e.env"
    lines = list(good)
    fields = lines[4].split(",")
    fields[1] = " 1.5"
    lines[4] = ",".join(fields)
    bad_e.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpaceNavError) as info:
        read_env(bad_e)
    assert str(bad_e) in str(info.value) and "e" in str(info.value) and "1.5" in str(info.value)
    bad_num = tmp_path / "bad_num.env"
    lines = list(good)
    lines[0] = "6600.9, tomorrow"
    bad_num.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpaceNavError) as info:
        read_env(bad_num)
    assert all(words in str(info.value) for words in (str(bad_num), "line 1", "tomorrow"))


# ---- found by an adversarial review: each must be one clear error, never a traceback

MORE_CASES = [
    ("a = 6878137.0", "a = 1" + "0" * 400, "protected.elements.a", "too large"),
    ('pc_method = "foster"', 'pc_method = ["foster"]', "model.pc_method", "must be the name of a pc method"),
    ("e = 0.0012", "e = 0.0012\n", None, None),  # control: unchanged scenario reads
    ("[2500.0, 1200.0, 0.0],\n    [1200.0, 90000.0, 0.0]", "[2500.0, 1e6, 0.0],\n    [1e6, 90000.0, 0.0]",
     "objects[0].uncertainty.covariance", "positive semi-definite"),
    ('frame = "RTN"', 'frame = "ECI"\nsigma_rtn_m = [1.0, 2.0, 3.0]', "objects[0].uncertainty", "exactly one"),
    ("start_mjd2000 = 9500.0", "start_mjd2000 = -1e9", "start_mjd2000", "between -15705 and 36525 MJD2000"),
    ("raan = 0.6981317007977318", "raan = 40.0e3", "protected.elements.raan", "radians"),
    ("sigma_rtn_m = [30.0, 120.0, 20.0]", "sigma_rtn_m = [30.0, 1e300, 20.0]", "sigma_rtn_m[1]", "must be in"),
    ("schema_version = 1", "schema_version = true", "schema_version", "unsupported"),
    ('name = "sun_synchronous_covariance"', "name = 5", "name", "must be a string"),
    ('name = "CUBESAT-C"', 'name = "DEBRIS-A"', "objects[2].name", "unique"),
]


@pytest.mark.parametrize(("old", "new", "field", "words"), MORE_CASES, ids=[c[2] or "control" for c in MORE_CASES])
def test_more_bad_scenario_fields(tmp_path, old, new, field, words):
    path = _edit(tmp_path, old, new)
    if field is None:
        read_scenario(path)
        return
    with pytest.raises(SpaceNavError) as info:
        read_scenario(path)
    msg = str(info.value)
    assert str(path) in msg and field in msg and words.lower() in msg.lower() and "\n" not in msg


@pytest.mark.parametrize(("v", "words"), [((0.0, 0.0, 0.0), "rectilinear"), ((7000.0, 0.0, 0.0), "rectilinear")])
def test_degenerate_cartesian_states(v, words):
    with pytest.raises(ScenarioError, match=words):
        Situation(SpaceObject("P", 9500.0, CartesianState((7e6, 0, 0), v), 1.0, Uncertainty((1, 1, 1))), (),
                  9500.0, 9501.0)


def test_screening_grid_is_bounded():
    sit = read_scenario(EXAMPLE).with_model(grid_step_s=1e-3)
    with pytest.raises(ScenarioError, match="screening steps"):
        Environment(sit)


def test_strict_json(tmp_path):
    dup = tmp_path / "dup.json"
    dup.write_text('{"start_mjd2000": 1, "start_mjd2000": 2}')
    with pytest.raises(SpaceNavError, match="duplicate key"):
        read_scenario(dup)
    nan_plan = tmp_path / "nan.json"
    nan_plan.write_text('[{"epoch_mjd2000": NaN, "dv_rtn_mps": [0, 0, 0]}]')
    with pytest.raises(SpaceNavError, match="NaN"):
        read_plan(nan_plan)


def test_csv_numbers_are_strict(tmp_path):
    path = tmp_path / "plan.csv"
    path.write_text("epoch_mjd2000,dv_r_mps,dv_t_mps,dv_n_mps\n9500.1,0,1_0,0\n")
    with pytest.raises(SpaceNavError, match="1_0"):
        read_plan(path)


def test_env_errors_name_the_object(tmp_path):
    lines = (Path(__file__).parent / "data" / "original" / "examples" / "test.env").read_text().splitlines()
    fields = lines[9].split(",")  # DEBRIS0 elements
    fields[1] = " 1.5"
    lines[9] = ",".join(fields)
    path = tmp_path / "obj.env"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpaceNavError) as info:
        read_env(path)
    assert "DEBRIS0" in str(info.value) and "1.5" in str(info.value)
    lines = (Path(__file__).parent / "data" / "original" / "examples" / "test.env").read_text().splitlines()
    lines[6] = "nan"  # the protected object's fuel
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpaceNavError, match="fuel"):
        read_env(path)


def test_env_numbers_are_strict(tmp_path):
    lines = (Path(__file__).parent / "data" / "original" / "examples" / "test.env").read_text().splitlines()
    lines[0] = "6600.9, 6601_1"
    path = tmp_path / "underscore.env"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(SpaceNavError) as info:
        read_env(path)
    assert all(w in str(info.value) for w in (str(path), "line 1", "6601_1"))


def test_the_accepted_ranges_table_is_documented():
    """docs/scenario-format.md lists every quantity of spacenav.ranges.RANGES with its bounds."""
    from spacenav.ranges import RANGES, _number_text

    text = (Path(__file__).resolve().parents[1] / "docs" / "scenario-format.md").read_text()
    for name, accepted in RANGES.items():
        assert f"| `{name}` | {_number_text(accepted.low)} to {_number_text(accepted.high)} |" in text, name


def test_an_upload_with_a_very_long_file_name_is_read(tmp_path):
    """Issue 15: the temporary copy of an upload was named after it, so a name of >= 256 bytes raised
    OSError ('File name too long'); the copy now has a short name and messages still name the upload."""
    from spacenav.engine import Environment
    from spacenav.io.inputs import UploadedFile, plan_from_file, situation_from_files

    original = Path(__file__).parent / "data" / "original"
    name = "x" * 300 + ".env"
    submission = situation_from_files([UploadedFile(name, (original / "vr" / "examples" / "test.env").read_bytes())])
    assert submission.situation.objects
    plan = Path(__file__).resolve().parents[1] / "examples" / "five_debris_plan.json"
    env = Environment(situation_from_files([UploadedFile("five_debris.toml", (plan.parent / "five_debris.toml")
                                                          .read_bytes())]).situation)
    assert len(plan_from_file(UploadedFile("p" * 300 + ".json", plan.read_bytes()), env).impulses) == 1
    with pytest.raises(SpaceNavError) as err:
        plan_from_file(UploadedFile("q" * 300 + ".json", b"{not json"), env)
    assert "q" * 300 + ".json" in str(err.value)


def test_a_5000_digit_number_in_a_text_file_is_not_read_as_infinity(tmp_path):
    """float() turns 5000 digits into inf; the text readers' number check now refuses it."""
    from spacenav.engine import Environment
    from spacenav.io.plans import read_plan
    from spacenav.io.scenario import read_scenario

    examples = Path(__file__).resolve().parents[1] / "examples"
    lines = (examples / "five_debris_plan.csv").read_text().splitlines()
    fields = lines[1].split(",")
    fields[-1] = "1" + "0" * 5000
    bad = tmp_path / "plan.csv"
    bad.write_text("\n".join([lines[0], ",".join(fields), *lines[2:]]) + "\n")
    with pytest.raises(SpaceNavError, match="not a finite number") as err:
        read_plan(bad, Environment(read_scenario(examples / "five_debris.toml")))
    assert "digits" in str(err.value) or "..." in str(err.value)  # shown shortened, not as 5000 digits


def test_an_input_larger_than_the_limit_is_a_clear_error(tmp_path, monkeypatch):
    import spacenav.io.files
    from spacenav.catalog import load_catalog
    from spacenav.io.cdm import read_cdm
    from spacenav.io.scenario import read_scenario

    monkeypatch.setattr(spacenav.io.files, "MAX_INPUT_BYTES", 1000)
    big = tmp_path / "big.toml"
    big.write_text("#" * 2000)
    for reader, suffix in ((read_scenario, ".toml"), (read_cdm, ".cdm"), (load_catalog, ".csv")):
        path = big.rename(big.with_suffix(suffix))
        with pytest.raises(SpaceNavError, match="larger than an input can be"):
            reader(path)
        big = path


def test_fuzzing_finds_of_the_scenario_plan_and_cdm_readers(tmp_path):
    """mu = 1e-320 divided by zero in the propagator; a CSV plan with a 200,000-character field raised
    csv.Error; a KVN line with 100,000 blanks made the line pattern backtrack for minutes."""
    from spacenav.io.cdm import _kvn_line
    from spacenav.io.plans import plan_from_csv_text
    from spacenav.model import ModelSettings

    with pytest.raises(ScenarioError, match="gravitational parameter"):
        ModelSettings(mu=1e-320)
    with pytest.raises(SpaceNavError, match="not a valid CSV file"):
        plan_from_csv_text("epoch_mjd2000,dv_r_mps,dv_t_mps,dv_n_mps\n" + "x" * 200_000 + ",0,0,0\n", source="p.csv")
    assert _kvn_line("X = " + " " * 100_000 + "1.5 [km]" + " " * 100_000) == ("X", "1.5", "km")
    assert _kvn_line("COMMENT HBR = 20 m") is None and _kvn_line("not a keyword line") is None


def test_an_impulse_beyond_the_dv_range_is_a_plan_error():
    from spacenav.model import Impulse

    with pytest.raises(PlanError, match=r"\|dv\| must be between 0 and 10000 m/s"):
        Impulse(6601.0, (1e5, 0.0, 0.0))
    assert Impulse(6601.0, (0.1, -0.2, 0.0)).dv_norm == pytest.approx(0.2236, abs=1e-4)
