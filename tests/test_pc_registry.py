"""The whole Pc registry on random encounter geometries.

``foster`` is checked against an independent adaptive integral (scipy's QUADPACK
in the other variable order, written here from the definition) to 1e-8; every
approximation is checked against ``foster`` within its documented domain and
accuracy (``PcMethod.domain`` / ``accuracy``); every method returns valid numbers
everywhere, broadcasts, and keeps scalars scalar. Geometries include aspect
ratios up to 1e4, HBR from 1e-3 to 1e3 sigma and Pc down to ~1e-30.
"""

from __future__ import annotations

import numpy as np
import pytest

from spacenav.collision import PC_METHODS, pc, pc_2d, pc_foster, principal_axes

from .pc_reference import random_encounters, random_geometries, reference_pc

ENCOUNTER_PLANE = sorted(n for n, m in PC_METHODS.items() if m.inputs == "encounter-plane")


@pytest.mark.parametrize(("aligned", "decades", "seed"), [(True, 4.0, 11), (False, 2.0, 12)])
def test_foster_against_independent_integral(aligned, decades, seed):
    miss, cov, hbr = random_geometries(400, seed=seed, max_aspect_decades=decades, axis_aligned=aligned)
    ours = pc_2d(miss, cov, hbr, "foster")
    ref = np.array([reference_pc(m, c, h) for m, c, h in zip(miss, cov, hbr, strict=True)])
    resolvable = ref > 1e-280
    rel = np.abs(ours - ref)[resolvable] / ref[resolvable]
    assert resolvable.sum() > 300
    assert rel.max() < 1e-8, f"worst {rel.max():.3g}"
    assert np.all(ours[~resolvable] < 1e-270)
    assert ref.min() < 1e-25 < 0.1 < ref.max()  # the sample spans tiny to large Pc


@pytest.mark.parametrize("name", ENCOUNTER_PLANE)
def test_documented_accuracy_against_foster(name):
    method = PC_METHODS[name]
    miss, cov, hbr = random_geometries(4000, seed=12)
    got = pc_2d(miss, cov, hbr, name)
    assert got.shape == hbr.shape
    assert np.all((got >= 0) & (got <= 1)), name
    reference = pc_foster(miss, cov, hbr)
    if name == "max":  # an upper bound, attained at some scale factor of the covariance
        assert np.all(got >= reference * (1 - 1e-9))
        scales = 10.0 ** np.linspace(-3, 3, 25)
        scanned = np.max([pc_foster(miss, cov * k, hbr) for k in scales], axis=0)
        assert np.all(got >= scanned * (1 - 1e-9))
        return
    if method.accuracy is None:
        assert name == "foster"
        return
    inside = method.domain(*principal_axes(miss, cov), hbr) & (reference > 1e-290)
    assert inside.sum() > 100, "the random sample should cover the documented domain"
    rel = np.abs(got[inside] - reference[inside]) / reference[inside]
    assert rel.max() <= method.accuracy, f"{name}: worst {rel.max():.3g} > documented {method.accuracy}"


@pytest.mark.parametrize("name", ENCOUNTER_PLANE)
def test_methods_broadcast_and_keep_scalars_scalar(name):
    miss, cov, hbr = random_geometries(6, seed=3, max_aspect_decades=1)
    batch = pc_2d(miss, cov, hbr, name)
    singles = [pc_2d(m, c, h, name) for m, c, h in zip(miss, cov, hbr, strict=True)]
    assert all(isinstance(s, float) for s in singles)
    np.testing.assert_allclose(batch, singles, rtol=1e-12, atol=1e-300)
    # one covariance for a (2, 3) batch of misses and radii
    grid = pc_2d(miss[:3][None, :, :] * np.array([1.0, 2.0])[:, None, None], cov[0], hbr[:3][None, :], name)
    assert grid.shape == (2, 3)


@pytest.mark.parametrize("name", ENCOUNTER_PLANE)
def test_edge_cases(name):
    cov = np.diag([100.0**2, 30.0**2])
    assert pc_2d([0.0, 0.0], cov, 0.0, name) == 0.0
    assert pc_2d([10.0, 0.0], cov, np.inf, name) == 1.0
    # a known position (zero covariance): 1 inside the disc, 0 outside
    assert pc_2d([3.0, 4.0], np.zeros((2, 2)), 5.5, name) == 1.0
    assert pc_2d([3.0, 4.0], np.zeros((2, 2)), 4.5, name) == 0.0


def test_states_api_broadcasts_batches():
    r1 = np.array([7.0e6, 0.0, 0.0])
    v1 = np.array([0.0, 7.5e3, 0.0])
    r2 = r1 + np.array([[0.0, 0.0, 100.0], [0.0, 0.0, 300.0], [50.0, 0.0, 0.0]])
    v2 = np.array([0.0, 0.0, 7.5e3])
    cov = np.diag([100.0, 400.0, 50.0]) ** 2
    batch = pc(r1, v1, cov, r2, v2, cov, 10.0)
    assert batch.shape == (3,)
    assert batch[0] > batch[1] > 0
    assert batch[0] == pytest.approx(pc(r1, v1, cov, r2[0], v2, cov, 10.0), rel=1e-14)


STATES_METHODS = sorted(n for n, m in PC_METHODS.items() if m.inputs == "states")


@pytest.mark.parametrize("name", STATES_METHODS)
def test_states_methods_agree_with_foster_on_fast_encounters(name):
    """Where the 2D model holds (fast LEO encounters, incl. retrograde orbits) the methods that
    follow the motion must give the 2D answer: Monte Carlo within 5 binomial sigmas, Nc3D 1 %."""
    r1, v1, cov1, r2, v2, cov2, hbr = random_encounters(30, seed=21)
    reference = pc(r1, v1, cov1, r2, v2, cov2, hbr, "foster")
    assert np.median(reference) > 1e-4 and np.any(reference > 1e-2)
    if name == "monte-carlo":
        trials = 20_000
        got = pc(r1, v1, cov1, r2, v2, cov2, hbr, name, trials=trials, seed=5)
        sigma = np.sqrt(np.maximum(reference * (1 - reference), 1.0 / trials) / trials)
        assert np.all(np.abs(got - reference) <= 5 * sigma), np.max(np.abs(got - reference) / sigma)
    else:
        got = pc(r1, v1, cov1, r2, v2, cov2, hbr, name)
        big = reference > 1e-8
        rel = np.abs(got - reference)[big] / reference[big]
        assert rel.max() <= 1e-2, f"{name}: worst {rel.max():.3g}"
