"""Two-body Monte Carlo Pc (spacenav.collision.monte_carlo) against outside references.

References: CARA's two-body Monte Carlo sampled at TCA for Alfano's (2009) twelve
cases (1e8 trials each, ``reference_interval`` of the ``*_MonteCarlo`` vectors,
windows from the matching ``*_Pc3D_Hall`` vectors), and CARA's unit test of
``Pc_MC_Kep2body_parallel`` for two Omitron CDMs (RelTol 0.1). Plus exact checks:
a zero covariance gives the deterministic answer, the closest-approach kernel
finds the true minimum, and the interval is the exact binomial one.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import spacenav.collision.monte_carlo as mc
from spacenav.collision.monte_carlo import clopper_pearson, monte_carlo_window, pc_monte_carlo
from spacenav.collision.registry import PC_METHODS
from spacenav.core import kepler
from spacenav.core.monte_carlo import closest_approach
from spacenav.errors import SpaceNavError
from tests import pc_vectors

MU = 3.986004418e14  # CARA's GM, equal to spacenav.constants.MU_EARTH
ALFANO = [f"Alfano2009_case{k:02d}_MonteCarlo" for k in range(1, 13)]
OMITRON = ["Omitron01HighPc_MC_Kep2body", "Omitron02MaxRadialSigma_MC_Kep2body"]


def vectors() -> dict[str, dict]:
    """The raw vectors by name (tests/pc_vectors.py reads and converts them)."""
    return {v.name: v.raw for v in pc_vectors.vectors()}


def load_case(vec: dict, all_vectors: dict[str, dict]) -> tuple[tuple, float | None]:
    """(r1, v1, cov1, r2, v2, cov2, hbr) in m, m/s, m^2... ECI (converted by tests/pc_vectors.py:
    CDM RTN covariances rotated block-wise as CARA's RIC2ECI.m, a non-rotating frame; their
    velocity blocks are zero anyway), and CARA's window half-width (s) from the matching
    ``*_Pc3D_Hall`` vector, or None."""
    v = next(x for x in pc_vectors.vectors() if x.name == vec["name"])
    window = None
    hall = all_vectors.get(vec["name"].replace("_MonteCarlo", "_Pc3D_Hall"))
    if hall is not None and vec["name"].endswith("_MonteCarlo"):
        window = hall["method_params"]["Tmax_initial"]
        assert hall["method_params"]["Tmin_initial"] == -window
    return (v.r1, v.v1, v.cov1, v.r2, v.v2, v.cov2, v.hbr), window


@pytest.fixture(scope="module")
def data() -> dict[str, dict]:
    return vectors()


# --- outside references ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", OMITRON)
def test_omitron_cdm_cases_within_cara_tolerance(data, name):
    """CARA's unit test: RelTol 0.1. Trials give a standard error below 3 % of Pc."""
    vec = data[name]
    args, _ = load_case(vec, data)
    tolerance = vec["tolerance_used_by_source"]
    assert (tolerance["type"], tolerance["value"]) == ("RelTol", 0.1)
    res = pc_monte_carlo(*args, trials=40_000 if vec["expected_pc"] > 0.1 else 400_000, seed=1)
    assert res.pc == pytest.approx(vec["expected_pc"], rel=0.1)


@pytest.mark.parametrize("name", ALFANO)
def test_alfano_cases_match_cara_monte_carlo(data, name):
    """With CARA's hit rule ("entry") and window, our interval holds CARA's 1e8-trial PcMC.

    Twelve cases are checked at once, so each uses the Bonferroni level 1 - 0.05/12
    (a family-wise 95 % level); a plain 95 % interval would miss one case in two
    runs by chance alone. 100k trials resolve Pc to ~1 % at 0.2, ~5 % at 0.004.
    """
    vec = data[name]
    args, window = load_case(vec, data)
    ref = vec["reference_interval"]["CARA_PcMC"]
    res = pc_monte_carlo(*args, trials=100_000, window_s=window, seed=7, count="entry")
    low, high = clopper_pearson(res.hits, res.trials, confidence=1 - 0.05 / len(ALFANO))
    assert low <= ref <= high, (res.pc, ref)


def test_contact_rule_counts_encounters_already_under_way(data):
    """Alfano's case 9 (HEO, window of a quarter period): 8 % of the trials are in
    contact at the window's start; "contact" counts them, CARA ("entry", the default) does not."""
    args, window = load_case(data["Alfano2009_case09_MonteCarlo"], data)
    ref = data["Alfano2009_case09_MonteCarlo"]["reference_interval"]
    contact = pc_monte_carlo(*args, trials=20_000, window_s=window, seed=3, count="contact")
    entry = pc_monte_carlo(*args, trials=20_000, window_s=window, seed=3)
    assert entry.hits < contact.hits
    assert entry.low95 <= ref["CARA_PcMC"] <= entry.high95
    assert contact.low95 > ref["CARA_PcMCHi95"] + 0.05


# --- exact checks ----------------------------------------------------------------------------------------------

def crossing_states(offset_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Two LEO objects crossing at ~10 km/s (velocities 80 deg apart, miss 30 m radial),
    given offset_s seconds before their TCA: r1, v1, r2, v2."""
    r, v = kepler.elements_to_rv(np.array([7.0e6, 0.001, 0.9, 0.4, 0.3, 1.0]), MU)
    k = r / np.linalg.norm(r)
    angle = np.radians(80.0)
    v2 = v * np.cos(angle) + np.cross(k, v) * np.sin(angle) + k * (k @ v) * (1 - np.cos(angle))  # Rodrigues
    at_tca = np.stack([np.concatenate([r, v]), np.concatenate([r + 30.0 * k, v2])])
    s1, s2 = kepler.propagate(at_tca, np.full((2, 1), -offset_s), MU)[:, 0]
    return s1[:3], s1[3:], s2[:3], s2[3:]


def true_min_distance(s1, s2, lo, hi) -> float:
    """Reference minimum: dense scan, then scipy's bounded search around every discrete minimum."""
    t = np.linspace(lo, hi, 20_001)
    states = kepler.propagate(np.stack([s1, s2]), np.stack([t, t]), MU)
    d = np.linalg.norm(states[0, :, :3] - states[1, :, :3], axis=1)
    best = min(d[0], d[-1])
    for k in np.flatnonzero((d[1:-1] <= d[:-2]) & (d[1:-1] <= d[2:])) + 1:
        def dist(tt):
            x = kepler.propagate(np.stack([s1, s2]), np.array([[tt], [tt]]), MU)[:, 0, :3]
            return np.linalg.norm(x[0] - x[1])
        best = min(best, minimize_scalar(dist, bounds=(t[k - 1], t[k + 1]), method="bounded",
                                         options={"xatol": 1e-10}).fun)
    return best


def test_zero_covariance_gives_the_deterministic_answer():
    """Zero covariance: every trial is the nominal pair, so Pc is 1 iff the true minimum
    distance (off the grid: TCA 0.37 s after the given epoch, grid step 5 s) is below HBR."""
    r1, v1, r2, v2 = crossing_states(0.37)
    zero = np.zeros((6, 6))
    d_true = true_min_distance(np.concatenate([r1, v1]), np.concatenate([r2, v2]), -10.0, 10.0)
    assert 29.0 < d_true < 31.0
    grid_min = np.linalg.norm(r2 - r1)  # the distance at the grid point t = 0
    assert grid_min > 10 * d_true
    above = pc_monte_carlo(r1, v1, zero, r2, v2, zero, d_true * (1 + 1e-6), trials=50, window_s=10.0)
    below = pc_monte_carlo(r1, v1, zero, r2, v2, zero, d_true * (1 - 1e-6), trials=50, window_s=10.0)
    assert (above.pc, above.hits, below.pc, below.hits) == (1.0, 50, 0.0, 0)
    default = pc_monte_carlo(r1, v1, zero, r2, v2, zero, d_true * (1 + 1e-6), trials=5)
    assert default.pc == 1.0 and default.window_s > 0.37  # the default window holds the offset TCA


def test_kernel_finds_true_minimum_with_several_passes():
    """Random close pairs, fast and slow, over a full orbital period (several minima):
    the kernel's minimum equals the dense-scan-and-refine reference."""
    rng = np.random.default_rng(11)
    period = 2 * np.pi * np.sqrt(7.0e6**3 / MU)
    r, v = kepler.elements_to_rv(np.array([7.0e6, 0.002, 0.9, 0.4, 0.3, 1.0]), MU)
    s1, s2 = [], []
    for k in range(12):
        dr = rng.normal(size=3) * 500.0
        if k % 2:  # slow, co-orbital: relative ellipse and drift
            dv = rng.normal(size=3) * 0.5
        else:  # crossing at up to ~14 km/s
            axis = rng.normal(size=3)
            dv = np.cross(axis / np.linalg.norm(axis), v) * rng.uniform(0.2, 1.4)
        s1.append(np.concatenate([r, v]))
        s2.append(np.concatenate([r + dr, v + dv]))
    s1, s2 = np.array(s1), np.array(s2)
    window = period / 2
    times = mc._grid_times(s1[0], s2[0], window, MU)
    d_min, t_min, d_start = (np.empty(len(s1)) for _ in range(3))
    closest_approach(s1, s2, times, MU, d_min, t_min, d_start)
    for i in range(len(s1)):
        ref = true_min_distance(s1[i], s2[i], -window, window)
        assert d_min[i] == pytest.approx(ref, rel=1e-7, abs=1e-6), i
        assert d_min[i] <= ref + 1e-6  # never above the true minimum
        assert -window <= t_min[i] <= window


def test_clopper_pearson_closed_forms():
    """Exact interval: for 0 hits the upper end is 1 - (alpha/2)^(1/n), for n hits the lower end (alpha/2)^(1/n)."""
    n = 1000
    low, high = clopper_pearson(0, n)
    assert low == 0.0 and high == pytest.approx(1 - 0.025 ** (1 / n), rel=1e-12)
    low, high = clopper_pearson(n, n)
    assert high == 1.0 and low == pytest.approx(0.025 ** (1 / n), rel=1e-12)
    low, high = clopper_pearson(50, n)
    assert low < 0.05 < high and high - low == pytest.approx(0.0281, abs=5e-4)


# --- behaviour -------------------------------------------------------------------------------------------------

def test_same_seed_same_result_other_seed_other_hits(data):
    args, _ = load_case(data["Omitron01HighPc_MC_Kep2body"], data)
    a = pc_monte_carlo(*args, trials=5000, seed=42)
    b = pc_monte_carlo(*args, trials=5000, seed=42)
    c = pc_monte_carlo(*args, trials=5000, seed=43)
    assert a == b
    assert a.hits != c.hits
    assert all(isinstance(x, float) for x in (a.pc, a.low95, a.high95, a.window_s))
    assert isinstance(a.hits, int) and a.trials == 5000
    assert pc_monte_carlo(*args, trials=5000.0, seed=42) == a  # a whole float is a valid count
    assert a.low95 < a.pc < a.high95


def test_batch_shapes_and_independent_streams(data):
    r1, v1, c1, r2, v2, c2, hbr = load_case(data["Omitron01HighPc_MC_Kep2body"], data)[0]
    single = pc_monte_carlo(r1, v1, c1, r2, v2, c2, hbr, trials=3000, seed=5)
    pair = pc_monte_carlo(np.stack([r1, r1]), v1, c1, r2, v2, c2, hbr, trials=3000, seed=5)
    assert pair.pc.shape == pair.low95.shape == pair.hits.shape == pair.window_s.shape == (2,)
    assert pair.hits[0] == single.hits  # element 0 uses the same stream as a scalar call
    assert pair.hits[1] != pair.hits[0]  # independent streams
    grid = pc_monte_carlo(np.stack([r1, r1]), v1, c1, r2, v2, c2, np.array([[1.0], [20.0], [1e4]]), trials=500)
    assert grid.pc.shape == (3, 2)
    assert np.all(grid.pc[2] == 1.0) and np.all(grid.pc[0] < grid.pc[1])
    reg = PC_METHODS["monte-carlo"]
    assert reg.inputs == "states" and reg.source and reg.validity
    assert reg.function(r1, v1, c1, r2, v2, c2, hbr, trials=3000, seed=5) == single.pc


def test_default_window_rule():
    """W = (|dr.u| + 8 sigma_x + hbr) / (|dv| - 8 sigma_v), capped at a quarter of the shorter period."""
    r1, v1, r2, v2 = crossing_states(0.0)
    cov = np.diag([100.0**2, 50.0**2, 20.0**2, 0.1**2, 0.1**2, 0.1**2])
    u = (v2 - v1) / np.linalg.norm(v2 - v1)
    sx, sv = np.sqrt(2 * u @ cov[:3, :3] @ u), np.sqrt(2 * u @ cov[3:, 3:] @ u)
    expected = (abs((r2 - r1) @ u) + 8 * sx + 10.0) / (np.linalg.norm(v2 - v1) - 8 * sv)
    assert monte_carlo_window(r1, v1, cov, r2, v2, cov, 10.0) == pytest.approx(expected, rel=1e-12)
    quarter = np.pi / 2 * np.sqrt(kepler.rv_to_elements(r1, v1, MU)[0] ** 3 / MU)
    assert monte_carlo_window(r1, v1, cov, r1, v1, cov, 10.0) == pytest.approx(quarter, rel=1e-9)  # |dv| = 0


def test_non_positive_definite_covariance_is_clipped():
    r1, v1, r2, v2 = crossing_states(0.0)
    cov = np.diag([100.0**2, 50.0**2, 20.0**2, 0.0, 0.0, 0.0])
    cov[0, 1] = cov[1, 0] = 1.2 * 100 * 50  # correlation 1.2: indefinite
    f = mc._factor(cov)
    clipped = f @ f.T
    assert np.linalg.eigvalsh(clipped).min() > -1e-9
    assert np.allclose(np.diag(clipped)[:3], np.diag(cov)[:3], rtol=0.15) and np.allclose(clipped[3:, 3:], 0)
    res = pc_monte_carlo(r1, v1, cov, r2, v2, cov, 100.0, trials=200)
    assert 0.0 <= res.pc <= 1.0


GOOD = crossing_states(0.0)
COV = np.eye(6)


@pytest.mark.parametrize(("kwargs", "field", "value_text"), [
    ({"r1": np.zeros(2)}, "r1", "array([0., 0.])"),
    ({"v2": np.array([np.nan, 0.0, 0.0])}, "v2", "nan"),
    ({"cov1": np.eye(3)}, "cov1", "(3, 3)"),
    ({"cov2": np.full((6, 6), np.inf)}, "cov2", "inf"),
    ({"hbr": -1.0}, "hbr", "-1.0"),
    ({"trials": 0}, "trials", "0"),
    ({"trials": 2.5}, "trials", "2.5"),
    ({"trials": True}, "trials", "True"),
    ({"window_s": 0.0}, "window_s", "0.0"),
    ({"seed": -3}, "seed", "-3"),
    ({"count": "first"}, "count", "'first'"),
    ({"r2": np.zeros((4, 3)) + GOOD[2], "hbr": np.ones(3)}, "hbr", "(4,)"),
    ({"v1": GOOD[1] * 2.0}, "v1", "array"),
])
def test_invalid_input_names_field_and_value(kwargs, field, value_text):
    args = {"r1": GOOD[0], "v1": GOOD[1], "cov1": COV, "r2": GOOD[2], "v2": GOOD[3], "cov2": COV, "hbr": 10.0}
    options = {k: kwargs.pop(k) for k in list(kwargs) if k in ("trials", "window_s", "seed", "count")}
    args.update(kwargs)
    with pytest.raises(SpaceNavError) as info:
        pc_monte_carlo(**args, trials=options.pop("trials", 10), **options)
    assert field in info.value.field
    assert f"field '{info.value.field}'" in str(info.value) and value_text in str(info.value)


def test_sampled_states_off_elliptic_orbits_are_an_error():
    cov = np.diag([1.0, 1.0, 1.0, 4000.0**2, 4000.0**2, 4000.0**2])  # km/s velocity sigmas
    with pytest.raises(SpaceNavError, match="not on elliptic orbits") as info:
        pc_monte_carlo(GOOD[0], GOOD[1], cov, GOOD[2], GOOD[3], COV, 10.0, trials=100)
    assert info.value.field == "cov1"
