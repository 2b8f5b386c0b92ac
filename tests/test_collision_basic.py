"""Pc methods used by the engine, checked against direct numerical integration.

(The full validation against published vectors is a separate work item; these
tests pin the two methods the engine needs to independent quadrature.)
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import integrate
from scipy.special import erf

from spacenav.collision import PC_METHODS, pc, pc_2d, project_to_encounter_plane


def dblquad_pc(miss, cov, hbr):
    """Reference: scipy dblquad of the 2D Gaussian density over the disc."""
    inv = np.linalg.inv(cov)
    norm = 1.0 / (2 * np.pi * np.sqrt(np.linalg.det(cov)))

    def density(y, x):
        d = np.array([x, y]) - miss
        return norm * np.exp(-0.5 * d @ inv @ d)

    val, _ = integrate.dblquad(density, -hbr, hbr, lambda x: -np.sqrt(hbr**2 - x**2),
                               lambda x: np.sqrt(hbr**2 - x**2), epsabs=0, epsrel=1e-11)
    return val


CASES = [
    (np.array([100.0, 50.0]), np.array([[200.0**2, 0.3 * 200 * 80], [0.3 * 200 * 80, 80.0**2]]), 10.0),
    (np.array([0.0, 0.0]), np.array([[50.0**2, 0.0], [0.0, 50.0**2]]), 20.0),
    (np.array([-300.0, 20.0]), np.array([[1000.0**2, 0.0], [0.0, 30.0**2]]), 5.0),
    (np.array([30.0, -10.0]), np.array([[15.0**2, 0.0], [0.0, 10.0**2]]), 40.0),  # HBR >> sigma
    (np.array([1500.0, 700.0]), np.array([[300.0**2, 100.0], [100.0, 200.0**2]]), 15.0),  # tiny Pc
]


@pytest.mark.parametrize(("miss", "cov", "hbr"), CASES)
def test_foster_matches_dblquad(miss, cov, hbr):
    ref = dblquad_pc(miss, cov, hbr)
    assert pc_2d(miss, cov, hbr, "foster") == pytest.approx(ref, rel=1e-7, abs=1e-300)


def test_chen_bai_close_to_foster_for_small_disc():
    miss = np.array([100.0, 50.0])
    cov = np.diag([300.0**2, 300.0**2])
    assert pc_2d(miss, cov, 1.0, "chen-bai") == pytest.approx(pc_2d(miss, cov, 1.0, "foster"), rel=1e-4)


def test_every_method_broadcasts_over_batches():
    miss = np.stack([c[0] for c in CASES])
    cov = np.stack([c[1] for c in CASES])
    hbr = np.array([c[2] for c in CASES])
    for name, method in PC_METHODS.items():
        if method.inputs != "encounter-plane":
            continue  # the states methods are tested in test_pc_monte_carlo.py and test_pc_3d.py
        batch = method.function(miss, cov, hbr)
        assert batch.shape == (len(CASES),), name
        single = [pc_2d(m, c, h, name) for m, c, h in CASES]
        np.testing.assert_allclose(batch, single, rtol=1e-12, err_msg=name)
        assert np.all((batch >= 0) & (batch <= 1))


def test_pc_from_states_projects_on_the_encounter_plane():
    r1, v1 = np.array([7e6, 0, 0]), np.array([0, 7500.0, 0])
    r2, v2 = np.array([7e6, 0, 120.0]), np.array([0, 0, 7500.0])
    cov1 = np.diag([100.0, 400.0, 50.0]) ** 2
    cov2 = np.diag([200.0, 300.0, 100.0]) ** 2
    dr, dv = r2 - r1, v2 - v1
    miss, cov2d = project_to_encounter_plane(dr, dv, cov1 + cov2)
    # dr is perpendicular to dv here up to the along-dv part; the projection drops it.
    assert np.linalg.norm(miss) <= np.linalg.norm(dr) + 1e-9
    assert pc(r1, v1, cov1, r2, v2, cov2, 5.0) == pytest.approx(dblquad_pc(miss, cov2d, 5.0), rel=1e-7)
    # a 6x6 covariance uses its position block
    big1 = np.zeros((6, 6))
    big1[:3, :3] = cov1
    assert pc(r1, v1, big1, r2, v2, cov2, 5.0) == pytest.approx(pc(r1, v1, cov1, r2, v2, cov2, 5.0), rel=1e-14)


def test_foster_with_an_exactly_known_position():
    """Zero covariance: Pc is 1 inside the hard-body disc and 0 outside."""
    zero = np.zeros((2, 2))
    assert pc_2d(np.array([3.0, 4.0]), zero, 10.0, "foster") == 1.0
    assert pc_2d(np.array([30.0, 4.0]), zero, 10.0, "foster") == 0.0
    line = np.diag([0.0, 5.0**2])  # x known exactly (2 m), y ~ N(0, 5 m): the chord |y| <= sqrt(96)
    expected = erf(np.sqrt(96.0) / (5.0 * np.sqrt(2.0)))
    assert pc_2d(np.array([2.0, 0.0]), line, 10.0, "foster") == pytest.approx(expected, rel=1e-12)


def test_constants_written_out_for_a_fast_start_equal_scipys():
    """validity._K_GAMMA and nc3d.RATE_CUT are literals (no scipy.special at import); they must be
    the erfcinv values they stand for."""
    import math

    from scipy.special import erfcinv

    from spacenav.collision import nc3d, validity

    assert math.sqrt(2.0) * float(erfcinv(validity.CONJUNCTION_GAMMA)) == validity._K_GAMMA
    assert float(np.exp(-(math.sqrt(2.0) * erfcinv(1e-6)) ** 2 / 2.0) / math.sqrt(2.0 * math.pi)) == nc3d.RATE_CUT
