"""Every encounter-plane Pc method against the published test vectors.

Vectors: tests/data/pc/pc_test_vectors.json (NASA CARA_Analysis_Tools, Orekit,
the original Space Navigator project; provenance per vector and in
tests/data/pc/PROVENANCE.md), converted to SI by tests/pc_vectors.py. The
tolerance is the source's own unless a comment says why not. The Monte Carlo and
3D vectors are checked in test_pc_monte_carlo.py and test_pc_3d.py.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from spacenav.collision import (
    CovarianceWarning,
    PcWarning,
    dilution_max_pc,
    frisbee_max_pc,
    pc,
    pc_chen_bai_ntw,
    pc_max_alfriend,
    project_to_encounter_plane,
)

from .pc_reference import reference_pc
from .pc_vectors import select, vectors

TWO_D = [v for v in vectors() if v.raw["input_type"] != "chen_bai_state_and_NTW_sigmas"
         and not any(k in v.name for k in ("Pc3D", "MonteCarlo", "MC_Kep", "Dilution", "Frisbee", "Pc_max", "square"))]


def test_every_vector_is_covered():
    """Each vector of the file is used by one of the Pc test modules."""
    names = {v.name for v in vectors()}
    here = {v.name for v in TWO_D}
    for word in ("Dilution", "Frisbee", "Pc_max", "square", "ChenBai"):
        here |= {v.name for v in select(word)}
    elsewhere = {n for n in names if any(k in n for k in ("Pc3D", "MonteCarlo", "MC_Kep"))}
    assert names == here | elsewhere
    assert len(names) == 84


@pytest.mark.parametrize("vector", TWO_D, ids=lambda v: v.name)
@pytest.mark.parametrize("method", ["foster", "elrod"])
def test_2d_vectors(vector, method):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr, method)
    expected = vector.expected
    if math.isnan(expected):
        assert math.isnan(got)
        assert any(issubclass(w.category, PcWarning) for w in caught)
        return
    tol = vector.tolerance
    if "NPD" in vector.name or "WithConjData_case1" in vector.name:
        # the non-positive-definite cases: remediated (with a warning), Pc as CARA
        assert any(issubclass(w.category, CovarianceWarning) for w in caught)
    if expected == 0:
        assert got <= 1e-10
        return
    rel = tol["value"] if tol["type"] == "RelTol" else 1e-3
    # CARA's own regression values (RelTol 1e-10 on PcCircle's fixed 64-point quadrature) carry that
    # quadrature's error, ~1e-4 when HBR >> sigma (docs/design.md §5): compare with 1e-3 there and check
    # against an independent high-precision integral instead (test_regression_values_carry_cara_error).
    rel = max(rel, 1e-3)
    assert got == pytest.approx(expected, rel=rel)


@pytest.mark.parametrize("vector", [v for v in TWO_D if v.tolerance.get("value") == 1e-10 and 0 < v.expected < 1],
                         ids=lambda v: v.name)
def test_regression_values_against_independent_integral(vector):
    """Where CARA's regression value is exact to 1e-10 we agree to 1e-8; where it differs, the
    independent adaptive integral (scipy QUADPACK, other variable order) sides with us."""
    miss, cov = project_to_encounter_plane(vector.r2 - vector.r1, vector.v2 - vector.v1,
                                           vector.cov1[:3, :3] + vector.cov2[:3, :3])
    ours = pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr)
    independent = reference_pc(miss, cov, vector.hbr)
    assert ours == pytest.approx(independent, rel=1e-9)
    cara_error = abs(vector.expected - independent) / independent
    assert cara_error < 3e-4  # CARA's 64-point quadrature error, as its notes say (~1e-4)


def test_square_hard_body_vectors_follow_the_small_disc_limit():
    """CARA's square HBR variants: for HBR << sigma (this case, 20 m against km sigmas) Pc is
    proportional to the area, so the circumscribing square gives 4/pi times the circle and the
    equal-area square the circle's value. (SpaceNav integrates circles only.)"""
    circle = select("Omitron01_Pc2D_Foster_circle")[0]
    value = pc(circle.r1, circle.v1, circle.cov1, circle.r2, circle.v2, circle.cov2, circle.hbr)
    square, equal_area = select("Omitron01_Pc2D_Foster_square")
    assert {square.name, equal_area.name} == {"Omitron01_Pc2D_Foster_square", "Omitron01_Pc2D_Foster_squareEquArea"}
    assert value * 4 / np.pi == pytest.approx(square.expected, rel=1e-3)
    assert value == pytest.approx(equal_area.expected, rel=1e-3)


def test_chen_bai_book_example():
    """Chen, Bai et al. 2017 p. 177 (ISS vs debris), as in the original project's test."""
    (v,) = select("ChenBai")
    i = v.raw["chen_bai_inputs"]
    got = pc_chen_bai_ntw(v.r1, v.v1, v.r2, v.v2, [i["sigma_1N"], i["sigma_1T"], i["sigma_1W"]],
                          [i["sigma_2N"], i["sigma_2T"], i["sigma_2W"]], i["cs_r1"] + i["cs_r2"])
    assert got == pytest.approx(v.expected, rel=1e-4)
    assert abs(got - v.expected) < 5e-8  # the source's own assertAlmostEqual


@pytest.mark.parametrize("vector", select("Pc_max"), ids=lambda v: v.name)
def test_alfriend_maximum_pc(vector):
    """Orekit's Alfriend1999Max on the Armellin/ESA set: relative difference ~1e-10 there."""
    miss, cov = project_to_encounter_plane(vector.r2 - vector.r1, vector.v2 - vector.v1, vector.cov1 + vector.cov2)
    assert pc_max_alfriend(miss, cov, vector.hbr) == pytest.approx(vector.expected, rel=1e-8)
    # and the exact maximum over scaling bounds the nominal Pc from above
    nominal = pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr)
    exact_max = pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr, "max")
    assert exact_max >= nominal


@pytest.mark.parametrize("vector", select("Dilution"), ids=lambda v: v.name)
def test_dilution_maximum_pc(vector):
    """CARA DilutionMaxPc (both covariances scaled) at commit a80d016: PcMax within 0.5 %, flag 11."""
    result = dilution_max_pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr)
    assert result.pc_max == pytest.approx(vector.expected, rel=5e-3)
    assert result.diluted == 11
    assert result.pc_max >= result.pc_unscaled


def test_dilution_flags_per_object():
    """The flag cases of CARA's DilutionMaxPc test 1: shrink one covariance so that only the other is diluted."""
    v = select("Omitron01HighPc_DilutionMaxPc")[0]
    args = (v.r1, v.v1, v.cov1[:3, :3], v.r2, v.v2, v.cov2[:3, :3], v.hbr)

    def flag(c1_scale, c2_scale):
        r1, v1, c1, r2, v2, c2, hbr = args
        return dilution_max_pc(r1, v1, c1 * c1_scale, r2, v2, c2 * c2_scale, hbr, scaling="separate").diluted

    assert flag(1.0, 1.0) == 11
    assert flag(1e-3, 1.0) == 1
    assert flag(1.0, 1e-6) == 10
    assert flag(1e-3, 1e-6) == 0


@pytest.mark.parametrize("vector", select("Frisbee"), ids=lambda v: v.name)
def test_frisbee_single_covariance_maximum(vector):
    """CARA FrisbeeMaxPc with the secondary covariance unknown (zeros): AbsTol 5e-7."""
    got = frisbee_max_pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, np.zeros((6, 6)), vector.hbr)
    assert abs(got - vector.expected) <= 5e-7
    # the manufactured case's secondary covariance is the worst case itself: RelTol 1e-4 vs Foster
    full = pc(vector.r1, vector.v1, vector.cov1, vector.r2, vector.v2, vector.cov2, vector.hbr)
    assert got == pytest.approx(full, rel=1e-4)
