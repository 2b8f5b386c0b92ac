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
    """ITRF states: the along-track axis follows v + w x r (DESIGN.md §2), not the Earth-relative v."""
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
