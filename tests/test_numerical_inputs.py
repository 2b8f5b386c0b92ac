"""What the numerical propagator takes from its inputs: the drag and solar-pressure coefficients of
CDMs, B* of mean elements, the force-model settings (the physics itself:
tests/test_numerical_propagator.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from spacenav.catalog import load_catalog
from spacenav.constants import MU_EARTH, SECONDS_PER_DAY
from spacenav.io.cdm import read_cdm
from spacenav.model import MeanElements, ModelSettings, Situation, SpaceObject
from spacenav.propagation.numerical import (
    BSTAR_TO_BALLISTIC_M2_KG,
    NumericalPropagator,
    ballistic_coefficient_from_bstar,
)

DATA = Path(__file__).parent / "data"
CDM = DATA / "cdm" / "cara_000035946_conj_000030648_20221210_140311_20221206_003234.cdm"


def test_cdms_give_both_area_to_mass_ratios():
    c = read_cdm(CDM)  # CD_AREA_OVER_MASS / CR_AREA_OVER_MASS of both objects, as written in the file
    assert (c.primary.cd_area_over_mass_m2_kg, c.primary.cr_area_over_mass_m2_kg) == (0.022378, 0.00927)
    assert (c.secondary.cd_area_over_mass_m2_kg, c.secondary.cr_area_over_mass_m2_kg) == (0.403329, 0.177647)
    from spacenav.io.cdm import situation_from_cdms

    sit = situation_from_cdms([c], propagator="numerical")
    assert (sit.protected.ballistic_coefficient_m2_kg, sit.protected.srp_coefficient_m2_kg) == (0.022378, 0.00927)
    assert (sit.objects[0].ballistic_coefficient_m2_kg, sit.objects[0].srp_coefficient_m2_kg) == (0.403329, 0.177647)


def test_mean_elements_without_a_ballistic_coefficient_take_it_from_bstar():
    """B = 2 B* / (2.461e-5 x 6378.135) (Hoots & Roehrich 1980): 12.74 m^2/kg per 1/ER; the same trajectory as the
    object given that B explicitly, and a different one from the object without drag."""
    assert pytest.approx(12.741621, rel=1e-6) == BSTAR_TO_BALLISTIC_M2_KG
    assert ballistic_coefficient_from_bstar(-1e-4) == 0.0
    catalog = load_catalog(DATA / "catalog" / "stations.tle", duplicates="latest")
    k = catalog.index_of(25544)
    elements = MeanElements.from_satrec(catalog.satrecs[k], 25544, "ISS")
    iss = SpaceObject.from_mean_elements("ISS", elements)
    start = iss.epoch_mjd2000
    model = ModelSettings(propagator="numerical")
    expected = ballistic_coefficient_from_bstar(catalog.satrecs[k].bstar)
    assert 1e-4 < expected < 0.1
    t = np.array([0.0, 43200.0, 86400.0])

    def track(obj):
        return NumericalPropagator(Situation(obj, (), start, start + 1.0, model=model)).protected.states(t)

    from_bstar = track(iss)
    given = track(dataclasses.replace(iss, ballistic_coefficient_m2_kg=expected))
    np.testing.assert_array_equal(from_bstar, given)
    no_drag = track(dataclasses.replace(iss, ballistic_coefficient_m2_kg=0.0))
    assert np.linalg.norm(from_bstar[-1, :3] - no_drag[-1, :3]) > 10.0  # the drag is in


def test_propagate_keeps_its_shapes_for_empty_and_nan_times():
    """(B, T, 6) for an empty batch and NaN rows for NaN times (an empty batch once broke the auto agent)."""
    from spacenav.model import KeplerianElements

    sat = SpaceObject("sat", 9000.0, KeplerianElements(6878137.0, 0.001, 0.9, 0.1, 0.2, 0.3),
                      ballistic_coefficient_m2_kg=0.01)
    prop = NumericalPropagator(Situation(sat, (), 9000.0, 9000.5, model=ModelSettings(propagator="numerical")))
    assert prop.propagate(np.zeros((0, 6)), np.zeros(0), np.zeros((0, 1))).shape == (0, 1, 6)
    out = prop.propagate(prop.protected_state0[None], np.zeros(1), np.array([[np.nan, 600.0]]))
    assert out.shape == (1, 2, 6) and np.isnan(out[0, 0]).all() and np.isfinite(out[0, 1]).all()
    burned = prop.protected_state0 + np.array([0, 0, 0, 0.0, 0.1, 0.0])
    moved = prop.propagate(burned[None], np.zeros(1), np.array([[np.nan, 600.0]]))
    assert np.isnan(moved[0, 0]).all() and 0.0 < np.linalg.norm(moved[0, 1, :3] - out[0, 1, :3]) < 200.0


def test_generated_situations_meet_their_debris_on_the_numerical_trajectory(tmp_path):
    """generate --propagator numerical: each debris object is met at its epoch, within its drawn
    offset (placed on the numerical trajectory: a two-body placement is kilometres off a day later
    under J2), every orbit clears the perigee floor, and the files read back."""
    from typer.testing import CliRunner

    from spacenav.cli.main import app
    from spacenav.core import kepler
    from spacenav.engine import Environment
    from spacenav.generator import NUMERICAL_PERIGEE_FLOOR_M, generate_situation
    from spacenav.io.scenario import read_scenario

    sit = generate_situation(np.random.default_rng(3), 6, propagator="numerical")
    assert sit.model.propagator == "numerical"
    env = Environment(sit)
    batch = env.evaluate()
    for k, obj in enumerate(sit.objects):
        t = (obj.epoch_mjd2000 - sit.start_mjd2000) * SECONDS_PER_DAY
        rows = np.nonzero(batch.approach_object == k)[0]
        row = rows[np.argmin(np.abs(batch.approach_tca_s[rows] - t))]
        offset = np.linalg.norm(np.array(obj.state.r_m) - env.protected_states(None, np.array([t]))[0, :3])
        assert abs(batch.approach_tca_s[row] - t) < 1.0 and batch.approach_miss_m[row] <= offset + 1.0
        a, e = kepler.rv_to_elements(np.array(obj.state.r_m), np.array(obj.state.v_mps), MU_EARTH)[:2]
        assert a * (1 - e) >= NUMERICAL_PERIGEE_FLOOR_M and 0.005 <= obj.ballistic_coefficient_m2_kg <= 0.05
    result = CliRunner().invoke(app, ["generate", "--count", "1", "--objects", "2", "--seed", "4",
                                      "--propagator", "numerical", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    (path,) = tmp_path.glob("*.toml")
    assert read_scenario(path).model.propagator == "numerical"
    bad = CliRunner().invoke(app, ["generate", "--propagator", "sgp4", "--out", str(tmp_path)])
    assert bad.exit_code != 0 and "--propagator" in bad.output and "Traceback" not in bad.output
