"""Hall's 3D Nc (``nc3d``) and the 2D-Pc usage check, against NASA CARA's published values.

References: tests/data/pc/pc_test_vectors.json (CARA_Analysis_Tools unit tests and
examples, the Alfano 2009 cases) and tests/data/cdm/ (real CARA CDMs; expected
values in SOURCES.md). The CDM values are read here with a tiny KVN reader.
"""

from __future__ import annotations

import functools
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from spacenav.collision import nc3d, pc
from spacenav.collision.nc3d import Nc3DResult, coppola_bounds, nc3d_single, pc_nc3d
from spacenav.collision.registry import PC_METHODS
from spacenav.collision.validity import check_2d_validity
from spacenav.constants import MU_EARTH
from spacenav.core import kepler
from spacenav.core import nc3d_kernels as kern
from spacenav.core.frames import covariance_rtn_to_eci, rtn_to_eci
from spacenav.core.sphere_quadrature import gauss_product_rule, sphere_rule
from spacenav.errors import SpaceNavError

DATA = Path(__file__).parent / "data"
VECTORS = DATA / "pc" / "pc_test_vectors.json"
CDM_DIR = DATA / "cdm"
TERRA_CDM = "cara_000025994_conj_000037558_20210324_151047_20210323_154356.cdm"
WORLDVIEW_CDM = "cara_000035946_conj_000030648_20221210_140311_20221206_003234.cdm"
OMITRON08_CDM = "cara_OmitronTestCase_Test08_3DNc.cdm"
#: CARA's unit test runs the Omitron 08 CDM (which has no HBR comment) with 20 m.
OMITRON08_HBR = 20.0


# ----------------------------------------------------------------------------- data helpers

@functools.cache
def vectors() -> dict[str, dict]:
    """All published test vectors by name."""
    return {v["name"]: v for v in json.loads(VECTORS.read_text())}


THREE_D = sorted(name for name in vectors() if "Pc3D_Hall" in name)


def load_vector(vec: dict) -> tuple[tuple, tuple[float, float] | None]:
    """(r1, v1, C1, r2, v2, C2, HBR) in m, m/s, ECI 6x6 covariances, and CARA's time window if it set one."""
    km = vec["units"]["position"] == "km"
    r1, v1, r2, v2 = (np.asarray(vec[k], float) * (1e3 if km else 1.0) for k in ("r1", "v1", "r2", "v2"))
    c1, c2 = np.asarray(vec["C1"], float), np.asarray(vec["C2"], float)
    if vec["input_type"] == "cdm_state_rtn6x6cov":  # CDM: covariance in each object's RTN, m^2...
        c1, c2 = covariance_rtn_to_eci(c1, r1, v1), covariance_rtn_to_eci(c2, r2, v2)
    params = vec.get("method_params") or {}
    window = (params["Tmin_limit"], params["Tmax_limit"]) if "Tmin_limit" in params else None
    return (r1, v1, c1, r2, v2, c2, float(vec["HBR"])), window


_COV_KEYS = ("CR_R", "CT_R", "CT_T", "CN_R", "CN_T", "CN_N", "CRDOT_R", "CRDOT_T", "CRDOT_N", "CRDOT_RDOT",
             "CTDOT_R", "CTDOT_T", "CTDOT_N", "CTDOT_RDOT", "CTDOT_TDOT", "CNDOT_R", "CNDOT_T", "CNDOT_N",
             "CNDOT_RDOT", "CNDOT_TDOT", "CNDOT_NDOT")
_STATE_KEYS = ("X", "Y", "Z", "X_DOT", "Y_DOT", "Z_DOT")


def read_cdm(name: str) -> dict:
    """The few KVN values Nc3D needs: states (km, km/s -> m, m/s), RTN covariances (m^2 ... -> ECI), HBR, DCP."""
    objects: list[dict] = []
    hbr = None
    for line in (CDM_DIR / name).read_text().splitlines():
        text = line.strip()
        if m := re.match(r"COMMENT\s+HBR\s*=\s*([0-9.eE+-]+)", text):
            hbr = float(m.group(1))
        elif m := re.match(r"COMMENT DCP Density Forecast Uncertainty\s*=\s*(\S+)", text):
            objects[-1]["dcp_sigma"] = float(m.group(1))
        elif m := re.match(r"COMMENT DCP Sensitivity Vector RTN (Pos|Vel)\s*=\s*(\S+)\s+(\S+)\s+(\S+)", text):
            objects[-1]["dcp_" + m.group(1)] = np.array([float(m.group(k)) for k in (2, 3, 4)])
        elif "=" in text and not text.startswith("COMMENT"):
            key, value = (s.strip() for s in text.split("=", 1))
            if key == "OBJECT":
                objects.append({})
            elif objects and key in _STATE_KEYS + _COV_KEYS:
                objects[-1][key] = float(value.split("[")[0])
    out = []
    for obj in objects:
        r = np.array([obj[k] for k in _STATE_KEYS[:3]]) * 1e3
        v = np.array([obj[k] for k in _STATE_KEYS[3:]]) * 1e3
        lower = iter(obj[k] for k in _COV_KEYS)
        cov = np.zeros((6, 6))
        for i in range(6):
            for j in range(i + 1):
                cov[i, j] = cov[j, i] = next(lower)
        dcp = None
        if "dcp_Pos" in obj:
            dcp = (obj["dcp_sigma"], np.concatenate([rtn_to_eci(obj["dcp_Pos"], r, v),
                                                      rtn_to_eci(obj["dcp_Vel"], r, v)]))
        out.append({"r": r, "v": v, "cov": covariance_rtn_to_eci(cov, r, v), "dcp": dcp})
    return {"objects": out, "hbr": hbr}


def cdm_args(name: str, hbr: float | None = None) -> tuple:
    cdm = read_cdm(name)
    (a, b) = cdm["objects"]
    return (a["r"], a["v"], a["cov"], b["r"], b["v"], b["cov"], hbr if hbr is not None else cdm["hbr"])


def sources_value(name: str, label: str) -> float:
    """A value quoted in tests/data/cdm/SOURCES.md on the row of CDM ``name`` (e.g. label "Nc3D")."""
    row = next(line for line in (CDM_DIR / "SOURCES.md").read_text().splitlines() if line.startswith(f"| {name}"))
    return float(re.search(rf"{label} ([0-9.eE+-]+)", row).group(1))


@functools.cache
def nc3d_of_vector(name: str) -> Nc3DResult:
    args, window = load_vector(vectors()[name])
    return nc3d_single(*args, window_s=window)


def rel(a: float, b: float) -> float:
    return abs(a - b) / abs(b)


# ----------------------------------------------------------------------------- published values

@pytest.mark.parametrize("name", THREE_D)
def test_nc3d_within_source_tolerance(name):
    vec = vectors()[name]
    tol = vec["tolerance_used_by_source"].get("value", 1e-3)  # Example 2 (no tolerance): same event as Omitron 08
    res = nc3d_of_vector(name)
    assert res.converged, res.message
    assert rel(res.pc, vec["expected_pc"]) <= tol


# Alfano cases where CARA's own trapezoid sum over 1000 points is converged: agreement is to the digits.
# (Cases 2 and 6 and the default-window cases differ at 4e-4..8e-4: CARA's non-uniform trapezoid
# error and its zero-velocity-spread branch; see tools/validate_nc3d.py.)
TIGHT = [f"Alfano2009_case{k:02d}_Pc3D_Hall" for k in (1, 3, 4, 5, 7, 8, 9, 10, 11, 12)]


@pytest.mark.parametrize("name", TIGHT)
def test_nc3d_matches_cara_digits_where_its_integral_converged(name):
    assert rel(nc3d_of_vector(name).nc, vectors()[name]["expected_pc"]) < 1e-5


def test_cdm_terra_and_worldview_nc3d():
    """CARA_PcMethod_Test_Conjunctions.xlsx Nc3D values (SOURCES.md), from the CDMs themselves."""
    for name in (TERRA_CDM, WORLDVIEW_CDM):
        expected = sources_value(name, "Nc3D")
        assert rel(pc_nc3d(*cdm_args(name)), expected) < 1e-3, name


def test_omitron08_cdm_matches_vector_and_unit_test():
    got = pc_nc3d(*cdm_args(OMITRON08_CDM, OMITRON08_HBR))
    assert rel(got, vectors()["Omitron08_3DNc_Pc3D_Hall"]["expected_pc"]) < 1e-3
    assert rel(got, nc3d_of_vector("Omitron08_3DNc_Pc3D_Hall").nc) < 1e-9  # same event, same numbers


def test_fast_encounters_agree_with_foster():
    """Short, fast encounters: Nc3D equals the 2D Pc (Hall 2021) to the quadrature's accuracy."""
    cases = [load_vector(vectors()[n])[0] for n in ("CARA_Example1_Pc3D_Hall", "Omitron01HighPc_MC_Kep2body",
                                                    "Omitron05MinMiss_DilutionMaxPc", "FrisbeeMaxPc_Test01_HBR10")]
    cases.append(cdm_args(TERRA_CDM))
    for args in cases:
        assert rel(pc_nc3d(*args), pc(*args, method="foster")) < 1e-3


def test_slow_encounter_breaks_2d():
    """Omitron 08 (66.8 m/s): 2D Pc 2.27e-20 but Nc3D 1.93e-5 (CARA test2D3DDisagreementCase)."""
    args, _ = load_vector(vectors()["Omitron08_3DNc_Pc3D_Hall"])
    assert pc(*args, method="foster") < 1e-19
    assert nc3d_of_vector("Omitron08_3DNc_Pc3D_Hall").nc > 1e-5


# ----------------------------------------------------------------------------- fast encounters at any inclination

#: A fast LEO encounter (4.2 km/s) with object 2 at i = 179.48 deg (1 + cos i = 4.0e-5): linearised in the
#: input frame, where the prograde equinoctial set is strongly non-linear, Nc3D was 4.907e-5 against
#: Foster's 1.0293e-4 and a two-body Monte Carlo of 1.07e-4 (2e6 trials, 95 % interval 9.31e-5..1.22e-4).
#: Object 1: a = 7251.0 km, e = 0.0016, i = 146.93 deg; object 2: a = 7400.9 km, e = 0.0218.
NEAR_RETROGRADE = {
    "r1": [2845030.960096118, -6656883.217114966, -48995.10202954197],  # m, ECI
    "v1": [-5711.680701760332, -2471.2475803590737, 4051.627779594194],  # m/s
    "r2": [2844311.8497512834, -6656944.289548179, -48775.05182765753],
    "v2": [-6897.375942441831, -2947.3453027489622, 44.71412019023562],
    "sigma1": 50.0,  # m, isotropic position sigma (velocity block zero)
    "sigma2": 300.0,
    "hbr": 20.302885368891857,  # m
    "foster": 1.0293447789243948e-4,
}


def near_retrograde_args() -> tuple:
    case = NEAR_RETROGRADE
    covs = []
    for sigma in (case["sigma1"], case["sigma2"]):
        cov = np.zeros((6, 6))
        cov[:3, :3] = sigma**2 * np.eye(3)
        covs.append(cov)
    return (np.array(case["r1"]), np.array(case["v1"]), covs[0], np.array(case["r2"]), np.array(case["v2"]), covs[1],
            case["hbr"])


def test_near_retrograde_equatorial_fast_encounter():
    """i = 179.48 deg, 4.2 km/s: Nc3D equals the 2D Pc (it was a factor 2.1 low before the frame was rotated)."""
    args = near_retrograde_args()
    assert rel(pc(*args, method="foster"), NEAR_RETROGRADE["foster"]) < 1e-9
    res = nc3d_single(*args)
    assert res.converged and res.reoriented
    assert rel(res.nc, NEAR_RETROGRADE["foster"]) < 0.01
    check = check_2d_validity(*args)
    assert check.valid, check.reasons
    assert check.inaccuracy < 1e-3


def test_working_frame_keeps_both_orbits_off_the_pole():
    """Whatever the two orbit normals, the frame the kernels use has 1 + cos i >= RETRO_MARGIN for both."""
    rng = np.random.default_rng(5)
    normals = rng.normal(size=(2000, 2, 3))
    normals[:200, 0] = [0.0, 0.0, -1.0]  # exactly retrograde equatorial ...
    normals[:100, 1] = [-1.0, 0.0, 0.0]  # ... with the other normal on a rotated frame's pole
    normals[100:200, 1] = [0.0, -1.0, 0.0]
    for h1, h2 in normals:
        r1, r2 = np.cross(h1, rng.normal(size=3)), np.cross(h2, rng.normal(size=3))
        v1, v2 = np.cross(h1, r1), np.cross(h2, r2)  # r x v is along h
        rot = nc3d._working_frame(r1, v1, r2, v2)
        rot = np.eye(3) if rot is None else rot
        assert min(nc3d._pole_margin(rot @ r1, rot @ v1), nc3d._pole_margin(rot @ r2, rot @ v2)) >= nc3d.RETRO_MARGIN


#: Inclination bands (deg) of the sweep: prograde equatorial, prograde, polar, retrograde, retrograde equatorial.
INCLINATION_BANDS = {"prograde equatorial": (0.01, 1.0), "prograde": (20.0, 70.0), "polar": (80.0, 100.0),
                     "retrograde": (110.0, 170.0), "retrograde equatorial": (179.0, 179.99)}
#: Every ordered pair of bands, twice, except the two equatorial bands with themselves (coplanar: slow).
SWEEP = [(k, a, b) for k, (a, b) in enumerate(
    (a, b) for _ in range(2) for a in INCLINATION_BANDS for b in INCLINATION_BANDS
    if not (a == b and "equatorial" in a))]


def _orbit_velocity_through(rhat: np.ndarray, inc_deg: float, rng: np.random.Generator) -> np.ndarray:
    """Unit along-track direction at the unit position ``rhat`` of an orbit of inclination ``inc_deg``.

    The orbit normal h = (sin i sin O, -sin i cos O, cos i) must satisfy h . rhat = 0, which fixes
    the node O up to the ascending/descending choice (needs |latitude| <= min(i, 180 deg - i)).
    """
    inc = math.radians(inc_deg)
    x, y, z = rhat
    rho = math.hypot(x, y)
    s = math.asin(-z / (math.tan(inc) * rho))
    node = math.atan2(y, x) + (s if rng.random() < 0.5 else math.pi - s)
    h = np.array([math.sin(inc) * math.sin(node), -math.sin(inc) * math.cos(node), math.cos(inc)])
    return np.cross(h, rhat)


def _random_covariance(rng: np.random.Generator) -> np.ndarray:
    """6x6 covariance: position sigmas 20 m..2 km (isotropic or three random ones, randomly oriented), and in
    half the cases an isotropic velocity sigma of 1 mm/s..0.1 m/s (else a zero velocity block)."""
    if rng.random() < 0.4:
        sigmas = np.full(3, rng.uniform(20.0, 500.0))
    else:
        sigmas = np.exp(rng.uniform(math.log(20.0), math.log(2000.0), 3))
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    cov = np.zeros((6, 6))
    cov[:3, :3] = q @ np.diag(sigmas**2) @ q.T
    if rng.random() < 0.5:
        cov[3:, 3:] = rng.uniform(1e-3, 0.1) ** 2 * np.eye(3)
    return cov


def random_fast_encounter(seed: int, band1: str, band2: str) -> tuple:
    """A fast LEO conjunction at TCA: (r1, v1, C1, r2, v2, C2, HBR) in m, m/s, m^2...

    Both (near-circular, e < ~0.03) orbits pass through one point at 6700-7500 km radius with
    inclinations drawn from the two bands; the relative speed exceeds 1 km/s; object 2 is offset in
    the encounter plane (so this is the linear TCA) by a miss of 0-3 sigma of the combined covariance
    projected there; HBR 5-20 m.
    """
    rng = np.random.default_rng(seed)
    for _ in range(1000):
        incs = [rng.uniform(*INCLINATION_BANDS[band]) for band in (band1, band2)]
        lat_max = min(min(i, 180.0 - i) for i in incs)
        lat, lon = math.radians(0.9 * lat_max * rng.uniform(-1.0, 1.0)), rng.uniform(0.0, 2.0 * math.pi)
        rhat = np.array([math.cos(lat) * math.cos(lon), math.cos(lat) * math.sin(lon), math.sin(lat)])
        radius = rng.uniform(6.7e6, 7.5e6)
        v1, v2 = (math.sqrt(MU_EARTH / radius) * rng.uniform(0.98, 1.02)
                  * (math.cos(gamma) * _orbit_velocity_through(rhat, inc, rng) + math.sin(gamma) * rhat)
                  for inc, gamma in zip(incs, rng.uniform(-0.01, 0.01, 2), strict=True))
        if np.linalg.norm(v2 - v1) > 1e3:
            break
    else:
        raise AssertionError(f"no fast encounter for bands {band1}, {band2}")
    c1, c2 = _random_covariance(rng), _random_covariance(rng)
    dv = v2 - v1
    u = dv / np.linalg.norm(dv)
    e1 = np.cross(u, rhat)
    e1 /= np.linalg.norm(e1)
    plane = np.stack([e1, np.cross(u, e1)])
    z = rng.normal(size=2)
    z *= rng.uniform(0.0, 3.0) / np.linalg.norm(z)
    miss = plane.T @ (np.linalg.cholesky(plane @ (c1 + c2)[:3, :3] @ plane.T) @ z)
    r1 = radius * rhat
    return r1, v1, c1, r1 + miss, v2, c2, rng.uniform(5.0, 20.0)


@pytest.mark.parametrize(("seed", "band1", "band2"), SWEEP)
def test_fast_encounters_at_every_inclination(seed, band1, band2):
    """Fast LEO encounters (> 1 km/s): the 2D model holds, so Nc3D equals Foster's Pc within 1 % and the
    usage check passes, whatever the inclinations (retrograde equatorial ones included)."""
    args = random_fast_encounter(seed, band1, band2)
    res = nc3d_single(*args)
    assert res.converged, res.message
    assert rel(res.nc, pc(*args, method="foster")) < 0.01
    check = check_2d_validity(*args)
    assert check.valid, check.reasons


# ----------------------------------------------------------------------------- the usage check

FLAGGED = ["Alfano2009_case01_Pc3D_Hall", "Alfano2009_case02_Pc3D_Hall", "Alfano2009_case04_Pc3D_Hall",
           "Alfano2009_case09_Pc3D_Hall", "Alfano2009_case10_Pc3D_Hall", "Alfano2009_case11_Pc3D_Hall",
           "Alfano2009_case12_Pc3D_Hall", "Omitron08_3DNc_Pc3D_Hall", "CARA_Example2_Pc3D_Hall",
           "AlfanoCDM07_Pc3D_Hall_vs_MC"]
NOT_FLAGGED = ["CARA_Example1_Pc3D_Hall", "Alfano2009_case03_Pc3D_Hall", "Omitron01HighPc_MC_Kep2body",
               "Omitron02MaxRadialSigma_MC_Kep2body", "Omitron05MinMiss_DilutionMaxPc", "FrisbeeMaxPc_Test01_HBR5"]


@pytest.mark.parametrize("name", FLAGGED)
def test_validity_flags_slow_encounters(name):
    args, _ = load_vector(vectors()[name])
    result = check_2d_validity(*args)
    assert not result.valid
    assert result.reasons and all(isinstance(r, str) and r for r in result.reasons)


@pytest.mark.parametrize("name", NOT_FLAGGED)
def test_validity_passes_fast_encounters(name):
    args, _ = load_vector(vectors()[name])
    result = check_2d_validity(*args)
    assert result.valid, result.reasons
    assert result.reasons == []
    assert result.duration_ratio < 0.02 and result.offset_ratio < 0.01 and result.inaccuracy < 0.02


def test_validity_on_cdms():
    worldview = check_2d_validity(*cdm_args(WORLDVIEW_CDM))
    omitron = check_2d_validity(*cdm_args(OMITRON08_CDM, OMITRON08_HBR))
    terra = check_2d_validity(*cdm_args(TERRA_CDM))
    assert not worldview.valid and not omitron.valid
    assert any("differing by a factor" in r for r in worldview.reasons)
    assert terra.valid and terra.relative_speed > 1e4
    assert 50.0 < worldview.relative_speed < 60.0  # the CDM says 54 m/s


def test_validity_zero_relative_speed_and_comparison():
    case12 = check_2d_validity(*load_vector(vectors()["Alfano2009_case12_Pc3D_Hall"])[0])
    assert not case12.valid and "relative speed is zero" in case12.reasons[0]
    # Alfano case 5 (0.5 m/s but linear motion): the small-HBR estimate is pessimistic, Nc3D vs Pc2D is not.
    args = load_vector(vectors()["Alfano2009_case05_Pc3D_Hall"])[0]
    estimated = check_2d_validity(*args)
    measured = check_2d_validity(*args, compare_nc3d=True)
    assert not estimated.valid and estimated.inaccuracy > 0.02
    assert measured.valid and measured.inaccuracy_nc3d < 1e-3 and measured.nc3d == pytest.approx(0.04449, rel=1e-3)


# ----------------------------------------------------------------------------- API, batches, errors

def test_registered_as_states_method():
    method = PC_METHODS["nc3d"]
    assert method.inputs == "states" and method.function is pc_nc3d
    assert "Hall 2021" in method.source and method.validity


def test_batch_shapes_and_scalar_float():
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    r1, v1, c1, r2, v2, c2, hbr = args
    single = pc_nc3d(*args)
    assert isinstance(single, float)
    by_hbr = pc_nc3d(r1, v1, c1, r2, v2, c2, np.array([0.0, hbr, 2 * hbr]))
    assert by_hbr.shape == (3,)
    assert by_hbr[0] == 0.0 and by_hbr[1] == pytest.approx(single, rel=1e-12) and by_hbr[2] > 2 * single
    stacked = pc_nc3d(np.stack([r1, r1])[:, None], v1, np.stack([c1, c1])[:, None], r2, v2, c2, hbr)
    assert stacked.shape == (2, 1)
    np.testing.assert_allclose(stacked, single, rtol=1e-12)


def test_frame_rotation_invariance():
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    r1, v1, c1, r2, v2, c2, hbr = args
    ang = 0.4
    rot = np.array([[np.cos(ang), -np.sin(ang), 0.0], [np.sin(ang), np.cos(ang), 0.0], [0.0, 0.0, 1.0]])
    rot = rot @ np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.3), -np.sin(0.3)], [0.0, np.sin(0.3), np.cos(0.3)]])
    big = np.kron(np.eye(2), rot)
    turned = pc_nc3d(rot @ r1, rot @ v1, big @ c1 @ big.T, rot @ r2, rot @ v2, big @ c2 @ big.T, hbr)
    assert rel(turned, pc_nc3d(*args)) < 1e-4


def test_window_forms_and_cross_correlation():
    args, _ = load_vector(vectors()["Alfano2009_case05_Pc3D_Hall"])
    assert pc_nc3d(*args, window_s=1419.0) == pytest.approx(pc_nc3d(*args, window_s=(-1419.0, 1419.0)), rel=1e-12)
    terra = cdm_args(TERRA_CDM)
    objs = read_cdm(TERRA_CDM)["objects"]
    none = pc_nc3d(*terra)
    zero = pc_nc3d(*terra, cross_correlation=(0.0, objs[0]["dcp"][1], 0.0, objs[1]["dcp"][1]))
    xc = pc_nc3d(*terra, cross_correlation=(objs[0]["dcp"][0], objs[0]["dcp"][1], objs[1]["dcp"][0],
                                            objs[1]["dcp"][1]))
    assert zero == pytest.approx(none, rel=1e-12)
    assert xc != pytest.approx(none, rel=1e-3)  # the correlated density error changes the relative covariance


def test_large_hard_body_radius_switches_sphere_rule():
    """HBR >> a position sigma: the flux sits on a small patch of the sphere, too small for 5810 nodes."""
    r1, v1, c1, r2, v2, c2, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])[0]
    res = nc3d_single(r1, v1, c1, r2, v2, c2, 1000.0)
    assert res.converged and res.sphere_rule.startswith("Gauss product")
    assert rel(res.nc, pc(r1, v1, c1, r2, v2, c2, 1000.0, method="foster")) < 2e-3  # Lebedev alone: +2.9 %
    huge = nc3d_single(r1, v1, c1, r2, v2, c2, 2000.0)
    assert not huge.converged and math.isnan(huge.pc) and "too large" in huge.message
    assert nc3d_of_vector("CARA_Example1_Pc3D_Hall").sphere_rule == "Lebedev 5810"


def test_result_diagnostics():
    res = nc3d_of_vector("Omitron08_3DNc_Pc3D_Hall")
    assert res.times.shape == res.rates.shape and res.n_evaluations > 100
    peak = res.times[np.nanargmax(res.rates)]
    assert res.window[0] <= peak <= res.window[1]
    assert peak < 0.5 * sum(res.coppola) and res.window[0] < res.coppola[0]  # curved: earlier, window widened
    assert not res.reoriented and nc3d_of_vector("Alfano2009_case01_Pc3D_Hall").reoriented  # GEO retrograde


@pytest.mark.parametrize(("field", "value"), [
    ("cov1", np.eye(3)), ("r1", [1.0, 2.0]), ("r1", [np.nan, 0.0, 0.0]), ("hbr", -1.0), ("hbr", np.inf),
])
def test_bad_input_raises(field, value):
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    names = ["r1", "v1", "cov1", "r2", "v2", "cov2", "hbr"]
    bad = list(args)
    bad[names.index(field)] = value
    with pytest.raises(SpaceNavError) as info:
        pc_nc3d(*bad)
    assert info.value.field == field


def test_other_bad_inputs():
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    r1, v1, c1, r2, v2, c2, hbr = args
    with pytest.raises(SpaceNavError, match="broadcast"):
        pc_nc3d(np.stack([r1, r1]), v1, c1, np.stack([r2, r2, r2]), v2, c2, hbr)
    with pytest.raises(SpaceNavError, match="bound"):
        pc_nc3d(r1, 3.0 * v1, c1, r2, v2, c2, hbr)  # hyperbolic
    with pytest.raises(SpaceNavError) as info:
        pc_nc3d(*args, window_s=(10.0, -10.0))
    assert info.value.field == "window_s"
    with pytest.raises(SpaceNavError):
        check_2d_validity(np.stack([r1, r1]), v1, c1, r2, v2, c2, hbr)


# ----------------------------------------------------------------------------- building blocks

def test_sphere_rules_are_exact_for_polynomials():
    for nodes, weights in (sphere_rule(131), sphere_rule(17), gauss_product_rule(17)):
        assert weights.sum() == pytest.approx(4 * np.pi, rel=1e-13)
        x, y, z = nodes.T
        assert np.sum(weights * x**2 * y**2 * z**4) == pytest.approx(4 * np.pi / 315, rel=1e-12)  # degree 8
        np.testing.assert_allclose(np.linalg.norm(nodes, axis=1), 1.0, rtol=1e-14)
    assert sphere_rule(131)[0].shape == (5810, 3)
    with pytest.raises(ValueError):
        sphere_rule(4)


def test_equinoctial_roundtrip_and_jacobian():
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    r, v = args[0], args[1]
    el = np.empty(6)
    assert kern.cartesian_to_equinoctial(r, v, MU_EARTH, el)
    x, jac = np.empty(6), np.empty((6, 6))
    kern.state_and_jacobian(el, 0.0, MU_EARTH, x, jac)
    np.testing.assert_allclose(x, np.concatenate([r, v]), rtol=0, atol=1e-6)
    dt = 1234.5
    kern.state_and_jacobian(el, dt, MU_EARTH, x, jac)
    ref = kepler.propagate(np.concatenate([r, v])[None], np.array([[dt]]), MU_EARTH)[0, 0]
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-5)
    fd = np.empty((6, 6))
    xp, xm, dummy = np.empty(6), np.empty(6), np.empty((6, 6))
    for k in range(6):
        h = 1e-6 * max(abs(el[k]), 1e-3)
        ep, em = el.copy(), el.copy()
        ep[k] += h
        em[k] -= h
        kern.state_and_jacobian(ep, dt, MU_EARTH, xp, dummy)
        kern.state_and_jacobian(em, dt, MU_EARTH, xm, dummy)
        fd[:, k] = (xp - xm) / (2 * h)
    assert np.max(np.abs(fd - jac) / np.linalg.norm(jac, axis=0)) < 1e-6


def test_coppola_bounds_bracket_a_fast_encounter():
    args, _ = load_vector(vectors()["CARA_Example1_Pc3D_Hall"])
    r1, v1, c1, r2, v2, c2, hbr = args
    tau0, tau1 = coppola_bounds(r2 - r1, v2 - v1, c1 + c2, hbr)
    assert -1.0 < tau0 < 0.0 < tau1 < 1.0
    assert coppola_bounds(r2 - r1, np.zeros(3), c1 + c2, hbr) == (-math.inf, math.inf)
    res = nc3d_of_vector("CARA_Example1_Pc3D_Hall")
    assert res.window == pytest.approx((tau0, tau1))  # nothing significant at the edges: no widening
