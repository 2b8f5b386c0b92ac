"""Covariance tools: frames, combination, sigmas, and CARA's remediation of
non-positive-definite covariances (checked against the worked examples documented
in CARA's RemediateCovariance2x2.m, nasa/CARA_Analysis_Tools)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from spacenav.collision import (
    CovarianceWarning,
    clip_eigenvalues,
    combined_covariance,
    frame_to_rtn,
    inertial_velocity,
    pc_2d,
    remediate_2x2,
    rtn_sigmas,
    rtn_to_frame,
    sigmas,
)
from spacenav.core.frames import rtn_basis


def _packed(c11, c21, c22):
    return np.array([[c11, c21], [c21, c22]])


def test_remediation_leaves_positive_definite_covariances_alone():
    """CARA's cases 1 and 2: positive definite, not remediated."""
    for packed, hbr in (((11.493179239816058, -0.769923146607295, 0.707747983192529), 0.020),
                        ((0.002280085895642, 0.001406387796577, 0.001118756581322), 0.020)):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            out = remediate_2x2(_packed(*packed), hbr)
        np.testing.assert_array_equal(out, _packed(*packed))


def test_remediation_clips_eigenvalues_like_cara():
    """CARA's case 3: an NPD covariance remediated to the documented matrix."""
    cov = _packed(3.775449988240942e12, 1.989896921166833e12, 1.048799414199283e12)
    with pytest.warns(CovarianceWarning, match="1 non-positive-definite"):
        out = remediate_2x2(cov, 52.84)
    expected = _packed(3.775449989181141e12, 1.989896919382987e12, 1.048799417583792e12)
    np.testing.assert_allclose(out, expected, rtol=1e-9)
    assert np.linalg.eigvalsh(out).min() > 0


def test_unremediable_covariance_gives_nan():
    """CARA's case 4 (and case 5: the good one of a batch is kept)."""
    bad = _packed(3.775449987954567e3, 1.989896922635340e12, 1.048799406668917e12)
    good = _packed(0.002280085895642, 0.001406387796577, 0.001118756581322)
    with pytest.warns(CovarianceWarning, match="could not be remediated"):
        out = remediate_2x2(np.stack([good, bad]), np.array([0.020, 0.05284]))
    np.testing.assert_array_equal(out[0], good)
    assert np.isnan(out[1]).all()
    with pytest.warns(CovarianceWarning):
        assert np.isnan(pc_2d([1.0, 0.0], bad, 0.05284))


def test_semidefinite_covariances_are_valid():
    """A known position or a line density is a valid covariance: no remediation, exact Pc."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert pc_2d([0.0, 0.0], np.zeros((2, 2)), 1.0) == 1.0
        line = pc_2d([0.0, 0.5], np.diag([4.0, 0.0]), 1.0)
    chord = np.sqrt(1.0 - 0.25)
    from scipy.stats import norm
    assert line == pytest.approx(norm.cdf(chord / 2.0) - norm.cdf(-chord / 2.0), rel=1e-12)


def test_clip_eigenvalues_keeps_eigenvectors():
    rng = np.random.default_rng(1)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    cov = q @ np.diag([-1.0, 2.0, 5.0]) @ q.T
    fixed, changed = clip_eigenvalues(cov, 0.5)
    assert changed
    np.testing.assert_allclose(fixed, q @ np.diag([0.5, 2.0, 5.0]) @ q.T, atol=1e-12)


def test_rtn_round_trip_and_sigmas():
    r = np.array([7.0e6, 1.0e5, -2.0e5])
    v = np.array([-100.0, 7.4e3, 1.0e3])
    cov_rtn = np.diag([10.0, 200.0, 30.0]) ** 2
    cov_rtn[0, 1] = cov_rtn[1, 0] = 0.3 * 10 * 200
    eci = rtn_to_frame(cov_rtn, r, v)
    np.testing.assert_allclose(frame_to_rtn(eci, r, v), cov_rtn, atol=1e-9)
    np.testing.assert_allclose(rtn_sigmas(eci, r, v), [10.0, 200.0, 30.0], rtol=1e-12)
    # the radial variance is the variance along r
    r_hat = r / np.linalg.norm(r)
    assert r_hat @ eci @ r_hat == pytest.approx(100.0, rel=1e-12)
    big = np.zeros((6, 6))
    big[:3, :3] = cov_rtn
    big[3:, 3:] = np.diag([0.1, 0.2, 0.05]) ** 2
    np.testing.assert_allclose(frame_to_rtn(rtn_to_frame(big, r, v), r, v), big, atol=1e-9)
    assert sigmas(np.diag([4.0, 9.0])).tolist() == [2.0, 3.0]


def test_earth_fixed_rtn_uses_the_inertial_velocity():
    """ITRF states: the along-track axis follows v + w x r (docs/design.md, Frames), not the Earth-relative v."""
    r = np.array([6.9e6, 0.0, 0.0])
    v_fixed = np.array([0.0, 1.0e3, 7.4e3])  # Earth-relative velocity of a ~98 deg orbit
    v_inertial = inertial_velocity(r, v_fixed)
    assert v_inertial[1] == pytest.approx(1.0e3 + 7.292115146706979e-5 * 6.9e6)
    cov_rtn = np.diag([10.0, 500.0, 20.0]) ** 2
    fixed = rtn_to_frame(cov_rtn, r, v_fixed, earth_fixed=True)
    t_hat = rtn_basis(r, v_inertial)[1]
    assert t_hat @ fixed @ t_hat == pytest.approx(500.0**2, rel=1e-12)
    naive = rtn_to_frame(cov_rtn, r, v_fixed)
    assert not np.allclose(naive, fixed, rtol=1e-3)


def test_combined_covariance_uses_position_blocks():
    a, b = np.eye(6) * 2.0, np.eye(3) * 3.0
    np.testing.assert_array_equal(combined_covariance(a, b), np.eye(3) * 5.0)


def test_rtn_to_eci_is_the_frame_of_the_state():
    """R along r, N along r x v, T = N x R, for states of any leading shape (vectors broadcast)."""
    from spacenav.core.frames import eci_to_rtn, rtn_to_eci

    rng = np.random.default_rng(5)
    r, v = rng.normal(size=(4, 2, 3)) * 7e6, rng.normal(size=(4, 2, 3)) * 7e3
    r_hat = r / np.linalg.norm(r, axis=-1, keepdims=True)
    n_hat = np.cross(r, v) / np.linalg.norm(np.cross(r, v), axis=-1, keepdims=True)
    for axis, expected in ((0, r_hat), (1, np.cross(n_hat, r_hat)), (2, n_hat)):
        assert np.allclose(rtn_to_eci(np.eye(3)[axis], r, v), expected, rtol=0, atol=1e-15)
    x = rng.normal(size=(4, 2, 3))
    assert np.allclose(eci_to_rtn(rtn_to_eci(x, r, v), r, v), x, rtol=0, atol=1e-14)


def test_principal_axes_are_the_eigen_decomposition():
    """The compiled principal axes against numpy's eigh: sigmas = sqrt(eigenvalues), the miss
    components along the eigenvectors (up to sign), for thin, isotropic and axis-aligned cases."""
    from spacenav.collision import principal_axes

    rng = np.random.default_rng(7)
    a = rng.normal(0.0, 100.0, (500, 2, 2)) * rng.uniform(0.0, 1.0, (500, 1, 1)) ** 4
    cov = a @ np.swapaxes(a, 1, 2)
    cov[:20] = np.eye(2) * rng.uniform(0.1, 5.0, (20, 1, 1))  # isotropic
    cov[20:40] = np.diag([1e-8, 1e6])  # thin, along y
    cov[40:60] = np.diag([1e6, 1e-8])  # thin, along x
    miss = rng.normal(0.0, 300.0, (500, 2))
    u1, u2, s1, s2 = principal_axes(miss, cov)
    values, vectors = np.linalg.eigh(cov)  # ascending: column 1 is the major axis
    np.testing.assert_allclose(s1, np.sqrt(values[:, 1]), rtol=1e-12)
    np.testing.assert_allclose(s2, np.sqrt(np.maximum(values[:, 0], 0.0)), rtol=1e-6, atol=1e-9)
    generic = slice(60, None)  # eigh's eigenvectors of a repeated eigenvalue are arbitrary
    np.testing.assert_allclose(np.abs(u1[generic]), np.abs(np.einsum("ij,ij->i", miss, vectors[:, :, 1]))[generic],
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(np.hypot(u1, u2), np.hypot(miss[:, 0], miss[:, 1]), rtol=1e-14)
    np.testing.assert_allclose(np.abs(u1[40:60]), np.abs(miss[40:60, 0]), rtol=1e-14)
    assert np.isnan(principal_axes(np.zeros(2), np.full((2, 2), np.nan))[0])


def test_combined_position_covariance_is_the_sum_of_the_rotated_ones():
    """frames.combined_position_covariance against each uncertainty's own ECI covariance, summed:
    RTN sigmas, a full RTN covariance, an isotropic one and one given in ECI."""
    from spacenav.core.frames import combined_position_covariance
    from spacenav.model import Uncertainty

    uncertainties = [Uncertainty(sigma_rtn_m=(50.0, 400.0, 30.0)),
                     Uncertainty(covariance=[[900.0, 120.0, 5.0], [120.0, 4e4, -30.0], [5.0, -30.0, 400.0]]),
                     Uncertainty(sigma_rtn_m=(80.0, 80.0, 80.0)),
                     Uncertainty(covariance=[[100.0, 20.0, 0.0], [20.0, 300.0, 0.0], [0.0, 0.0, 50.0]], frame="ECI")]
    rng = np.random.default_rng(3)
    n = 40
    first, second = rng.integers(0, 4, n), rng.integers(0, 4, n)
    r = rng.normal(0.0, 7e6, (2, n, 3))
    v = np.cross(r, rng.normal(0.0, 1.0, (2, n, 3)))
    v *= 7500.0 / np.linalg.norm(v, axis=-1, keepdims=True)
    states = np.concatenate([r, v], axis=-1)
    got = combined_position_covariance(np.array([u.position_covariance() for u in uncertainties]),
                                       np.array([u.position_covariance_rotates for u in uncertainties]),
                                       first, second, states[0], states[1])
    for c in range(n):
        want = (uncertainties[first[c]].position_covariance_eci(r[0, c], v[0, c])
                + uncertainties[second[c]].position_covariance_eci(r[1, c], v[1, c]))
        np.testing.assert_allclose(got[c], want, rtol=1e-13, atol=1e-9)
    assert [u.position_covariance_rotates for u in uncertainties] == [True, True, False, False]
